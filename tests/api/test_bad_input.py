"""Every bad input is a 4xx naming the field and what is allowed; never a 500."""

from __future__ import annotations

import httpx
import pytest

STEP = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}}


def check(resp: httpx.Response, status: int, field: str, words: str) -> None:
    assert resp.status_code == status, resp.text
    body = resp.json()
    assert set(body) == {"detail", "errors"}
    assert any(e["field"] == field for e in body["errors"]), body
    assert words.lower() in (body["detail"] + " ".join(e["message"] for e in body["errors"])).lower(), body


def test_unknown_vessel_is_404_listing_ids(client: httpx.Client) -> None:
    check(client.post("/simulations", json={**STEP, "vessel": "titanic"}), 404, "vessel", "naval_vessel")


def test_unknown_parameter_is_422_listing_valid_ones(client: httpx.Client) -> None:
    check(
        client.post("/simulations", json={**STEP, "parameters": {"N_uuu": 1}}),
        422,
        "parameters.N_uuu",
        "N_|u|r",
    )
    resp = client.post("/simulations", json={**STEP, "parameter_scale": {"bogus": 2}})
    check(resp, 422, "parameter_scale.bogus", "valid names")


@pytest.mark.parametrize(
    ("raw", "field", "words"),
    [
        (
            '{"vessel": "naval_vessel", "duration_s": NaN, "rudder": {"kind": "step", "angle_deg": 1}}',
            "duration_s",
            "finite",
        ),
        (
            '{"vessel": "naval_vessel", "duration_s": Infinity, "rudder": {"kind": "step", "angle_deg": 1}}',
            "duration_s",
            "finite",
        ),
        (
            '{"vessel": "naval_vessel", "initial_speed_m_s": NaN, '
            '"rudder": {"kind": "step", "angle_deg": 1}}',
            "initial_speed_m_s",
            "finite",
        ),
    ],
)
def test_non_finite_numbers_are_422(client: httpx.Client, raw: str, field: str, words: str) -> None:
    resp = client.post("/simulations", content=raw, headers={"content-type": "application/json"})
    check(resp, 422, field, words)


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"duration_s": -1}, "duration_s", "greater than 0"),
        ({"duration_s": 0}, "duration_s", "greater than 0"),
        ({"duration_s": 7201}, "duration_s", "7200"),
        ({"sample_time_s": 0}, "sample_time_s", "0.01"),
        ({"sample_time_s": 0.005}, "sample_time_s", "0.01"),
        ({"initial_speed_m_s": 0}, "initial_speed_m_s", "greater than 0"),
        ({"initial_speed_m_s": -3}, "initial_speed_m_s", "greater than 0"),
        ({"duration_s": 7200, "sample_time_s": 0.01}, "body", "200000"),
        ({"rudder": {"kind": "step", "angle_deg": 91}}, "rudder.angle_deg", "90"),
        ({"rudder": {"kind": "sine", "amplitude_deg": 80, "period_s": 5, "bias_deg": 20}}, "rudder", "90"),
        (
            {"rudder": {"kind": "timeseries", "time_s": [0, 2, 1], "angle_deg": [0, 1, 2]}},
            "rudder",
            "increasing",
        ),
        ({"rudder": {"kind": "timeseries", "time_s": [0, 1], "angle_deg": [0]}}, "rudder", "same length"),
        ({"rudder": {"kind": "warp"}}, "rudder.kind", "step"),
        ({"rudder": {"kind": "step", "angle_deg": "ten"}}, "rudder.angle_deg", "number"),
        ({"duration_s": "long"}, "duration_s", "number"),
        ({"colour": "red"}, "colour", "extra"),
        ({"model": "quantum"}, "model", "nonlinear"),
        ({"steering": {"max_rate_deg_s": -1}}, "steering.max_rate_deg_s", "greater than 0"),
    ],
)
def test_bad_fields_are_422_naming_the_field(
    client: httpx.Client, change: dict[str, object], field: str, words: str
) -> None:
    check(client.post("/simulations", json={**STEP, **change}), 422, field, words)


def test_empty_and_malformed_bodies_are_422(client: httpx.Client) -> None:
    check(
        client.post("/simulations", content=b"", headers={"content-type": "application/json"}),
        422,
        "body",
        "required",
    )
    resp = client.post("/simulations", content=b"{not json", headers={"content-type": "application/json"})
    assert resp.status_code == 422
    check(client.post("/simulations", json=[1, 2]), 422, "body", "")
    check(
        client.post("/simulations", json={"rudder": {"kind": "step", "angle_deg": 1}}),
        422,
        "vessel",
        "required",
    )


def test_body_that_is_not_utf8_is_422(client: httpx.Client) -> None:
    resp = client.post("/simulations", content=b"\xff\xfe{", headers={"content-type": "application/json"})
    check(resp, 422, "body", "json")


def test_wrong_method_says_which_are_allowed(client: httpx.Client) -> None:
    resp = client.delete("/simulations")
    assert resp.status_code == 405 and resp.headers["allow"] == "POST"


def test_a_bool_is_not_a_number(client: httpx.Client) -> None:
    check(client.post("/simulations", json={**STEP, "duration_s": True}), 422, "duration_s", "number")


def test_body_over_2_mb_is_413(client: httpx.Client) -> None:
    n = 200_000
    big = {**STEP, "rudder": {"kind": "timeseries", "time_s": list(range(n)), "angle_deg": [1.2345678] * n}}
    resp = client.post("/simulations", json=big)
    check(resp, 413, "body", "2 MB")


def test_batch_limits(client: httpx.Client) -> None:
    check(client.post("/simulations/batch", json={"runs": []}), 422, "runs", "at least 1")
    resp = client.post("/simulations/batch", json={"runs": [STEP, {**STEP, "vessel": "titanic"}]})
    check(resp, 404, "runs.1.vessel", "naval_vessel")
    check(client.post("/simulations/batch", json={"runs": [STEP] * 1001}), 422, "runs", "1000")


def test_steering_given_twice_is_422(client: httpx.Client) -> None:
    body = {**STEP, "steering": {"max_angle_deg": 30}, "parameters": {"delta_max": 20}}
    check(client.post("/simulations", json=body), 422, "steering.max_angle_deg", "once")


def test_server_still_healthy_after_bad_input(client: httpx.Client) -> None:
    assert client.get("/health").json()["status"] == "ok"
