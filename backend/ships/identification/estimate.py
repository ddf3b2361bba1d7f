"""Output-error identification: the parameters whose simulated records best match the measured ones.

The unknowns are scale factors theta_i on the base vessel's values of the chosen parameters (1 = the
base's). The residuals are (model - measured) / sigma_c over every sample of every fitted channel c of
every record, sigma_c the channel's noise level (given, else estimated: ``records.noise_level``). They are
minimised by :func:`scipy.optimize.least_squares` (trust-region reflective, within the bounds the
parameters' admissible ranges give); its Jacobian is one batched run per record of the p models with one
parameter perturbed (``model.run_variants``: the nominal run is the residual evaluation's, kept).

Where a noise level was not given the fit is done twice: first weighted by the records' own noise
estimate, then re-weighted by each channel's residual RMS at that solution and refitted from it (the
maximum-likelihood weighting of channels with unknown Gaussian noise). At the solution:

    cov = s^2 (J^T J)^-1,  s^2 = sum r^2 / (N - p),

from the Jacobian's singular values; the standard errors, 95 % intervals (Student's t, N - p degrees of
freedom), the correlation matrix, and warnings for pairs with |rho| > :data:`MAX_CORRELATION` and for
small singular values of the column-normalised Jacobian (the parameters that make up the direction the
records hardly see).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.optimize
import scipy.stats

from backend.ships import sensitivity, work
from backend.ships.build import Variant
from backend.ships.errors import CancelledError, InputError, ModelError, ParameterError
from backend.ships.identification import model
from backend.ships.identification.records import IdentificationError, noise_level
from backend.ships.vessels import VESSELS, get_vessel
from backend.ships.vessels.base import Vessel
from backend.ships.vessels.stored import ensure

MAX_PARAMETERS = 12
MAX_RECORDS = 8
MAX_STARTS = 8
MAX_EVALUATIONS = 60  # residual evaluations of one fit (least_squares' max_nfev)
MAX_CORRELATION = 0.95
SMALL_SINGULAR = 1e-3  # of the largest, for the column-normalised Jacobian: a warning
SINGULAR = 1e-9  # the same, below which the records determine fewer parameters than asked: a refusal
FD_STEP = 1e-6  # relative step of the Jacobian's forward differences (on the scale factor)
AUTO_COUNT = 4  # parameters chosen when none are given
AUTO_CHANGE = 0.1  # the sensitivity study's +-10 % change that ranks them
MAX_WORK_STEPS = 400_000_000  # RK4 steps of the whole identification, at most (a few minutes of 2 cores)
TOLERANCE = 1e-10  # least_squares' ftol, xtol and gtol

Progress = Callable[[int], None]
"""Called with the number of model runs just done."""


@dataclass(frozen=True)
class Plan:
    """A checked identification: the vessel, the records (fitted and held out), the parameters (None:
    chosen by :func:`select`), the starts."""

    vessel: Vessel
    records: tuple[model.Setup, ...]
    validation: tuple[model.Setup, ...]
    parameters: tuple[str, ...] | None
    starts: int = 1
    seed: int = 0
    rudder_bias: bool = False
    factor_bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def steps_per_evaluation(self) -> int:
        return sum(s.steps for s in self.records)

    @property
    def n_parameters(self) -> int:
        return AUTO_COUNT if self.parameters is None else len(self.parameters)

    @property
    def max_runs(self) -> int:
        """Model runs of the whole identification at most (every fit to its evaluation limit)."""
        p = self.n_parameters + (1 if self.rudder_bias else 0)
        per_fit = MAX_EVALUATIONS * (1 + p) * len(self.records)
        choose = 0
        if self.parameters is None:
            choose = len(sensitivity.default_parameters(self.vessel)) * 2 + 1
        return choose * len(self.records) + (self.starts + 1) * per_fit + 2 * len(self.validation)

    @property
    def typical_runs(self) -> int:
        """Model runs of a usual identification (about 8 evaluations per fit): for progress."""
        p = self.n_parameters
        auto = (2 * len(sensitivity.default_parameters(self.vessel)) + 1) if self.parameters is None else 0
        return (auto + (self.starts + 1) * 8 * (1 + p)) * len(self.records) + 2 * len(self.validation)


def check_parameters(vessel: Vessel, names: Sequence[str], field_name: str = "parameters") -> None:
    """Refuse an unknown parameter, one the model does not use, one whose base value is 0 (a scale of it
    is no change), a name given twice, or too many."""
    table = vessel.table
    if not names:
        raise IdentificationError("at least one parameter to estimate is needed (or null)", field_name)
    if len(names) > MAX_PARAMETERS:
        raise IdentificationError(f"{len(names)} parameters; at most {MAX_PARAMETERS} at once", field_name)
    seen: set[str] = set()
    for i, name in enumerate(names):
        where = f"{field_name}.{i}"
        if name not in table:
            raise IdentificationError(
                f"unknown parameter {name[:40]!r} of {vessel.id}; its parameters: {', '.join(table.names)}",
                where,
            )
        if name in seen:
            raise IdentificationError(f"{name} is given twice", where)
        seen.add(name)
        p = table[name]
        if p.unused is not None:
            raise IdentificationError(
                f"{name} is not used by {vessel.id}'s model ({p.unused}): no record can determine it", where
            )
        if p.derived is not None:
            raise IdentificationError(
                f"{name} is derived ({p.derived.text}): estimate the parameters it is made of", where
            )
        if table.published[name] == 0.0:
            raise IdentificationError(
                f"{name} is 0 in {vessel.id}: the estimate is a factor on the base value, so a zero "
                "coefficient cannot be estimated (store a ship with a non-zero first guess as the base)",
                where,
            )


def bounds(vessel: Vessel, names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Each scale factor's bounds from its parameter's admissible range (open ends just inside)."""
    lo, hi = [], []
    for name in names:
        p = vessel.table[name]
        base = vessel.table.published[name]
        a, b = p.admissible.lo / base, p.admissible.hi / base
        a, b = (a, b) if base > 0 else (b, a)
        lo.append(a + (1e-9 if math.isfinite(a) else 0.0))
        hi.append(b - (1e-9 if math.isfinite(b) else 0.0))
    return np.array(lo), np.array(hi)


