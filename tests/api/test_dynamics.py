"""POST /dynamics: the right-hand side, checked against equilibria and the simulated trajectory."""

from __future__ import annotations

import math

import httpx
import numpy as np
import pytest

from backend.ships import commands, simulate


def test_evaluate_dynamics_straight_running_is_an_equilibrium(client: httpx.Client) -> None:
    body = {"vessel": "naval_vessel", "state": {"u_m_s": 8.0}, "rudder_rad": 0.0}
    got = client.post("/dynamics", json=body).json()
    d = got["derivative"]
    assert d["north_dot_m_s"] == pytest.approx(8.0)
    for name in (
        "u_dot_m_s2",
        "v_dot_m_s2",
        "p_dot_rad_s2",
        "r_dot_rad_s2",
        "phi_dot_rad_s",
        "psi_dot_rad_s",
    ):
        assert d[name] == pytest.approx(0.0, abs=1e-12), name
    assert got["forces"]["Y_N"] == 0.0 and got["forces"]["X_N"] == pytest.approx(0.0, abs=1e-6)
    # at a lower speed than the approach speed the thrust exceeds the resistance
    slower = client.post("/dynamics", json={**body, "state": {"u_m_s": 7.0}}).json()
    assert slower["derivative"]["u_dot_m_s2"] > 0


def test_evaluate_dynamics_matches_the_simulated_trajectory(client: httpx.Client) -> None:
    """Central differences of a simulated run equal /dynamics at the same state (constant rudder)."""
    res = simulate.simulate(
        "container_rpmm", commands.Step(math.radians(10)), duration=60.0, sample_time=0.01
    )
    s = res.series
    k = 4000  # t = 40 s, the rudder has settled at 10 deg
    state = {
        "u_m_s": s["u"][k],
        "v_m_s": s["v"][k],
        "p_rad_s": s["p"][k],
        "r_rad_s": s["r"][k],
        "phi_rad": s["phi"][k],
        "psi_rad": s["psi"][k],
    }
    got = client.post(
        "/dynamics", json={"vessel": "container_rpmm", "state": state, "rudder_rad": s["delta"][k]}
    ).json()["derivative"]
    for api, name in (
        ("u_dot_m_s2", "u"),
        ("v_dot_m_s2", "v"),
        ("p_dot_rad_s2", "p"),
        ("r_dot_rad_s2", "r"),
        ("phi_dot_rad_s", "phi"),
        ("psi_dot_rad_s", "psi"),
    ):
        numeric = (s[name][k + 1] - s[name][k - 1]) / 0.02
        scale = np.max(np.abs(np.gradient(s[name], 0.01)))
        assert got[api] == pytest.approx(numeric, abs=1e-4 * scale), name


def test_evaluate_dynamics_bad_input(client: httpx.Client) -> None:
    bad = client.post("/dynamics", json={"vessel": "naval_vessel", "state": {"u_m_s": 0}, "rudder_rad": 0})
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "state.u_m_s"
    unknown = client.post("/dynamics", json={"vessel": "x", "state": {"u_m_s": 8}, "rudder_rad": 0})
    assert unknown.status_code == 404
    scale = client.post(
        "/dynamics",
        json={"vessel": "naval_vessel", "state": {"u_m_s": 8}, "rudder_rad": 0, "parameter_scale": {"q": 1}},
    )
    assert scale.status_code == 422 and scale.json()["errors"][0]["field"] == "parameter_scale.q"
