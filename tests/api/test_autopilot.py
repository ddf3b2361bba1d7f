"""The autopilot rudder kind through the API (issue 16): the response's controller block and reference
series, batch = single, bad input, destabilising gains reported."""

from __future__ import annotations

import math

import httpx
import numpy as np
import pytest

from backend.ships import autopilot, simulate
from shared_models.simulation import SimulationResponse

AP = {"vessel": "naval_vessel", "duration_s": 120, "rudder": {"kind": "autopilot", "heading_deg": 20}}


def test_autopilot_run_equals_physics_core(client: httpx.Client) -> None:
    resp = client.post("/simulations", json=AP)
    assert resp.status_code == 200, resp.text
    body = SimulationResponse.model_validate(resp.json())
    core = simulate.simulate("naval_vessel", autopilot.Autopilot(math.radians(20)), duration=120)
    assert body.series.heading_command_deg is not None and body.series.heading_deg is not None
    np.testing.assert_allclose(body.series.heading_deg, np.degrees(core.series["psi"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        body.series.heading_command_deg, np.degrees(core.series["psi_d"]), rtol=0, atol=1e-12
    )
    c = body.controller
    assert c is not None and core.controller is not None
    assert c.kp == core.controller.kp and c.closed_loop_stable
    assert c.gain_margin_db is not None and c.gain_margin_db > 6
    assert c.phase_margin_deg is not None and c.phase_margin_deg > 30
    assert c.predicted_settling_s is not None and 0 < c.predicted_settling_s < 120
    assert c.roll_zero_rad_s is not None and c.roll_gain_s == 0.0  # RRD off


def test_open_loop_runs_carry_no_controller(client: httpx.Client) -> None:
    body = client.post("/simulations", json={**AP, "rudder": {"kind": "step", "angle_deg": 5}}).json()
    assert "controller" not in body and "heading_command_deg" not in body["series"]


def test_batch_equals_single(client: httpx.Client) -> None:
    runs = [AP, {**AP, "vessel": "nomoto_tanker", "duration_s": 200}]
    batch = client.post("/simulations/batch", json={"runs": runs})
    assert batch.status_code == 200
    for run, got in zip(runs, batch.json()["results"], strict=True):
        one = client.post("/simulations", json=run).json()
        assert got["series"] == one["series"]
        assert {k: v for k, v in got["controller"].items()} == one["controller"]


@pytest.mark.parametrize("heading", [360.5, -400, 1e9])
def test_an_order_outside_360_deg_is_422_naming_the_field(client: httpx.Client, heading: float) -> None:
    resp = client.post("/simulations", json={**AP, "rudder": {"kind": "autopilot", "heading_deg": heading}})
    assert resp.status_code == 422
    assert [e["field"] for e in resp.json()["errors"]] == ["rudder.heading_deg"]


def test_roll_damping_on_a_3dof_ship_is_422(client: httpx.Client) -> None:
    rudder = {"kind": "autopilot", "heading_deg": 10, "roll_damping": {"enabled": True}}
    resp = client.post("/simulations", json={**AP, "vessel": "mariner", "rudder": rudder})
    assert resp.status_code == 422
    assert resp.json()["errors"][0]["field"] == "rudder.roll_damping.enabled"


def test_destabilising_gains_are_allowed_and_reported(client: httpx.Client) -> None:
    rudder = {
        "kind": "autopilot",
        "heading_deg": 20,
        "controller": {"natural_frequency_rad_s": 1.0, "damping_ratio": 0.01},
    }
    resp = client.post("/simulations", json={**AP, "rudder": rudder})
    assert resp.status_code == 200
    c = resp.json()["controller"]
    assert c["closed_loop_stable"] is False
    assert c["phase_margin_deg"] < 0 and c["gain_margin_db"] < 0
    assert c["predicted_settling_s"] is None
    assert resp.json()["status"] in ("ok", "diverged")  # the rudder's limits bound the oscillation


def test_course_change_manoeuvre(client: httpx.Client) -> None:
    body = {"vessel": "nomoto_tanker", "kind": "course_change", "heading_deg": 20, "side": "starboard"}
    resp = client.post("/manoeuvres", json=body)
    assert resp.status_code == 200, resp.text
    m = resp.json()["metrics"]
    assert m["course_change_overshoot_deg"] <= 1.0
    assert m["course_change_settling_time_s"] <= 1.1 * m["course_change_predicted_settling_s"]
    assert m["course_change_max_rudder_deg"] <= 35.0
    assert resp.json()["series"]["heading_command_deg"][-1] == pytest.approx(20.0, abs=0.1)
    bad = client.post("/manoeuvres", json={**body, "heading_deg": 180})
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "heading_deg"


def test_a_study_stores_an_autopilot_run_and_a_course_change(client: httpx.Client) -> None:
    body = {
        "title": "autopilot (issue 16 test)",
        "runs": [{"label": "20 deg", "request": AP}],
        "manoeuvres": [
            {"label": "course change", "request": {"vessel": "naval_vessel", "kind": "course_change"}}
        ],
    }
    resp = client.post("/studies", json=body)
    assert resp.status_code in (200, 201), resp.text
    sid = resp.json()["id"]
    stored = client.get(f"/studies/{sid}/runs/0").json()
    direct = client.post("/simulations", json=AP).json()
    assert stored["series"] == direct["series"] and stored["controller"] == direct["controller"]
    m = client.get(f"/studies/{sid}/manoeuvres/0").json()["metrics"]
    assert m["course_change_overshoot_deg"] <= 1.0
    if resp.status_code == 201:  # stored by this test: its creator's token deletes it
        token = resp.json()["delete_token"]
        assert (
            client.delete(f"/studies/{sid}", headers={"Authorization": f"Bearer {token}"}).status_code == 204
        )


def test_uncertainty_of_the_closed_loop(client: httpx.Client) -> None:
    body = {
        "vessel": "naval_vessel",
        "samples": 20,
        "seed": 1,
        "simulation": {"rudder": {"kind": "autopilot", "heading_deg": 20}, "duration_s": 100},
    }
    resp = client.post("/uncertainty", json=body)
    assert resp.status_code == 200, resp.text


def test_linearizations_carry_the_default_autopilots_loop(client: httpx.Client) -> None:
    resp = client.post("/linearizations", json={"vessel": "naval_vessel"})
    assert resp.status_code == 200
    body = resp.json()
    heading, rrd = body["autopilot"]
    n = len(body["frequency_response"]["omega_rad_s"])
    assert len(heading["loop_magnitude_db"]) == len(heading["sensitivity_db"]) == n
    run = client.post("/simulations", json=AP).json()["controller"]
    assert heading["kp"] == run["kp"] and heading["roll_gain_s"] == 0.0 and rrd["roll_gain_s"] != 0.0
    assert heading["closed_loop_stable"] and rrd["closed_loop_stable"]
    # the same loop on a coarser grid: margins within a few per cent of the run's
    assert heading["phase_margin_deg"] == pytest.approx(run["phase_margin_deg"], rel=0.05)
    # roll damping reduces roll at the roll resonance and amplifies it somewhere below (the waterbed)
    assert min(rrd["roll_ratio_db"]) < -6.0 and max(rrd["roll_ratio_db"]) > 1.0
    mariner = client.post("/linearizations", json={"vessel": "mariner"}).json()["autopilot"]
    assert len(mariner) == 1 and mariner[0]["roll_ratio_db"] is None