def check_factor_bounds(
    vessel: Vessel,
    given: Mapping[str, Sequence[float]],
    names: Sequence[str] | None,
    field_name: str = "bounds",
) -> dict[str, tuple[float, float]]:
    """The user's bounds on scale factors, checked: each a parameter estimated (or, with ``names`` None,
    one the vessel has), lo < hi, finite, and inside the factor range its admissible range allows
    (nothing is clamped: a bound beyond it is refused, naming that range)."""
    out: dict[str, tuple[float, float]] = {}
    for name, pair in given.items():
        where = f"{field_name}.{name}"
        if names is not None and name not in names:
            raise IdentificationError(
                f"{name[:40]!r} is not among the parameters estimated ({', '.join(names)})", where
            )
        if names is None:
            check_parameters(vessel, [name], where)
        if len(pair) != 2 or not all(math.isfinite(x) for x in pair) or not pair[0] < pair[1]:
            raise IdentificationError(
                f"the bounds of {name} are [lo, hi] factors on its base value, finite, lo < hi; got "
                f"{list(pair)}",
                where,
            )
        lo, hi = bounds(vessel, [name])
        if pair[0] < lo[0] - 1e-12 or pair[1] > hi[0] + 1e-12:
            raise IdentificationError(
                f"the bounds of {name} must lie within [{lo[0]:.6g}, {hi[0]:.6g}] (its admissible range "
                f"{vessel.table[name].admissible.text} over its base value {vessel.table.published[name]:g})",
                where,
            )
        out[name] = (float(pair[0]), float(pair[1]))
    return out


START_STEP = 1e-6  # absolute step (SI, rad) of the Jacobian's differences in an initial state
BIAS_STEP = 1e-6  # rad: the same in a record's rudder bias


