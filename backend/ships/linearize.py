"""Linearised lateral (sway-roll-yaw) models about straight running (P&B section 7.2, Fossen 7.2, 7.4).

State ``z``: the vessel's lateral states (``Vessel.lateral``): [v, p, r, phi, psi] for a 4-DOF ship,
[v, r, psi] for a 3-DOF one, [r, psi] or [r, q, psi] for a Nomoto model (SI, rad); input the actual
rudder angle delta (rad): ``z_dot = A z + B delta``. Surge (and a shaft speed) are held at straight
running; at a symmetric straight-running state they do not enter the lateral equations to first order.
Two independent computations, the :data:`METHODS`:

- :func:`numeric`: a central-difference Jacobian of the full nonlinear right-hand side (every term of the
  vessel's tables included) at straight running with the propulsion that holds the approach speed;
- :func:`analytic`: the source's own linear model, where the vessel has one (``Vessel.analytic``): P&B's
  matrices of eqs. (50)-(56) with the misprints of docs/model.md corrected, the published linear matrices
  of Son & Nomoto's container ship, Table 7.1's transfer functions for the Nomoto models.

What is derived from the linear model (modes, transfer functions, Nomoto constants, pivot point) is in
:mod:`backend.ships.analysis`; the linear model packed for the integrator, in
:mod:`backend.ships.linear_model`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from backend.ships.errors import InputError
from backend.ships.params import Values
from backend.ships.vessels.base import LATERAL, WORK_SIZE, Vessel, check_speed

__all__ = [
    "LATERAL",
    "METHODS",
    "LinearModel",
    "Method",
    "analytic",
    "available_methods",
    "has_method",
    "linearize",
    "method_function",
    "numeric",
]


@dataclass(frozen=True)
class LinearModel:
    """``A`` (n, n) and ``B`` (n,) in the states ``states`` (SI and rad), about straight running at
    ``speed`` (m/s)."""

    A: np.ndarray
    B: np.ndarray
    speed: float
    method: str
    states: tuple[str, ...] = LATERAL


def numeric(vessel: Vessel, values: Values, speed: float) -> LinearModel:
    """Jacobian of the nonlinear model with respect to the lateral states and delta by central
    differences with one Richardson step, D = 2 D(h/2) - D(h).

    The modulus terms (Y_v|v| v|v|, K_p|p| p|p|, ...) have zero slope at zero, but a plain central
    difference gives them a slope of coefficient x h; the Richardson step removes that O(h) error exactly
    and leaves O(h^2). h is 1e-5 of each variable's natural scale (speed for v, speed / L for the rates,
    1 for the angles, the rudder and a model's own states).
    """
    built = vessel.build(values, speed)
    P, S, x0 = built.P, built.S, built.x0
    states = vessel.lateral(values)
    idx = [vessel.state_names.index(n) for n in states]
    length = values["L_pp"]
    natural = {"v": speed, "p": speed / length, "r": speed / length}
    work = np.zeros(WORK_SIZE)

    def f(x: np.ndarray, delta: float) -> np.ndarray:
        dx = np.zeros(x.size)
        vessel.rhs(x, delta, P, S, dx, work)
        return dx[idx]

    def central(j: int | None, h: float) -> np.ndarray:
        if j is None:
            return np.asarray((f(x0, h) - f(x0, -h)) / (2 * h))
        e = np.zeros(x0.size)
        e[idx[j]] = h
        return np.asarray((f(x0 + e, 0.0) - f(x0 - e, 0.0)) / (2 * h))

    def derivative(j: int | None, scale: float) -> np.ndarray:
        h = 1e-5 * scale
        return np.asarray(2 * central(j, h / 2) - central(j, h))

    A = np.column_stack([derivative(j, natural.get(name, 1.0)) for j, name in enumerate(states)])
    B = derivative(None, 1.0)
    return LinearModel(A=A, B=B, speed=speed, method="numeric", states=states)


def analytic(vessel: Vessel, values: Values, speed: float) -> LinearModel:
    """The source's own linear model; :class:`~backend.ships.errors.InputError` (field ``method``) for a
    vessel without one (:func:`has_method` asks first)."""
    if vessel.analytic is None:
        raise InputError(
            f"no analytic linearisation for {vessel.id}; use method 'numeric'",
            "method",
            available_methods(vessel),
        )
    A, B = vessel.analytic(values, speed)
    return LinearModel(A=A, B=B, speed=speed, method="analytic", states=vessel.lateral(values))


Method = Callable[[Vessel, Values, float], LinearModel]
METHODS: dict[str, Method] = {"numeric": numeric, "analytic": analytic}


def method_function(method: str) -> Method:
    """The linearisation of :data:`METHODS` named ``method``; :class:`~backend.ships.errors.InputError`
    (field ``method``) for another name."""
    try:
        return METHODS[method]
    except KeyError:
        raise InputError(
            f"method must be one of {tuple(METHODS)}, got {method!r}", "method", tuple(METHODS)
        ) from None


def has_method(vessel: Vessel, method: str) -> bool:
    """Whether ``method`` can linearise ``vessel`` (every vessel has ``numeric``; ``analytic`` needs the
    source's own linear model)."""
    return method in METHODS and (METHODS[method] is not analytic or vessel.analytic is not None)


def available_methods(vessel: Vessel) -> tuple[str, ...]:
    """The names of :data:`METHODS` that can linearise ``vessel``."""
    return tuple(m for m in METHODS if has_method(vessel, m))


def linearize(vessel: Vessel, values: Values, speed: float, method: str = "numeric") -> LinearModel:
    """The linear model of ``vessel`` about straight running at ``speed`` by ``method`` (a name of
    :data:`METHODS`); a speed below the vessel's minimum is refused (field ``speed``)."""
    function = method_function(method)
    check_speed(vessel, values, speed)
    return function(vessel, values, speed)
