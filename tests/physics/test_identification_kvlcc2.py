"""The real case of issue 27: the KVLCC2 identified from MARIN's SIMMAN free-running 10/10 zig-zags.

The records are public but carry no licence, so they are not in this repository: this module reads them
from ``RUDDERLAB_SIMMAN_DIR`` (the six ``MARIN_FREE_KVLCC2_*_m.dat`` files as published; docs/kvlcc2.md
names the source) and is skipped where that is not set. ``python -m benchmarks.identification_kvlcc2``
prints the whole comparison; docs/identification.md has its numbers, and says that the issue's goal for
the held-out manoeuvres is *not* reached by this fit.

What is asserted: the record metrics of the identification (its reading of the records: trim, switching
heading, overshoots, tactical diameter) are MARIN's as docs/kvlcc2.md measured them independently with
the manoeuvre metric functions; the fit converges, and the identified ship's own 10/10 zig-zags (its
steering machine, the closed loop) are nearer the tank's than the published set's.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from backend.ships.identification import identify, records
from backend.ships.manoeuvres import runs
from backend.ships.manoeuvres.base import Setup
from backend.ships.vessels.base import Vessel
from benchmarks import identification_kvlcc2 as kv

DIR = os.environ.get("RUDDERLAB_SIMMAN_DIR")
pytestmark = pytest.mark.skipif(
    not DIR, reason="RUDDERLAB_SIMMAN_DIR not set: the SIMMAN records are not distributed with RudderLab"
)

# docs/kvlcc2.md, "Against the SIMMAN free-running tests": MARIN's runs measured with the service's metrics
MARIN_OVERSHOOTS = {"zz_10": (9.35, 15.17), "zz_-10": (8.12, 22.00), "zz_20": (15.66, 12.74),
                    "zz_-20": (12.59, 16.02)}  # fmt: skip
MARIN_TACTICAL_L = {"tc_35": 3.07, "tc_-35": 3.33}


@pytest.fixture(scope="module")
def result() -> tuple[identify.Result, Vessel]:
    assert DIR is not None
    vessel = kv.base_vessel()
    limit = vessel.table.published["delta_max"]

    def record(name: str, where: str, fitted: bool) -> records.Record:
        cols = kv.read(Path(DIR) / f"MARIN_FREE_KVLCC2_{name}_m.dat")
        keep = {"time_s", "rudder_deg", "heading_deg", "yaw_rate_deg_s"}
        if not fitted:
            keep |= {"north_m", "east_m"}
        return records.check_record({k: v for k, v in cols.items() if k in keep}, name, where, None, limit)

    fit = [record(n, f"records.{i}", True) for i, n in enumerate(kv.FIT)]
    held = [record(n, f"validation.{i}", False) for i, n in enumerate(kv.HELD_OUT)]
    return identify.identify(identify.plan(vessel, fit, held, list(kv.PARAMETERS))), vessel


def test_the_records_read_as_docs_kvlcc2_measured_them(result: tuple[identify.Result, Vessel]) -> None:
    res, vessel = result
    L = vessel.table.published["L_pp"]
    for v in res.validation:
        assert v.record_metrics is not None, v.label
        if v.kind == "zigzag":
            got = v.record_metrics.overshoots_deg[:2]
            assert got == pytest.approx(MARIN_OVERSHOOTS[v.label], abs=0.05), v.label
        else:
            assert v.kind == "turning_circle"
            td = v.record_metrics.tactical_diameter_m
            assert td is not None and td / L == pytest.approx(MARIN_TACTICAL_L[v.label], abs=0.01)


def test_the_fit_improves_on_the_published_set_where_it_was_fitted(
    result: tuple[identify.Result, Vessel],
) -> None:
    res, vessel = result
    assert res.status == "converged"
    identified = {e.name: e.scale for e in res.estimates}
    for side, label in (("port", "zz_10"), ("starboard", "zz_-10")):
        marin = MARIN_OVERSHOOTS[label]

        def error(scales: dict[str, float], side: str = side, marin: tuple[float, float] = marin) -> float:
            zz = runs.zigzag(
                Setup(vessel, scales=scales), side, math.radians(10.0), math.radians(10.0)
            ).zigzag
            assert zz is not None
            return max(abs(math.degrees(o.angle) - m) for o, m in zip(zz.overshoots[:2], marin, strict=True))

        assert error(identified) < error({}), side


def test_a_rudder_bias_per_record_fits_the_zigzags_but_is_no_single_neutral_angle(
    result: tuple[identify.Result, Vessel],
) -> None:
    """Set A (N_r, N_v, Y_v, Y_r) with each record's rudder bias (docs/identification.md, "With a rudder
    bias per record"): both 10/10s fitted to within 0.6 deg heading RMS, better than without it, and the
    two biases differ by far more than their standard errors — the bias soaks up an asymmetry of the
    port-first record, it is not the ship's one straight-running trim (-0.8 deg in both records)."""
    assert DIR is not None
    plain, vessel = result
    limit = vessel.table.published["delta_max"]
    keep = {"time_s", "rudder_deg", "heading_deg", "yaw_rate_deg_s"}
    fit = [
        records.check_record(
            {k: v for k, v in kv.read(Path(DIR) / f"MARIN_FREE_KVLCC2_{n}_m.dat").items() if k in keep},
            n, f"records.{i}", None, limit,
        )
        for i, n in enumerate(kv.FIT)
    ]  # fmt: skip
    res = identify.identify(identify.plan(vessel, fit, (), ["N_r", "N_v", "Y_v", "Y_r"], rudder_bias=True))
    assert res.status == "converged"
    worst_plain = max(f.errors.rms["heading_deg"] for f in plain.fit)
    for f in res.fit:
        assert f.errors.rms["heading_deg"] < 0.6 < worst_plain
    port, starboard = res.fit
    assert port.rudder_bias is not None and starboard.rudder_bias is not None
    assert port.rudder_bias_std_error is not None and starboard.rudder_bias_std_error is not None
    gap = abs(port.rudder_bias - starboard.rudder_bias)
    assert math.degrees(gap) > 0.5
    assert gap > 20.0 * (port.rudder_bias_std_error + starboard.rudder_bias_std_error)
