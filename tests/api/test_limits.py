"""Every reproduction of the hardening issue, against a real uvicorn: physical validity at the boundary,
bounded work, one error path, responsiveness, the server's own limits on slow or idle connections.

No test here measures time: each waits for the condition it means (a counter in /health, a closed
socket). ``HANG_GUARD_S`` is a client timeout that only turns a hang into a failure.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from collections.abc import Iterator
from typing import Any

import httpx
import pytest

from tests.conftest import backend_server

HANG_GUARD_S = 60.0
NAVAL_STEP = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}}
# 7200 s with the fastest servo the model admits (0.005 s steps): 1.44 million RK4 steps a run, 7201 samples
HEAVY_RUN = {**NAVAL_STEP, "duration_s": 7200, "sample_time_s": 1.0, "parameters": {"T_delta": 0.01}}
HEAVY_BATCH = {"runs": [HEAVY_RUN] * 13}  # 18.7 million steps: half a minute of one core


def errors_of(resp: httpx.Response, status: int) -> list[dict[str, str]]:
    assert resp.status_code == status, resp.text
    body = resp.json()
    assert set(body) == {"detail", "errors"} and body["errors"], body
    return list(body["errors"])


def field_error(resp: httpx.Response, status: int, field: str, *words: str) -> str:
    """The message of the error naming ``field``; it must contain every word."""
    found = [e["message"] for e in errors_of(resp, status) if e["field"] == field]
    assert found, resp.text
    for w in words:
        assert w in found[0], (w, found[0])
    return found[0]


def wait_until(condition: Any, what: str, guard_s: float = HANG_GUARD_S) -> None:
    deadline = time.monotonic() + guard_s
    while not condition():
        assert time.monotonic() < deadline, f"never happened: {what}"
        time.sleep(0.02)


# --- physical validity ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("parameters", "field", "words"),
    [
        ({"T_delta": 0}, "parameters.T_delta", (">= 0.01",)),
        ({"T_delta": 1e-300}, "parameters.T_delta", (">= 0.01",)),
        ({"T_delta": 1e-12}, "parameters.T_delta", (">= 0.01",)),
        ({"delta_dot_max": 0}, "parameters.delta_dot_max", ("> 0",)),
        ({"m": 0}, "parameters.m", ("> 0",)),
        ({"I_zz": 0}, "parameters.I_zz", ("> 0",)),
        ({"rho": 0}, "parameters.rho", ("> 0",)),
        ({"L_pp": 0}, "parameters.L_pp", ("not used",)),
        ({"L_pp": 4800}, "parameters.L_pp", ("not used",)),
        ({"B": 0}, "parameters.B", ("not used", "hull")),
    ],
)
def test_out_of_range_parameter_is_422_naming_it_and_its_range(
    client: httpx.Client, parameters: dict[str, float], field: str, words: tuple[str, ...]
) -> None:
    body = {**NAVAL_STEP, "duration_s": 0.1, "parameters": parameters}
    for path in ("/simulations", "/dynamics", "/linearizations", "/manoeuvres"):
        if path == "/dynamics":
            req: dict[str, Any] = {"vessel": "naval_vessel", "state": {}, "rudder_rad": 0.1}
            req["parameters"] = parameters
        elif path == "/linearizations":
            req = {"vessel": "naval_vessel", "parameters": parameters}
        elif path == "/manoeuvres":
            req = {"vessel": "naval_vessel", "kind": "zigzag", "parameters": parameters}
        else:
            req = body
        field_error(client.post(path, json=req), 422, field, *words)


def test_scaled_parameter_out_of_range_names_parameter_scale(client: httpx.Client) -> None:
    resp = client.post("/simulations", json={**NAVAL_STEP, "parameter_scale": {"T_delta": 1e-9}})
    field_error(resp, 422, "parameter_scale.T_delta", "T_delta x 1e-09", ">= 0.01 s")


def test_steering_block_out_of_range_names_the_steering_field(client: httpx.Client) -> None:
    resp = client.post("/simulations", json={**NAVAL_STEP, "steering": {"time_constant_s": 0.001}})
    errors_of(resp, 422)  # the schema's own bound (>= 0.01 s) or the table's: either names the field
    assert resp.json()["errors"][0]["field"] == "steering.time_constant_s"


def test_batch_error_names_the_run(client: httpx.Client) -> None:
    runs = [NAVAL_STEP, {**NAVAL_STEP, "parameters": {"rho": 0}}]
    field_error(client.post("/simulations/batch", json={"runs": runs}), 422, "runs.1.parameters.rho", "> 0")


def test_sensitivity_change_out_of_range_is_refused_up_front(client: httpx.Client) -> None:
    body = {
        "vessel": "naval_vessel",
        "parameters": ["T_delta"],
        "changes_percent": [-99.9999999],
        "mode": "job",
    }
    field_error(client.post("/sensitivity", json=body), 422, "changes_percent.0", "T_delta", ">= 0.01")


def test_sensitivity_of_an_unused_parameter_is_refused(client: httpx.Client) -> None:
    body = {"vessel": "naval_vessel", "parameters": ["N_|u|r", "B"]}
    field_error(client.post("/sensitivity", json=body), 422, "parameters.1", "not used")


def test_vessel_detail_publishes_ranges_and_unused_parameters(client: httpx.Client) -> None:
    params = {p["name"]: p for p in client.get("/vessels/naval_vessel").json()["parameters"]}
    assert params["T_delta"]["admissible"] == ">= 0.01" and params["T_delta"]["minimum"] == 0.01
    assert params["m"]["minimum"] == 0.0 and params["m"]["minimum_exclusive"] is True
    assert params["B"]["unused"] and params["L_pp"]["unused"] and params["N_|u|r"]["unused"] is None
    assert params["GM"]["admissible"] == "any finite value"  # a negative GM (loll) is physics


# --- bounded work --------------------------------------------------------------------------------------


def test_batch_beyond_the_sample_limit_is_refused_before_it_runs(client: httpx.Client) -> None:
    long_run = {**NAVAL_STEP, "duration_s": 7200}
    resp = client.post("/simulations/batch", json={"runs": [long_run] * 100})
    field_error(resp, 422, "runs", "7200100 output samples", "at most 2000000")


def test_batch_beyond_the_step_limit_is_refused(client: httpx.Client) -> None:
    resp = client.post("/simulations/batch", json={"runs": [HEAVY_RUN] * 14})
    field_error(resp, 422, "runs", "RK4 steps", "at most 20000000")


def test_health_publishes_the_limits(client: httpx.Client) -> None:
    limits = client.get("/health").json()["limits"]
    assert limits["max_batch_samples"] == 2_000_000 and limits["max_steps_per_run"] == 2_000_000
    assert limits["max_body_bytes"] == 2 * 1024 * 1024 and limits["compute_slots"] >= 1


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


@pytest.fixture(scope="module")
def small_server() -> Iterator[tuple[str, int]]:
    """One compute slot, no queue, a 1 s header timeout: the limits are reached with few requests."""
    env = {"RUDDERLAB_COMPUTE_SLOTS": "1", "RUDDERLAB_COMPUTE_QUEUE": "0", "RUDDERLAB_HEADER_TIMEOUT_S": "1"}
    with backend_server(**env) as (url, proc):
        yield url, proc.pid


def health(url: str) -> dict[str, Any]:
    state: dict[str, Any] = httpx.get(f"{url}/api/v1/health", timeout=HANG_GUARD_S).json()["compute"]
    return state


def test_memory_after_the_batch_probe_stays_within_200_mb(small_server: tuple[str, int]) -> None:
    url, pid = small_server
    before = rss_mb(pid)
    long_run = {**NAVAL_STEP, "duration_s": 7200}
    for _ in range(3):
        resp = httpx.post(f"{url}/api/v1/simulations/batch", json={"runs": [long_run] * 100}, timeout=60)
        assert resp.status_code == 422
    assert rss_mb(pid) - before < 200.0


def open_heavy_request(
    url: str, body: dict[str, Any], path: str = "/api/v1/simulations/batch"
) -> socket.socket:
    """Send a whole POST on a raw socket and leave the answer unread (the caller closes it)."""
    host, port = url.removeprefix("http://").split(":")
    sock = socket.create_connection((host, int(port)), timeout=HANG_GUARD_S)
    data = json.dumps(body).encode()
    head = f"POST {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\n"
    sock.sendall(head.encode() + f"Content-Length: {len(data)}\r\n\r\n".encode() + data)
    return sock


def test_full_queue_is_503_with_retry_after_and_a_gone_client_stops_its_work(
    small_server: tuple[str, int],
) -> None:
    url, _ = small_server
    start = health(url)
    sock = open_heavy_request(url, HEAVY_BATCH)
    try:
        wait_until(lambda: health(url)["running"] == 1, "the heavy batch runs")
        resp = httpx.post(f"{url}/api/v1/simulations", json=NAVAL_STEP, timeout=HANG_GUARD_S)
        assert resp.status_code == 503 and resp.headers["Retry-After"] == "1"
        assert "busy" in resp.json()["detail"]
        assert httpx.get(f"{url}/api/v1/health", timeout=HANG_GUARD_S).status_code == 200  # never waits
    finally:
        sock.close()  # the client goes away: its work stops within one chunk of RK4 steps
    wait_until(lambda: health(url)["running"] == 0, "the cancelled batch frees its slot")
    end = health(url)
    assert end["cancelled"] == start["cancelled"] + 1 and end["refused"] == start["refused"] + 1
    assert httpx.post(f"{url}/api/v1/simulations", json=NAVAL_STEP, timeout=HANG_GUARD_S).status_code == 200


def test_deadline_stops_a_computation_with_503() -> None:
    with backend_server(RUDDERLAB_REQUEST_DEADLINE_S="0.2") as (url, _):
        resp = httpx.post(f"{url}/api/v1/simulations/batch", json=HEAVY_BATCH, timeout=HANG_GUARD_S)
        assert resp.status_code == 503 and "deadline" in resp.json()["detail"]
        assert health(url)["cancelled"] == 1


# --- the server's own limits ---------------------------------------------------------------------------


def closed_by_server(sock: socket.socket) -> bool:
    """Whether the server closed the connection (recv returns b'' or the connection was reset)."""
    sock.settimeout(HANG_GUARD_S)
    try:
        while True:
            chunk = sock.recv(4096)
            if not chunk:
                return True
    except ConnectionResetError:
        return True
    except TimeoutError:
        return False


def test_dripped_headers_are_cut(small_server: tuple[str, int]) -> None:
    url, _ = small_server
    host, port = url.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port))) as sock:
        sock.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\n")  # the headers never end
        assert closed_by_server(sock)


def test_idle_connection_is_closed(small_server: tuple[str, int]) -> None:
    url, _ = small_server
    host, port = url.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port))) as sock:
        assert closed_by_server(sock)


def test_idle_sockets_at_the_connection_limit_do_not_lock_clients_out() -> None:
    """Twice the connection limit of sockets that connect and send nothing (and are opened again as the
    server closes them): a client's request is still served, the longest-idle sockets making room."""
    with backend_server(RUDDERLAB_MAX_CONNECTIONS="20") as (url, _):
        host, port = url.removeprefix("http://").split(":")
        idle = [socket.create_connection((host, int(port))) for _ in range(40)]
        try:
            for _ in range(3):  # a client among the squatters, three times over
                assert httpx.get(f"{url}/api/v1/health", timeout=HANG_GUARD_S).status_code == 200
                for i, sock in enumerate(idle):  # the squatter opens all of them again
                    sock.close()
                    idle[i] = socket.create_connection((host, int(port)))
        finally:
            for sock in idle:
                sock.close()


