"""The standard manoeuvres on the two P&B ships: symmetry, cross-checks between manoeuvres and with plain
simulations, and the IMO verdicts taken from the worse side."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from backend.ships import commands, simulate
from backend.ships.manoeuvres import ManoeuvreError, Report, Setup, runs, standard_report
from backend.ships.vessels import get_vessel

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
