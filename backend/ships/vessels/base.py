"""What a vessel is to the rest of the code: data (a parameter table) plus a compiled right-hand side."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from backend.ships.params import ParameterTable, Values


@dataclass(frozen=True)
class Built:
    """Everything the integrator needs for one run: float parameters ``P`` (SI, rad; ``P[0:3]`` is the
    steering machine), int structure ``S`` and the initial state ``x0`` (without the rudder angle)."""

    P: np.ndarray
    S: np.ndarray
    x0: np.ndarray


@dataclass(frozen=True)
class Vessel:
    """A ship model.

    ``build(values, approach_speed)`` turns resolved parameter values (units of the table) into a
    :class:`Built`; ``rhs`` is the family's compiled right-hand side ``rhs(x, delta, P, S, dx)``;
    ``channels`` maps the standard series names (``u v p r phi psi north east``) to state indices;
    a channel a vessel does not have (roll for a 3-DOF model) is simply absent.
    """

    id: str
    name: str
    description: str
    dof: int
    source: str
    references: tuple[str, ...]
    table: ParameterTable
    build: Callable[[Values, float], Built]
    rhs: Callable[..., Any]
    channels: Mapping[str, int]
    state_names: tuple[str, ...]
    forces: Callable[..., Any] | None = (
        None  # forces(x, delta, P, S, out4, work): X, Y, K, N without Coriolis
    )
    heel_limit_deg: float = 60.0
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def length(self) -> float:
        return self.table.published["L_pp"]

    @property
    def nominal_speed(self) -> float:
        return self.table.published["U_nom"]

    def steering_defaults(self) -> tuple[float, float, float]:
        """Published (max angle deg, max rate deg/s, time constant s)."""
        v = self.table.published
        return v["delta_max"], v["delta_dot_max"], v["T_delta"]
