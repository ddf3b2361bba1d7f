"""``python -m benchmarks.uncertainty_memory``: a real backend process's memory (``/proc/<pid>/status``) for
the largest uncertainty studies the limits allow: idle (after warm-up), the peak of the study (VmHWM, reset
through ``/proc/<pid>/clear_refs`` just before it) and what is still held once it is over (VmRSS).

The cases (``--case``, repeatable; all by default):

- ``long``: 10 samples x 200 000 output samples (7 199.964 s at 0.036 s): Son & Nomoto's ship (the most
  series: 9 states, speed, rudder, command) under the autopilot (its reference heading) in a sea (the wave
  elevation): 14 series of 2 000 000 values each, the most a study may hold. A job (2 000 000 output
  samples is over the 600 000 answered at once).
- ``many``: 1 000 samples x 2 000 output samples (199.9 s at 0.1 s), the same ship, command and sea.
- ``sync``: the largest study answered at once: 3 samples x 200 000 output samples (600 000).
- ``get``: the ``long`` job's answer fetched (GET /uncertainty/{id}), its own peak.
- ``manoeuvre`` (not by default: minutes): 10 000 zig-zags of a Nomoto model, a job.

A benchmark, never an assertion (``tests/api/test_uncertainty_memory.py`` checks the bound):
docs/uncertainty.md has the numbers measured.
"""

from __future__ import annotations

import argparse
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx

from benchmarks.http import free_port

SEA = {
    "waves": {"significant_height_m": 2.0, "peak_period_s": 8.0, "from_deg": 90, "components": 8, "seed": 1}
}
AUTOPILOT = {"kind": "autopilot", "heading_deg": 20}


def study(samples: int, duration_s: float, sample_time_s: float, mode: str = "auto") -> dict[str, Any]:
    return {
        "vessel": "container_son_nomoto",
        "samples": samples,
        "seed": 3,
        "spread": {"distribution": "normal", "percent": 5},
        "mode": mode,
        "simulation": {
            "rudder": AUTOPILOT,
            "duration_s": duration_s,
            "sample_time_s": sample_time_s,
            "environment": SEA,
        },
    }


CASES = {
    "long": study(10, 7199.964, 0.036),
    "many": study(1000, 199.9, 0.1),
    "sync": study(3, 7199.964, 0.036, mode="sync"),
    # a manoeuvre study keeps a summary per sample: 10 000 zig-zags of a Nomoto model (the cheapest
    # manoeuvre; --manoeuvre-samples changes the count), to see the growth per sample
    "manoeuvre": {
        "vessel": "nomoto_cargo",
        "samples": 10_000,
        "seed": 3,
        "spread": {"percent": 5},
        "manoeuvre": {"kind": "zigzag", "sample_time_s": 1.0},
    },
}
DEFAULT_CASES = ("long", "many", "sync", "get")
POLL_S = 0.05


def status(pid: int) -> dict[str, float]:
    """VmRSS and VmHWM in MB."""
    out = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            out[key] = int(value.split()[0]) / 1024
    return out


def reset_peak(pid: int) -> None:
    """VmHWM back to the current VmRSS (Linux >= 4.0: writing 5 to clear_refs)."""
    Path(f"/proc/{pid}/clear_refs").write_text("5")


class Server:
    def __init__(self, env: dict[str, str]) -> None:
        self.port = free_port()
        self.tmp = tempfile.TemporaryDirectory()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "backend", "--port", str(self.port)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=dict(os.environ, RUDDERLAB_DATA_DIR=self.tmp.name, **env),
        )
        self.api = f"http://127.0.0.1:{self.port}/api/v1"
        deadline = time.monotonic() + 300
        while True:
            try:
                if httpx.get(f"{self.api}/health", timeout=5).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            if time.monotonic() > deadline or self.proc.poll() is not None:
                raise RuntimeError("the backend did not start")
            time.sleep(0.1)

    def job(self, job_id: str) -> tuple[str, str | None]:
        with sqlite3.connect(f"file:{self.tmp.name}/rudderlab.sqlite3?mode=ro", uri=True, timeout=60) as db:
            row = db.execute("SELECT status, message FROM jobs WHERE id = ?", (job_id,)).fetchone()
        return str(row[0]), row[1]

    def close(self) -> None:
        self.proc.terminate()
        self.proc.wait(timeout=30)
        self.tmp.cleanup()


