"""An identification from start to end: the checked plan (:func:`plan`), the parameters chosen when none
are given, the fit (several starts when asked), the statistics, the fit per record and channel, and the
held-out validation records predicted by the identified and by the base model."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.integrate

from backend.ships import work
from backend.ships.build import Variant
from backend.ships.identification import choice as choosing
from backend.ships.identification import estimate, metrics, model, statistics
from backend.ships.identification.choice import Choice
from backend.ships.identification.estimate import Plan, Problem
from backend.ships.identification.records import DEG, IdentificationError, Record
from backend.ships.vessels.base import Vessel

METHOD = (
    "output-error nonlinear least squares (scipy.optimize.least_squares, trust-region reflective), the "
    "model driven by the measured rudder, residuals weighted per channel by its noise level"
)


@dataclass(frozen=True)
class Estimate:
    name: str
    value: float
    published: float  # the base vessel's value
    scale: float
    std_error: float  # of the value
    ci95: tuple[float, float]
    ci95_scale: tuple[float, float]
    at_bound: bool


@dataclass(frozen=True)
class ChannelErrors:
    rms: Mapping[str, float]
    max: Mapping[str, float]


@dataclass(frozen=True)
class RecordFit:
    label: str
    errors: ChannelErrors  # model with the estimates - record
    noise: Mapping[str, float]  # the noise level each channel was weighted by
    model: Mapping[str, np.ndarray]  # the identified model's channels at the record's times
    time: np.ndarray
    rudder_bias: float | None = None  # rad, estimated (None: not asked for)
    rudder_bias_std_error: float | None = None  # rad


@dataclass(frozen=True)
class Validation:
    label: str
    identified: ChannelErrors
    base: ChannelErrors  # the base vessel's (the published values) errors
    kind: str | None
    record_metrics: metrics.Metrics | None
    identified_metrics: metrics.Metrics | None
    base_metrics: metrics.Metrics | None
    model: Mapping[str, np.ndarray]
    time: np.ndarray
    rudder_bias: float = 0.0  # rad: the rudder less this drove both models (the fitted records' mean)


@dataclass(frozen=True)
class Result:
    vessel: str
    estimates: tuple[Estimate, ...]
    correlation: np.ndarray
    warnings: tuple[str, ...]
    fit: tuple[RecordFit, ...]
    validation: tuple[Validation, ...]
    choice: Choice | None
    status: str
    message: str
    iterations: int
    jacobians: int
    runs: int
    s2: float
    dof: int
    records_sha256: str

    @property
    def parameters(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.estimates)

    @property
    def values(self) -> dict[str, float]:
        return {e.name: e.value for e in self.estimates}


def plan(
    vessel: Vessel,
    records: Sequence[Record],
    validation: Sequence[Record] = (),
    parameters: Sequence[str] | None = None,
    speed: float | None = None,
    starts: int = 1,
    seed: int = 0,
    limits: work.Limits = work.LIMITS,
    rudder_bias: bool = False,
    factor_bounds: Mapping[str, Sequence[float]] | None = None,
) -> Plan:
    """Check everything that can be checked before a run: the parameters, each record against the vessel
    and the work limits, the whole identification's work."""
    if not records:
        raise IdentificationError("at least one record is needed", "records")
    if len(records) > estimate.MAX_RECORDS or len(validation) > estimate.MAX_RECORDS:
        which = "records" if len(records) > estimate.MAX_RECORDS else "validation"
        raise IdentificationError(f"at most {estimate.MAX_RECORDS} {which}", which)
    if not 1 <= starts <= estimate.MAX_STARTS:
        raise IdentificationError(f"starts must be 1 .. {estimate.MAX_STARTS}, got {starts}", "starts")
    if parameters is not None:
        estimate.check_parameters(vessel, parameters)
    if speed is not None and (not math.isfinite(speed) or speed <= 0.0):
        raise IdentificationError(f"initial_speed_m_s must be > 0, got {speed}", "initial_speed_m_s")
    setups = tuple(model.setup(vessel, r, speed, f"records.{i}", limits) for i, r in enumerate(records))
    held = tuple(model.setup(vessel, r, speed, f"validation.{i}", limits) for i, r in enumerate(validation))
    names = None if parameters is None else tuple(parameters)
    given = estimate.check_factor_bounds(vessel, factor_bounds or {}, names)
    p = Plan(vessel, setups, held, names, starts, seed, rudder_bias, given)
    worst = p.max_runs * max(s.steps for s in (*setups, *held))
    if worst > estimate.MAX_WORK_STEPS:
        raise IdentificationError(
            f"the identification could take {worst} RK4 steps ({p.max_runs} runs of records up to "
            f"{max(s.record.duration for s in setups):g} s); at most {estimate.MAX_WORK_STEPS} (shorter or "
            "fewer records, fewer parameters or starts)",
            "records",
        )
    return p


