"""The standard manoeuvres run on a vessel model: each builds its rudder command, simulates from straight
running, and measures the result with :mod:`metrics`.

Angles here are radians, rudder > 0 towards port (the project's convention); ``side`` says where the first
rudder deflection turns the ship. The straight approach before the rudder order lasts ``approach`` seconds.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

from backend.ships import autopilot, commands, simulate, work
from backend.ships.environment import Environment
from backend.ships.errors import ManoeuvreError as ManoeuvreError  # re-exported: its home was here
from backend.ships.manoeuvres import criteria, metrics
from backend.ships.vessels.base import Vessel, check_speed

M = TypeVar("M")
TURNING_RUDDER_DEG = 35.0  # MSC.137(76): 35 deg or the maximum rudder angle permissible at the test speed
PULLOUT_RUDDER_DEG = 20.0
SPIRAL_ANGLES_DEG = (25.0, 20.0, 15.0, 10.0, 5.0, 3.0, 1.0, 0.0)  # one side; mirrored and swept back
TURNS_FOR_STEADY = 2.0  # a turning circle runs at least to 720 deg; the last turn gives the steady values
MAX_TURNS = 16  # ... and at most this many turns, until the turn's mean yaw rate is steady
STEADY_TOLERANCE = 1e-3  # relative change of the mean yaw rate between the last two turns
MAX_DURATION = 7200.0  # s, the longest run a manoeuvre may take (as a simulation request)
MIN_HOLD = 10.0  # s, the shortest hold of a pull-out or spiral step
MAX_TURN_RATE_PRIME = (
    3.0  # |r| L / U beyond this (a turning diameter under L / 1.5) is outside any ship's range
)


@dataclass(frozen=True)
class Setup:
    """What every manoeuvre shares: the vessel, the approach speed and the parameter variant."""

    vessel: Vessel
    speed: float | None = None  # m/s; None: the vessel's nominal speed
    overrides: Mapping[str, float] = field(default_factory=dict)
    scales: Mapping[str, float] = field(default_factory=dict)
    approach: float = 10.0  # s of straight running before the rudder order
    sample_time: float = 0.2  # s
    budget: work.Budget | None = field(default=None, compare=False)  # a cancel flag with a deadline
    environment: Environment | None = None  # current, wind, waves: the metrics are then over ground

    def __post_init__(self) -> None:
        if self.speed is not None:  # the vessel's own minimum, with these parameters' U_nom
            check_speed(self.vessel, self.vessel.table.resolve(self.overrides, self.scales), self.speed)
        _check_time("approach", self.approach, 600.0)
        if not (math.isfinite(self.sample_time) and 0.0 < self.sample_time <= 2.0):
            raise ManoeuvreError(f"sample_time must be in (0, 2] s, got {self.sample_time!r}", "sample_time")

    @property
    def approach_speed(self) -> float:
        return self.vessel.nominal_speed if self.speed is None else self.speed

    @property
    def l_over_v(self) -> float:
        return self.vessel.length / self.approach_speed

    def max_rudder(self) -> float:
        """The steering machine's limit (rad) with this variant's overrides."""
        values = self.vessel.table.resolve(self.overrides, self.scales)
        return math.radians(values["delta_max"])

    def run(self, command: simulate.Command, duration: float) -> simulate.SimulationResult:
        return simulate.simulate(
            self.vessel,
            command,
            duration=duration,
            sample_time=self.sample_time,
            speed=self.speed,
            overrides=self.overrides,
            scales=self.scales,
            budget=self.budget,
            environment=self.environment,
        )


@dataclass(frozen=True)
class Outcome:
    """A manoeuvre's time history, metrics and the criteria it bears on."""

    kind: str
    side: str  # "port" or "starboard": the first deflection
    rudder: float  # rad (magnitude)
    heading: float | None  # rad, zig-zag switching heading
    result: simulate.SimulationResult
    t_execute: float  # s
    turning: metrics.TurningMetrics | None = None
    initial: metrics.InitialTurning | None = None
    zigzag: metrics.ZigZagMetrics | None = None
    pullout: metrics.PullOut | None = None
    spiral: tuple[metrics.SpiralPoint, ...] = ()
    hysteresis: metrics.Hysteresis | None = None
    course_change: metrics.CourseChange | None = None
    criteria: tuple[criteria.Criterion, ...] = ()
    messages: tuple[str, ...] = ()

    @property
    def max_heel(self) -> tuple[float, float] | None:
        """(signed heel of largest magnitude (rad), time after the rudder order (s)); None without roll."""
        phi = self.result.series.get("phi")
        return None if phi is None else metrics.largest_magnitude(self.result.time, phi, self.t_execute)