@dataclass
class Problem:
    """The residuals of one set of records and parameters, with their weights and a count of runs.

    The unknowns ``x`` are the p scale factors, then for each record the changes of its initial measured
    states (``model.Setup.start``, SI/rad): nuisance parameters, so that the noise of a record's first
    samples does not offset its whole run and the intervals of the scale factors account for it. With
    ``rudder_bias``, each record also has a rudder neutral angle (rad, the record's last unknown): the
    model is driven by the recorded rudder less it, as a ship that needs some rudder to go straight (a
    propeller's side force, an offset of the angle sensor) is modelled by one that does not."""

    vessel: Vessel
    setups: tuple[model.Setup, ...]
    names: tuple[str, ...]
    sigma: list[dict[str, float]]  # per record: channel -> noise level (column units)
    budget: work.Budget | None = None
    progress: Progress | None = None
    runs: int = 0
    cache: dict[bytes, list[np.ndarray]] = field(default_factory=dict)
    rudder_bias: bool = False

    @property
    def p(self) -> int:
        return len(self.names)

    @property
    def size(self) -> int:
        """Unknowns: the scale factors and every record's initial states (and rudder bias)."""
        return self.p + sum(self._nuisances(s) for s in self.setups)

    def _nuisances(self, s: model.Setup) -> int:
        return len(s.start) + (1 if self.rudder_bias else 0)

    def x0(self, theta: np.ndarray) -> np.ndarray:
        return np.concatenate([theta, np.zeros(self.size - self.p)])

    def nuisance_names(self) -> list[str]:
        names = []
        for s in self.setups:
            names += [f"{s.record.label}: initial {state}" for state in s.start]
            if self.rudder_bias:
                names.append(f"{s.record.label}: rudder bias")
        return names

    def _offsets(self, x: np.ndarray) -> list[np.ndarray]:
        """Per record, the changes of its initial measured states."""
        out, i = [], self.p
        for s in self.setups:
            out.append(x[i : i + len(s.start)])
            i += self._nuisances(s)
        return out

    def biases(self, x: np.ndarray) -> list[float]:
        """Per record, its rudder bias (rad; 0 without ``rudder_bias``)."""
        out, i = [], self.p
        for s in self.setups:
            i += self._nuisances(s)
            out.append(float(x[i - 1]) if self.rudder_bias else 0.0)
        return out

    def variant(self, theta: np.ndarray) -> Variant:
        return Variant(scales={n: float(v) for n, v in zip(self.names, theta, strict=True)})

    def _weighted(self, k: int, out: np.ndarray) -> np.ndarray:
        s, sigma = self.setups[k], self.sigma[k]
        ch = model.channels(self.vessel, s, out)
        return np.concatenate([(ch[c] - s.record.channels[c]) / sigma[c] for c in s.fitted])

    def _run(
        self, k: int, rows: Sequence[tuple[np.ndarray, np.ndarray]], bias: float = 0.0
    ) -> list[np.ndarray]:
        """Record ``k``'s weighted residuals of each (theta, initial-state change) under the rudder less
        ``bias``, one batched run."""
        variants = [self.variant(theta) for theta, _ in rows]
        outs, _ = model.run_variants(
            self.vessel, self.setups[k], variants, self.budget, [o for _, o in rows], bias
        )
        self.runs += len(rows)
        if self.progress is not None:
            self.progress(len(rows))
        return [self._weighted(k, out) for out in outs]

    def segments(self, x: np.ndarray) -> list[np.ndarray]:
        key = x.tobytes()
        if key not in self.cache:
            if len(self.cache) > 64:
                self.cache.clear()
            theta, offsets, biases = x[: self.p], self._offsets(x), self.biases(x)
            self.cache[key] = [
                self._run(k, [(theta, offsets[k])], biases[k])[0] for k in range(len(self.setups))
            ]
        return self.cache[key]

    def fun(self, x: np.ndarray) -> np.ndarray:
        return np.concatenate(self.segments(x))

    def jac(self, x: np.ndarray) -> np.ndarray:
        """Forward differences: for each record, the p models with one scale factor perturbed and the
        models with one of its initial states perturbed, in one batched run."""
        f0 = self.segments(x)
        theta, offsets, biases = x[: self.p], self._offsets(x), self.biases(x)
        steps = FD_STEP * np.maximum(np.abs(theta), 1e-3)
        J = np.zeros((sum(f.size for f in f0), self.size))
        row, col = 0, self.p
        for k, s in enumerate(self.setups):
            rows = []
            for i in range(self.p):
                t = theta.copy()
                t[i] += steps[i]
                rows.append((t, offsets[k]))
            for m in range(len(s.start)):
                o = offsets[k].copy()
                o[m] += START_STEP
                rows.append((theta, o))
            seg = self._run(k, rows, biases[k])
            n = f0[k].size
            for i in range(self.p):
                J[row : row + n, i] = (seg[i] - f0[k]) / steps[i]
            for m in range(len(s.start)):
                J[row : row + n, col + m] = (seg[self.p + m] - f0[k]) / START_STEP
            if self.rudder_bias:  # another rudder: a run of its own
                shifted = self._run(k, [(theta, offsets[k])], biases[k] + BIAS_STEP)[0]
                J[row : row + n, col + len(s.start)] = (shifted - f0[k]) / BIAS_STEP
            row += n
            col += self._nuisances(s)
        return J

    def channel_rms(self, x: np.ndarray) -> list[dict[str, float]]:
        """Per record and channel, the RMS of the unweighted residual (column units)."""
        out = []
        for s, sigma, seg in zip(self.setups, self.sigma, self.segments(x), strict=True):
            rec: dict[str, float] = {}
            n = s.record.samples
            for j, c in enumerate(s.fitted):
                rec[c] = float(np.sqrt(np.mean((seg[j * n : (j + 1) * n] * sigma[c]) ** 2)))
            out.append(rec)
        return out


