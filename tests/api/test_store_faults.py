"""The service with a database that stalls or cannot be written: answers within the database's deadline,
never a request held until the database comes back (docs/service.md, "Every peer has a deadline")."""

from __future__ import annotations

import subprocess
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest

from tests.conftest import backend_server
from tests.store import pg

STEP = {"vessel": "naval_vessel", "duration_s": 5, "rudder": {"kind": "step", "angle_deg": 5}}


@pytest.fixture
def own_cluster(pg_cluster: pg.Cluster) -> Iterator[pg.Cluster]:
    with pg.running_cluster() as cluster:
        yield cluster


def test_a_stalled_postgresql_is_503_at_the_deadline_and_the_rest_answers(own_cluster: pg.Cluster) -> None:
    env = {"RUDDERLAB_DATABASE_URL": own_cluster.url(), "RUDDERLAB_DB_TIMEOUT_S": "1"}
    with backend_server(**env) as (url, _), httpx.Client(base_url=f"{url}/api/v1", timeout=120) as c:
        body = {"title": "stall", "runs": [{"label": "a", "request": STEP}]}
        sid = c.post("/studies", json=body).json()["id"]
        assert c.get("/health").json()["store"]["timeout_s"] == 1.0
        own_cluster.pause()
        try:
            with ThreadPoolExecutor(6) as pool:
                reads = [pool.submit(c.get, f"/studies/{sid}") for _ in range(3)]
                writes = [
                    pool.submit(c.post, "/studies", json={**body, "title": f"stall {k}"}) for k in range(3)
                ]
                answers = [f.result() for f in (*reads, *writes)]
            for resp in answers:
                assert resp.status_code == 503, resp.text
                assert resp.json()["errors"][0]["field"] == "store"
                assert "no answer within 2 s" in resp.json()["detail"]  # the deadline cut it, not the resume
            assert c.post("/simulations", json=STEP).status_code == 200  # computing never waited on it
            assert c.get("/health").status_code == 200
        finally:
            own_cluster.resume()
        assert c.get(f"/studies/{sid}").status_code == 200  # back without a restart


def test_a_read_only_store_is_read_and_says_so(small_mount: Path) -> None:
    env = {"RUDDERLAB_DATABASE_URL": f"sqlite:///{small_mount / 'rudderlab.sqlite3'}"}
    body = {"title": "kept", "runs": [{"label": "a", "request": STEP}]}
    with backend_server(**env) as (url, _):
        created = httpx.post(f"{url}/api/v1/studies", json=body, timeout=60).json()
    subprocess.run(["mount", "-o", "remount,ro", str(small_mount)], check=True)
    with backend_server(**env) as (url, _), httpx.Client(base_url=f"{url}/api/v1", timeout=60) as c:
        store = c.get("/health").json()["store"]
        assert store["state"] == "read-only" and store["read_only"] is True
        assert c.get(f"/studies/{created['id']}").json()["title"] == "kept"
        assert c.get(f"/studies/{created['id']}/runs/0").status_code == 200
        refused = c.delete(
            f"/studies/{created['id']}", headers={"Authorization": f"Bearer {created['delete_token']}"}
        )
        assert refused.status_code == 503 and "read-only" in refused.json()["detail"]
        again = c.post("/studies", json={**body, "title": "new"})
        assert again.status_code == 503 and "read-only" in again.json()["detail"]
