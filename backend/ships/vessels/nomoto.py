"""Nomoto models of Fossen's Table 7.1 (section 7.2): a course-stable cargo ship and a course-unstable tanker.

Yaw only, in the source's convention delta_s (> 0 turns to starboard):

- second order (7.46)/(7.51), with Bech's nonlinear extension (7.55):
  T1 T2 r_ddot + (T1 + T2) r_dot + sigma H(r) = K (delta_s + T3 delta_s_dot);
- first order (7.49)/(7.52), with Norrbin's (7.53): T r_dot + sigma H(r) = K delta_s, T = T1 + T2 - T3 (7.48);

with H(r) = n3 r^3 + n1 r (7.58)-(7.60) and sigma = sign(K). Multiplying by sigma gives Norrbin's
normalised form |T| r_dot + n3 r^3 + n1 r = |K| delta_s of (7.59), where n1 = +1 for a course-stable and
-1 for a course-unstable ship: with n3 = 0 and the published n1 = sigma the model is exactly Table 7.1's
linear one (K and the T's of the tanker are negative, and sigma H(r) = r). ``order`` (1 or 2) chooses the
model.

State ``[r, q, psi, north, east]``. q = r_dot - (K T3 / (T1 T2)) delta_s removes the rudder rate from
(7.55): q_dot = (K delta_s - (T1 + T2) r_dot - sigma H(r)) / (T1 T2), so the steering machine's delta is
the only input. The first-order model leaves q at 0 and out of its linearisation (states [r, psi]).

A Nomoto model has no surge or sway: the track is integrated at the constant approach speed along the
heading, north_dot = U cos(psi), east_dot = U sin(psi) (no drift angle), and surge, sway, speed, heel and
roll rate are absent from its results. At an approach speed U other than u0 the constants are scaled as
Fossen's non-dimensional form (7.2.5) keeps K' = K L/U and T' = T U/L fixed: K U/u0, T u0/U.

Sign conversion at this boundary: delta_s = -delta (RudderLab: delta > 0 turns to port). Reported in
RudderLab's convention, the cargo ship's gain is therefore K = -0.185 1/s.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from backend.ships import docs
from backend.ships.dynamics import check_finite
from backend.ships.errors import ModelError, ParameterError
from backend.ships.jit import compiled
from backend.ships.loads import LoadModel, windage
from backend.ships.params import ANY, POSITIVE, Parameter, ParameterTable, Range, Values
from backend.ships.vessels.base import Built, Vessel, steering_si, steering_table

STATE_NAMES = ("r", "q", "psi", "north", "east")
SPEED, ORDER, K_GAIN, T1_, T2_, T3_, T_EQ, N1, N3, SIGMA = range(3, 13)
P_SIZE = 13
_SOURCE = "Fossen (2011) Table 7.1"


def _p(
    name: str,
    symbol: str,
    value: float,
    unit: str,
    desc: str,
    group: str,
    source: str = _SOURCE,
    admissible: Range = ANY,
    unused: str | None = None,
) -> Parameter:
    return Parameter(name, symbol, value, unit, desc, source, group, admissible=admissible, unused=unused)


def _table(
    L: float,
    u0: float,
    dwt: float,
    K: float,
    T1: float,
    T2: float,
    T3: float,
    steering: tuple[Parameter, ...],
) -> ParameterTable:
    stable = K > 0
    return ParameterTable(
        (
            _p(
                "L_pp",
                "L",
                L,
                "m",
                "Length (the 3D hull and the IMO criteria; K and the T's are dimensional).",
                "particulars",
                admissible=POSITIVE,
                unused="K and the T's of Table 7.1 are dimensional: the Nomoto model has no length scale",
            ),
            _p(
                "U_nom",
                "u_0",
                u0,
                "m/s",
                "Speed at which K and the T's were identified; the default approach speed. The track is "
                "integrated at the approach speed.",
                "particulars",
                admissible=POSITIVE,
            ),
            _p(
                "dwt",
                "∇",
                dwt,
                "t",
                "Deadweight, as Table 7.1 prints it (not used by the dynamics).",
                "particulars",
                admissible=POSITIVE,
                unused="printed by Table 7.1 for reference: a Nomoto model has no mass",
            ),
            _p(
                "K",
                "K",
                K,
                "1/s",
                "Nomoto gain in the source's convention (delta_s > 0 to starboard); RudderLab's delta = "
                "-delta_s, so the reported r/delta gain is -K.",
                "hydrodynamic",
            ),
            _p("T1", "T_1", T1, "s", "First time constant of (7.46).", "hydrodynamic"),
            _p("T2", "T_2", T2, "s", "Second time constant of (7.46).", "hydrodynamic"),
            _p("T3", "T_3", T3, "s", "Zero time constant of (7.46).", "hydrodynamic"),
            Parameter(
                "T_eq",
                "T",
                T1 + T2 - T3,
                "s",
                "Equivalent time constant of the first-order model, T = T1 + T2 - T3 (7.48); recomputed "
                "from T1, T2, T3 unless overridden.",
                "Fossen (2011) eq. (7.48)",
                "hydrodynamic",
                derived=lambda p: p["T1"] + p["T2"] - p["T3"],
            ),
            _p(
                "order",
                "order",
                2.0,
                "1",
                "2: the second-order model (7.46)/(7.55); 1: the first-order model (7.49)/(7.53).",
                "model",
                "Fossen (2011) section 7.2",
                Range(1.0, 2.0),  # and an integer: _order
            ),
            _p(
                "n1",
                "n_1",
                1.0 if stable else -1.0,
                "1",
                "Linear coefficient of H(r) = n3 r^3 + n1 r in Norrbin's normalisation (7.59)-(7.60): "
                "+1 for a course-stable, -1 for a course-unstable ship. The published value makes the "
                "model Table 7.1's linear one.",
                "hydrodynamic",
                "Fossen (2011) eq. (7.60)",
            ),
            _p(
                "n3",
                "n_3",
                0.0,
                "s^2",
                "Cubic coefficient of H(r) (Norrbin 7.54, Bech 7.58), r in rad/s; 0: the linear model. Table "
                "7.1 gives none; a positive value bounds the steady turn rate of the unstable tanker.",
                "hydrodynamic",
                "Fossen (2011) eq. (7.60)",
            ),
            *steering,
        )
    )


def constants(values: Values, speed: float) -> tuple[float, float, float, float, float]:
    """(K, T1, T2, T3, T) at ``speed``: K U/u0 and T u0/U (Fossen 7.2.5)."""
    ratio = speed / values["U_nom"]
    return (
        values["K"] * ratio,
        values["T1"] / ratio,
        values["T2"] / ratio,
        values["T3"] / ratio,
        values["T_eq"] / ratio,
    )


def _order(values: Values) -> int:
    order = values["order"]
    if order not in (1.0, 2.0):
        raise ParameterError(f"order must be 1 or 2, got {order:g}", field="order")
    return int(order)


def lateral_states(values: Values) -> tuple[str, ...]:
    return ("r", "psi") if _order(values) == 1 else ("r", "q", "psi")


def build(values: Values, approach_speed: float) -> Built:
    order = _order(values)
    K, T1, T2, T3, T = constants(values, approach_speed)
    # the equations divide by T1 T2 (order 2) or by T (order 1); either time constant may be negative
    if order == 2 and not (T1 * T2 != 0.0 and math.isfinite(K * T3 / (T1 * T2))):
        raise ModelError(
            f"the second-order model divides by T1 T2 = {values['T1']:g} s x {values['T2']:g} s, which "
            "must not be 0 or so small that K T3 / (T1 T2) overflows (use order 1)",
            field="T1" if abs(values["T1"]) <= abs(values["T2"]) else "T2",
        )
    if order == 1 and not (T != 0.0 and math.isfinite(K / T)):
        raise ModelError(
            f"the first-order model divides by T = T1 + T2 - T3 = {values['T_eq']:g} s, which must not be 0 "
            "or so small that K / T overflows",
            field="T_eq",
        )
    P = np.zeros(P_SIZE)
    P[0:3] = steering_si(values)
    P[SPEED], P[ORDER] = approach_speed, order
    P[K_GAIN], P[T1_], P[T2_], P[T3_], P[T_EQ] = K, T1, T2, T3, T
    P[N1], P[N3] = values["n1"], values["n3"]
    P[SIGMA] = 1.0 if K >= 0.0 else -1.0
    x0 = np.zeros(len(STATE_NAMES))
    check_finite(P, x0)
    return Built(P=P, S=np.zeros((0, 4), np.int64), x0=x0)


@compiled(nogil=True)
def rhs(x: np.ndarray, delta: float, P: np.ndarray, S: np.ndarray, dx: np.ndarray, work: np.ndarray) -> None:
    """Norrbin (7.53) or Bech (7.55) in the states [r, q, psi, north, east]."""
    r, q, psi = x[0], x[1], x[2]
    ds = -delta  # the source's rudder angle: delta_s > 0 turns to starboard
    K = P[K_GAIN]
    h = P[SIGMA] * (P[N3] * r * r * r + P[N1] * r)
    if P[ORDER] == 1.0:
        dx[0] = (K * ds - h) / P[T_EQ]
        dx[1] = 0.0
    else:
        t1t2 = P[T1_] * P[T2_]
        r_dot = q + K * P[T3_] / t1t2 * ds
        dx[0] = r_dot
        dx[1] = (K * ds - (P[T1_] + P[T2_]) * r_dot - h) / t1t2
    dx[2] = r
    dx[3] = P[SPEED] * math.cos(psi)
    dx[4] = P[SPEED] * math.sin(psi)


RHO = 1025.0  # kg/m^3, for the yaw inertia of a prime estimate (windage.json)


def yaw_inertia(vessel_id: str, values: Values) -> float:
    """I_z - N_rdot (kg m^2) of ``data/windage.json``'s estimate: a prime value x 1/2 rho L^5, or a
    fraction of m L^2."""
    extra = windage(vessel_id).extra
    L = values["L_pp"]
    if "yaw_inertia_prime" in extra:
        return extra["yaw_inertia_prime"] * 0.5 * RHO * L**5
    return extra["yaw_inertia_per_m_L2"] * extra["mass"] * L * L


def _loads(vessel_id: str) -> Callable[[Values, float], LoadModel]:
    def loads(values: Values, speed: float) -> LoadModel:
        """A yaw moment N as an equivalent rudder angle (Fossen's delta_w): the Nomoto model comes from
        m33 r_dot - N_r r = N_delta delta_s with K = N_delta / (-N_r), T = m33 / (-N_r), so N_delta = K m33 /
        T and delta_w = N / N_delta = N T / (K m33), added to delta_s where it drives the model (not to the
        rudder-rate term T3): first order r_dot += K delta_w / T = N / m33; second order q_dot += K delta_w
        / (T1 T2) = N T / (m33 T1 T2). Sway, surge and roll loads have no state to act on."""
        m33 = yaw_inertia(vessel_id, values)
        _, t1, t2, _, t = constants(values, speed)
        gain = np.zeros((1, 4))
        if _order(values) == 1:
            gain[0, 3] = 1.0 / m33
            return LoadModel(("r",), gain, RHO, 9.81, values["L_pp"], 0.0, windage(vessel_id))
        gain[0, 3] = t / (m33 * t1 * t2)
        return LoadModel(("q",), gain, RHO, 9.81, values["L_pp"], 0.0, windage(vessel_id))

    return loads


def analytic(values: Values, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Table 7.1's transfer functions in state space (the linear part, H(r) = n1 r), delta = -delta_s:
    order 2 in [r, q, psi], order 1 in [r, psi]."""
    K, T1, T2, T3, T = constants(values, speed)
    s1 = (1.0 if K >= 0.0 else -1.0) * values["n1"]
    if _order(values) == 1:
        return np.array([[-s1 / T, 0.0], [1.0, 0.0]]), np.array([-K / T, 0.0])
    t1t2 = T1 * T2
    c = K * T3 / t1t2
    A = np.array([[0.0, 1.0, 0.0], [-s1 / t1t2, -(T1 + T2) / t1t2, 0.0], [1.0, 0.0, 0.0]])
    B = -np.array([c, (K - (T1 + T2) * c) / t1t2, 0.0])
    return A, B


def _vessel(
    vessel_id: str, name: str, description: str, table: ParameterTable, reference: str, hull_style: str
) -> Vessel:
    return Vessel(
        equations=docs.NOMOTO,
        id=vessel_id,
        name=name,
        description=description,
        dof=1,
        source="Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control (2011), 7.2, Table 7.1",
        references=(
            reference,
            "K. Nomoto, T. Taguchi, K. Honda and S. Hirano, On the steering qualities of ships, "
            "Int. Shipbuilding Progress 4, 1957.",
            "T. I. Fossen, Handbook of Marine Craft Hydrodynamics and Motion Control, Wiley 2011, "
            "eqs. (7.46)-(7.60) and Table 7.1.",
        ),
        table=table,
        build=build,
        rhs=rhs,
        channels={"r": 0, "psi": 2, "north": 3, "east": 4},
        state_names=STATE_NAMES,
        lateral_states=lateral_states,
        analytic=analytic,
        hull_style=hull_style,
        loads=_loads(vessel_id),
        min_speed_reason=(
            "Table 7.1's constants are scaled to the speed as K U/u0 and T u0/U (Fossen 7.2.5): at a fifth "
            "of u0 the time constants are 5 times the published ones, and a ship slower than that has no "
            "steerage way (about 3 kn)"
        ),
    )


CARGO = _vessel(
    "nomoto_cargo",
    "Cargo ship, Nomoto model (Fossen Table 7.1)",
    "The Mariner class cargo ship as a course-stable Nomoto model (K = 0.185 1/s, T1 = 118 s, T2 = 7.8 s, "
    "T3 = 18.5 s at 7.7 m/s), second or first order, with Norrbin/Bech's cubic yaw term as an option. "
    "Yaw only: the track is run at the constant approach speed.",
    _table(
        161.0,
        7.7,
        16622.0,
        0.185,
        118.0,
        7.8,
        18.5,
        steering_table(40.0, 5.0, 1.0, "fossen-ch7-vessels.md, Mariner", "The Mariner's (the same ship)."),
    ),
    "M. S. Chislett and J. Strom-Tejsen, Planar motion mechanism tests and full-scale steering and "
    "manoeuvring predictions for a Mariner class vessel, 1965.",
    "cargo",
)

TANKER = _vessel(
    "nomoto_tanker",
    "Fully loaded oil tanker, Nomoto model (Fossen Table 7.1)",
    "A 350 m fully loaded tanker (389 100 dwt) as a course-unstable Nomoto model (K = -0.019 1/s, "
    "T1 = -124.1 s, T2 = 16.4 s, T3 = 46 s at 8.1 m/s): at zero rudder a small yaw rate grows. Second or "
    "first order, with Norrbin/Bech's cubic yaw term as an option. Yaw only.",
    _table(
        350.0,
        8.1,
        389100.0,
        -0.019,
        -124.1,
        16.4,
        46.0,
        steering_table(
            35.0,
            2.33,
            1.0,
            "RudderLab default",
            "Table 7.1 gives none: RudderLab's default, 35 deg and 35 to 30 deg in 28 s (IMO).",
        ),
    ),
    "J. Dyne and P. Tragardh, Simulation of a large tanker, 1975.",
    "tanker",
)
