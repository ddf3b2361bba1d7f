"""Hull (and RPMM rudder) forces as a sum of coefficient x monomial terms (see ``terms.py``)."""

from __future__ import annotations

import numpy as np

from backend.ships.jit import compiled


@compiled(nogil=True)
def term_sum(factors: np.ndarray, monomials: np.ndarray, coef: np.ndarray, out: np.ndarray) -> None:
    """Add sum_k coef[k, j] * prod(factors[monomials[k]]) to ``out[j]`` for j = X, Y, K, N.

    Parameters
    ----------
    factors : (N_FACTORS,) values of 1, v, r, p, phi, delta, u, |v|, ... in the vessel's units.
    monomials : (n_mono, 4) factor indices from :func:`terms.term_table`.
    coef : (4 * n_mono,) coefficient block, row k holding monomial k's X, Y, K, N coefficients.
    out : (4,) accumulator for X, Y, K, N (not cleared here).
    """
    x = 0.0
    y = 0.0
    k_ = 0.0
    n = 0.0
    for k in range(monomials.shape[0]):
        m = (
            factors[monomials[k, 0]]
            * factors[monomials[k, 1]]
            * factors[monomials[k, 2]]
            * factors[monomials[k, 3]]
        )
        x += coef[4 * k] * m
        y += coef[4 * k + 1] * m
        k_ += coef[4 * k + 2] * m
        n += coef[4 * k + 3] * m
    out[0] += x
    out[1] += y
    out[2] += k_
    out[3] += n
