"""Shared helpers for the physics tests: metrics computed independently of the code under test."""

from __future__ import annotations

import math

import numpy as np

from backend.ships import dynamics
from backend.ships.vessels.base import Vessel

DEG = math.pi / 180.0


def numeric_jacobian(vessel: Vessel, speed: float, values: dict[str, float] | None = None) -> np.ndarray:
    """Central-difference Jacobian of the vessel's right-hand side about straight running (8 x 8)."""
    vals = dict(vessel.table.published if values is None else values)
    built = vessel.build(vals, speed)
    x0 = built.x0

    def f(x: np.ndarray) -> np.ndarray:
        dx = np.zeros(x.size)
        vessel.rhs(x, 0.0, built.P, built.S, dx, np.zeros(64))
        return dx

    jac = np.zeros((x0.size, x0.size))
    for i in range(x0.size):
        step = 1e-6 * max(1.0, abs(x0[i]))
        e = np.zeros(x0.size)
        e[i] = step
        jac[:, i] = (f(x0 + e) - f(x0 - e)) / (2 * step)
    return jac


def roll_mode(vessel: Vessel, speed: float) -> complex:
    """The oscillatory eigenvalue (Im > 0) of the sway-roll-yaw block [v, p, r, phi]."""
    idx = [dynamics.STATE_NAMES.index(n) for n in ("v", "p", "r", "phi")]
    jac = numeric_jacobian(vessel, speed)
    eig = np.linalg.eigvals(jac[np.ix_(idx, idx)])
    osc = [e for e in eig if e.imag > 1e-6]
    assert len(osc) == 1, eig
    return complex(osc[0])


def downward_zero_crossings(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Times where y crosses zero going down, by linear interpolation."""
    i = np.nonzero((y[:-1] > 0) & (y[1:] <= 0))[0]
    return t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])


def first_time(t: np.ndarray, mask: np.ndarray) -> float:
    """First time at which ``mask`` holds (nan if never)."""
    hits = np.nonzero(mask)[0]
    return float(t[hits[0]]) if hits.size else math.nan