def test_chunked_body_over_2_mb_is_413(client: httpx.Client) -> None:
    def chunks() -> Iterator[bytes]:
        yield b'{"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}, "parameters": {'
        for i in range(3000):
            yield f'"x{i}": {"1" * 1000},'.encode()
        yield b'"y": 1}}'

    resp = client.post("/simulations", content=chunks(), headers={"content-type": "application/json"})
    assert "content-length" not in resp.request.headers  # sent chunked
    field_error(resp, 413, "body", "2 MB")


# --- one error path ------------------------------------------------------------------------------------


def test_rudder_kind_defaults_to_step(client: httpx.Client) -> None:
    resp = client.post("/simulations", json={"vessel": "naval_vessel", "rudder": {"angle_deg": 10}})
    assert resp.status_code == 200
    explicit = client.post("/simulations", json=NAVAL_STEP).json()
    assert resp.json()["series"]["heading_deg"] == explicit["series"]["heading_deg"]


def test_malformed_json_names_the_body(client: httpx.Client) -> None:
    resp = client.post(
        "/simulations",
        content=b'{"vessel": "naval_vessel", "rudder": {',
        headers={"content-type": "application/json"},
    )
    field_error(resp, 422, "body", "not valid JSON")


def test_huge_vessel_name_is_not_echoed(client: httpx.Client) -> None:
    resp = client.post("/simulations", json={**NAVAL_STEP, "vessel": "x" * 1_000_000})
    field_error(resp, 422, "vessel", "at most 64")
    assert len(resp.content) < 2000


