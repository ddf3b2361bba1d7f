"""``python -m benchmarks.hardening``: the hardening issue's measurements, on loopback (its own uvicorn).

1. Each bad request of the issue: its status and how long the answer took (the target: 4xx within 1 s).
2. The server's memory (VmRSS) before and after the 100 x 7200 s batch probe, repeated (target: < 200 MB).
3. GET /health latency (p50, p99, max) while 40 heavy requests are in flight (target: p99 <= 50 ms),
   and what the 40 got (200 / 503 with Retry-After).
4. The largest allowed run as JSON and CSV: its time, and /health's worst latency meanwhile.

Bounded: every request has a timeout, and the whole run stops by itself (a few minutes).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import subprocess
import sys
import threading
import time
from collections import Counter
from typing import Any

import httpx

from benchmarks.http import free_port

STEP = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}}
HEAVY = {**STEP, "duration_s": 7200, "sample_time_s": 1.0, "parameters": {"T_delta": 0.01}}  # 1.44 M steps
LARGEST = {**STEP, "duration_s": 7199.964, "sample_time_s": 0.036}  # 200 000 samples: the most a run may give

PROBES: list[tuple[str, str, Any]] = [
    ("T_delta 0", "/simulations", {**STEP, "parameters": {"T_delta": 0}}),
    ("delta_dot_max 0", "/simulations", {**STEP, "parameters": {"delta_dot_max": 0}}),
    ("T_delta 1e-300", "/simulations", {**STEP, "parameters": {"T_delta": 1e-300}}),
    ("T_delta 1e-12, 0.1 s", "/simulations", {**STEP, "duration_s": 0.1, "parameters": {"T_delta": 1e-12}}),
    (
        "sensitivity T_delta -99.9999999 %",
        "/sensitivity",
        {
            "vessel": "naval_vessel",
            "parameters": ["T_delta"],
            "changes_percent": [-99.9999999],
            "mode": "job",
        },
    ),
    ("batch 100 x 7200 s", "/simulations/batch", {"runs": [{**STEP, "duration_s": 7200}] * 100}),
    ("m 0", "/simulations", {**STEP, "parameters": {"m": 0}}),
    ("I_zz 0", "/simulations", {**STEP, "parameters": {"I_zz": 0}}),
    ("L_pp 4800 (unused)", "/simulations", {**STEP, "parameters": {"L_pp": 4800}}),
    ("rho 0", "/simulations", {**STEP, "parameters": {"rho": 0}}),
    ("1 MB vessel name", "/simulations", {**STEP, "vessel": "x" * 1_000_000}),
    ("malformed JSON", "/simulations", b'{"vessel": "naval_vessel", "rudder": {'),
]


def percentile(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def _probe(url: str, stop: Any, results: Any) -> None:
    latencies = []
    with httpx.Client(timeout=30.0) as c:
        while not stop.is_set():
            t0 = time.perf_counter()
            c.get(f"{url}/api/v1/health").raise_for_status()
            latencies.append(1e3 * (time.perf_counter() - t0))
            stop.wait(0.02)
    results.put(latencies)


class HealthProbe:
    """GET /health every 20 ms on its own connection, in a process of its own (so that this process's
    clients do not delay it), until stopped; latencies in ms."""

    def __init__(self, url: str) -> None:
        self.latencies: list[float] = []
        self._stop = multiprocessing.Event()
        self._results: Any = multiprocessing.Queue()
        self._process = multiprocessing.Process(target=_probe, args=(url, self._stop, self._results))

    def __enter__(self) -> HealthProbe:
        self._process.start()
        return self

    def __exit__(self, *_: object) -> None:
        self._stop.set()
        self.latencies = self._results.get(timeout=60)
        self._process.join(timeout=60)

    def summary(self) -> dict[str, float]:
        lat = self.latencies
        return {
            "n": len(lat),
            "p50_ms": round(statistics.median(lat), 2),
            "p99_ms": round(percentile(lat, 0.99), 2),
            "max_ms": round(max(lat), 2),
        }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--heavy", type=int, default=40, help="heavy requests in flight at once")
    args = parser.parse_args()
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "backend", "--port", str(port)],
        stderr=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}"
    api = f"{url}/api/v1"
    out: dict[str, Any] = {
        "machine": {"cpus": os.cpu_count(), "load_average": os.getloadavg()},
    }
    try:
        with httpx.Client(timeout=60.0) as c:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                try:
                    if c.get(f"{api}/health").status_code == 200:
                        break
                except httpx.TransportError:
                    time.sleep(0.1)
            c.post(f"{api}/simulations", json=STEP).raise_for_status()  # compiled
            probes = {}
            for name, path, body in PROBES:
                t0 = time.perf_counter()
                if isinstance(body, bytes):
                    r = c.post(api + path, content=body, headers={"content-type": "application/json"})
                else:
                    r = c.post(api + path, json=body)
                probes[name] = {"status": r.status_code, "ms": round(1e3 * (time.perf_counter() - t0), 1)}
            out["bad_requests"] = probes
            before = rss_mb(proc.pid)
            for _ in range(5):
                c.post(f"{api}/simulations/batch", json={"runs": [{**STEP, "duration_s": 7200}] * 100})
            out["batch_probe_rss_mb"] = {"before": round(before, 1), "after_5": round(rss_mb(proc.pid), 1)}

        statuses: Counter[str] = Counter()
        lock = threading.Lock()

        def heavy() -> None:
            with httpx.Client(timeout=120.0) as hc:
                r = hc.post(f"{api}/simulations", json=HEAVY)
            key = f"{r.status_code}" + (" Retry-After" if "retry-after" in r.headers else "")
            with lock:
                statuses[key] += 1

        with HealthProbe(url) as probe:
            threads = [threading.Thread(target=heavy) for _ in range(args.heavy)]
            t0 = time.perf_counter()
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            wall = time.perf_counter() - t0
        out[f"health_while_{args.heavy}_heavy_requests"] = {
            **probe.summary(),
            "heavy_answers": dict(statuses),
            "wall_s": round(wall, 2),
        }

        largest = {}
        with httpx.Client(timeout=120.0) as c:
            for fmt in ("json", "csv"):
                with HealthProbe(url) as probe:
                    t0 = time.perf_counter()
                    r = c.post(f"{api}/simulations?format={fmt}", json=LARGEST)
                    r.raise_for_status()
                    ms = 1e3 * (time.perf_counter() - t0)
                largest[fmt] = {
                    "ms": round(ms, 1),
                    "MB": round(len(r.content) / 1e6, 1),
                    "health": probe.summary(),
                }
        out["largest_run"] = largest
        print(json.dumps(out, indent=2))
    finally:
        proc.terminate()
        proc.wait(timeout=30)


if __name__ == "__main__":
    main()