def _sign(side: str) -> float:
    if side not in ("port", "starboard"):
        raise ManoeuvreError(f"side must be 'port' or 'starboard', got {side!r}", "side")
    return 1.0 if side == "port" else -1.0


def _check_rudder(setup: Setup, rudder: float) -> None:
    limit = setup.max_rudder()
    if not math.isfinite(rudder) or rudder <= 0.0 or rudder > limit + 1e-12:
        raise ManoeuvreError(
            f"rudder angle must be > 0 and at most the steering machine's limit "
            f"{math.degrees(limit):g} deg, got {math.degrees(rudder):g} deg",
            "rudder",
        )


def _check_time(name: str, value: float, upper: float) -> None:
    if not math.isfinite(value) or value < 0.0 or value > upper:
        raise ManoeuvreError(f"{name} must be between 0 and {upper:g} s, got {value:g}", name)


def _diverged(result: simulate.SimulationResult) -> tuple[str, ...]:
    return (f"the run diverged: {result.message}",) if result.status != "ok" else ()


def _trim(result: simulate.SimulationResult, t_end: float) -> simulate.SimulationResult:
    """The run up to ``t_end`` (plus one sample)."""
    n = min(len(result.time), int(np.searchsorted(result.time, t_end - 1e-9)) + 1)
    return simulate.SimulationResult(
        result.vessel,
        result.time[:n],
        {k: v[:n] for k, v in result.series.items()},
        result.status,
        result.message,
        result.diverged_at,
        result.values,
        result.controller,
    )


def _speed(result: simulate.SimulationResult) -> np.ndarray:
    """The speed series; for a model without surge and sway (a Nomoto model), the speed along its track."""
    s = result.series
    if "speed" in s:
        return s["speed"]
    if len(result.time) < 2:
        return np.zeros(len(result.time))
    speed: np.ndarray = np.hypot(np.gradient(s["north"], result.time), np.gradient(s["east"], result.time))
    return speed


def _run_until(
    setup: Setup,
    command: commands.Command,
    span: float,
    measure: Callable[[simulate.SimulationResult], M],
    done: Callable[[M], bool],
    *,
    start: float = 0.0,
    clamp: bool = True,
) -> tuple[simulate.SimulationResult, M, float]:
    """Simulate ``command`` for ``start + span`` s and measure the run; while ``done(measured)`` is false
    and the run has not diverged, run again with ``span`` doubled, within :data:`MAX_DURATION`: the last
    run is cut to it (``clamp``) or the doubling stops before exceeding it (not ``clamp``).

    Returns the last run, its measurement and its ``span``."""
    while True:
        result = setup.run(command, start + span)
        measured = measure(result)
        if done(measured) or result.status != "ok":
            return result, measured, span
        if start + 2.0 * span > MAX_DURATION:
            if not clamp or start + span >= MAX_DURATION:
                return result, measured, span
            span = MAX_DURATION - start
        else:
            span = 2.0 * span


def _turn_duration(setup: Setup, turns: float) -> float:
    """A first guess of the time to turn ``turns`` full circles: 4 L / V per circle, generous."""
    return setup.approach + turns * max(120.0, 8.0 * math.pi * setup.l_over_v)


def _turn_means(result: simulate.SimulationResult, turned: np.ndarray, t_end: float) -> tuple[float, float]:
    """Mean yaw rate over the last full turn before ``t_end`` and over the turn before that."""
    t, r = result.time, result.series["r"]
    total = float(np.interp(t_end, t, turned))
    cuts = [metrics.first_crossing(t, turned, total - k * 2.0 * math.pi) or 0.0 for k in (1, 2)]
    last = (t >= cuts[0]) & (t <= t_end)
    before = (t >= cuts[1]) & (t < cuts[0])
    return float(np.mean(r[last])), float(np.mean(r[before]))


