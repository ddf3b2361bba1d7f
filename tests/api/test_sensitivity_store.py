"""Sensitivity jobs in the database, through REST on real server processes (SQLite and PostgreSQL): a job
outlives its process (done: still there; running when the process died: ``interrupted`` with its rows), and
a job posted to one process is polled and cancelled from another."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.conftest import backend_server, new_database

BIG = {
    "vessel": "naval_vessel",
    "changes_percent": [float(c) for c in range(1, 31)],
    "tests": ["step"],
    "mode": "job",
}
SMALL = {
    "vessel": "naval_vessel",
    "parameters": ["K_p"],
    "changes_percent": [10],
    "tests": ["step"],
    "mode": "job",
}
POLL_S = 0.05  # the interval between two GETs while waiting for a condition


def poll(base: str, job_id: str, until: Any, timeout: float = 120.0) -> dict[str, Any]:
    deadline = time.monotonic() + timeout
    while True:
        job: dict[str, Any] = httpx.get(f"{base}/api/v1/sensitivity/{job_id}", timeout=30).json()
        if until(job):
            return job
        assert time.monotonic() < deadline, job
        time.sleep(POLL_S)


@pytest.fixture(params=["sqlite", "postgresql"])
def db_url(request: pytest.FixtureRequest, tmp_path: Path) -> str:
    return new_database(request, request.param, tmp_path)


def test_jobs_outlive_their_process(db_url: str) -> None:
    with backend_server(RUDDERLAB_DATABASE_URL=db_url) as (base, proc):
        small = httpx.post(f"{base}/api/v1/sensitivity", json=SMALL, timeout=30).json()["job_id"]
        done = poll(base, small, lambda j: j["status"] == "done")
        created = httpx.post(f"{base}/api/v1/sensitivity", json=BIG, timeout=30).json()
        running, owner = created["job_id"], {"Authorization": f"Bearer {created['cancel_token']}"}
        partial = poll(base, running, lambda j: j["rows_total"] > 0)
        proc.kill()  # a crash: no shutdown, no last write
        proc.wait()
    with backend_server(RUDDERLAB_DATABASE_URL=db_url) as (base, _):
        again = httpx.get(f"{base}/api/v1/sensitivity/{small}").json()
        assert (
            again["status"] == "done"
            and again["rows"] == done["rows"]
            and again["summary"] == done["summary"]
        )
        lost = httpx.get(f"{base}/api/v1/sensitivity/{running}").json()
        assert lost["status"] == "interrupted" and "stopped" in lost["message"]
        assert lost["rows_total"] >= partial["rows_total"] > 0 and lost["runs_done"] < lost["runs"] == 811
        assert lost["rows"][: partial["rows_total"]] == partial["rows"]
        # the token outlives the process that gave it: it is in the database
        assert (
            httpx.delete(f"{base}/api/v1/sensitivity/{running}", headers=owner).json()["status"]
            == "interrupted"
        )


def test_a_job_posted_to_one_process_is_polled_and_cancelled_from_another(db_url: str) -> None:
    with (
        backend_server(RUDDERLAB_DATABASE_URL=db_url) as (a, _),
        backend_server(RUDDERLAB_DATABASE_URL=db_url) as (b, _),
    ):
        created = httpx.post(f"{a}/api/v1/sensitivity", json=BIG, timeout=30).json()
        job_id, owner = created["job_id"], {"Authorization": f"Bearer {created['cancel_token']}"}
        seen_b = poll(b, job_id, lambda j: j["rows_total"] > 0)
        assert seen_b["runs"] == 811 and seen_b["status"] == "running"
        assert httpx.delete(f"{b}/api/v1/sensitivity/{job_id}", timeout=30).status_code == 401
        cancelled = httpx.delete(f"{b}/api/v1/sensitivity/{job_id}", headers=owner, timeout=30).json()
        assert cancelled["status"] == "cancelled" and 0 < cancelled["runs_done"] < 811
        seen_a = httpx.get(f"{a}/api/v1/sensitivity/{job_id}").json()
        assert seen_a["status"] == "cancelled" and seen_a["rows"] == cancelled["rows"]
        small = httpx.post(f"{b}/api/v1/sensitivity", json=SMALL, timeout=30).json()["job_id"]
        assert poll(a, small, lambda j: j["status"] == "done")["runs_done"] == 2
