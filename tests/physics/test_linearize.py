"""Linearised models (P&B 7.2, 8.1; Fossen 7.4): two independent Jacobians, transfer functions, Nomoto,
pivot point, and the linear model against the nonlinear one."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from backend.ships import analysis, commands, linear_model, linearize, simulate
from backend.ships.vessels import VESSELS, get_vessel
from tests.physics.helpers import DEG

ASYMMETRIC = {n: 0.0 for n in ("Y_0", "N_0", "K_0", "Y_0u", "N_0u", "K_0u")}
LATERAL = ("v", "p", "r", "phi")


def _force_level(vessel_id: str, model: linearize.LinearModel) -> tuple[np.ndarray, np.ndarray]:
    vessel = VESSELS[vessel_id]
    H = analysis._mass_matrix_vpr(vessel, vessel.table.published)
    return H @ model.A[:3], H @ model.B[:3]


@pytest.mark.parametrize("speed", [12.7, 9.0, 15.0])
def test_container_numeric_equals_analytic_to_round_off(speed: float) -> None:
    v = VESSELS["container_rpmm"]
    num = linearize.numeric(v, v.table.published, speed)
    ana = linearize.analytic(v, v.table.published, speed)
    np.testing.assert_allclose(num.A, ana.A, rtol=2e-9, atol=1e-12 * np.max(np.abs(ana.A)))
    np.testing.assert_allclose(num.B, ana.B, rtol=2e-9, atol=1e-14)


def test_naval_numeric_differs_from_analytic_by_the_rudder_tilt() -> None:
    """(55)-(56) assume untilted rudders: with theta_tilt = 0 the two agree to round-off; with the
    published 6 deg the rudder's Y and N parts shrink by 1 - cos 6 deg = 0.55 % and its K part by 10.8 %."""
    v = VESSELS["naval_vessel"]
    untilted = v.table.resolve({"theta_tilt": 0.0})
    num0 = linearize.numeric(v, untilted, 8.0)
    ana = linearize.analytic(v, untilted, 8.0)
    np.testing.assert_allclose(num0.A, ana.A, rtol=1e-8, atol=1e-10 * np.max(np.abs(ana.A)))
    np.testing.assert_allclose(num0.B, ana.B, rtol=1e-8, atol=1e-14)
    # force level (H A, H B): the difference is the rudder term alone
    num = linearize.numeric(v, v.table.published, 8.0)
    _, g_num = _force_level("naval_vessel", num)
    _, g_ana = _force_level("naval_vessel", ana)
    ratio = g_num / g_ana
    lever = v.table.published["l_z"] - v.table.published["z_G"]
    k_ratio = (lever * math.cos(6 * DEG) - 3.2 * math.sin(6 * DEG)) / lever  # tilted roll lever arm
    np.testing.assert_allclose(ratio, [math.cos(6 * DEG), k_ratio, math.cos(6 * DEG)], rtol=1e-7)
    print(f"naval B: numeric / analytic at force level = {ratio.round(4)} (tilt 6 deg)")


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_transfer_functions_equal_the_state_space_response(vessel_id: str) -> None:
    v = VESSELS[vessel_id]
    an = analysis.analyse(v, v.table.published, v.nominal_speed)
    A, B = an.model.A, an.model.B
    for output, tf in an.transfer_functions.items():
        i = linearize.LATERAL.index(analysis.OUTPUTS[output])
        for w in (1e-3, 0.05, 0.3, 0.9, 5.0):
            expected = np.linalg.solve(1j * w * np.eye(5) - A, B)[i]
            assert tf(1j * w) == pytest.approx(expected, rel=1e-10), (output, w)
            k = np.prod(1j * w - tf.zeros) / np.prod(1j * w - tf.poles) * tf.gain
            assert k == pytest.approx(expected, rel=1e-10)
        mag, phase = an.frequency_response[output]
        h = np.array([np.linalg.solve(1j * w * np.eye(5) - A, B)[i] for w in an.omega])
        np.testing.assert_allclose(mag, 20 * np.log10(np.abs(h)), rtol=1e-12)
        np.testing.assert_allclose(np.cos(np.radians(phase)), np.cos(np.angle(h)), atol=1e-9)
    assert an.omega.size == 200


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_roll_response_is_non_minimum_phase(vessel_id: str) -> None:
    """A right-half-plane zero in delta -> phi (Fossen example 7.7): the inward-then-outward heel."""
    v = VESSELS[vessel_id]
    tf = analysis.analyse(v, v.table.published, v.nominal_speed).transfer_functions["roll"]
    assert tf.non_minimum_phase
    assert np.any(tf.zeros.real > 0)
    # the sign change of the step response is what a RHP zero does: initial and final heel differ in sign
    t = np.linspace(0, 400, 40001)
    _, y = signal.step((tf.num, tf.den), T=t)
    assert y[200] < 0 < y[-1]  # inward (port side down) at 2 s, outward in the end


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_nomoto_second_order_step_matches_the_sway_yaw_subsystem(vessel_id: str) -> None:
    v = VESSELS[vessel_id]
    an = analysis.analyse(v, v.table.published, v.nominal_speed)
    A3, B3 = an.sway_yaw_subsystem
    A_vr, B_vr = A3[:2, :2], B3[:2]
    t = np.linspace(0, 150, 1501)
    _, r_ss = signal.step((A_vr, B_vr.reshape(2, 1), np.array([[0.0, 1.0]]), np.zeros((1, 1))), T=t)
    n = an.nomoto
    nomoto = (n.K * np.array([n.T3, 1.0]), np.polymul([n.T1, 1.0], [n.T2, 1.0]))
    _, r_nm = signal.step(nomoto, T=t)
    np.testing.assert_allclose(r_nm, r_ss, atol=1e-9 * np.max(np.abs(r_ss)))
    assert pytest.approx(n.T1 + n.T2 - n.T3) == n.T
    print(
        f"{vessel_id} Nomoto: K = {n.K:.4f} 1/s, T1 = {n.T1:.2f} s, T2 = {n.T2:.2f} s, T3 = {n.T3:.2f} s, "
        f"T = {n.T:.2f} s"
    )


