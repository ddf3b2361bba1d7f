"""Each vessel's slowest approach speed: published, refused below (naming the field and the minimum) in
every path a speed enters, and at the minimum itself a run and a linear model that are finite."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from backend.ships import analysis, autopilot, commands, linearize, manoeuvres, sensitivity, simulate
from backend.ships.errors import InputError, ShipsError, StudyError
from backend.ships.vessels import VESSELS

IDS = sorted(VESSELS)
STEP = commands.Step(math.radians(10))
TINY = (5e-324, 1e-310, 1e-100)


def _stated_minimum(err: ShipsError) -> float:
    """The minimum the refusal states (m/s)."""
    found = re.search(r"must be at least ([0-9.e+-]+) m/s", str(err))
    assert found, str(err)
    return float(found.group(1))


def test_published_minimum_speeds() -> None:
    """0.2 U_nom (steerage way), the Mariner 0.6 U0 (its rudder terms vanish at U0/2); the products of the
    printed decimals, not their binary round-off (0.2 x 7 m/s is 1.4 m/s)."""
    expected = {
        "container_rpmm": 2.54,
        "naval_vessel": 1.6,
        "container_son_nomoto": 1.4,
        "mariner": 4.6305,
        "nomoto_cargo": 1.54,
        "nomoto_tanker": 1.62,
        "kvlcc2_l7": 0.2358,
    }
    for vid, speed in expected.items():
        assert VESSELS[vid].min_speed() == speed, vid
    kvlcc2 = VESSELS["kvlcc2"]
    assert kvlcc2.min_speed() == pytest.approx(0.2 * kvlcc2.nominal_speed, rel=1e-15)
    assert all(VESSELS[v].min_speed_reason for v in IDS)


@pytest.mark.parametrize("vid", IDS)
def test_below_the_minimum_is_refused_naming_speed_and_the_minimum(vid: str) -> None:
    v = VESSELS[vid]
    lo = v.min_speed()
    for speed in (*TINY, math.nextafter(lo, 0.0)):
        with pytest.raises(InputError) as err:
            simulate.prepare(v, STEP, duration=10.0, speed=speed)
        assert err.value.field == "speed"
        stated = _stated_minimum(err.value)
        # the stated (rounded-up) minimum is itself admitted, and within 1e-3 of the true one
        assert lo <= stated <= lo * 1.001
        assert f"{v.min_speed_fraction:g} x U_nom" in str(err.value) and repr(speed) in str(err.value)
    simulate.prepare(v, STEP, duration=10.0, speed=_stated_minimum(err.value))


@pytest.mark.parametrize("vid", IDS)
def test_every_path_refuses_a_tiny_speed(vid: str) -> None:
    v = VESSELS[vid]
    values = v.table.resolve({}, {})
    calls = {
        "linearize numeric": lambda s: linearize.linearize(v, values, s, "numeric"),
        "analyse": lambda s: analysis.analyse(v, values, s),
        "batch": lambda s: simulate.simulate_batch(v, STEP, [simulate.Variant()], duration=5.0, speed=s),
        "dynamics": lambda s: simulate.evaluate(v, {}, 0.0, approach_speed=s),
        "linear twin": lambda s: simulate.prepare(simulate.linear_model.linear_twin(v), STEP, speed=s),
        "manoeuvre": lambda s: manoeuvres.Setup(v, speed=s),
        "autopilot": lambda s: simulate.prepare(v, autopilot.Autopilot(0.1), duration=10.0, speed=s),
    }
    if v.analytic is not None:
        calls["linearize analytic"] = lambda s: linearize.linearize(v, values, s, "analytic")
    for name, call in calls.items():
        for speed in TINY:
            with pytest.raises(InputError) as err:
                call(speed)
            assert err.value.field == "speed", name
            assert _stated_minimum(err.value) >= v.min_speed(), name
    with pytest.raises(StudyError) as study_err:
        sensitivity.plan(v, speed=1e-310)
    assert study_err.value.field == "speed" and "must be at least" in str(study_err.value)


@pytest.mark.parametrize("vid", IDS)
def test_at_the_minimum_a_run_and_its_linear_model_are_finite(vid: str) -> None:
    v = VESSELS[vid]
    lo = v.min_speed()
    res = simulate.simulate(v, STEP, duration=300.0, sample_time=0.5, speed=lo)
    assert res.status == "ok", res.message
    assert all(np.all(np.isfinite(s)) for s in res.series.values())
    ana = analysis.analyse(v, v.table.resolve({}, {}), lo)
    assert np.all(np.isfinite(ana.model.A)) and np.all(np.isfinite(ana.model.B))
    assert np.all(np.isfinite(ana.eigenvalues))
    for tf in ana.transfer_functions.values():
        assert np.all(np.isfinite(tf.den)) and np.all(np.isfinite(tf.num))
    # the rudder turns the ship the same way as at the nominal speed
    nominal = analysis.analyse(v, v.table.resolve({}, {}), v.nominal_speed)
    assert ana.nomoto is not None and nominal.nomoto is not None
    assert math.copysign(1.0, ana.nomoto.K) == math.copysign(1.0, nominal.nomoto.K)


def test_mariner_minimum_is_above_the_speed_where_its_rudder_vanishes() -> None:
    """Y_d (1 + u')^2 with u' = (U - U0)/U: no rudder force at U0/2, and the rudder gain's sign reversed
    below it; the published minimum is above that point."""
    v = VESSELS["mariner"]
    values = v.table.resolve({}, {})
    u0 = v.nominal_speed

    def gain(speed: float) -> float:  # the Nomoto K of the [v, r] subsystem, linearised without the check
        model = linearize.numeric(v, values, speed)
        assert model.states == ("v", "r", "psi")
        return analysis.nomoto_constants(model.A[:2, :2], model.B[:2]).K

    assert np.max(np.abs(linearize.numeric(v, values, u0 / 2).B)) < 1e-12
    assert gain(0.4 * u0) * gain(u0) < 0 and gain(v.min_speed()) * gain(u0) > 0
    assert v.min_speed() > u0 / 2


def test_an_override_of_u_nom_moves_the_minimum() -> None:
    v = VESSELS["container_rpmm"]
    with pytest.raises(InputError) as err:
        simulate.prepare(v, STEP, speed=3.0, overrides={"U_nom": 20.0})
    assert err.value.field == "speed" and _stated_minimum(err.value) == 4.0
    simulate.prepare(v, STEP, speed=3.0, overrides={"U_nom": 15.0})
    # a sensitivity change of U_nom that lifts the minimum above the study's speed is the change's refusal
    with pytest.raises(StudyError) as study_err:
        sensitivity.plan(v, ["U_nom"], [-10.0, 500.0], ["step"], speed=12.0)
    assert study_err.value.field == "changes_percent.1" and "must be at least" in str(study_err.value)


@pytest.mark.parametrize("vid", [v for v in IDS if "u" in VESSELS[v].channels])
def test_dynamics_refuses_a_state_slower_than_a_run_may_go(vid: str) -> None:
    v = VESSELS[vid]
    floor = simulate.SPEED_LIMIT_FRACTION * v.nominal_speed
    for u in (1e-310, 1e-9, 0.999 * floor):
        with pytest.raises(InputError) as err:
            simulate.evaluate(v, {"u": u}, 0.0)
        assert err.value.field == "u" and "5% of the approach speed" in str(err.value)
    out = simulate.evaluate(v, {"u": floor}, 0.1)
    assert all(math.isfinite(x) for x in out.derivative.values())
    assert out.forces is None or all(math.isfinite(f) for f in out.forces)
    # sway alone keeps the speed through the water up; what the model then gives is finite, or refused
    # (Son & Nomoto's propeller advance ratio J ~ u overflows its rudder inflow 1 / J^2)
    try:
        drift = simulate.evaluate(v, {"u": 1e-310, "v": floor}, 0.0)
    except InputError as err:
        assert err.field == "state" and "not finite" in str(err)
    else:
        assert all(math.isfinite(x) for x in drift.derivative.values())


@pytest.mark.parametrize("frequency", [1e-300, 1e-12])
def test_an_autopilot_too_slow_to_settle_has_no_predicted_settling(frequency: float) -> None:
    """Its settling is looked for within the longest run (7200 s), not for 40 / omega seconds."""
    res = simulate.simulate(
        "nomoto_cargo", autopilot.Autopilot(0.2, natural_frequency=frequency), duration=20.0, sample_time=1.0
    )
    assert res.controller is not None and res.controller.predicted_settling is None
    assert all(np.all(np.isfinite(s)) for s in res.series.values())
