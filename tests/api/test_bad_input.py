"""Every bad input is a 4xx naming the field and what is allowed; never a 500."""

from __future__ import annotations

import json
from urllib.parse import quote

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


NOMOTO_STEP = {"vessel": "nomoto_cargo", "rudder": {"kind": "step", "angle_deg": 10}}


@pytest.mark.parametrize(
    ("path", "body", "field", "minimum"),
    [
        ("/simulations", {**NOMOTO_STEP, "initial_speed_m_s": 5e-324}, "initial_speed_m_s", "1.54"),
        ("/simulations", {**STEP, "initial_speed_m_s": 1e-310}, "initial_speed_m_s", "1.6"),
        (
            "/simulations/batch",
            {"runs": [NOMOTO_STEP, {**NOMOTO_STEP, "initial_speed_m_s": 5e-324}]},
            "runs.1.initial_speed_m_s",
            "1.54",
        ),
        (
            "/dynamics",
            {"vessel": "nomoto_cargo", "state": {}, "rudder_rad": 0, "approach_speed_m_s": 5e-324},
            "approach_speed_m_s",
            "1.54",
        ),
        ("/linearizations", {"vessel": "nomoto_cargo", "speed_m_s": 5e-324}, "speed_m_s", "1.54"),
        ("/linearizations", {"vessel": "naval_vessel", "speed_m_s": 1e-310}, "speed_m_s", "1.6"),
        ("/manoeuvres", {"vessel": "nomoto_cargo", "kind": "zigzag", "speed_m_s": 1.0}, "speed_m_s", "1.54"),
        ("/manoeuvres/report", {"vessel": "mariner", "speed_m_s": 4.0}, "speed_m_s", "4.631"),
        ("/sensitivity", {"vessel": "naval_vessel", "speed_m_s": 1e-310}, "speed_m_s", "1.6"),
        (
            "/uncertainty",
            {
                "vessel": "nomoto_cargo",
                "samples": 4,
                "spread": {"percent": 5},
                "simulation": {"rudder": NOMOTO_STEP["rudder"], "initial_speed_m_s": 5e-324},
            },
            "simulation.initial_speed_m_s",
            "1.54",
        ),
        (
            "/uncertainty",
            {
                "vessel": "mariner",
                "samples": 4,
                "spread": {"percent": 5},
                "manoeuvre": {"kind": "turning_circle", "speed_m_s": 4.0},
            },
            "manoeuvre.speed_m_s",
            "4.631",
        ),
    ],
)
def test_a_speed_below_the_vessels_minimum_is_422_stating_it(
    client: httpx.Client, path: str, body: dict[str, object], field: str, minimum: str
) -> None:
    """5e-324 m/s was a 500 on the Nomoto models, 1e-310 m/s a linear model of nulls on the naval vessel."""
    check(client.post(path, json=body), 422, field, f"must be at least {minimum} m/s")


def _numbers(x: object) -> list[object]:
    if isinstance(x, dict):
        return [n for v in x.values() for n in _numbers(v)]
    if isinstance(x, list):
        return [n for v in x for n in _numbers(v)]
    return [x]


def test_at_each_vessels_published_minimum_speed_every_number_is_a_number(client: httpx.Client) -> None:
    """GET /vessels/{id} publishes the minimum with its reason; a run and a linear model there are finite."""
    for summary in client.get("/vessels").json():
        vid = summary["id"]
        detail = client.get(f"/vessels/{vid}").json()
        lo = detail["min_speed_m_s"]
        assert 0 < lo == pytest.approx(detail["min_speed_fraction"] * detail["nominal_speed_m_s"])
        assert detail["min_speed_reason"]
        run = client.post(
            "/simulations",
            json={"vessel": vid, "initial_speed_m_s": lo, "duration_s": 300, "rudder": STEP["rudder"]},
        )
        assert run.status_code == 200, run.text
        assert run.json()["status"] == "ok" and None not in _numbers(run.json()["series"]), vid
        lin = client.post("/linearizations", json={"vessel": vid, "speed_m_s": lo})
        assert lin.status_code == 200, lin.text
        body = lin.json()
        bode = [b for b in body["frequency_response"].values() if b is not None]  # null: a channel it lacks
        assert None not in _numbers([body["A"], body["B"], body["eigenvalues"], bode])
        assert body["nomoto"] is not None and None not in _numbers(
            {
                k: v
                for k, v in body["nomoto"].items()
                if k not in ("T2_s", "T3_s") or body["nomoto"]["order"] == 2
            }
        )


