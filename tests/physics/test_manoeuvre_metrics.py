"""Manoeuvre metrics and IMO limits on constructed trajectories whose answers are known in closed form,
independently of any ship model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from backend.ships.manoeuvres import criteria, metrics


def circle_track(
    side: float,
    radius: float,
    speed: float,
    psi0: float,
    n0: float,
    e0: float,
    t_exec: float,
    n_per_quarter: int,
) -> dict[str, np.ndarray]:
    """Straight running on heading psi0 until t_exec, then an exact circle of ``radius`` to the ``side``
    (+1 starboard: heading increasing), at constant speed; 3 full turns. Samples fall on the 90 deg marks."""
    omega = speed / radius
    dt = (math.pi / 2.0) / omega / n_per_quarter
    n_before = round(t_exec / dt)
    t_exec = n_before * dt
    t = np.arange(n_before + 12 * n_per_quarter + 1) * dt
    tau = np.clip(t - t_exec, 0.0, None)
    straight = np.minimum(t - t_exec, 0.0)  # distance before the execute point (negative)
    theta = side * omega * tau
    psi = psi0 + theta
    # in the execute frame: along = R sin|theta|, across = side R (1 - cos theta); before: along = U (t - t_e)
    along = speed * straight + radius * np.sin(np.abs(theta))
    across = side * radius * (1.0 - np.cos(theta))
    c, s = math.cos(psi0), math.sin(psi0)
    north = n0 + along * c - across * s
    east = e0 + along * s + across * c
    return {
        "t": t,
        "north": north,
        "east": east,
        "psi": psi,
        "speed": np.full_like(t, speed),
        "t_exec": t_exec,
    }


@pytest.mark.parametrize("side", [1.0, -1.0])
@pytest.mark.parametrize("psi0_deg", [0.0, 37.0, -120.0])
def test_exact_circle(side: float, psi0_deg: float) -> None:
    R, U, beta, heel = 400.0, 6.0, math.radians(8.0), math.radians(3.0)
    tr = circle_track(side, R, U, math.radians(psi0_deg), 1234.0, -567.0, 20.0, 400)
    t = tr["t"]
    u = np.full_like(t, U * math.cos(beta))
    v = np.full_like(t, side * U * math.sin(beta))
    phi = np.where(t >= tr["t_exec"], side * heel, 0.0)
    r = np.where(t >= tr["t_exec"], side * U / R, 0.0)
    m = metrics.turning_metrics(
        t, tr["north"], tr["east"], tr["psi"], tr["speed"], tr["t_exec"], r=r, u=u, v=v, phi=phi
    )
    assert m.side == side
    assert m.advance == pytest.approx(R, rel=1e-12)
    assert m.transfer == pytest.approx(R, rel=1e-12)
    assert m.tactical_diameter == pytest.approx(2 * R, rel=1e-12)
    assert m.steady_diameter == pytest.approx(2 * R, rel=1e-9)
    assert m.steady_diameter_from_rates == pytest.approx(2 * R, rel=1e-12)
    assert m.speed_loss == pytest.approx(0.0, abs=1e-12)
    assert m.steady_yaw_rate == pytest.approx(side * U / R, rel=1e-12)
    assert m.steady_drift_angle == pytest.approx(side * beta, rel=1e-12)
    # v + x r = 0 at x = -v / r = -R sin(beta): behind the origin for this (outward) sway
    assert m.steady_pivot_point == pytest.approx(-R * math.sin(beta), rel=1e-12)
    assert m.steady_heel == pytest.approx(side * heel, rel=1e-12)
    assert m.max_heel == pytest.approx(side * heel)
    quarter = (math.pi / 2) * R / U
    assert [mk.time for mk in m.marks] == pytest.approx([quarter, 2 * quarter, 3 * quarter, 4 * quarter])
    # (advance, transfer) at 90, 180, 270, 360 deg: (R, R), (0, 2R), (-R, R), (0, 0)
    assert [mk.advance for mk in m.marks] == pytest.approx([R, 0, -R, 0], abs=1e-9)
    assert [mk.transfer for mk in m.marks] == pytest.approx([R, 2 * R, R, 0], abs=1e-9)
    assert m.steady_window is not None
    assert m.steady_window[1] - m.steady_window[0] == pytest.approx(4 * quarter)


def test_turn_that_never_gets_to_90_deg() -> None:
    tr = circle_track(1.0, 400.0, 6.0, 0.0, 0.0, 0.0, 20.0, 100)
    keep = tr["psi"] < math.radians(80.0)
    m = metrics.turning_metrics(
        tr["t"][keep], tr["north"][keep], tr["east"][keep], tr["psi"][keep], tr["speed"][keep], tr["t_exec"]
    )
    assert m.advance is None and m.tactical_diameter is None and m.steady_diameter is None
    assert m.marks == ()


def test_speed_loss_and_spiralling_in() -> None:
    """A turn whose speed falls from U0 to U1: speed loss 1 - U1/U0 over the steady turn."""
    t = np.linspace(0.0, 2000.0, 200_001)
    U0, U1, R = 8.0, 6.0, 300.0
    speed = np.where(t <= 10.0, U0, U1)  # U0 at the rudder order, U1 after
    r = np.where(t <= 10.0, 0.0, U1 / R)
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(t))])
    north = np.concatenate([[0.0], np.cumsum(speed[1:] * np.cos(psi[1:]) * np.diff(t))])
    east = np.concatenate([[0.0], np.cumsum(speed[1:] * np.sin(psi[1:]) * np.diff(t))])
    m = metrics.turning_metrics(t, north, east, psi, speed, 10.0, r=r)
    assert m.speed_loss == pytest.approx(0.25, abs=1e-12)
    assert m.steady_diameter == pytest.approx(2 * R, rel=1e-3)
    assert m.steady_diameter_from_rates == pytest.approx(2 * R, rel=1e-12)


def test_initial_turning_on_a_circle() -> None:
    R, U = 500.0, 5.0
    tr = circle_track(-1.0, R, U, math.radians(10.0), 0.0, 0.0, 30.0, 2000)
    it = metrics.initial_turning_metrics(tr["t"], tr["north"], tr["east"], tr["psi"], tr["t_exec"])
    ten = math.radians(10.0)
    assert it.time == pytest.approx(ten * R / U, rel=1e-9)
    # the arc length; the chords' sum falls short by dtheta^2 / 24 = 2.6e-8 of it
    assert it.distance == pytest.approx(ten * R, rel=5e-8)
    assert it.advance == pytest.approx(R * math.sin(ten), rel=1e-7)  # interpolated between samples


def synthetic_zigzag(
    first: float, switch: float, amplitudes: list[float], omega: float, t_exec: float, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heading change made of sine half-waves of amplitudes A_k (k-th half-wave), the first towards
    ``first`` (+1: heading increasing); the rudder command reverses where |heading change| reaches
    ``switch`` on the way out, as the closed-loop zig-zag does."""
    half = math.pi / omega
    t = np.arange(0.0, t_exec + half * len(amplitudes) + 1e-9, dt)
    tau = t - t_exec
    rel = np.zeros_like(t)
    cmd = np.zeros_like(t)
    reversals = [t_exec + k * half + math.asin(switch / a) / omega for k, a in enumerate(amplitudes)]
    for k, a in enumerate(amplitudes):
        w = (tau >= k * half) & (tau <= (k + 1) * half)
        rel[w] = first * (-1) ** k * a * np.sin(omega * (tau[w] - k * half))
    # the command: -first (a starboard rudder turns to starboard, heading increasing) until reversal 1
    sign = -first
    for i, ti in enumerate(t):
        if ti < t_exec:
            continue
        sign = -first * (-1) ** sum(ti >= r for r in reversals)
        cmd[i] = sign * 0.17
    return t, 0.3 + rel, cmd