def test_every_answer_carries_a_request_id(client: httpx.Client) -> None:
    ok = client.get("/health")
    bad = client.post("/simulations", json={"vessel": "titanic"})
    ids = {ok.headers["X-Request-ID"], bad.headers["X-Request-ID"]}
    assert len(ids) == 2 and all(len(i) == 16 for i in ids)


def test_a_bug_is_a_logged_500_with_the_request_id(caplog: pytest.LogCaptureFixture) -> None:
    from fastapi.testclient import TestClient

    from backend.api.app import create_app

    app = create_app()

    @app.get("/api/v1/boom")
    def boom() -> None:
        raise RuntimeError("secret internals")

    with TestClient(app, base_url="http://127.0.0.1", raise_server_exceptions=False) as tc:
        resp = tc.get("/api/v1/boom")
    assert resp.status_code == 500
    request_id = resp.headers["X-Request-ID"]
    assert request_id in resp.json()["detail"] and "secret" not in resp.text
    assert any(request_id in r.getMessage() and r.exc_info for r in caplog.records)


def test_concurrent_overrides_never_leak_through_the_gate(small_server: tuple[str, int]) -> None:
    """Requests refused with 503 and requests served alternate on one slot; each served answer is its
    own (the scale it asked for), whatever else was refused or running."""
    url, _ = small_server
    answers: dict[float, list[float]] = {}
    lock = threading.Lock()

    def go(scale: float) -> None:
        body = {**NAVAL_STEP, "duration_s": 20, "parameter_scale": {"N_|u|r": scale}}
        deadline = time.monotonic() + HANG_GUARD_S
        while time.monotonic() < deadline:  # a 503 is answered at once: ask again until served
            resp = httpx.post(f"{url}/api/v1/simulations", json=body, timeout=HANG_GUARD_S)
            if resp.status_code == 200:
                with lock:
                    answers[scale] = resp.json()["series"]["yaw_rate_deg_s"]
                return
            assert resp.status_code == 503
            time.sleep(0.01)

    scales = [0.6, 0.8, 1.0, 1.2, 1.4]
    threads = [threading.Thread(target=go, args=(s,)) for s in scales]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s in scales:
        alone = httpx.post(
            f"{url}/api/v1/simulations",
            json={**NAVAL_STEP, "duration_s": 20, "parameter_scale": {"N_|u|r": s}},
            timeout=HANG_GUARD_S,
        ).json()["series"]["yaw_rate_deg_s"]
        assert answers[s] == alone
