"""A real uvicorn process on a free port for the API tests."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator

import httpx
import pytest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="session")
def api_url() -> Iterator[str]:
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "backend", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        # room for the tests' 20 concurrent requests in the compute queue (tests/api/test_limits.py
        # checks the 503 of a full queue on a server of its own)
        env=dict(os.environ, PYTHONUNBUFFERED="1", RUDDERLAB_COMPUTE_QUEUE="64"),
    )
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            if httpx.get(f"{url}/api/v1/health", timeout=1.0).status_code == 200:
                break
        except httpx.TransportError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError("backend did not answer /health within 60 s")
        try:  # wait for the process to exit (a start-up error) for at most 0.1 s, then ask again
            proc.wait(timeout=0.1)
        except subprocess.TimeoutExpired:
            continue
        err = proc.stderr.read().decode() if proc.stderr else ""
        raise RuntimeError(f"backend exited at start-up: {err}")
    yield url
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="session")
def client(api_url: str) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=f"{api_url}/api/v1", timeout=60.0) as c:
        yield c