@pytest.mark.parametrize("first", [1.0, -1.0])
def test_synthetic_zigzag(first: float) -> None:
    switch, omega, t_exec, dt = math.radians(10.0), 2 * math.pi / 60.0, 5.0, 0.01
    amps = [math.radians(a) for a in (14.0, 17.5, 16.0, 16.5)]
    t, psi, cmd = synthetic_zigzag(first, switch, amps, omega, t_exec, dt)
    z = metrics.zigzag_metrics(t, psi, cmd, t_exec, switch)
    expected_rev = [k * math.pi / omega + math.asin(switch / a) / omega for k, a in enumerate(amps)]
    assert z.reversals == pytest.approx(expected_rev, abs=1e-4)
    assert [o.angle for o in z.overshoots][:3] == pytest.approx([a - switch for a in amps[:3]], abs=1e-9)
    assert [o.time for o in z.overshoots][:3] == pytest.approx(
        [(k + 0.5) * math.pi / omega for k in range(3)], abs=1e-6
    )
    assert [o.heading for o in z.overshoots][:3] == pytest.approx(
        [first * (-1) ** k * a for k, a in enumerate(amps[:3])], abs=1e-9
    )
    assert z.initial_turning_time == pytest.approx(expected_rev[0], abs=1e-4)
    assert z.time_to_check_yaw == pytest.approx(0.5 * math.pi / omega - expected_rev[0], abs=1e-4)
    assert z.period == pytest.approx(expected_rev[2] - expected_rev[0], abs=1e-4)