def _steady_turn_end(
    result: simulate.SimulationResult, turned: np.ndarray, t_execute: float
) -> tuple[float | None, bool]:
    """(time of the first whole turn, from the second on, whose mean yaw rate is within
    :data:`STEADY_TOLERANCE` of the turn before; True) or (the last whole turn of the run; False)."""
    t_end = None
    if "r" not in result.series:
        return None, False
    for turns in range(int(TURNS_FOR_STEADY), MAX_TURNS + 1):
        t_turn = metrics.first_crossing(result.time, turned, turns * 2.0 * math.pi, t_execute)
        if t_turn is None:
            break
        t_end = t_turn
        last, before = _turn_means(result, turned, t_turn)
        if abs(last - before) <= STEADY_TOLERANCE * abs(last):
            return t_end, True
    return t_end, False


def turned_at(result: simulate.SimulationResult, turned: np.ndarray, t: float) -> float:
    """Whole turns of heading change at time ``t``."""
    return round(float(np.interp(t, result.time, turned)) / (2.0 * math.pi))


def turning_circle(setup: Setup, side: str = "port", rudder: float | None = None) -> Outcome:
    """Rudder to ``rudder`` (default 35 deg or the limit) after the approach; runs full turns until the
    mean yaw rate of the last turn differs from the turn before by less than :data:`STEADY_TOLERANCE`
    (at least 2, at most :data:`MAX_TURNS` turns, within :data:`MAX_DURATION`); the last turn gives the
    steady values."""
    sign = _sign(side)
    rudder = min(math.radians(TURNING_RUDDER_DEG), setup.max_rudder()) if rudder is None else rudder
    _check_rudder(setup, rudder)
    command = commands.Step(sign * rudder, setup.approach)

    def measure(result: simulate.SimulationResult) -> tuple[np.ndarray, float | None, bool, bool]:
        psi = result.series["psi"]
        turned = np.abs(psi - psi[0])
        t_end, steady = _steady_turn_end(result, turned, setup.approach)
        return turned, t_end, steady, bool(turned[-1] >= MAX_TURNS * 2.0 * math.pi)

    # the run grows (doubling) only while its turns are not yet steady
    duration = min(_turn_duration(setup, TURNS_FOR_STEADY + 1.0), MAX_DURATION)
    result, (turned, t_end, steady, _), _ = _run_until(
        setup, command, duration, measure, lambda m: m[2] or m[3]
    )
    s = result.series
    messages = list(_diverged(result))
    if t_end is not None and not steady:
        messages.append(
            f"the yaw rate was still changing after {turned_at(result, turned, t_end):.0f} turns: steady "
            "values are approximate"
        )
    if t_end is not None:
        result = _trim(result, t_end)
        s = result.series
    elif result.status == "ok":
        messages.append(
            f"the heading changed by {math.degrees(turned[-1]):.0f} deg in {result.time[-1]:.0f} s, "
            "short of two full turns: no steady turning values"
        )
    tm = metrics.turning_metrics(
        result.time,
        s["north"],
        s["east"],
        s["psi"],
        _speed(result),
        setup.approach,
        r=s.get("r"),
        u=s.get("u"),
        v=s.get("v"),
        phi=s.get("phi"),
    )
    length = setup.vessel.length
    crit = (criteria.advance(tm.advance, length), criteria.tactical_diameter(tm.tactical_diameter, length))
    return Outcome(
        "turning_circle",
        side,
        rudder,
        None,
        result,
        setup.approach,
        turning=tm,
        criteria=crit,
        messages=(*messages, *_wild_yaw(setup, result)),
    )


def initial_turning(setup: Setup, side: str = "port", rudder: float | None = None) -> Outcome:
    """10 deg rudder (default) after the approach; the distance travelled by 10 deg of heading change."""
    sign = _sign(side)
    rudder = math.radians(10.0) if rudder is None else rudder
    _check_rudder(setup, rudder)
    duration = setup.approach + max(60.0, 10.0 * setup.l_over_v)
    change = math.radians(10.0)

    def measure(result: simulate.SimulationResult) -> metrics.InitialTurning:
        s = result.series
        return metrics.initial_turning_metrics(
            result.time, s["north"], s["east"], s["psi"], setup.approach, change
        )

    result, it, _ = _run_until(
        setup,
        commands.Step(sign * rudder, setup.approach),
        duration,
        measure,
        lambda it: it.time is not None,
    )
    messages = list(_diverged(result))
    if it.time is None:
        messages.append("the heading never changed by 10 deg")
    else:  # keep a short tail after the 10 deg mark for the plots
        result = _trim(result, setup.approach + 1.5 * it.time)
    return Outcome(
        "initial_turning",
        side,
        rudder,
        None,
        result,
        setup.approach,
        initial=it,
        criteria=(criteria.initial_turning(it.distance, setup.vessel.length),),
        messages=(*messages, *_wild_yaw(setup, result)),
    )