@pytest.mark.parametrize("vessel_id", ["naval_vessel", "container_rpmm"])
def test_pivot_point_7_65_is_the_steady_turn_of_the_force_equations(vessel_id: str) -> None:
    """Fossen (7.65) from the force-level derivatives equals -v/r of the steady state of the sway and yaw
    force equations solved directly, and (naval vessel) the pivot point of a nonlinear 1 deg steady turn."""
    v = VESSELS[vessel_id]
    an = analysis.analyse(v, v.table.published, v.nominal_speed)
    F, G = _force_level(vessel_id, an.model)
    steady = -np.linalg.solve(F[np.ix_([0, 2], [0, 2])], G[[0, 2]])
    assert an.pivot_point == pytest.approx(-steady[0] / steady[1], rel=1e-10)
    res = simulate.simulate(
        v,
        commands.Step(1 * DEG),
        duration=1500.0,
        sample_time=1.0,
        overrides=ASYMMETRIC if vessel_id == "container_rpmm" else {},
    )
    x_turn = -res.series["v"][-1] / res.series["r"][-1]
    print(
        f"{vessel_id} pivot: (7.65) {an.pivot_point:.1f} m, "
        f"decoupled (7.64) {an.pivot_point_decoupled:.1f} m, "
        f"coupled {an.pivot_point_coupled:.1f} m, nonlinear 1 deg turn {x_turn:.1f} m"
    )
    assert x_turn > 0 and an.pivot_point > 0  # forward of the CG-frame origin, as pilots know it
    if vessel_id == "naval_vessel":
        assert x_turn == pytest.approx(an.pivot_point, rel=0.05)


def test_naval_roll_period_within_10_percent_of_t0() -> None:
    v = VESSELS["naval_vessel"]
    an = analysis.analyse(v, v.table.published, 8.0)
    assert an.roll_mode is not None
    assert an.roll_mode.period == pytest.approx(an.roll_period_formula, rel=0.10)
    assert an.roll_period_formula == pytest.approx(7.811, abs=1e-3)


def test_container_roll_period_and_its_gap() -> None:
    """Container: 26.86 s against T0 = 26.22 s (+2.4 %): T0 leaves out the sway-yaw coupling through H
    (K_vdot, Y_pdot, m z_G) and K_v, K_r; the decoupled roll subsystem (7.145) comes closer to T0."""
    v = VESSELS["container_rpmm"]
    an = analysis.analyse(v, v.table.published, 12.7)
    assert an.roll_mode is not None and an.roll_subsystem_mode is not None
    gap_full = an.roll_mode.period / an.roll_period_formula - 1
    gap_decoupled = an.roll_subsystem_mode.period / an.roll_period_formula - 1
    print(
        f"container roll period: coupled {an.roll_mode.period:.2f} s, "
        f"decoupled {an.roll_subsystem_mode.period:.2f} s, "
        f"T0 {an.roll_period_formula:.2f} s"
    )
    assert abs(gap_full) < 0.05
    assert abs(gap_decoupled) < abs(gap_full) + 0.02
    slowest = max(an.eigenvalues, key=lambda e: e.real)
    assert slowest.real == pytest.approx(2.2e-4, abs=0.3e-4)  # slightly unstable, as model-notes.md says


