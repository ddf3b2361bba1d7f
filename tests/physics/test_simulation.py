"""The P&B ships in 4 DOF: equilibria, symmetry, the 10 deg port step, roll period, convergence.

Numbers worth reporting are printed (``pytest -s``) and collected by ``python -m benchmarks.report``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from backend.ships import commands, dynamics, simulate
from backend.ships.vessels import VESSELS
from tests.physics.helpers import DEG, downward_zero_crossings, first_time, roll_mode

STEP10 = commands.Step(10 * DEG)  # P&B test 1: 10 deg towards port
CHIRP = commands.Chirp(5 * DEG, 10.0, 6.0, 150.0)  # P&B test 2
ASYMMETRIC = ("Y_0", "N_0", "K_0", "X_0", "Y_0u", "N_0u", "K_0u")  # constant and u'_a-proportional
LATERAL = ("v", "p", "r", "phi", "psi")


@pytest.mark.parametrize("speed", [None, 5.0, 10.0])
def test_naval_straight_running_is_an_exact_equilibrium(speed: float | None) -> None:
    res = simulate.simulate("naval_vessel", commands.Step(0.0), speed=speed)
    u0 = 8.0 if speed is None else speed
    for name in LATERAL:
        assert np.all(res.series[name] == 0.0), name
    np.testing.assert_allclose(res.series["u"], u0, rtol=1e-12)
    np.testing.assert_allclose(res.series["north"], u0 * res.time, rtol=1e-12)


@pytest.mark.parametrize("speed", [None, 9.0])
def test_container_straight_running_drifts_only_through_its_asymmetric_terms(speed: float | None) -> None:
    zeroed = simulate.simulate(
        "container_rpmm", commands.Step(0.0), speed=speed, overrides={n: 0.0 for n in ASYMMETRIC}
    )
    u0 = 12.7 if speed is None else speed
    for name in LATERAL:
        assert np.all(zeroed.series[name] == 0.0), name
    np.testing.assert_allclose(zeroed.series["u"], u0, rtol=1e-12)
    real = simulate.simulate("container_rpmm", commands.Step(0.0), speed=speed)
    drift = {n: float(real.series[n][-1]) for n in ("v", "r", "phi", "psi", "east")}
    print(
        f"container straight running, 150 s at {u0} m/s: v={drift['v']:.4f} m/s, "
        f"r={drift['r'] / DEG:.4f} deg/s, heel={drift['phi'] / DEG:.3f} deg, "
        f"heading={drift['psi'] / DEG:.2f} deg, east={drift['east']:.1f} m"
    )
    # Y_0 > 0 pushes to starboard and N_0 < 0 turns to port: a slow drift, small against test 1.
    test1 = simulate.simulate("container_rpmm", STEP10, speed=speed)
    assert abs(drift["psi"]) < 0.15 * abs(test1.series["psi"][-1])
    assert real.series["speed"][-1] == pytest.approx(u0, rel=1e-2)


@pytest.mark.parametrize("command", [STEP10, CHIRP, commands.ZigZag(20 * DEG, 20 * DEG)])
def test_naval_mirror_symmetry(command: commands.Command) -> None:
    """delta -> -delta flips v, p, r, phi, psi (the hull, twin tilted rudders and Gz are symmetric)."""
    if isinstance(command, commands.ZigZag):
        mirrored: commands.Command = commands.ZigZag(command.angle, command.heading, first_port=False)
    elif isinstance(command, commands.Step):
        mirrored = commands.Step(-command.angle)
    else:
        assert isinstance(command, commands.Chirp)
        mirrored = commands.Chirp(-command.amplitude, command.period_start, command.period_end, command.sweep)
    a = simulate.simulate("naval_vessel", command)
    b = simulate.simulate("naval_vessel", mirrored)
    for name in (*LATERAL, "east", "delta"):
        peak = np.max(np.abs(a.series[name]))
        assert np.max(np.abs(a.series[name] + b.series[name])) <= 1e-13 * peak, name
    for name in ("u", "north"):
        np.testing.assert_allclose(a.series[name], b.series[name], rtol=1e-14)


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_port_step_turns_to_port_with_inward_then_outward_heel(vessel_id: str) -> None:
    res = simulate.simulate(vessel_id, STEP10, duration=400.0)
    t, s = res.time, res.series
    assert res.status == "ok"
    steady = t >= 300.0
    r_ss = float(np.mean(s["r"][steady]))
    phi_ss = float(np.mean(s["phi"][steady]))
    assert r_ss < 0  # delta > 0 is a port turn
    assert np.ptp(s["r"][steady]) < 0.02 * abs(r_ss)  # a steady turn
    # inward heel first (port side down, phi < 0: the rudder force acts below the CG) ...
    i_min = int(np.argmin(s["phi"]))
    assert s["phi"][i_min] < -0.5 * DEG and t[i_min] < 30.0
    # ... then outward (starboard down) in the steady turn
    assert phi_ss > 0.5 * DEG
    u0 = VESSELS[vessel_id].nominal_speed
    speed_loss = 1.0 - float(np.mean(s["speed"][steady])) / u0
    assert 0.0 < speed_loss < 0.3
    t90 = first_time(t, s["psi"] <= -90 * DEG)
    print(
        f"{vessel_id} test 1: steady r = {r_ss / DEG:.3f} deg/s, steady heel = {phi_ss / DEG:.2f} deg, "
        f"inward heel {s['phi'][i_min] / DEG:.2f} deg at {t[i_min]:.1f} s, speed loss = "
        f"{100 * speed_loss:.1f} %, time to 90 deg = {t90:.1f} s"
    )
    # the steady turn is a steady state of the equations: the accelerations vanish there
    assert abs(s["v"][-1] - s["v"][-200]) < 1e-3 * abs(s["v"][-1])


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_roll_decay_period(vessel_id: str) -> None:
    """Free roll decay from 2 deg against T0 = 2 pi sqrt((I_xx - K_pdot) / (rho g nabla GM)) (P&B 8.1,
    with I_xx) and against the damped period of the numerically linearised roll mode."""
    vessel = VESSELS[vessel_id]
    overrides = {n: 0.0 for n in ASYMMETRIC if n in vessel.table}
    res = simulate.simulate(
        vessel,
        commands.Step(0.0),
        duration=3 * 30.0 if vessel_id == "naval_vessel" else 60.0,
        sample_time=0.01,
        overrides=overrides,
        initial_heel=2 * DEG,
    )
    crossings = downward_zero_crossings(res.time, res.series["phi"])
    period_decay = float(np.mean(np.diff(crossings)))
    vals = vessel.table.published
    k_pdot = vals["K_pdot"] * (
        0.5 * vals["rho"] * vals["L_pp"] ** 5 if vessel_id == "container_rpmm" else 1.0
    )
    t0 = (
        2
        * math.pi
        * math.sqrt((vals["I_xx"] - k_pdot) / (vals["rho"] * vals["g"] * vals["displacement"] * vals["GM"]))
    )
    lam = roll_mode(vessel, vessel.nominal_speed)
    period_damped = 2 * math.pi / lam.imag
    period_undamped = 2 * math.pi / abs(lam)
    print(
        f"{vessel_id} roll: decay {period_decay:.3f} s, eigen damped {period_damped:.3f} s, "
        f"undamped {period_undamped:.3f} s, T0 {t0:.3f} s ({100 * (period_undamped / t0 - 1):+.1f} %), "
        f"zeta {-lam.real / abs(lam):.3f}"
    )
    assert period_decay == pytest.approx(period_damped, rel=0.01)
    # T0 ignores the coupling to sway and yaw (K_vdot, Y_pdot, m z_G in H, K_v, K_r) and the damping
    assert period_undamped == pytest.approx(t0, rel=0.10)


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
@pytest.mark.parametrize("command", [STEP10, CHIRP], ids=["step", "chirp"])
def test_halving_the_step_changes_the_response_by_less_than_0_1_percent(
    vessel_id: str, command: commands.Command
) -> None:
    coarse = simulate.simulate(vessel_id, command)
    fine = simulate.simulate(vessel_id, command, max_step=simulate.MAX_STEP / 2)
    for name in (*LATERAL, "u"):
        ref = fine.series[name] - (fine.series[name][0] if name == "u" else 0.0)
        diff = np.max(np.abs(coarse.series[name] - fine.series[name]))
        assert diff < 1e-3 * np.max(np.abs(ref)), name


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_batch_equals_single_runs(vessel_id: str) -> None:
    names = [p.name for p in VESSELS[vessel_id].table if p.group == "hydrodynamic"][:6]
    variants = [simulate.Variant()]
    variants += [simulate.Variant(scales={n: f}) for n in names for f in (0.5, 1.5)]
    variants.append(simulate.Variant(overrides={"GM": -0.5, "BM": 0.0}))  # capsizes: a diverged run
    batch = simulate.simulate_batch(vessel_id, STEP10, variants)
    assert any(r.status == "diverged" for r in batch)
    for var, got in zip(variants, batch, strict=True):
        single = simulate.simulate(vessel_id, STEP10, overrides=var.overrides, scales=var.scales)
        assert got.status == single.status and got.diverged_at == single.diverged_at
        for name, series in single.series.items():
            np.testing.assert_array_equal(got.series[name], series, err_msg=name)


def test_overrides_do_not_leak() -> None:
    default = simulate.simulate("naval_vessel", STEP10)
    changed = simulate.simulate("naval_vessel", STEP10, scales={"N_|u|r": 1.5})
    again = simulate.simulate("naval_vessel", STEP10)
    assert not np.allclose(changed.series["r"], default.series["r"])
    for name, series in default.series.items():
        np.testing.assert_array_equal(again.series[name], series)
    assert VESSELS["naval_vessel"].table.published["N_|u|r"] == -4.71e6


def test_heading_is_unwrapped_past_360_deg() -> None:
    res = simulate.simulate("naval_vessel", commands.Step(35 * DEG), duration=600.0)
    assert res.series["psi"][-1] < -2 * math.pi
    assert np.max(np.abs(np.diff(res.series["psi"]))) < 5 * DEG


def test_kinematics_track_follows_heading() -> None:
    """North/east integrate (u cos psi - v sin psi cos phi, u sin psi + v cos psi cos phi) (P&B eq. 5)."""
    res = simulate.simulate("naval_vessel", STEP10, sample_time=0.05)
    s = res.series
    vn = s["u"] * np.cos(s["psi"]) - s["v"] * np.sin(s["psi"]) * np.cos(s["phi"])
    ve = s["u"] * np.sin(s["psi"]) + s["v"] * np.cos(s["psi"]) * np.cos(s["phi"])
    dt = 0.05
    north = np.concatenate([[0.0], np.cumsum((vn[1:] + vn[:-1]) / 2 * dt)])
    east = np.concatenate([[0.0], np.cumsum((ve[1:] + ve[:-1]) / 2 * dt)])
    np.testing.assert_allclose(s["north"], north, atol=0.05)
    np.testing.assert_allclose(s["east"], east, atol=0.05)
    assert s["east"][-1] < 0  # a port turn goes west of the initial track


def test_capsize_is_reported_not_raised() -> None:
    # negative GM without the BM tan^2 term: no angle of loll to stop at (GM = -0.5 alone lolls at 18 deg)
    res = simulate.simulate("container_rpmm", STEP10, overrides={"GM": -0.5, "BM": 0.0})
    assert res.status == "diverged"
    assert res.diverged_at is not None and 0 < res.diverged_at < 150
    assert res.message is not None and "capsized" in res.message
    assert res.time[-1] <= res.diverged_at
    for series in res.series.values():
        assert np.all(np.isfinite(series))
        assert series.size == res.time.size
    assert np.max(np.abs(res.series["phi"])) <= 60 * DEG


def test_speed_collapse_is_reported() -> None:
    # X_u|u| > 0 makes straight running at 8 m/s an unstable equilibrium: the speed lost in the turn
    # feeds on itself until the ship stops
    res = simulate.simulate("naval_vessel", STEP10, overrides={"X_u|u|": 1960.0}, duration=300)
    assert res.status == "diverged" and res.message is not None and "speed" in res.message
    assert res.series["speed"][-1] >= 0.05 * 8.0


def test_input_errors_name_the_field() -> None:
    with pytest.raises(simulate.InputError) as err:
        simulate.simulate("naval_vessel", STEP10, duration=-1.0)
    assert err.value.field == "duration"
    with pytest.raises(simulate.InputError) as err:
        simulate.simulate("naval_vessel", STEP10, sample_time=math.nan)
    assert err.value.field == "sample_time"
    with pytest.raises(simulate.InputError) as err:
        simulate.simulate("naval_vessel", STEP10, speed=0.0)
    assert err.value.field == "speed"
    assert dynamics.N_STATES == 8