def zigzag(
    setup: Setup, side: str = "port", rudder: float | None = None, heading: float | None = None
) -> Outcome:
    """A rudder/heading zig-zag (default 10/10), run until the third overshoot has been measured."""
    _sign(side)
    rudder = math.radians(10.0) if rudder is None else rudder
    heading = rudder if heading is None else heading
    _check_rudder(setup, rudder)
    if not math.isfinite(heading) or heading <= 0.0 or heading >= math.radians(90.0):
        raise ManoeuvreError(
            f"heading must be > 0 and < 90 deg, got {math.degrees(heading):g} deg", "heading"
        )
    command = commands.ZigZag(rudder, heading, side == "port", setup.approach)
    duration = setup.approach + max(200.0, 40.0 * setup.l_over_v)

    def measure(result: simulate.SimulationResult) -> metrics.ZigZagMetrics:
        s = result.series
        return metrics.zigzag_metrics(result.time, s["psi"], s["delta_c"], setup.approach, heading)

    result, zz, _ = _run_until(
        setup, command, duration, measure, lambda zz: len(zz.overshoots) >= 3 and len(zz.reversals) >= 4
    )
    s = result.series
    messages = list(_diverged(result))
    if len(zz.reversals) >= 4:  # the run ends a little after the fourth reversal
        result = _trim(result, setup.approach + zz.reversals[3] + 0.25 * (zz.period or 0.0))
        s = result.series
        zz = metrics.zigzag_metrics(result.time, s["psi"], s["delta_c"], setup.approach, heading)
    if len(zz.overshoots) < 3:
        messages.append(f"only {len(zz.overshoots)} overshoots within {result.time[-1]:.0f} s")
    crit: tuple[criteria.Criterion, ...] = ()
    deg = round(math.degrees(rudder), 6), round(math.degrees(heading), 6)
    first = math.degrees(zz.overshoots[0].angle) if zz.overshoots else None
    second = math.degrees(zz.overshoots[1].angle) if len(zz.overshoots) > 1 else None
    if deg == (10.0, 10.0):
        crit = (
            criteria.zigzag_10_first(first, setup.l_over_v),
            criteria.zigzag_10_second(second, setup.l_over_v),
        )
    elif deg == (20.0, 20.0):
        crit = (criteria.zigzag_20_first(first),)
    return Outcome(
        "zigzag",
        side,
        rudder,
        heading,
        result,
        setup.approach,
        zigzag=zz,
        criteria=crit,
        messages=(*messages, *_wild_yaw(setup, result)),
    )


def _hold(setup: Setup, hold: float | None, lengths: float = 20.0) -> float:
    """How long a rudder angle is held for a steady turn: ``lengths`` L / V, at least 120 s."""
    value = max(120.0, lengths * setup.l_over_v) if hold is None else hold
    if not math.isfinite(value) or value < MIN_HOLD or value > MAX_DURATION / 2.0:
        raise ManoeuvreError(
            f"hold must be between {MIN_HOLD:g} and {MAX_DURATION / 2.0:g} s, got {value:g}", "hold"
        )
    return value


def _wild_yaw(setup: Setup, result: simulate.SimulationResult) -> tuple[str, ...]:
    """A message when the yaw rate left any ship's range (|r| L / U > :data:`MAX_TURN_RATE_PRIME`)."""
    r = result.series.get("r")
    if r is None or not r.size:
        return ()
    prime = float(np.max(np.abs(r))) * setup.vessel.length / setup.approach_speed
    if prime <= MAX_TURN_RATE_PRIME:
        return ()
    return (
        f"the yaw rate reached |r| L/U = {prime:.3g}, a turning diameter under {2 / prime:.2g} L that no "
        "ship achieves: the model has left its valid range (a course-unstable linear model grows without "
        "bound)",
    )


