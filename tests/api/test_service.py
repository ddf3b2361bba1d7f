"""Service behaviour: a slow request does not stall others; CORS; the OpenAPI document's examples."""

from __future__ import annotations

import threading

import httpx


def test_slow_run_does_not_stall_health(client: httpx.Client, api_url: str) -> None:
    """While a batch of long runs (~3 s of computing) is in flight, /health still answers. Only answers to
    health requests sent after the batch request went out and received before its answer count, so
    neither a fast nor a slow machine changes what is checked."""
    run = {
        "vessel": "naval_vessel",
        "duration_s": 3600,
        "sample_time_s": 10,
        "rudder": {"kind": "sine", "amplitude_deg": 10, "period_s": 30},
    }
    sent = threading.Event()
    done = threading.Event()
    status: list[int] = []

    def slow() -> None:
        try:
            hooks = {"request": [lambda request: sent.set()]}
            with httpx.Client(timeout=300.0, event_hooks=hooks) as c:
                status.append(
                    c.post(f"{api_url}/api/v1/simulations/batch", json={"runs": [run] * 50}).status_code
                )
        finally:
            done.set()  # also after a transport error: the loop below must end

    thread = threading.Thread(target=slow)
    thread.start()
    answered_while_busy = 0
    while not done.is_set():
        was_sent = sent.is_set()
        ok = client.get("/health").json()["status"] == "ok"
        if ok and was_sent and not done.is_set():
            answered_while_busy += 1
    thread.join()
    assert status == [200]
    assert answered_while_busy >= 3


def test_cors_allows_no_origin_by_default(client: httpx.Client) -> None:
    """The dashboard calls the API from Python (frontend/client.py), so no browser origin needs CORS, not
    even the dashboard's: a page in its origin that ran a stranger's script could otherwise call it."""
    for origin in ("http://127.0.0.1:8080", "http://evil.example"):
        resp = client.get("/health", headers={"Origin": origin})
        assert resp.status_code == 200 and "access-control-allow-origin" not in resp.headers


def test_openapi_has_an_example_for_every_request_body(api_url: str) -> None:
    doc = httpx.get(f"{api_url}/openapi.json").json()
    for path, ops in doc["paths"].items():
        for method, op in ops.items():
            body = op.get("requestBody")
            if body is not None:
                assert "example" in body["content"]["application/json"], (method, path)
