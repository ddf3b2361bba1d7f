"""The standard manoeuvres on the two P&B ships: symmetry, cross-checks between manoeuvres and with plain
simulations, and the IMO verdicts taken from the worse side."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from backend.ships import commands, simulate
from backend.ships.manoeuvres import ManoeuvreError, Report, Setup, runs, standard_report
from backend.ships.vessels import VESSELS, get_vessel

DEG = math.pi / 180.0


@cache
def report(vessel: str) -> Report:
    return standard_report(Setup(get_vessel(vessel)))


def by(rep: Report, kind: str, side: str, rudder_deg: float | None = None) -> runs.Outcome:
    return next(
        o
        for o in rep.outcomes
        if o.kind == kind
        and o.side == side
        and (rudder_deg is None or abs(o.rudder / DEG - rudder_deg) < 1e-9)
    )


def test_naval_vessel_turns_mirror_exactly() -> None:
    """The naval vessel is symmetric: port and starboard manoeuvres give the same metrics."""
    rep = report("naval_vessel")
    p, s = by(rep, "turning_circle", "port").turning, by(rep, "turning_circle", "starboard").turning
    assert p is not None and s is not None
    for name in ("advance", "transfer", "tactical_diameter", "steady_diameter", "speed_loss"):
        assert getattr(p, name) == pytest.approx(getattr(s, name), rel=1e-9)
    assert p.steady_heel == pytest.approx(-s.steady_heel, rel=1e-9)  # type: ignore[operator]
    assert p.side == -1.0 and s.side == 1.0  # port: heading decreasing
    zp, zs = by(rep, "zigzag", "port", 10).zigzag, by(rep, "zigzag", "starboard", 10).zigzag
    assert zp is not None and zs is not None
    assert [o.angle for o in zp.overshoots] == pytest.approx([o.angle for o in zs.overshoots], rel=1e-9)


def test_turning_circle_values_agree_with_each_other() -> None:
    for vessel in ("naval_vessel", "container_rpmm"):
        for side in ("port", "starboard"):
            tm = by(report(vessel), "turning_circle", side).turning
            assert tm is not None and tm.steady_diameter is not None
            # a circle fitted to the positions vs 2 U / r from the velocities: 1 % (the drift angle bends
            # the midship track only through the slow speed change over the turn)
            assert tm.steady_diameter == pytest.approx(tm.steady_diameter_from_rates, rel=0.01)
            assert tm.advance is not None and tm.tactical_diameter is not None
            assert 0 < tm.transfer < tm.advance  # type: ignore[operator]
            assert tm.tactical_diameter > tm.transfer  # type: ignore[operator]
            assert 0 < tm.speed_loss < 0.6  # type: ignore[operator]


def test_turn_measured_from_the_rudder_order() -> None:
    """The naval vessel runs exactly straight before the order, so a longer approach changes nothing."""
    v = get_vessel("naval_vessel")
    a = runs.turning_circle(Setup(v, approach=10.0)).turning
    b = runs.turning_circle(Setup(v, approach=47.0)).turning
    assert a is not None and b is not None
    assert b.advance == pytest.approx(a.advance, rel=1e-6)
    assert b.tactical_diameter == pytest.approx(a.tactical_diameter, rel=1e-6)


def test_initial_turning_equals_the_zigzag_first_reversal() -> None:
    """Both measure the time from a 10 deg rudder order to 10 deg of heading change: one from the
    heading crossing, the other from the closed loop's rudder reversal."""
    for vessel in ("naval_vessel", "container_rpmm"):
        for side in ("port", "starboard"):
            it = by(report(vessel), "initial_turning", side).initial
            zz = by(report(vessel), "zigzag", side, 10).zigzag
            assert it is not None and zz is not None and it.time is not None
            assert zz.initial_turning_time == pytest.approx(it.time, abs=0.01)


def test_spiral_matches_steady_step_runs() -> None:
    """The spiral's steady yaw rate at 10 deg port equals test 1's steady yaw rate (one run settling
    from straight running), and the naval vessel's curve is odd without a loop."""
    rep = report("naval_vessel")
    sp = by(rep, "spiral", "port")
    res = simulate.simulate("naval_vessel", commands.Step(10 * DEG), duration=300.0)
    r_step = float(np.mean(res.series["r"][-200:]))
    pts = {(round(p.rudder / DEG, 6), p.branch): p.yaw_rate for p in sp.spiral}
    assert pts[(10.0, "down")] == pytest.approx(r_step, rel=1e-4)
    assert pts[(10.0, "up")] == pytest.approx(r_step, rel=1e-4)
    for (d, branch), r in pts.items():  # the up branch mirrors the down branch (the same history)
        other = (-d, "up" if branch == "down" else "down")
        if other in pts:
            assert pts[other] == pytest.approx(-r, rel=1e-6, abs=1e-9)
    assert sp.hysteresis is not None and sp.hysteresis.loop_rudder == ()


def test_pullout_of_the_naval_vessel() -> None:
    """Directionally stable: the yaw rate decays to zero after either turn."""
    rep = report("naval_vessel")
    for side, sign in (("port", -1.0), ("starboard", 1.0)):
        po = by(rep, "pullout", side).pullout
        assert po is not None
        assert sign * po.steady_yaw_rate > 1.5 * DEG
        assert abs(po.residual_yaw_rate) < 1e-4 * abs(po.steady_yaw_rate)