def pullout(
    setup: Setup, side: str = "port", rudder: float | None = None, hold: float | None = None
) -> Outcome:
    """A steady turn at ``rudder`` (default 20 deg or the limit) held for ``hold`` s, then the rudder back
    to 0 until the yaw rate settles: the release lasts ``hold`` s at first and is doubled (within
    :data:`MAX_DURATION`) while the last two windows' mean yaw rates differ by more than 1 % of the steady
    turn's. A directionally stable ship's yaw rate falls to the same residual on both sides."""
    sign = _sign(side)
    rudder = min(math.radians(PULLOUT_RUDDER_DEG), setup.max_rudder()) if rudder is None else rudder
    _check_rudder(setup, rudder)
    hold = _hold(setup, hold)
    t_on, t_off = setup.approach, setup.approach + hold
    command = commands.TimeSeries(
        (0.0, t_on, t_on + 1e-3, t_off, t_off + 1e-3), (0.0, 0.0, sign * rudder, sign * rudder, 0.0)
    )
    window = min(0.2 * hold, 60.0)
    messages: list[str] = []

    def measure(result: simulate.SimulationResult) -> tuple[metrics.PullOut, bool]:
        t, r = result.time, result.series["r"]
        po = metrics.pullout_metrics(t, r, t_off, window)
        previous = float(np.mean(r[(t >= t[-1] - 2 * window) & (t < t[-1] - window)]))
        return po, abs(po.residual_yaw_rate - previous) <= 0.01 * abs(po.steady_yaw_rate)

    # the release (from ``hold`` s) doubles while the yaw rate is still changing
    result, (po, settled), release = _run_until(
        setup, command, hold, measure, lambda m: m[1], start=t_off, clamp=False
    )
    if not settled and result.status == "ok":
        messages.append(f"the yaw rate was still changing {release:.0f} s after the rudder returned to 0")
    return Outcome(
        "pullout",
        side,
        rudder,
        None,
        result,
        setup.approach,
        pullout=po,
        messages=(*_diverged(result), *messages, *_wild_yaw(setup, result)),
    )


def spiral(
    setup: Setup,
    angles: tuple[float, ...] | None = None,
    hold: float | None = None,
    side: str = "port",
) -> Outcome:
    """Dieudonné's direct spiral: the rudder in steps from ``angles[0]`` through the mirrored list to
    ``-angles[0]`` (the down branch) and back (the up branch), each held ``hold`` s; the steady yaw rate
    of each step is the mean over its last fifth. ``side`` "starboard" starts from the other side."""
    sign = _sign(side)
    limit = setup.max_rudder()
    if angles is None:  # the default steps, those within the rudder limit, and the limit itself
        base = tuple(a for a in (math.radians(x) for x in SPIRAL_ANGLES_DEG) if a <= limit)
        base = base if math.radians(SPIRAL_ANGLES_DEG[0]) <= limit else (limit, *base)
    else:
        base = angles
    if not base:
        raise ManoeuvreError("at least one spiral angle is needed", "angles")
    for a in base:
        if not math.isfinite(a) or a < 0.0 or a > limit + 1e-12:
            raise ManoeuvreError(
                f"spiral angles must be between 0 and the steering machine's limit {math.degrees(limit):g} "
                f"deg, got {math.degrees(a):g}",
                "angles",
            )
    if max(base) <= 0.0:
        raise ManoeuvreError("at least one spiral angle must be > 0", "angles")
    mags = sorted(set(base), reverse=True)
    one_side = [sign * a for a in mags]
    down = one_side + [-a for a in reversed(one_side) if a != 0.0]
    up = list(reversed(down))[1:]
    steps = [(a, "down") for a in down] + [(a, "up") for a in up]
    if hold is None:  # 10 L/V per step, shortened so that the whole spiral fits in MAX_DURATION
        hold = min(_hold(setup, None, lengths=10.0), (MAX_DURATION - setup.approach) / len(steps) - 1.0)
    hold = _hold(setup, hold)
    total = setup.approach + hold * len(steps)
    if total > MAX_DURATION:
        raise ManoeuvreError(
            f"{len(steps)} steps of {hold:g} s take {total:g} s, more than {MAX_DURATION:g} s: fewer angles "
            "or a shorter hold",
            "hold",
        )
    times, values = [0.0], [0.0]
    for k, (a, _) in enumerate(steps):
        t0 = setup.approach + k * hold
        times += [t0, t0 + 1e-3]
        values += [values[-1], a]
    result = setup.run(commands.TimeSeries(tuple(times), tuple(values)), total + setup.sample_time)
    t, r = result.time, result.series["r"]
    points = []
    for k, (a, branch) in enumerate(steps):
        t1 = setup.approach + (k + 1) * hold
        if t1 > t[-1] + 1e-9:
            break
        w = (t >= t1 - 0.2 * hold) & (t <= t1)
        points.append(metrics.SpiralPoint(a, float(np.mean(r[w])), branch, float(r[w][-1] - r[w][0])))
    tol = math.radians(0.01)  # 0.01 deg/s: below it a yaw rate counts as zero for the loop test
    return Outcome(
        "spiral",
        side,
        max(mags),
        None,
        result,
        setup.approach,
        spiral=tuple(points),
        hysteresis=metrics.spiral_hysteresis(points, tol),
        messages=(*_diverged(result), *_wild_yaw(setup, result)),
    )


