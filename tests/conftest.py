"""A real uvicorn process on a free port for the API tests."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest

from tests.store import pg

# every server and app the tests start stores its studies and jobs in a directory of this run, never in the
# user's own data directory (a test that needs another database says so in its environment)
os.environ.setdefault("RUDDERLAB_DATA_DIR", tempfile.mkdtemp(prefix="rudderlab-tests-"))

# a safety net for a busy machine (imports and numba's compilation before /health says 200): the wait is
# for /health, not for time
START_TIMEOUT_S = 300.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def backend_server(**env: str) -> Iterator[tuple[str, subprocess.Popen[bytes]]]:
    """``python -m backend`` on a free loopback port with ``env`` added; yields (URL, process) once
    GET /api/v1/health answers 200, and stops the process afterwards."""
    port = free_port()
    # stderr to a file, not a pipe: a pipe nobody reads fills up (64 KiB of logged tracebacks) and then
    # blocks the server in its next log write, a hang that looks like a slow machine
    with tempfile.TemporaryFile() as err:
        proc = subprocess.Popen(
            [sys.executable, "-m", "backend", "--port", str(port)],
            stdout=subprocess.DEVNULL,
            stderr=err,
            env=dict(os.environ, PYTHONUNBUFFERED="1", **env),
        )
        url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + START_TIMEOUT_S
        try:
            while True:
                try:  # 200, not 503 {"status": "warming"} while the kernels compile
                    if httpx.get(f"{url}/api/v1/health", timeout=5.0).status_code == 200:
                        break
                except httpx.TransportError:
                    pass
                if time.monotonic() > deadline:
                    raise RuntimeError(f"backend did not answer /health within {START_TIMEOUT_S:g} s")
                try:  # wait for the process to exit (a start-up error) for at most 0.1 s, then ask again
                    proc.wait(timeout=0.1)
                except subprocess.TimeoutExpired:
                    continue
                err.seek(0)
                raise RuntimeError(f"backend exited at start-up: {err.read().decode(errors='replace')}")
            yield url, proc
        finally:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


@pytest.fixture(scope="session")
def api_url() -> Iterator[str]:
    # room for the tests' 20 concurrent requests in the compute queue (tests/api/test_limits.py checks the
    # 503 of a full queue on a server of its own)
    with backend_server(RUDDERLAB_COMPUTE_QUEUE="64") as (url, _):
        yield url


@pytest.fixture(scope="session")
def client(api_url: str) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=f"{api_url}/api/v1", timeout=60.0) as c:
        yield c


@pytest.fixture(scope="session")
def pg_cluster() -> Iterator[pg.Cluster]:
    try:
        ctx = pg.running_cluster()
        cluster = ctx.__enter__()
    except pg.PostgresMissingError as err:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"CI must test PostgreSQL: {err}", pytrace=False)
        pytest.skip(f"PostgreSQL variant: {err}")
    try:
        yield cluster
    finally:
        ctx.__exit__(None, None, None)


def new_database(request: pytest.FixtureRequest, backend: str, tmp_path: Path) -> str:
    """A fresh, empty database of ``backend`` for this test; dropped afterwards."""
    if backend == "sqlite":
        return f"sqlite:///{tmp_path / 'db' / 'rudderlab.sqlite3'}"
    cluster: pg.Cluster = request.getfixturevalue("pg_cluster")
    name = cluster.create_database()
    request.addfinalizer(lambda: cluster.drop_database(name))
    return cluster.url(name)


@pytest.fixture
def small_mount(tmp_path: Path) -> Iterator[Path]:
    """A 48 MB tmpfs of the test's own, to fill or to remount read-only (root only: CI and the development
    machines run as root; CI must have it)."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=48m", "tmpfs", str(mnt)], capture_output=True)
    if res.returncode != 0:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(f"CI must test read-only and full file systems: mount failed: {res.stderr!r}")
        pytest.skip(f"cannot mount a tmpfs here: {res.stderr.decode(errors='replace')}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)