def _errors(s: model.Setup, ch: Mapping[str, np.ndarray]) -> ChannelErrors:
    rms, mx = {}, {}
    for c in s.fitted:
        d = ch[c] - s.record.channels[c]
        rms[c] = float(np.sqrt(np.mean(d * d)))
        mx[c] = float(np.max(np.abs(d)))
    return ChannelErrors(rms, mx)


def _record_series(s: model.Setup) -> dict[str, np.ndarray]:
    """The record's own trajectory in physics names (psi from the yaw rate when no heading was measured)."""
    rc = s.record.channels
    out: dict[str, np.ndarray] = {}
    if "heading_deg" in rc:
        out["psi"] = rc["heading_deg"] * DEG
    elif "yaw_rate_deg_s" in rc:
        out["psi"] = scipy.integrate.cumulative_trapezoid(
            rc["yaw_rate_deg_s"] * DEG, s.record.time, initial=0
        )
    for col, name in (("north_m", "north"), ("east_m", "east"), ("speed_m_s", "speed")):
        if col in rc:
            out[name] = rc[col]
    return out


def _validate(
    vessel: Vessel, s: model.Setup, theta_variant: Variant, budget: work.Budget | None, bias: float = 0.0
) -> Validation:
    """The held-out record predicted by the identified and the base model, both driven by its rudder less
    ``bias`` (rad)."""
    outs, _ = model.run_variants(vessel, s, [theta_variant, Variant()], budget, None, bias)
    ident = model.channels(vessel, s, outs[0])
    base = model.channels(vessel, s, outs[1])
    t, rudder = s.record.time, s.record.rudder
    rec = _record_series(s)
    kind, t_exec = metrics.kind_of(t, rudder, rec["psi"])
    found: list[metrics.Metrics | None] = [None, None, None]
    if kind is not None:
        switch = metrics.zigzag_switch(t, rudder, rec["psi"], t_exec)
        trajectories = (rec, model.series(vessel, s, outs[0]), model.series(vessel, s, outs[1]))
        found = [metrics.measure(kind, t, rudder, t_exec, tr, switch) for tr in trajectories]
    return Validation(
        s.record.label, _errors(s, ident), _errors(s, base), kind, found[0], found[1], found[2], ident, t,
        bias,
    )  # fmt: skip


def _bias_std_errors(problem: Problem, nuisance_se: np.ndarray) -> list[float | None]:
    """Per record, the standard error of its rudder bias (the last of its nuisance unknowns)."""
    if not problem.rudder_bias:
        return [None] * len(problem.setups)
    out: list[float | None] = []
    i = 0
    for s in problem.setups:
        i += len(s.start) + 1
        out.append(float(nuisance_se[i - 1]))
    return out


def records_sha256(records: Sequence[Record]) -> str:
    """One digest of the records fitted (each record's own SHA-256, in order)."""
    return hashlib.sha256("".join(r.sha256 for r in records).encode()).hexdigest()


FitStarts = Callable[[Problem, Sequence[np.ndarray], np.ndarray, np.ndarray], list[estimate.Fit]]
"""(problem, starting points, lower and upper bounds) -> one fit per starting point, in order."""


def fit_here(
    problem: Problem, starts: Sequence[np.ndarray], lo: np.ndarray, hi: np.ndarray
) -> list[estimate.Fit]:
    """The starts one after another in this thread (the default)."""
    return [estimate.fit(problem, x, lo, hi) for x in starts]