COURSE_CHANGE_DEG = 20.0  # the default ordered heading change


def course_change(setup: Setup, side: str = "port", heading: float | None = None) -> Outcome:
    """An ordered heading change of ``heading`` (rad, default 20 deg) towards ``side`` under the heading
    autopilot (designed on the vessel's own Nomoto model), engaged at the end of the approach; run for
    twice the time its design predicts to settle (and 60 s), and measured: overshoot, time to reach the
    order within +-0.5 deg, and to stay there."""
    sign = -_sign(side)  # port: heading decreasing
    heading = math.radians(COURSE_CHANGE_DEG) if heading is None else heading
    if not math.isfinite(heading) or heading <= 0.0 or heading >= math.pi:
        raise ManoeuvreError(
            f"heading must be > 0 and < 180 deg, got {math.degrees(heading):g} deg", "heading"
        )
    command = autopilot.Autopilot(sign * heading, start=setup.approach)
    probe = simulate.prepare(
        setup.vessel,
        command,
        duration=setup.approach + 1.0,
        sample_time=setup.sample_time,
        speed=setup.speed,
        overrides=setup.overrides,
        scales=setup.scales,
        environment=setup.environment,
    )
    design = probe.prep.controller
    predicted = None if design is None else design.predicted_settling
    span = 600.0 if predicted is None else 2.0 * (predicted - setup.approach) + 60.0
    result = setup.run(command, min(MAX_DURATION, setup.approach + span))
    s = result.series
    cc = metrics.course_change_metrics(result.time, s["psi"], s["delta"], setup.approach, sign * heading)
    messages = list(_diverged(result))
    if cc.settling_time is None:
        messages.append(f"not within 0.5 deg of the order at the end of the run ({result.time[-1]:.0f} s)")
    return Outcome(
        "course_change",
        side,
        cc.max_rudder,
        heading,
        result,
        setup.approach,
        course_change=cc,
        messages=(*messages, *_wild_yaw(setup, result)),
    )


@dataclass(frozen=True)
class Settings:
    """The settings of :func:`run`; a kind ignores those it does not use."""

    side: str = "port"
    rudder: float | None = None
    heading: float | None = None
    hold: float | None = None
    angles: tuple[float, ...] | None = None


RUNNERS: dict[str, Callable[[Setup, Settings], Outcome]] = {
    "turning_circle": lambda setup, o: turning_circle(setup, o.side, o.rudder),
    "zigzag": lambda setup, o: zigzag(setup, o.side, o.rudder, o.heading),
    "initial_turning": lambda setup, o: initial_turning(setup, o.side, o.rudder),
    "pullout": lambda setup, o: pullout(setup, o.side, o.rudder, o.hold),
    "spiral": lambda setup, o: spiral(setup, o.angles, o.hold, o.side),
    "course_change": lambda setup, o: course_change(setup, o.side, o.heading),
}
KINDS = tuple(RUNNERS)  # the manoeuvre names, in the API's order


