"""``python -m benchmarks.http``: the REST service's speed on loopback (starts its own uvicorn).

Round trip of the 150 s P&B test-1 simulation at one client (median, p90, p99, max of ``--single``
sequential requests on one connection), throughput with 8 concurrent clients, and a bounded load run (50
concurrent clients for 30 s by default): errors, p50 and p99.
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import threading
import time

import httpx

BODY = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _percentile(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def _clients(url: str, n: int, seconds: float) -> tuple[list[float], int]:
    latencies: list[float] = []
    errors = 0
    lock = threading.Lock()
    stop = time.monotonic() + seconds

    def worker() -> None:
        nonlocal errors
        with httpx.Client(timeout=30.0) as c:
            while time.monotonic() < stop:
                t0 = time.perf_counter()
                try:
                    ok = c.post(f"{url}/api/v1/simulations", json=BODY).status_code == 200
                except httpx.HTTPError:
                    ok = False
                dt = time.perf_counter() - t0
                with lock:
                    latencies.append(dt)
                    errors += 0 if ok else 1

    threads = [threading.Thread(target=worker) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return latencies, errors


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--single", type=int, default=1000, help="requests of the single client")
    parser.add_argument("--load-seconds", type=float, default=30.0)
    parser.add_argument("--load-clients", type=int, default=50)
    args = parser.parse_args()
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "backend", "--port", str(port)],
        stderr=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}"
    try:
        with httpx.Client(timeout=60.0) as c:
            for _ in range(600):
                try:
                    if c.get(f"{url}/api/v1/health").status_code == 200:
                        break
                except httpx.TransportError:
                    time.sleep(0.1)
            for _ in range(5):
                c.post(f"{url}/api/v1/simulations", json=BODY)
            rtt = []
            for _ in range(args.single):
                t0 = time.perf_counter()
                c.post(f"{url}/api/v1/simulations", json=BODY).raise_for_status()
                rtt.append(time.perf_counter() - t0)
        lat8, err8 = _clients(url, 8, 10.0)
        lat, err = _clients(url, args.load_clients, args.load_seconds)
        print(
            json.dumps(
                {
                    "single_client_requests": len(rtt),
                    "single_round_trip_median_ms": round(1e3 * statistics.median(rtt), 2),
                    "single_round_trip_p90_ms": round(1e3 * _percentile(rtt, 0.9), 2),
                    "single_round_trip_p99_ms": round(1e3 * _percentile(rtt, 0.99), 2),
                    "single_round_trip_max_ms": round(1e3 * max(rtt), 2),
                    "clients8_requests_per_s": round(len(lat8) / 10.0, 1),
                    "clients8_errors": err8,
                    f"load_{args.load_clients}_clients_{args.load_seconds:g}s": {
                        "requests": len(lat),
                        "errors": err,
                        "p50_ms": round(1e3 * _percentile(lat, 0.5), 1),
                        "p99_ms": round(1e3 * _percentile(lat, 0.99), 1),
                    },
                },
                indent=2,
            )
        )
    finally:
        proc.terminate()
        proc.wait(timeout=10)


if __name__ == "__main__":
    main()
