"""Faults of the database itself become one StoreUnavailable with a message that names the database and
the cause: an SQLite path that cannot be created or written, a PostgreSQL server that is down or stops."""

from __future__ import annotations

import contextlib
import os
import socket
import sqlite3
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from backend.store import Store, StoreUnavailable, space
from backend.store.engine import read
from tests.store import data, pg


def test_sqlite_under_a_file_is_unavailable(tmp_path: Path) -> None:
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("")
    with pytest.raises(
        StoreUnavailable, match=r"cannot create its directory .*not-a-dir.*RUDDERLAB_DATA_DIR"
    ):
        Store.open(f"sqlite:///{blocker / 'rudderlab.sqlite3'}")


def test_sqlite_path_that_is_a_directory_is_unavailable(tmp_path: Path) -> None:
    (tmp_path / "db.sqlite3").mkdir()
    with pytest.raises(StoreUnavailable, match=r"sqlite.*db\.sqlite3 is unavailable: unable to open"):
        Store.open(f"sqlite:///{tmp_path / 'db.sqlite3'}")


def test_sqlite_read_only_database_refuses_writes_as_unavailable(tmp_path: Path) -> None:
    path = tmp_path / "db.sqlite3"
    Store.open(f"sqlite:///{path}").close()
    # read-only as the operating system would make it for a non-root user, whoever runs the test
    ro = Store.open(f"sqlite:///file:{path}?mode=ro&uri=true", upgrade=False)
    try:
        assert ro.studies.list() == ([], 0)  # reads still answer
        with pytest.raises(StoreUnavailable, match="readonly database"):
            ro.studies.put(**data.study(1))  # type: ignore[arg-type]
        with pytest.raises(StoreUnavailable):
            ro.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST)
    finally:
        ro.close()
    assert sqlite3.connect(path).execute("SELECT count(*) FROM studies").fetchone() == (0,)


def test_postgresql_not_listening_is_unavailable() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # free once closed: nothing listens there
    hidden = rf"postgresql\+psycopg://u:\*\*\*@127\.0\.0\.1:{port}/db is unavailable"  # no password
    with pytest.raises(StoreUnavailable, match=hidden):
        Store.open(f"postgresql://u:secret@127.0.0.1:{port}/db")


@pytest.fixture
def own_cluster(pg_cluster: pg.Cluster) -> Iterator[pg.Cluster]:
    """A cluster of this test's own (it is stopped mid-test); needs the session one to exist first."""
    with pg.running_cluster() as cluster:
        yield cluster


def test_postgresql_stopped_is_unavailable_and_recovers(own_cluster: pg.Cluster) -> None:
    store = Store.open(own_cluster.url())
    try:
        first = data.study(1)
        assert store.studies.put(**first)  # type: ignore[arg-type]
        job_id = store.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST).id
        own_cluster.stop()
        with pytest.raises(
            StoreUnavailable, match=rf"127\.0\.0\.1:{own_cluster.port}/postgres is unavailable"
        ):
            store.studies.get(str(first["study_id"]))
        with pytest.raises(StoreUnavailable):
            store.studies.put(**data.study(2))  # type: ignore[arg-type]
        with pytest.raises(StoreUnavailable):
            store.jobs.append_rows(job_id, [b"x"])
        own_cluster.start()
        got = store.studies.get(str(first["study_id"]))  # the pool's dead connections are replaced
        assert got is not None and len(got.runs) == 3
        assert store.studies.put(**data.study(2))  # type: ignore[arg-type]
    finally:
        store.close()


