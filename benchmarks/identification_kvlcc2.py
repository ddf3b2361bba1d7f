"""``python -m benchmarks.identification_kvlcc2 DIR``: the real case of issue 27, on the public SIMMAN KVLCC2
free-running records of MARIN (docs/kvlcc2.md names them and where they are published; they carry no
licence, so they are not in this repository: ``DIR`` holds ``MARIN_FREE_KVLCC2_{zz_10,zz_-10,zz_20,zz_-20,
tc_35,tc_-35}_m.dat`` as published, or set ``RUDDERLAB_SIMMAN_DIR``).

The base is ``kvlcc2`` (full scale, Yasukawa & Yoshimura 2015's set) at MARIN's propeller speed, 91.7 rpm
(``n_P`` = 1.5283 rps, as docs/kvlcc2.md runs it). Fitted: the two 10/10 zig-zags. Predicted, with the
records' own rudder: the two 20/20 zig-zags and the two 35 deg turning circles. For each held-out record
the overshoots or the tactical diameter of the record, of the identified ship and of the published set,
measured the same way (``backend/ships/identification/metrics.py``).

Reading the files: 11 columns, t, north, east, heel, heading, the earth-fixed velocity (north, east), p,
r, rudder, rpm (degrees, m, s). Every value is printed with 3 significant digits, so after 100 s the time
column steps by whole seconds: the time is rebuilt as i * dt, dt the slope of a straight line through
(i, t) of every row (0.1353 s). The speed is the magnitude of the earth-fixed velocity (no current).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from backend.services import vessels as service
from backend.ships.identification import identify, records
from backend.ships.manoeuvres import runs
from backend.ships.manoeuvres.base import Setup
from backend.ships.vessels.base import Vessel
from backend.ships.vessels.stored import vessel_of

MARIN_RPS = 1.5283  # 91.7 rpm, the records' propeller speed (docs/kvlcc2.md)
FIT = ("zz_10", "zz_-10")
HELD_OUT = ("zz_20", "zz_-20", "tc_35", "tc_-35")
PARAMETERS = ("N_r", "N_v", "Y_v", "Y_r", "N_rrr", "Y_vrr")  # set D of docs/identification.md


def read(path: Path) -> dict[str, np.ndarray]:
    """A MARIN ``.dat`` file as record columns (module doc)."""
    rows = []
    for line in path.read_text(encoding="latin-1").splitlines():
        parts = line.split()
        if len(parts) == 11:
            try:
                rows.append([float(x) for x in parts])
            except ValueError:
                continue
    a = np.array(rows)
    i = np.arange(a.shape[0])
    dt = float(np.polyfit(i, a[:, 0], 1)[0])
    return {
        "time_s": i * dt,
        "north_m": a[:, 1],
        "east_m": a[:, 2],
        "heading_deg": a[:, 4],
        "speed_m_s": np.hypot(a[:, 5], a[:, 6]),
        "yaw_rate_deg_s": a[:, 8],
        "rudder_deg": a[:, 9],
    }


def trim(rudder: np.ndarray) -> float:
    """The straight-running rudder before the order (the first 5 s): the tank's ship needs -0.8 to -1.2 deg
    to go straight (its propeller's side force, which the model does not have)."""
    return float(np.mean(rudder[:37]))


def base_vessel() -> Vessel:
    """``kvlcc2`` at MARIN's propeller speed, registered as a stored ship would be; its rudder limit 36 deg
    (the turns' records reach 35.2 deg: their straight-running trim of -0.8 deg added to the 35 deg order,
    and a rudder beyond the ship's limit is refused)."""
    request = SimpleNamespace(
        family=None, base="kvlcc2", options=None, parameters={"n_P": MARIN_RPS, "delta_max": 36.0},
        name="KVLCC2 at 91.7 rpm",
        source=None, description=None, hull_style=None,
    )  # fmt: skip
    definition = service.from_table(request, service.definition_of("kvlcc2"))
    definition, _ = service.with_id(definition)
    return vessel_of(dataclasses.replace(definition))


def own_manoeuvres(vessel: Vessel, scales: dict[str, float]) -> dict[str, object]:
    """The ship's own standard manoeuvres (its steering machine, the closed-loop zig-zag), as
    docs/kvlcc2.md runs them beside MARIN's: 10/10 and 20/20 both sides (overshoots, deg), 35 deg turns
    (advance and tactical diameter, L)."""
    setup = Setup(vessel, scales=scales)
    L = vessel.table.published["L_pp"]
    out: dict[str, object] = {}
    for angle in (10.0, 20.0):
        for side in ("port", "starboard"):
            zz = runs.zigzag(setup, side, math.radians(angle), math.radians(angle)).zigzag
            assert zz is not None
            out[f"zz {angle:g}/{angle:g} {side}"] = [
                round(math.degrees(o.angle), 2) for o in zz.overshoots[:2]
            ]
    for side in ("port", "starboard"):
        tc = runs.turning_circle(setup, side, math.radians(35.0)).turning
        assert tc is not None
        # a ship that never turns through 180 deg has no tactical diameter: None
        out[f"turn 35 {side}"] = [
            None if x is None else round(x / L, 3) for x in (tc.advance, tc.tactical_diameter)
        ]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("dir", nargs="?", default=os.environ.get("RUDDERLAB_SIMMAN_DIR"))
    parser.add_argument("--parameters", default=",".join(PARAMETERS), help="comma-separated, or 'auto'")
    parser.add_argument(
        "--channels",
        default="heading_deg,yaw_rate_deg_s",
        help="the fitted records' columns (comma-separated)",
    )
    parser.add_argument(
        "--trimmed",
        action="store_true",
        help="drive the model by the rudder less its straight-running trim (default: as recorded)",
    )
    parser.add_argument(
        "--rudder-bias",
        action="store_true",
        help="estimate each fitted record's rudder neutral angle too (the request's rudder_bias)",
    )
    parser.add_argument(
        "--bounds",
        default="",
        help="factor bounds, e.g. 'N_rrr=0.5:2,Y_vrr=0.5:2' (the request's bounds)",
    )
    parser.add_argument("--json", help="also write the results to this file")
    args = parser.parse_args()
    if not args.dir:
        raise SystemExit("give the directory of the MARIN records (or RUDDERLAB_SIMMAN_DIR): see the doc")
    folder = Path(args.dir)
    vessel = base_vessel()
    limit = vessel.table.published["delta_max"]

    keep = {"time_s", "rudder_deg", *args.channels.split(",")}

    def record(name: str, where: str, only: set[str] | None) -> records.Record:
        cols = read(folder / f"MARIN_FREE_KVLCC2_{name}_m.dat")
        if only is not None:
            cols = {k: v for k, v in cols.items() if k in only}
        if args.trimmed:
            cols["rudder_deg"] = cols["rudder_deg"] - trim(cols["rudder_deg"])
        return records.check_record(cols, name, where, None, limit)

    fit = [record(n, f"records.{i}", keep) for i, n in enumerate(FIT)]
    # held out with the track: a turn's tactical diameter needs it
    held = [record(n, f"validation.{i}", keep | {"north_m", "east_m"}) for i, n in enumerate(HELD_OUT)]
    names = None if args.parameters == "auto" else args.parameters.split(",")
    t0 = time.perf_counter()
    bounds = {}
    for item in filter(None, args.bounds.split(",")):
        name, _, pair = item.partition("=")
        lo, _, hi = pair.partition(":")
        bounds[name] = (float(lo), float(hi))
    plan = identify.plan(vessel, fit, held, names, rudder_bias=args.rudder_bias, factor_bounds=bounds)
    res = identify.identify(plan)
    elapsed = time.perf_counter() - t0
    out: dict[str, object] = {
        "time_s": round(elapsed, 1),
        "status": res.status,
        "evaluations": res.iterations,
        "runs": res.runs,
        "estimates": {
            e.name: [round(e.scale, 4), [round(x, 4) for x in e.ci95_scale]] for e in res.estimates
        },
        "warnings": list(res.warnings),
        "fit_rms": {f.label: {c: round(v, 4) for c, v in f.errors.rms.items()} for f in res.fit},
        "rudder_bias_deg": {
            f.label: [
                round(math.degrees(f.rudder_bias), 3),
                round(math.degrees(f.rudder_bias_std_error or 0.0), 3),
            ]
            for f in res.fit
            if f.rudder_bias is not None
        },
    }
    if res.choice is not None:
        out["chosen"] = list(res.choice.parameters)
    L = vessel.table.published["L_pp"]
    table = {}
    for v in res.validation:
        row: dict[str, object] = {"kind": v.kind}
        for who, m in (("record", v.record_metrics), ("identified", v.identified_metrics),
                       ("published", v.base_metrics)):  # fmt: skip
            if m is None:
                row[who] = None
            elif m.kind == "zigzag":
                row[who] = [round(x, 2) for x in m.overshoots_deg[:2]]
            else:
                td = m.tactical_diameter_m
                adv = m.advance_m
                row[who] = {"tactical_diameter_L": None if td is None else round(td / L, 3),
                            "advance_L": None if adv is None else round(adv / L, 3)}  # fmt: skip
        row["heading_rms_deg"] = {"identified": round(v.identified.rms["heading_deg"], 2),
                                  "published": round(v.base.rms["heading_deg"], 2)}  # fmt: skip
        table[v.label] = row
    out["held_out"] = table
    identified = {e.name: e.scale for e in res.estimates}
    out["own_manoeuvres"] = {
        "identified": own_manoeuvres(vessel, identified),
        "published": own_manoeuvres(vessel, {}),
    }
    print(json.dumps(out, indent=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