def identify(
    p: Plan,
    budget: work.Budget | None = None,
    progress: Callable[[int], None] | None = None,
    fit_starts: FitStarts = fit_here,
) -> Result:
    """Run a planned identification (:func:`plan`); ``progress`` is called with the runs done;
    ``fit_starts`` fits the starting points (elsewhere, e.g. on a Dask cluster, when there are several)."""
    vessel = p.vessel
    choice = None
    if p.parameters is None:
        choice = choosing.select(vessel, p.records, budget, progress)
        names = choice.parameters
    else:
        names = p.parameters
    sig = estimate.sigmas(p.records)
    problem = Problem(vessel, p.records, tuple(names), sig, budget, progress, rudder_bias=p.rudder_bias)
    lo_t, hi_t = estimate.bounds(vessel, names)
    for i, n in enumerate(names):  # the user's bounds, inside the admissible ones (checked by plan)
        if n in p.factor_bounds:
            lo_t[i], hi_t[i] = p.factor_bounds[n]
    lo, hi = estimate.full_bounds(problem, lo_t, hi_t)
    x0 = problem.x0(np.clip(np.ones(len(names)), lo_t, hi_t))
    statistics.determined(problem, x0)  # a refusal before any iteration
    rng = np.random.default_rng(p.seed)
    starts = [x0] + [
        problem.x0(np.clip(rng.uniform(0.5, 1.5, len(names)), lo_t, hi_t)) for _ in range(p.starts - 1)
    ]
    fits = fit_starts(problem, starts, lo, hi) if len(starts) > 1 else fit_here(problem, starts, lo, hi)
    best = min(fits, key=lambda f: f.cost)
    iterations = sum(f.iterations for f in fits)
    jacobians = sum(f.jacobians for f in fits)
    if any(c not in s.record.noise for s in p.records for c in s.fitted):  # re-weighted by the residuals
        rms = problem.channel_rms(best.theta)
        new_sig = [
            {c: (s.record.noise[c] if c in s.record.noise else max(rms_c[c], 1e-6 * sg[c], 1e-12))
             for c in s.fitted}
            for s, rms_c, sg in zip(p.records, rms, sig, strict=True)
        ]  # fmt: skip
        problem = Problem(
            vessel, p.records, tuple(names), new_sig, budget, progress, problem.runs,
            rudder_bias=p.rudder_bias,
        )  # fmt: skip
        sig = new_sig
        second = estimate.fit(problem, best.theta, lo, hi)
        iterations += second.iterations
        jacobians += second.jacobians
        best = second if second.status != "stopped" or second.cost <= best.cost else best
    x = best.theta
    J = problem.jac(x)
    r = problem.fun(x)
    st = statistics.statistics([*names, *problem.nuisance_names()], J, r, len(names))
    theta = x[: len(names)]
    lo, hi = lo_t, hi_t
    table = vessel.table
    estimates = []
    warnings = list(st.warnings)
    unused = [n for n in p.factor_bounds if n not in names]
    if unused:
        warnings.append(f"bounds given for parameters not chosen, not used: {', '.join(unused)}")
    for i, n in enumerate(names):
        base = table.published[n]
        half = st.t95 * st.std_error[i]
        scale_ci = (float(theta[i] - half), float(theta[i] + half))
        value_ci = sorted((scale_ci[0] * base, scale_ci[1] * base))
        at_bound = bool(theta[i] <= lo[i] + 1e-9 or theta[i] >= hi[i] - 1e-9)
        if at_bound and n in p.factor_bounds:
            bound = p.factor_bounds[n]
            warnings.append(f"{n} ended at a bound given for it (factors [{bound[0]:g}, {bound[1]:g}])")
        elif at_bound:
            warnings.append(f"{n} ended at a bound of its admissible range ({table[n].admissible.text})")
        estimates.append(
            Estimate(
                n, float(theta[i] * base), float(base), float(theta[i]), float(st.std_error[i] * abs(base)),
                (value_ci[0], value_ci[1]), scale_ci, at_bound,
            )
        )  # fmt: skip
    if best.status != "converged":
        warnings.append(f"the fit did not converge ({best.status}): {best.message}")
    variant = Variant(scales=dict(zip(names, (float(x) for x in theta), strict=True)))
    fits_out = []
    biases = problem.biases(x)
    bias_se = _bias_std_errors(problem, st.nuisance_std_error)
    for s, sg, off, b, b_se in zip(p.records, sig, problem._offsets(x), biases, bias_se, strict=True):
        outs, _ = model.run_variants(vessel, s, [variant], budget, [off], b)
        ch = model.channels(vessel, s, outs[0])
        fits_out.append(
            RecordFit(
                s.record.label, _errors(s, ch), sg, ch, s.record.time,
                b if p.rudder_bias else None, b_se,
            )
        )  # fmt: skip
    # a held-out record has no bias of its own: the ship's neutral angle is the fitted records' mean
    held_bias = float(np.mean(biases)) if p.rudder_bias else 0.0
    validation = tuple(_validate(vessel, s, variant, budget, held_bias) for s in p.validation)
    runs = problem.runs + len(p.records) + 2 * len(p.validation)
    return Result(
        vessel.id, tuple(estimates), st.correlation, tuple(warnings), tuple(fits_out), validation, choice,
        best.status, best.message, iterations, jacobians, runs, st.s2, st.dof,
        records_sha256([s.record for s in p.records]),
    )  # fmt: skip