def run(
    kind: str,
    setup: Setup,
    *,
    side: str = "port",
    rudder: float | None = None,
    heading: float | None = None,
    hold: float | None = None,
    angles: tuple[float, ...] | None = None,
) -> Outcome:
    """One manoeuvre of :data:`KINDS`; settings a kind does not use are ignored (None by default)."""
    runner = RUNNERS.get(kind)
    if runner is None:
        raise ManoeuvreError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}", "kind", KINDS)
    return runner(setup, Settings(side, rudder, heading, hold, angles))


@dataclass(frozen=True)
class Report:
    """The standard manoeuvres of one vessel, both sides, and the IMO verdicts on the worse side."""

    setup: Setup
    outcomes: tuple[Outcome, ...]
    criteria: tuple[criteria.Criterion, ...]
    notes: tuple[str, ...]


def standard_report(setup: Setup) -> Report:
    """Turning circles (35 deg or the limit), 10/10 and 20/20 zig-zags, initial turning and pull-outs,
    each to both sides, and a direct spiral."""
    sides = ("port", "starboard")
    tc = [turning_circle(setup, s) for s in sides]
    it = [initial_turning(setup, s) for s in sides]
    z10 = [zigzag(setup, s) for s in sides]
    notes = [criteria.STOPPING_NOTE]
    if setup.max_rudder() >= math.radians(20.0) - 1e-12:
        z20 = [zigzag(setup, s, math.radians(20.0), math.radians(20.0)) for s in sides]
    else:
        z20 = []
        notes.append(
            f"The 20/20 zig-zag is not possible: the rudder limit is "
            f"{math.degrees(setup.max_rudder()):g} deg."
        )
    po = [pullout(setup, s) for s in sides]
    sp = [spiral(setup)]
    L, lv = setup.vessel.length, setup.l_over_v

    def over(outs: list[Outcome], k: int) -> list[float | None]:
        return [
            math.degrees(o.zigzag.overshoots[k].angle) if o.zigzag and len(o.zigzag.overshoots) > k else None
            for o in outs
        ]

    crit = (
        criteria.advance(criteria.worst([o.turning.advance if o.turning else None for o in tc]), L),
        criteria.tactical_diameter(
            criteria.worst([o.turning.tactical_diameter if o.turning else None for o in tc]), L
        ),
        criteria.initial_turning(criteria.worst([o.initial.distance if o.initial else None for o in it]), L),
        criteria.zigzag_10_first(criteria.worst(over(z10, 0)), lv),
        criteria.zigzag_10_second(criteria.worst(over(z10, 1)), lv),
        criteria.zigzag_20_first(criteria.worst(over(z20, 0))),
    )
    wild = [o for o in (*tc, *it, *z10, *z20, *po, *sp) if _wild_yaw(setup, o.result)]
    if wild:
        names = ", ".join(
            f"{o.kind.replace('_', ' ')} ({o.side}, {math.degrees(o.rudder):g} deg)" for o in wild
        )
        notes.append(
            f"Outside any ship's range (|r| L/U > {MAX_TURN_RATE_PRIME:g}) in: {names}. Their values and "
            "verdicts describe the model (measured before or while it ran away), not a ship."
        )
    r_p, r_s = (o.pullout.residual_yaw_rate for o in po if o.pullout)
    if any(_wild_yaw(setup, o.result) for o in po):
        notes.append(
            "Pull-out: the yaw rate grew without bound after the rudder returned to 0: the model is "
            "course-unstable and has nothing that limits the turn (for the Nomoto models, set n3 > 0)."
        )
        return Report(setup, tuple(tc + it + z10 + z20 + po + sp), crit, tuple(notes))
    notes.append(
        f"Pull-out residual yaw rates: {math.degrees(r_p):+.3f} deg/s after a port turn, "
        f"{math.degrees(r_s):+.3f} deg/s after a starboard turn"
        + (
            " (the same: directionally stable)"
            if abs(r_p - r_s) <= max(math.radians(0.02), 0.05 * max(abs(r_p), abs(r_s)))
            else " (different: directionally unstable, or not yet settled)"
        )
    )
    return Report(setup, tuple(tc + it + z10 + z20 + po + sp), crit, tuple(notes))
