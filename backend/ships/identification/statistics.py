"""The statistics of a fit: standard errors, correlation and identifiability warnings from the Jacobian at
the solution, and the refusal of parameters the records cannot determine (before any iteration)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.stats

from backend.ships.identification.estimate import MAX_CORRELATION, SINGULAR, SMALL_SINGULAR, Problem
from backend.ships.identification.records import IdentificationError


@dataclass(frozen=True)
class Statistics:
    std_error: np.ndarray  # of the scale factors
    correlation: np.ndarray
    dof: int
    s2: float  # the residual variance factor (about 1 for a model that fits to the noise)
    t95: float
    warnings: tuple[str, ...]
    singular: np.ndarray  # of the column-normalised Jacobian, largest first
    nuisance_std_error: np.ndarray  # of the other unknowns (initial states, rudder biases), in order


def statistics(names: Sequence[str], J: np.ndarray, r: np.ndarray, p: int) -> Statistics:
    """Standard errors, correlation and identifiability warnings from the Jacobian at the solution (its
    first ``p`` columns the parameters; the others, named after them in ``names``, the records' initial
    states, whose uncertainty the parameters' intervals include). The results are of the first ``p``."""
    n, q = J.shape
    dof = max(1, n - q)
    s2 = float(r @ r) / dof
    norms = np.linalg.norm(J, axis=0)
    norms[norms == 0.0] = 1.0
    _, sv, vt = np.linalg.svd(J / norms, full_matrices=False)
    inv = np.where(sv > SINGULAR * sv[0], 1.0 / np.maximum(sv, 1e-300) ** 2, 0.0)
    cov_n = (vt.T * inv) @ vt
    cov = s2 * cov_n / np.outer(norms, norms)
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    d = np.sqrt(np.maximum(np.diag(cov_n), 1e-300))
    corr = cov_n / np.outer(d, d)
    np.fill_diagonal(corr, 1.0)
    se, nuisance, corr = se[:p], se[p:], corr[:p, :p]
    warnings = []
    for i in range(p):
        for j in range(i + 1, p):
            if abs(corr[i, j]) > MAX_CORRELATION:
                warnings.append(
                    f"{names[i]} and {names[j]} are correlated (rho = {corr[i, j]:+.3f}): these records "
                    "hardly separate them; a record of another kind (a turn, another zig-zag) helps"
                )
    for k in range(q):
        if sv[k] < SMALL_SINGULAR * sv[0]:
            big = [names[i] for i in np.argsort(-np.abs(vt[k])) if abs(vt[k, i]) > 0.3]
            warnings.append(
                f"a direction in the parameters the records hardly see (singular value "
                f"{sv[k] / sv[0]:.1e} of the largest): mostly {', '.join(big)}"
            )
    t95 = float(scipy.stats.t.ppf(0.975, dof))
    return Statistics(se, corr, dof, s2, t95, tuple(warnings), sv, nuisance)


def determined(problem: Problem, x: np.ndarray, field_name: str = "parameters") -> np.ndarray:
    """The Jacobian at ``theta``; refuses (naming ``field_name``) parameters the records cannot
    determine: more parameters than residuals, a parameter that does not change the simulated records, or
    columns that are dependent."""
    J = problem.jac(x)
    n, p = J.shape
    names = [*problem.names, *problem.nuisance_names()]
    if p > n:
        raise IdentificationError(
            f"{p} parameters and {n} measured values: the records determine at most {n}", field_name
        )
    norms = np.linalg.norm(J, axis=0)
    scale = float(np.max(norms)) if norms.size else 0.0
    for i, nrm in enumerate(norms[: problem.p]):
        if not nrm > 1e-12 * max(scale, 1e-300) or nrm == 0.0:
            raise IdentificationError(
                f"{names[i]} does not change the simulated records (a state these records never excite): "
                "they cannot determine it",
                f"{field_name}.{i}",
            )
    norms[norms == 0.0] = 1.0
    _, sv, vt = np.linalg.svd(J / norms, full_matrices=False)
    rank = int(np.sum(sv > SINGULAR * sv[0]))
    if rank < p:
        worst = vt[-1]
        names_dep = [names[i] for i in np.argsort(-np.abs(worst)) if abs(worst[i]) > 0.2]
        raise IdentificationError(
            f"these records determine only {rank} of the {p} parameters: {', '.join(names_dep)} change the "
            "simulated records together (estimate fewer, or add a record of another kind)",
            field_name,
        )
    return J
