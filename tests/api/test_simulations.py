"""POST /simulations and /simulations/batch against a real uvicorn process."""

from __future__ import annotations

import csv
import io
import math
from concurrent.futures import ThreadPoolExecutor

import httpx
import numpy as np
import pytest
import scipy.io

from backend.ships import commands, simulate
from shared_models.simulation import SimulationResponse

STEP = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 10}}


def post(client: httpx.Client, body: object, **kw: object) -> httpx.Response:
    return client.post("/simulations", json=body, **kw)  # type: ignore[arg-type]


def test_create_simulation_test1_equals_physics_core(client: httpx.Client) -> None:
    resp = post(client, STEP)
    assert resp.status_code == 200
    body = SimulationResponse.model_validate(resp.json())
    core = simulate.simulate("naval_vessel", commands.Step(math.radians(10)))
    assert body.status == "ok" and len(body.time_s) == 1501
    np.testing.assert_allclose(body.series.yaw_rate_deg_s, np.degrees(core.series["r"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(body.series.heel_deg, np.degrees(core.series["phi"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(body.series.north_m, core.series["north"], rtol=0, atol=1e-9)
    assert body.summary.final_heading_deg == pytest.approx(math.degrees(core.series["psi"][-1]))
    assert body.summary.max_abs_heel_deg == pytest.approx(np.degrees(np.abs(core.series["phi"]).max()))


@pytest.mark.parametrize(
    "rudder",
    [
        {"kind": "sine", "amplitude_deg": 5, "period_s": 8, "bias_deg": 1},
        {"kind": "chirp", "amplitude_deg": 5, "period_start_s": 10, "period_end_s": 6},
        {"kind": "zigzag", "angle_deg": 10, "heading_deg": 10, "first": "starboard"},
        {"kind": "timeseries", "time_s": [0, 10, 20], "angle_deg": [0, 10, -5]},
    ],
    ids=lambda r: r["kind"],
)
def test_create_simulation_every_command_kind(client: httpx.Client, rudder: dict[str, object]) -> None:
    resp = post(client, {"vessel": "container_rpmm", "duration_s": 60, "rudder": rudder})
    assert resp.status_code == 200, resp.text
    body = resp.json()
    assert body["status"] == "ok" and len(body["series"]["rudder_command_deg"]) == 601
    assert max(abs(x) for x in body["series"]["rudder_command_deg"]) > 0


def test_create_simulation_parameter_override_and_steering(client: httpx.Client) -> None:
    body = {**STEP, "parameter_scale": {"N_|u|r": 1.5}, "steering": {"max_rate_deg_s": 5}}
    got = post(client, body).json()
    core = simulate.simulate(
        "naval_vessel",
        commands.Step(math.radians(10)),
        scales={"N_|u|r": 1.5},
        overrides={"delta_dot_max": 5},
    )
    np.testing.assert_allclose(got["series"]["yaw_rate_deg_s"], np.degrees(core.series["r"]), atol=1e-12)
    rate = np.diff(got["series"]["rudder_deg"]) / 0.1
    assert rate.max() <= 5 + 1e-9


def test_create_simulation_csv_and_mat_load_back(client: httpx.Client) -> None:
    js = post(client, STEP).json()
    text = post(client, STEP, params={"format": "csv"})
    assert text.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(text.text)))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "time_s" and "heel_deg" in header and len(data) == 1501
    np.testing.assert_allclose(data[:, header.index("heel_deg")], js["series"]["heel_deg"], rtol=1e-15)
    via_accept = post(client, STEP, headers={"Accept": "text/csv"})
    assert via_accept.text == text.text
    mat = scipy.io.loadmat(io.BytesIO(post(client, STEP, params={"format": "mat"}).content))
    np.testing.assert_array_equal(mat["time_s"].ravel(), js["time_s"])
    for name, values in js["series"].items():
        np.testing.assert_array_equal(mat[name].ravel(), values, err_msg=name)


def test_create_simulation_batch_in_order(client: httpx.Client) -> None:
    runs = [{**STEP, "rudder": {"kind": "step", "angle_deg": a}} for a in (5, -5, 10)]
    results = client.post("/simulations/batch", json={"runs": runs}).json()["results"]
    assert [r["series"]["rudder_command_deg"][-1] for r in results] == pytest.approx([5, -5, 10])
    single = post(client, runs[1]).json()
    assert results[1]["series"] == single["series"]


def test_create_simulation_diverged_is_200(client: httpx.Client) -> None:
    body = {
        "vessel": "container_rpmm",
        "rudder": {"kind": "step", "angle_deg": 10},
        "parameters": {"GM": -0.5, "BM": 0.0},
    }
    resp = post(client, body)
    assert resp.status_code == 200
    got = resp.json()
    assert got["status"] == "diverged" and "capsized" in got["message"]
    assert 0 < got["diverged_at_s"] < 150 and len(got["time_s"]) == len(got["series"]["heel_deg"])


def test_concurrent_requests_get_their_own_answers(client: httpx.Client, api_url: str) -> None:
    factors = [0.5 + 0.05 * i for i in range(20)]
    bodies = [{**STEP, "parameter_scale": {"N_|u|r": f}, "duration_s": 100} for f in factors]
    alone = [post(client, b).json()["series"]["yaw_rate_deg_s"] for b in bodies]

    def go(b: dict[str, object]) -> list[float]:
        with httpx.Client(base_url=f"{api_url}/api/v1", timeout=60.0) as c:
            return list(post(c, b).json()["series"]["yaw_rate_deg_s"])

    with ThreadPoolExecutor(max_workers=20) as pool:
        together = list(pool.map(go, bodies))
    for a, b in zip(alone, together, strict=True):
        assert a == b
    assert len({round(a[-1], 9) for a in alone}) == 20  # the overrides really differ