def test_postgresql_stalled_is_unavailable_at_its_deadline_and_recovers(own_cluster: pg.Cluster) -> None:
    """A server that accepts and acknowledges but never answers (SIGSTOP): no server-side timeout and no TCP
    keepalive can end the wait; the client-side deadline does, on a pooled connection and on a new one."""
    store = Store.open(own_cluster.url(), timeout_s=1.0)
    try:
        first = data.study(1)
        assert store.studies.put(**first)  # type: ignore[arg-type]
        job_id = store.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST).id
        own_cluster.pause()
        try:
            stalled = r"127\.0\.0\.1:\d+/postgres is unavailable: no answer within 2 s"
            with pytest.raises(StoreUnavailable, match=stalled):  # a pooled connection, read
                store.studies.get(str(first["study_id"]))
            with pytest.raises(StoreUnavailable, match="unavailable"):  # a write
                store.jobs.append_rows(job_id, [b"x"])
            with pytest.raises(StoreUnavailable, match="unavailable"):  # several at once: none waits forever
                store.studies.list()
        finally:
            own_cluster.resume()
        got = store.studies.get(str(first["study_id"]))  # the cut connections are replaced
        assert got is not None and len(got.runs) == 3
        assert store.jobs.append_rows(job_id, [b"x"]) == 0
    finally:
        store.close()


def test_postgresql_sessions_carry_the_server_side_timeouts(pg_cluster: pg.Cluster) -> None:
    """statement_timeout, lock_timeout, keepalives and tcp_user_timeout are set on every connection."""
    store = Store.open(pg_cluster.url(), timeout_s=2.5)
    try:
        with store.engine.connect() as conn:
            shown = {
                k: conn.exec_driver_sql(f"SHOW {k}").scalar() for k in ("statement_timeout", "lock_timeout")
            }
            info = conn.connection.dbapi_connection.info  # type: ignore[union-attr]
            params = info.get_parameters()
        assert shown == {"statement_timeout": "2500ms", "lock_timeout": "2500ms"}
        assert params["keepalives"] == "1" and params["tcp_user_timeout"] == "2500"
        assert params["connect_timeout"] == "3"
        with (
            pytest.raises(StoreUnavailable, match="statement timeout"),  # the server's own bound
            read(store.engine) as conn,
        ):
            conn.exec_driver_sql("SELECT pg_sleep(5)")
    finally:
        store.close()


def test_sqlite_on_a_read_only_mount_opens_read_only(small_mount: Path) -> None:
    path = small_mount / "rudderlab.sqlite3"
    with contextlib.closing(Store.open(f"sqlite:///{path}")) as rw:
        first = data.study(1)
        assert rw.studies.put(**first)  # type: ignore[arg-type]
    subprocess.run(["mount", "-o", "remount,ro", str(small_mount)], check=True)
    with contextlib.closing(Store.open(f"sqlite:///{path}")) as ro:
        assert ro.read_only
        got = ro.studies.get(str(first["study_id"]))
        assert got is not None and len(got.runs) == 3  # every read answers
        assert ro.studies.get_run(str(first["study_id"]), 0).payload == first["runs"][0].payload  # type: ignore[union-attr, index]
        with pytest.raises(StoreUnavailable, match="read-only"):
            ro.studies.delete(str(first["study_id"]))
        with pytest.raises(StoreUnavailable, match="read-only"):
            ro.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST)


def test_sqlite_on_a_full_disk_still_deletes_and_gives_the_space_back(small_mount: Path) -> None:
    """Fill the 48 MB file system with studies until a put is refused; a delete still succeeds (the reserve
    file makes room for its log), and the space it frees takes a new study."""
    path = small_mount / "rudderlab.sqlite3"
    with contextlib.closing(Store.open(f"sqlite:///{path}")) as store:
        reserve = path.with_name(path.name + ".reserve")
        assert reserve.stat().st_blocks * 512 >= space.RESERVE_BYTES  # allocated, not sparse
        stored: list[str] = []
        with pytest.raises(StoreUnavailable, match="full"):
            for seed in range(1000):  # ~0.6 MB a study: full long before the end
                study = data.study(seed, n_runs=4, n=4000)
                store.studies.put(**study)  # type: ignore[arg-type]
                stored.append(str(study["study_id"]))
        assert len(stored) >= 4
        free_before = os.statvfs(small_mount).f_bavail
        for sid in stored[:3]:
            assert store.studies.delete(sid)  # 204 through the API, not a 503
            assert store.studies.get(sid) is None
        assert os.statvfs(small_mount).f_bavail > free_before  # given back to the file system
        again = data.study(5000, n_runs=4, n=4000)
        assert store.studies.put(**again)  # type: ignore[arg-type]
        assert store.studies.get(str(again["study_id"])) is not None
