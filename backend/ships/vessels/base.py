"""What a vessel is to the rest of the code: data (a parameter table) plus a compiled right-hand side."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any

import numpy as np

from backend.ships.docs import Equation
from backend.ships.errors import InputError
from backend.ships.loads import LoadModel
from backend.ships.params import POSITIVE, Parameter, ParameterTable, Range, Values

# Admissible ranges of the steering machine, the same for every vessel (deg, deg/s, s): a limit of 0 deg
# is no rudder and beyond 90 deg the angle wraps; a rate of 0 freezes the rudder; the servo gain is
# 1 / T_delta and the RK4 step is at most T_delta / 2, so a time constant below 10 ms only costs steps.
DELTA_MAX_RANGE = Range(0.0, 90.0, lo_open=True)
DELTA_DOT_MAX_RANGE = POSITIVE
T_DELTA_RANGE = Range(0.01)

# The slowest approach speed a vessel's model admits, as a fraction of its nominal speed U_nom (the speed its
# coefficients were identified at), unless the vessel says otherwise (``Vessel.min_speed_fraction``).
# Every model here is a manoeuvring model of a ship under way: forces that scale with U^2 and derivatives
# from tests at service speed, none of the low-speed physics (cross-flow drag, a propeller at bollard pull,
# a rudder in the race of a ship at rest). Below about a fifth of the service speed a ship has no steerage
# way in practice (about 3 kn for the 7-8 m/s ships: 0.2 x 8 m/s = 1.6 m/s). The equations also divide by U
# (the prime system's v/U and rL/U, P&B's u'_a = (U - U_nom)/U, the MMG's beta and J) or scale with it
# (Nomoto's T u0/U), so a speed near 0 is not a slow ship but a model that overflows.
MIN_SPEED_FRACTION = 0.2
MIN_SPEED_REASON = (
    "a manoeuvring model of a ship under way, identified at its nominal speed: below a fifth of it a ship "
    "has no steerage way (about 3 kn at 8 m/s), and the model has none of the low-speed physics"
)

# Scratch floats handed to every right-hand side: rhs(x, delta, P, S, dx, work) may use work[:WORK_SIZE].
WORK_SIZE = 64

# The lateral (sway-roll-yaw) states in the order the linearisation uses; a vessel has the ones it has.
LATERAL = ("v", "p", "r", "phi", "psi")


@dataclass(frozen=True)
class Built:
    """Everything the integrator needs for one run: float parameters ``P`` (SI, rad; ``P[0:3]`` is the
    steering machine), int structure ``S`` and the initial state ``x0`` (without the rudder angle)."""

    P: np.ndarray
    S: np.ndarray
    x0: np.ndarray

    def __post_init__(self) -> None:
        # S is read-only, as the term tables are (terms.term_table): numba types a read-only array apart
        # from a writable one, so mixed flags would compile, and cache, every kernel twice
        if self.S.flags.writeable:
            S = self.S.view()
            S.flags.writeable = False
            object.__setattr__(self, "S", S)


@dataclass(frozen=True)
class Vessel:
    """A ship model.

    ``build(values, approach_speed)`` turns resolved parameter values (units of the table) into a
    :class:`Built`; ``rhs`` is the family's compiled right-hand side ``rhs(x, delta, P, S, dx, work)``, one of
    :data:`backend.ships.families.FAMILIES`;
    ``channels`` maps the standard series names (``u v p r phi psi north east``, and ``n`` for a shaft
    speed) to state indices; a channel a vessel does not have (roll for a 3-DOF model) is simply absent.

    For the linearisation (``linearize.py``): ``lateral_states(values)`` names the states of the linear
    model (default: the :data:`LATERAL` states the vessel has, in that order; a model with a state of its
    own, such as the second-order Nomoto model's, says so here); ``lateral_mass(values)`` is the
    dimensional mass matrix over the lateral states that have a force equation (v, p, r, in that order),
    needed to recover force-level derivatives of a model with roll; ``analytic(values, speed)`` is the
    source's closed-form or published linear model ``(A, B)`` in the ``lateral_states`` order.

    ``loads(values, speed)``: how wind and wave loads reach the equations (``loads.py``), None for a
    vessel that takes none.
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
    hull_style: str = "cargo"  # how a viewer draws it: "naval", "container", "cargo" or "tanker"
    notes: tuple[str, ...] = field(default_factory=tuple)
    lateral_states: Callable[[Values], tuple[str, ...]] | None = None
    lateral_mass: Callable[[Values], np.ndarray] | None = None
    analytic: Callable[[Values, float], tuple[np.ndarray, np.ndarray]] | None = None
    loads: Callable[[Values, float], LoadModel] | None = None
    # documentation served with the vessel (GET /vessels/{id}): the equations its model integrates, and why
    # its source's own linear model differs from the tangent of the simulated one (None: they agree)
    equations: tuple[Equation, ...] = ()
    linear_note: str | None = None
    # the slowest approach speed: this fraction of U_nom (the vessel's, with any override), and why
    min_speed_fraction: float = MIN_SPEED_FRACTION
    min_speed_reason: str = MIN_SPEED_REASON

    def min_speed(self, values: Values | None = None) -> float:
        """The slowest approach speed (m/s) the model admits with these parameter values (None: the
        published ones): :attr:`min_speed_fraction` x U_nom, the product of the two decimal numbers as
        printed (0.2 x 7 m/s is 1.4 m/s, not the binary product 1.4000000000000001)."""
        u_nom = (self.table.published if values is None else values)["U_nom"]
        return float(Decimal(repr(self.min_speed_fraction)) * Decimal(repr(float(u_nom))))

    def lateral(self, values: Values) -> tuple[str, ...]:
        """The states of the linear model for these parameter values."""
        if self.lateral_states is not None:
            return self.lateral_states(values)
        return tuple(n for n in LATERAL if n in self.channels)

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


def check_speed(vessel: Vessel, values: Values, speed: float, name: str = "speed") -> None:
    """Refuse an approach speed below the vessel's :meth:`Vessel.min_speed` (or not a finite number) with
    :class:`~backend.ships.errors.InputError` naming ``name``; the message states the minimum (rounded up,
    so that the printed value itself is admitted) and why."""
    lo = vessel.min_speed(values)
    if isinstance(speed, int | float) and math.isfinite(speed) and speed >= lo:
        return
    raise InputError(
        f"{name} must be at least {rounded_up(lo)} m/s for {vessel.id} ({vessel.min_speed_fraction:g} x "
        f"U_nom = {vessel.min_speed_fraction:g} x {values['U_nom']:g} m/s: {vessel.min_speed_reason}), got "
        f"{speed!r}",
        name,
    )


def rounded_up(x: float, digits: int = 4) -> str:
    """``x`` with at most ``digits`` significant digits, rounded up: the number printed, read back as a
    float, is >= x (so a client may send it)."""
    text = f"{x:.{digits}g}"
    if not math.isfinite(x) or float(text) >= x:
        return text
    d = Decimal(text)
    return f"{d + Decimal(1).scaleb(d.adjusted() - digits + 1):.{digits}g}"


def steering_si(values: Values) -> tuple[float, float, float]:
    """``P[0:3]`` of every vessel: (delta_max rad, delta_dot_max rad/s, servo gain 1/s) from the table's
    steering parameters (deg, deg/s, s)."""
    return (math.radians(values["delta_max"]), math.radians(values["delta_dot_max"]), 1.0 / values["T_delta"])


def steering_table(
    delta_max: float, delta_dot_max: float, time_constant: float, source: str, note: str = ""
) -> tuple[Parameter, ...]:
    """The three steering-machine parameters of a source that gives angle limit, rate limit and servo
    time constant (delta_dot = (delta_c - delta) / T_delta within the limits)."""
    tail = f" {note}" if note else ""
    return (
        Parameter(
            "delta_max",
            "δ_max",
            delta_max,
            "deg",
            f"Rudder angle limit.{tail}",
            source,
            "steering",
            admissible=DELTA_MAX_RANGE,
        ),
        Parameter(
            "delta_dot_max",
            "δ̇_max",
            delta_dot_max,
            "deg/s",
            f"Rudder rate limit.{tail}",
            source,
            "steering",
            admissible=DELTA_DOT_MAX_RANGE,
        ),
        Parameter(
            "T_delta",
            "T_δ",
            time_constant,
            "s",
            f"Steering servo time constant: delta_dot = (delta_c - delta) / T_delta.{tail}",
            source,
            "steering",
            admissible=T_DELTA_RANGE,
        ),
    )