def test_refine_peak_is_exact_on_a_parabola() -> None:
    t = np.arange(0.0, 10.0, 0.5)
    y = 3.0 - 2.0 * (t - 4.3) ** 2
    tp, yp = metrics.refine_peak(t, y, int(np.argmax(y)))
    assert (tp, yp) == pytest.approx((4.3, 3.0), abs=1e-12)


def test_pullout_metrics() -> None:
    t = np.arange(0.0, 600.0, 0.1)
    r_ss, r_res, tau = 0.02, 0.003, 20.0
    r = np.where(t < 300.0, r_ss, r_res + (r_ss - r_res) * np.exp(-(t - 300.0) / tau))
    po = metrics.pullout_metrics(t, r, 300.0, 50.0)
    assert po.steady_yaw_rate == pytest.approx(r_ss, rel=1e-12)
    assert po.residual_yaw_rate == pytest.approx(r_res, rel=1e-4)  # e^{-12.5} of the excess is left


def test_spiral_hysteresis() -> None:
    """An unstable ship's loop: for |delta| <= 2 deg the down branch stays on the port turn, the up branch
    on the starboard one."""
    deg = math.radians
    angles = [10, 5, 2, 1, 0, -1, -2, -5, -10]

    def r_of(d: float, branch: str) -> float:
        if abs(d) <= 2:
            return deg(-0.3 if branch == "down" else 0.3)
        return deg(-0.1 * d)

    pts = [metrics.SpiralPoint(deg(a), r_of(a, "down"), "down", 0.0) for a in angles]
    pts += [metrics.SpiralPoint(deg(a), r_of(a, "up"), "up", 0.0) for a in reversed(angles[:-1])]
    h = metrics.spiral_hysteresis(pts, deg(0.01))
    assert h.width == pytest.approx(deg(4.0))
    assert h.height == pytest.approx(deg(0.6))
    assert sorted(h.loop_rudder) == pytest.approx([deg(a) for a in (-2, -1, 0, 1, 2)])
    stable = [metrics.SpiralPoint(p.rudder, deg(-0.1 * math.degrees(p.rudder)), p.branch, 0.0) for p in pts]
    assert metrics.spiral_hysteresis(stable, deg(0.01)).width == 0.0


@pytest.mark.parametrize(
    ("l_over_v", "first", "second"),
    [
        (5.0, 10.0, 25.0),
        (9.999, 10.0, 25.0),
        (10.0, 10.0, 25.0),  # 5 + 0.5 * 10 and 17.5 + 0.75 * 10: continuous at the boundary
        (10.001, 10.0005, 25.00075),
        (20.0, 15.0, 32.5),
        (29.999, 19.9995, 39.99925),
        (30.0, 20.0, 40.0),
        (45.0, 20.0, 40.0),
    ],
)
def test_zigzag_limits_at_the_l_over_v_boundaries(l_over_v: float, first: float, second: float) -> None:
    assert criteria.first_overshoot_limit_10(l_over_v) == pytest.approx(first, abs=1e-12)
    assert criteria.second_overshoot_limit_10(l_over_v) == pytest.approx(second, abs=1e-12)


def test_criteria_verdicts() -> None:
    L = 100.0
    assert criteria.advance(450.0, L).passed is True
    assert criteria.advance(450.1, L).passed is False
    assert criteria.tactical_diameter(500.0, L).passed is True
    assert criteria.tactical_diameter(501.0, L).passed is False
    assert criteria.initial_turning(250.0, L).passed is True
    assert criteria.initial_turning(251.0, L).passed is False
    assert criteria.zigzag_20_first(25.0).passed is True
    assert criteria.zigzag_20_first(25.01).passed is False
    assert criteria.zigzag_10_first(None, 5.0).passed is None
    assert criteria.worst([3.0, 5.0]) == 5.0
    assert criteria.worst([3.0, None]) is None