def test_report_criteria_take_the_worse_side() -> None:
    rep = report("container_rpmm")
    crit = {c.name: c for c in rep.criteria}
    tds = [by(rep, "turning_circle", s).turning.tactical_diameter for s in ("port", "starboard")]  # type: ignore[union-attr]
    assert crit["tactical diameter"].value == max(tds)  # type: ignore[type-var]
    assert crit["tactical diameter"].limit == pytest.approx(5 * get_vessel("container_rpmm").length)
    lv = get_vessel("container_rpmm").length / get_vessel("container_rpmm").nominal_speed
    assert crit["10/10 zig-zag first overshoot"].limit == pytest.approx(5 + 0.5 * lv)
    assert any("astern" in n for n in rep.notes)


def test_bad_settings_name_the_field() -> None:
    setup = Setup(get_vessel("naval_vessel"))
    with pytest.raises(ManoeuvreError) as err:
        runs.turning_circle(setup, rudder=50 * DEG)  # the naval vessel's limit is 45 deg
    assert err.value.field == "rudder" and "45" in str(err.value)
    with pytest.raises(ManoeuvreError) as err:
        runs.zigzag(setup, side="up")
    assert err.value.field == "side"
    with pytest.raises(ManoeuvreError) as err:
        runs.spiral(setup, hold=3000.0)
    assert err.value.field == "hold"


@pytest.mark.parametrize("vessel", sorted(VESSELS))
def test_every_vessel_has_a_standard_report(vessel: str) -> None:
    """A vessel is data plus force functions: the manoeuvres run on each without per-vessel code."""
    rep = report(vessel)
    assert len(rep.criteria) == 6
    for side in ("port", "starboard"):
        tc = by(rep, "turning_circle", side)
        assert tc.turning is not None and tc.turning.tactical_diameter is not None, tc.messages
        assert tc.turning.side == (-1.0 if side == "port" else 1.0)  # port: heading decreasing
        zig = by(rep, "zigzag", side, 10)
        assert zig.zigzag is not None
        if vessel == "nomoto_tanker":  # course unstable: 10 deg of rudder cannot check the second swing
            assert len(zig.zigzag.overshoots) < 2 and any("overshoots" in m for m in zig.messages)
        else:
            assert len(zig.zigzag.overshoots) >= 2


def test_nomoto_turning_circle_is_the_closed_form() -> None:
    """A first-order Nomoto ship at constant speed U turns at r = K delta: diameter 2 U / (K delta)."""
    v = get_vessel("nomoto_cargo")
    setup = Setup(v, overrides={"order": 1.0})
    tm = runs.turning_circle(setup, "starboard", rudder=10 * DEG).turning
    assert tm is not None and tm.steady_diameter is not None
    K = v.table.published["K"]
    expected = 2 * v.nominal_speed / (abs(K) * 10 * DEG)
    assert tm.steady_diameter == pytest.approx(expected, rel=1e-3)
    assert tm.speed_loss == pytest.approx(0.0, abs=1e-4)  # the speed along the sampled track


def test_unstable_tanker_spiral_has_a_loop() -> None:
    """With the cubic term n3 r^3 the course-unstable tanker (n1 = -1) has steady turns K delta = n3 r^3 - r,
    which fold at r_f = 1/sqrt(3 n3), |K| delta_f = (2/3) r_f: for |delta| < delta_f it stays on the turn it
    came from. n3 is chosen for delta_f = 3.5 deg, so the spiral's loop holds 0, +-1 and +-2 deg but not
    +-5 deg; the course-stable cargo ship has no loop."""
    v = get_vessel("nomoto_tanker")
    K = abs(v.table.published["K"])
    r_f = 1.5 * K * 3.5 * DEG
    angles = tuple(a * DEG for a in (10.0, 5.0, 2.0, 1.0, 0.0))
    tanker = runs.spiral(Setup(v, overrides={"n3": 1.0 / (3.0 * r_f**2)}), angles, hold=400.0)
    assert tanker.hysteresis is not None
    assert sorted(round(d / DEG, 6) for d in tanker.hysteresis.loop_rudder) == [-2.0, -1.0, 0.0, 1.0, 2.0]
    assert tanker.hysteresis.width == pytest.approx(4 * DEG)
    cargo = runs.spiral(Setup(get_vessel("nomoto_cargo")), angles, hold=400.0)
    assert cargo.hysteresis is not None and cargo.hysteresis.loop_rudder == ()


@pytest.mark.parametrize(
    ("vessel", "overrides"), [("naval_vessel", {}), ("mariner", {"Y_0": 0.0, "N_0": 0.0})]
)
def test_small_rudder_turn_pivot_equals_the_linear_models(vessel: str, overrides: dict[str, float]) -> None:
    """-v/r of a 0.5 deg nonlinear turning circle (metrics on the trajectory) against the steady turn of
    the linearised model (linear algebra): linear = nonlinear for small inputs (the Mariner's asymmetric
    terms zeroed, as straight running needs)."""
    from backend.ships import analysis

    v = get_vessel(vessel)
    an = analysis.analyse(v, v.table.resolve(overrides, {}), v.nominal_speed, "numeric", 10)
    tm = runs.turning_circle(Setup(v, overrides=overrides), "starboard", rudder=0.5 * DEG).turning
    assert tm is not None and tm.steady_pivot_point is not None and an.pivot_point_coupled is not None
    assert tm.steady_pivot_point == pytest.approx(an.pivot_point_coupled, rel=0.01)
