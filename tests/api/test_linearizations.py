"""POST /linearizations and the linear model through /simulations."""

from __future__ import annotations

import math

import httpx
import numpy as np
import pytest

from backend.ships import analysis
from backend.ships.vessels import VESSELS
from shared_models.linearization import LinearizationResponse


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_create_linearization_equals_the_physics_core(client: httpx.Client, vessel_id: str) -> None:
    resp = client.post("/linearizations", json={"vessel": vessel_id})
    assert resp.status_code == 200, resp.text
    body = LinearizationResponse.model_validate(resp.json())
    v = VESSELS[vessel_id]
    core = analysis.analyse(v, v.table.published, v.nominal_speed)
    np.testing.assert_allclose(body.A, core.model.A, rtol=1e-15)
    assert body.units == "SI, rad" and body.states == ["v", "p", "r", "phi", "psi"]
    assert body.roll_mode is not None and body.roll_mode.period_s == pytest.approx(core.roll_mode.period)
    assert body.roll_mode.period_formula_s == pytest.approx(core.roll_period_formula)
    assert body.transfer_functions.roll.non_minimum_phase
    assert len(body.frequency_response.omega_rad_s) == 200 == len(body.frequency_response.roll.magnitude_db)
    assert body.comparison is not None and body.comparison.other_method == "analytic"
    assert body.nomoto is not None and body.nomoto.T_s == pytest.approx(
        body.nomoto.T1_s + body.nomoto.T2_s - body.nomoto.T3_s
    )
    if vessel_id == "container_rpmm":
        assert body.comparison.max_relative_difference < 1e-8
    else:
        assert 1e-3 < body.comparison.max_relative_difference < 0.2  # the rudder tilt


def test_create_linearization_tf_matches_bode(client: httpx.Client) -> None:
    body = client.post("/linearizations", json={"vessel": "naval_vessel", "n_frequencies": 50}).json()
    tf = body["transfer_functions"]["yaw_rate"]
    w = body["frequency_response"]["omega_rad_s"]
    mag = body["frequency_response"]["yaw_rate"]["magnitude_db"]
    for i in (0, 25, 49):
        h = np.polyval(tf["num"], 1j * w[i]) / np.polyval(tf["den"], 1j * w[i])
        assert 20 * math.log10(abs(h)) == pytest.approx(mag[i], abs=1e-9)


def test_create_linearization_analytic_and_bad_input(client: httpx.Client) -> None:
    ok = client.post(
        "/linearizations", json={"vessel": "container_rpmm", "method": "analytic", "speed_m_s": 10}
    )
    assert ok.status_code == 200 and ok.json()["comparison"]["other_method"] == "numeric"
    assert client.post("/linearizations", json={"vessel": "x"}).status_code == 404
    bad = client.post("/linearizations", json={"vessel": "naval_vessel", "parameters": {"zz": 1}})
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "parameters.zz"
    neg = client.post("/linearizations", json={"vessel": "naval_vessel", "parameters": {"GM": -0.5}})
    assert (neg.status_code == 200 and neg.json()["roll_mode"] is None) or neg.json()["roll_mode"][
        "period_formula_s"
    ] is None


def test_create_simulation_linear_model(client: httpx.Client) -> None:
    body = {"vessel": "naval_vessel", "rudder": {"kind": "step", "angle_deg": 0.5}}
    nl = client.post("/simulations", json=body).json()
    li = client.post("/simulations", json={**body, "model": "linear"}).json()
    assert li["model"] == "linear" and li["status"] == "ok"
    r_nl, r_li = np.array(nl["series"]["yaw_rate_deg_s"]), np.array(li["series"]["yaw_rate_deg_s"])
    assert np.max(np.abs(r_nl - r_li)) < 0.02 * np.max(np.abs(r_nl))
    assert set(li["series"]["surge_m_s"]) == {8.0}