def small(name: str) -> dict[str, Any]:
    """A small study of the case's kind (2 samples, 10 s runs)."""
    body = dict(CASES[name], samples=2, mode="sync")
    if "simulation" in body:
        body["simulation"] = dict(body["simulation"], duration_s=10.0)
    return body


def warm(server: Server, name: str, c: httpx.Client) -> None:
    """A small study of the case's kind first: what a first request loads is the idle process's."""
    c.post(f"{server.api}/uncertainty", json=small(name)).raise_for_status()


def run_case(server: Server, name: str, c: httpx.Client) -> dict[str, Any]:
    pid = server.proc.pid
    idle = status(pid)["VmRSS"]
    reset_peak(pid)
    t0 = time.perf_counter()
    body = CASES[name]
    resp = c.post(f"{server.api}/uncertainty", json=body)
    out: dict[str, Any] = {"status": resp.status_code}
    at_done: dict[str, float] | None
    if resp.status_code == 202:
        job_id = resp.json()["job_id"]
        # the job's state read from the store's file, not by GET (which would load the answer: its own case)
        while (job := server.job(job_id))[0] in ("queued", "running"):
            time.sleep(POLL_S)
        out["job"], out["message"] = job
        out["job_id"] = job_id
        out["s"] = round(time.perf_counter() - t0, 1)
        at_done = status(pid)  # the peak is read here: the tiny job's own submit reads the store (listing)
        out["done"] = round(at_done["VmRSS"], 1)
        # "done" is visible once the answer's transaction commits, and the worker may still be in the
        # commit (SQLite's checkpoint of the WAL) holding the answer: a tiny job queued behind it ends only
        # once the worker has let go of it
        tiny = c.post(f"{server.api}/uncertainty", json={**small(name), "mode": "job"}).json()["job_id"]
        while server.job(tiny)[0] in ("queued", "running"):
            time.sleep(POLL_S)
    else:
        out["MB"] = round(len(resp.content) / 1e6, 1)
        at_done = None
    out.setdefault("s", round(time.perf_counter() - t0, 1))
    st = status(pid)
    peak = (at_done or st)["VmHWM"]
    out.update(idle=round(idle, 1), peak=round(peak, 1), after=round(st["VmRSS"], 1))
    out["peak_minus_idle"] = round(peak - idle, 1)
    out["after_minus_idle"] = round(st["VmRSS"] - idle, 1)
    return out


def get_case(server: Server, job_id: str, c: httpx.Client) -> dict[str, Any]:
    pid = server.proc.pid
    idle = status(pid)["VmRSS"]
    reset_peak(pid)
    r = c.get(f"{server.api}/uncertainty/{job_id}")
    st = status(pid)
    return {
        "status": r.status_code,
        "MB": round(len(r.content) / 1e6, 1),
        "idle": round(idle, 1),
        "peak": round(st["VmHWM"], 1),
        "after": round(st["VmRSS"], 1),
        "peak_minus_idle": round(st["VmHWM"] - idle, 1),
        "after_minus_idle": round(st["VmRSS"] - idle, 1),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--case", action="append", choices=[*CASES, "get"])
    parser.add_argument("--manoeuvre-samples", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=1, help="each case this many times on its server")
    parser.add_argument("--dask", help="a Dask scheduler's address: the studies run there")
    parser.add_argument("--env", action="append", default=[], help="KEY=VALUE for the server")
    args = parser.parse_args()
    cases = args.case or list(DEFAULT_CASES)
    CASES["manoeuvre"]["samples"] = args.manoeuvre_samples
    env = dict(e.split("=", 1) for e in args.env)
    if args.dask:
        env["RUDDERLAB_DASK_SCHEDULER"] = args.dask
    out: dict[str, Any] = {"machine": {"cpus": os.cpu_count(), "load_average": os.getloadavg()}}
    with httpx.Client(timeout=600.0) as c:
        for name in cases:
            if name == "get":
                continue
            server = Server(env)  # a fresh process per case: its idle is the idle of a new server
            try:
                started = status(server.proc.pid)["VmRSS"]
                warm(server, name, c)
                runs = [run_case(server, name, c) for _ in range(args.repeat)]
                runs[0]["started"] = round(started, 1)
                out[name] = runs
                if name == "long" and "get" in cases:
                    out["get"] = get_case(server, runs[-1]["job_id"], c)
            finally:
                server.close()
    out["machine"]["load_average_end"] = os.getloadavg()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
