"""Service behaviour: a slow request does not stall others; CORS; the OpenAPI document's examples."""

from __future__ import annotations

import threading

import httpx


def test_slow_run_does_not_stall_health(client: httpx.Client, api_url: str) -> None:
    """While a batch of long runs (~3 s of computing) is in flight, /health still answers."""
    run = {
        "vessel": "naval_vessel",
        "duration_s": 3600,
        "sample_time_s": 10,
        "rudder": {"kind": "sine", "amplitude_deg": 10, "period_s": 30},
    }
    done = threading.Event()
    status: list[int] = []

    def slow() -> None:
        with httpx.Client(timeout=120.0) as c:
            status.append(
                c.post(f"{api_url}/api/v1/simulations/batch", json={"runs": [run] * 50}).status_code
            )
        done.set()

    thread = threading.Thread(target=slow)
    thread.start()
    answered_while_busy = 0
    while not done.is_set():
        if client.get("/health").json()["status"] == "ok" and not done.is_set():
            answered_while_busy += 1
    thread.join()
    assert status == [200]
    assert answered_while_busy >= 3


def test_cors_allows_the_dashboard_origin_only(client: httpx.Client) -> None:
    ok = client.get("/health", headers={"Origin": "http://127.0.0.1:8080"})
    assert ok.headers.get("access-control-allow-origin") == "http://127.0.0.1:8080"
    other = client.get("/health", headers={"Origin": "http://evil.example"})
    assert "access-control-allow-origin" not in other.headers


def test_openapi_has_an_example_for_every_request_body(api_url: str) -> None:
    doc = httpx.get(f"{api_url}/openapi.json").json()
    for path, ops in doc["paths"].items():
        for method, op in ops.items():
            body = op.get("requestBody")
            if body is not None:
                assert "example" in body["content"]["application/json"], (method, path)