@dataclass(frozen=True)
class Fit:
    theta: np.ndarray
    status: str  # "converged", "max_iterations", "stopped: ..." (a model refused on the way)
    message: str
    iterations: int  # least_squares' residual evaluations
    jacobians: int
    cost: float  # 0.5 sum r^2


@dataclass(frozen=True)
class Start:
    """One fit's whole input, self-contained so that another process (a Dask worker, which has no store)
    can run it: the ship by id and, for a stored one, its definition (JSON form); the setups, the
    parameters, the weights, the starting point and bounds, and the seconds it may take."""

    vessel_id: str
    definition: Mapping[str, Any] | None
    setups: tuple[model.Setup, ...]
    names: tuple[str, ...]
    sigma: list[dict[str, float]]
    theta0: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    seconds: float | None
    rudder_bias: bool = False


@dataclass(frozen=True)
class Started:
    """A :class:`Start`'s fit and the model runs it took."""

    fit: Fit
    runs: int


def start_of(
    problem: Problem, theta0: np.ndarray, lo: np.ndarray, hi: np.ndarray, seconds: float | None
) -> Start:
    v = problem.vessel
    stored = v.id not in VESSELS and v.definition is not None
    definition = v.definition.to_json() if stored and v.definition is not None else None
    return Start(
        v.id, definition, problem.setups, problem.names, problem.sigma, theta0, lo, hi, seconds,
        problem.rudder_bias,
    )  # fmt: skip


def run_start(start: Start) -> Started:
    """Fit one :class:`Start` (in any process: the ship is built from its definition where it is not
    known there)."""
    vessel = ensure(start.vessel_id, start.definition) or get_vessel(start.vessel_id)
    problem = Problem(
        vessel, start.setups, start.names, start.sigma, work.Budget(start.seconds),
        rudder_bias=start.rudder_bias,
    )  # fmt: skip
    return Started(fit(problem, start.theta0, start.lo, start.hi), problem.runs)


STATUS = {
    -1: "improper_input",
    0: "max_iterations",
    1: "converged",  # gtol
    2: "converged",  # ftol
    3: "converged",  # xtol
    4: "converged",  # ftol and xtol
}


def full_bounds(problem: Problem, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The scale factors' bounds, then none for the initial states."""
    free = np.full(problem.size - problem.p, np.inf)
    return np.concatenate([lo, -free]), np.concatenate([hi, free])


def fit(problem: Problem, theta0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> Fit:
    """One least-squares fit from ``theta0`` (the unknowns: scale factors and initial states, bounds ``lo``,
    ``hi`` of the same length); a model refused on the way (a mass matrix that is no longer
    positive definite...) stops it at the best point reached, with that status."""
    best: list[tuple[float, np.ndarray]] = []

    def fun(theta: np.ndarray) -> np.ndarray:
        r = problem.fun(theta)
        cost = 0.5 * float(r @ r)
        if not best or cost < best[0][0]:
            best[:] = [(cost, theta.copy())]
        return r

    try:
        res = scipy.optimize.least_squares(
            fun,
            np.clip(theta0, lo, hi),
            jac=problem.jac,
            bounds=(lo, hi),
            method="trf",
            x_scale="jac",
            ftol=TOLERANCE,
            xtol=TOLERANCE,
            gtol=TOLERANCE,
            max_nfev=MAX_EVALUATIONS,
        )
    except (ModelError, ParameterError, InputError) as err:
        if isinstance(err, CancelledError) or not best:
            raise
        cost, theta = best[0]
        return Fit(theta, "stopped", f"the fit stopped at its best point so far: {err}", 0, 0, cost)
    status = STATUS.get(int(res.status), "max_iterations")
    return Fit(
        np.asarray(res.x), status, str(res.message), int(res.nfev), int(res.njev or 0), float(res.cost)
    )


def sigmas(setups: Sequence[model.Setup]) -> list[dict[str, float]]:
    return [{c: noise_level(s.record, c) for c in s.fitted} for s in setups]