def test_dynamics_state_slower_than_a_run_may_go_is_422(client: httpx.Client) -> None:
    resp = client.post(
        "/dynamics", json={"vessel": "container_rpmm", "state": {"u_m_s": 1e-310}, "rudder_rad": 0}
    )
    check(resp, 422, "state.u_m_s", "must be at least 5% of the approach speed")


@pytest.mark.parametrize(
    "parameters", [{"I_xx": 1e300}, {"L_pp": 1e-30}, {"rho": 1e-300}, {"BM": 1e300}, {"Y_0u": 1e300}]
)
def test_extreme_parameters_give_a_finite_linear_model_or_a_422(
    client: httpx.Client, parameters: dict[str, float]
) -> None:
    """They were 200s with nulls in the Nomoto constants or transfer functions, and I_xx 1e300 a 500."""
    resp = client.post("/linearizations", json={"vessel": "container_rpmm", "parameters": parameters})
    if resp.status_code == 422:  # naming the parameters, or the one a mass matrix's refusal names
        field = resp.json()["errors"][0]["field"]
        names = {p["name"] for p in client.get("/vessels/container_rpmm").json()["parameters"]}
        assert field.startswith("parameters") or field in names, resp.text
        return
    assert resp.status_code == 200, resp.text
    body = resp.json()
    nomoto = body["nomoto"]
    assert nomoto is None or None not in _numbers(nomoto)
    assert None not in _numbers([body["A"], body["B"], body["eigenvalues"], body["transfer_functions"]])


ODD_NAMES = ["\x00", "naval_vessel\x00", "\u202eü🚢", "\ud800", "a" * 65, "a" * 100_000, "N_|u|r\x00", ""]


@pytest.mark.parametrize("name", ODD_NAMES, ids=range(len(ODD_NAMES)))
def test_odd_vessel_ids_and_parameter_names_are_4xx_naming_the_field(client: httpx.Client, name: str) -> None:
    """NUL, unicode (a lone surrogate too), 65 and 100 000 characters, empty: a 4xx naming the field."""
    q = json.dumps(name)  # a lone surrogate stays an escape
    step = '"rudder": {"kind": "step", "angle_deg": 1}'
    cases = [
        ("/simulations", f'{{"vessel": {q}, {step}}}', "vessel"),
        ("/simulations", f'{{"vessel": "naval_vessel", "parameters": {{{q}: 1.0}}, {step}}}', "parameters."),
        (
            "/simulations",
            f'{{"vessel": "naval_vessel", "parameter_scale": {{{q}: 2.0}}, {step}}}',
            "parameter_scale.",
        ),
        ("/dynamics", f'{{"vessel": {q}, "state": {{}}, "rudder_rad": 0}}', "vessel"),
        ("/linearizations", f'{{"vessel": "naval_vessel", "parameters": {{{q}: 1.0}}}}', "parameters."),
        ("/manoeuvres", f'{{"vessel": {q}, "kind": "zigzag"}}', "vessel"),
        ("/sensitivity", f'{{"vessel": "naval_vessel", "parameters": [{q}]}}', "parameters.0"),
    ]
    for path, text, field in cases:
        resp = client.post(path, content=text.encode(), headers={"content-type": "application/json"})
        assert resp.status_code in (404, 422), (path, resp.text[:300])
        fields = [e["field"] for e in resp.json()["errors"]]
        # a lone surrogate is no string at all: the JSON does not decode, and the body is the field
        assert any(f.startswith("body" if name == "\ud800" else field) for f in fields), (path, fields)
    if not name or len(name) > 1000:  # /vessels/ redirects to the list; httpx refuses a URL that long
        return
    for template in ("/vessels/{}", "/sensitivity/options/{}"):
        resp = client.get(template.format(quote(name.encode("utf-8", "surrogatepass"), safe="")))
        assert resp.status_code == 404 and resp.json()["errors"][0]["field"] == "vessel", resp.text[:300]