def _rms_percent(a: np.ndarray, b: np.ndarray) -> float:
    return float(100 * np.sqrt(np.mean((a - b) ** 2)) / np.max(np.abs(a)))


def test_linear_equals_nonlinear_for_small_inputs_naval() -> None:
    cmd = commands.Step(0.5 * DEG)
    nl = simulate.simulate("naval_vessel", cmd)
    li = simulate.simulate(linear_model.linear_twin(get_vessel("naval_vessel")), cmd)
    for name in LATERAL:
        peak = np.max(np.abs(nl.series[name]))
        assert np.max(np.abs(nl.series[name] - li.series[name])) < 0.02 * peak, name


def test_linear_is_the_tangent_of_the_container_model() -> None:
    """The container's modulus terms (Y_v|v| is 8 x Y_v) make its 0.5 deg response differ by ~15-19 % of
    peak; the difference shrinks linearly with the amplitude (the linear model is the tangent) and is
    within 2 % at 0.05 deg."""
    diffs = []
    for amplitude in (0.05, 0.1):
        cmd = commands.Step(amplitude * DEG)
        nl = simulate.simulate("container_rpmm", cmd, overrides=ASYMMETRIC)
        li = simulate.simulate(
            linear_model.linear_twin(get_vessel("container_rpmm")), cmd, overrides=ASYMMETRIC
        )
        diffs.append(
            max(np.max(np.abs(nl.series[n] - li.series[n])) / np.max(np.abs(nl.series[n])) for n in LATERAL)
        )
    assert diffs[0] < 0.02
    assert diffs[1] / diffs[0] == pytest.approx(2.0, rel=0.05)


def test_large_step_parts_more_for_the_container_than_the_naval_vessel() -> None:
    """P&B 8.1: at 10 deg the models part at low frequency, much more for the container ship."""
    rms = {}
    for vessel_id in ("naval_vessel", "container_rpmm"):
        over = ASYMMETRIC if vessel_id == "container_rpmm" else {}
        for test, cmd in (
            ("step10", commands.Step(10 * DEG)),
            ("chirp", commands.Chirp(5 * DEG, 10, 6, 150)),
            ("step0.5", commands.Step(0.5 * DEG)),
        ):
            nl = simulate.simulate(vessel_id, cmd, overrides=over)
            li = simulate.simulate(linear_model.linear_twin(get_vessel(vessel_id)), cmd, overrides=over)
            rms[vessel_id, test] = {n: _rms_percent(nl.series[n], li.series[n]) for n in LATERAL}
            print(
                vessel_id,
                test,
                "RMS difference % of peak:",
                {k: round(x, 1) for k, x in rms[vessel_id, test].items()},
            )
    for name in ("r", "phi", "v"):
        assert rms["container_rpmm", "step10"][name] > 2 * rms["naval_vessel", "step10"][name]
    # at the roll frequencies (the chirp) both linear models do well
    assert (
        max(rms["container_rpmm", "chirp"].values()) < 5 and max(rms["naval_vessel", "chirp"].values()) < 10
    )


def test_linear_simulation_uses_the_same_command_and_steering() -> None:
    cmd = commands.ZigZag(10 * DEG, 10 * DEG)
    nl = simulate.simulate("naval_vessel", cmd)
    li = simulate.simulate(linear_model.linear_twin(get_vessel("naval_vessel"), "analytic"), cmd)
    assert li.status == "ok"
    assert np.all(np.abs(np.diff(li.series["delta"])) / 0.1 <= 20 * DEG * (1 + 1e-9))
    assert np.all(li.series["u"] == 8.0)  # surge held at the approach speed
    # same switching logic: the first rudder reversal happens at nearly the same time
    first = lambda s: np.nonzero(np.diff(np.sign(s.series["delta_c"])))[0][0]  # noqa: E731
    assert abs(first(nl) - first(li)) <= 10
