"""``python -m benchmarks.stored_vessels``: what a stored ship costs (docs/service.md, "Stored vessels").

Against a ``python -m backend`` of its own (or ``--api``), once /health says ready: the time of POST /vessels
for new ships (``--repeat`` of them, each a base ship with one value changed), and for each such ship its
first and second simulation (the 150 s step of the contract at 0.1 s) beside the median of the same run of
its built-in base ship. The issue's targets: POST /vessels <= 50 ms, a stored ship's first
simulation within 1.5 x a built-in's. Prints JSON (``--json`` also writes it).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
import uuid
from typing import Any

import httpx

from benchmarks.load import START_TIMEOUT_S, _machine, _service, _wait_healthy
from shared_models.particulars import EXAMPLE

API = "/api/v1"
RUN = {"duration_s": 150, "sample_time_s": 0.1, "rudder": {"kind": "step", "angle_deg": 10}}
BASES = {"naval_vessel": "N_|u|r", "kvlcc2": "N_r", "mariner": "N_r"}


def _ms(c: httpx.Client, method: str, path: str, body: dict[str, Any]) -> tuple[float, httpx.Response]:
    t0 = time.perf_counter()
    r = c.request(method, f"{API}{path}", json=body)
    return (time.perf_counter() - t0) * 1e3, r


def measure(url: str, repeat: int, duration: float = 150.0) -> dict[str, Any]:
    """Each built-in run is timed between two stored ships' runs (paired, so that a change of the
    machine's load moves both)."""
    out: dict[str, Any] = {}
    run = {**RUN, "duration_s": duration}
    with httpx.Client(base_url=url, timeout=120.0) as c:
        for base, name in BASES.items():
            value = next(
                p["value"] for p in c.get(f"{API}/vessels/{base}").json()["parameters"] if p["name"] == name
            )
            _ms(c, "POST", "/simulations", {**run, "vessel": base})  # its build cached, as a user's
            builtin: list[float] = []
            posts, firsts, seconds = [], [], []
            for k in range(repeat):
                body = {
                    "from": "table",
                    "name": f"bench {uuid.uuid4().hex[:8]}",
                    "base": base,
                    "parameters": {name: value * (1.0 + 0.01 * (k + 1))},
                }
                ms, r = _ms(c, "POST", "/vessels", body)
                assert r.status_code == 201, r.text
                posts.append(ms)
                vid, token = r.json()["id"], r.json()["delete_token"]
                first, r = _ms(c, "POST", "/simulations", {**run, "vessel": vid})
                assert r.status_code == 200, r.text
                firsts.append(first)
                seconds.append(_ms(c, "POST", "/simulations", {**run, "vessel": vid})[0])
                builtin.append(_ms(c, "POST", "/simulations", {**run, "vessel": base})[0])
                c.delete(f"{API}/vessels/{vid}", headers={"Authorization": f"Bearer {token}"})

            med = statistics.median(builtin)
            out[f"table on {base}"] = {
                "post_vessels_ms_median": round(statistics.median(posts), 2),
                "post_vessels_ms_max": round(max(posts), 2),
                "builtin_run_ms_median": round(med, 2),
                "stored_first_run_ms_median": round(statistics.median(firsts), 2),
                "stored_first_run_ratio": round(statistics.median(firsts) / med, 3),
                "stored_second_run_ms_median": round(statistics.median(seconds), 2),
            }
        # a ship from main particulars (the contract's 140 m feeder, a speed changed each time): the MMG
        # regressions and the propeller's self-propulsion point computed in the request
        for model in ("mmg", "linear"):
            posts, firsts = [], []
            for k in range(repeat):
                body = {
                    "from": "particulars",
                    "model": model,
                    "name": f"bench {uuid.uuid4().hex[:8]}",
                    "particulars": {**EXAMPLE, "speed_m_s": 8.0 + 0.01 * k},
                }
                ms, r = _ms(c, "POST", "/vessels", body)
                assert r.status_code == 201, r.text
                posts.append(ms)
                vid, token = r.json()["id"], r.json()["delete_token"]
                first, r = _ms(c, "POST", "/simulations", {**run, "vessel": vid})
                assert r.status_code == 200, r.text
                firsts.append(first)
                c.delete(f"{API}/vessels/{vid}", headers={"Authorization": f"Bearer {token}"})
            out[f"particulars, {model}"] = {
                "post_vessels_ms_median": round(statistics.median(posts), 2),
                "post_vessels_ms_max": round(max(posts), 2),
                "stored_first_run_ms_median": round(statistics.median(firsts), 2),
            }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--api", default=None, help="a running service (default: start one)")
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--duration", type=float, default=150.0, help="each run's duration (s)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    with _service(args.api) as (url, proc):
        _wait_healthy(url, START_TIMEOUT_S, proc)
        result = {"machine": _machine(), "stored_vessels": measure(url, args.repeat, args.duration)}
    text = json.dumps(result, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
