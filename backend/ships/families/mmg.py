"""The MMG standard method (Yasukawa & Yoshimura 2015), 3 DOF, surge, sway, yaw: family ``mmg``.

KVLCC2 in two definitions: ``kvlcc2_l7``, the 7.00 m tank model whose coefficients Y&Y publish (the KVLCC2
L7 set, as the ``shipmmg`` package ships it, MIT), and ``kvlcc2``, the 320 m ship, Froude-scaled from it
(lengths x lambda = 320 / 7, volumes x lambda^3, speeds and shaft speeds x / sqrt(lambda), times and the
rudder rate likewise; the prime coefficients are the same).

Equations of motion at midships (Y&Y eqs. (4)), state ``[u, v, r, psi, north, east]``, v the sway
velocity at midships, m = rho nabla, I_zG the yaw inertia about the CG at x_G:

    (m + m_x) u_dot - (m + m_y) v r - x_G m r^2 = X_H + X_R + X_P
    (m + m_y) v_dot + x_G m r_dot + (m + m_x) u r = Y_H + Y_R
    (I_zG + x_G^2 m + J_z) r_dot + x_G m (v_dot + u r) = N_H + N_R

with the forces of :mod:`backend.ships.forces.mmg`; m_x, m_y are prime over 1/2 rho L^2 d, J_z over
1/2 rho L^4 d. U = sqrt(u^2 + v^2), beta = asin(-v / U), v' = v / U, r' = r L / U.

Sign: the MMG rudder angle is positive to starboard (the ship then turns to starboard), RudderLab's turns
to port, so the forces take delta_MMG = -delta; the axes are SNAME in both and nothing else is mirrored.
The flow-straightening asymmetry (gamma_R by the sign of beta_R) is a property of the flow, not of the
rudder sign, and stays as it is: a port turn here is Y&Y's port turn.

Propeller speed: the parameter ``n_P`` (rps); at its published value 0 the propeller turns at the
self-propulsion point of the approach speed, where the thrust balances the resistance straight ahead
(closed form, :func:`backend.ships.forces.mmg.self_propulsion_advance_ratio`; 11.85 rps for the model at
1.179 m/s). The 17.95 rps that shipmmg's KVLCC2 examples run at does not balance this coefficient set:
with it the model accelerates from 1.179 to 1.786 m/s (docs/kvlcc2.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from backend.ships import docs
from backend.ships.dynamics import check_finite, check_mass_matrix
from backend.ships.errors import ModelError
from backend.ships.families.base import STEERING, Built, Definition, Family, Model, steering_si, windage_of
from backend.ships.forces import mmg
from backend.ships.jit import compiled
from backend.ships.loads import LoadModel, Windage
from backend.ships.params import Values

STATE_NAMES = ("u", "v", "r", "psi", "north", "east")

# --- layout of P -----------------------------------------------------------------------------------------
LENGTH, Q_X, Q_N, RHO = 3, 4, 5, 6  # L (m), 1/2 rho L d, 1/2 rho L^2 d, rho
MINV = 7  # 9 entries: inverse of the mass matrix over (u, v, r), row-major
M_MY, M_MX, XG_M = 16, 17, 18  # m + m_y, m + m_x, x_G m
PROP = 19  # n (rps), D_P, t_P, w_P0, x'_P, k_0, k_1, k_2
RUD = 27  # A_R, f_alpha, eps, kappa, eta, gamma_R-, gamma_R+, l'_R, t_R, a_H, x_R (m), x_H (m)
HULL = 39  # the 17 prime hull coefficients, mmg.HULL_NAMES order
N_P = HULL + mmg.N_HULL


_MASS_TERMS = (
    (("m + m_x", "m_x"), None, None),
    (None, ("m + m_y", "m_y"), ("x_G m", "x_G")),
    (None, ("x_G m", "x_G"), ("I_zG + x_G^2 m + J_z", "J_z")),
)


def mass_matrix(values: Values) -> np.ndarray:
    """The dimensional mass matrix over (u, v, r) of the equations of motion (module doc)."""
    L, d, rho = values["L_pp"], values["T"], values["rho"]
    q2 = 0.5 * rho * L * L * d
    m, xg = values["m"], values["x_G"]
    return np.array(
        [
            [m + values["m_x"] * q2, 0.0, 0.0],
            [0.0, m + values["m_y"] * q2, xg * m],
            [0.0, xg * m, values["I_zG"] + xg * xg * m + values["J_z"] * q2 * L * L],
        ]
    )


def self_propulsion_speed(values: Values, speed: float) -> float:
    """The propeller speed (rps) that balances the resistance straight ahead at ``speed``."""
    J = mmg.self_propulsion_advance_ratio(
        values["R_0"],
        values["L_pp"],
        values["T"],
        values["D_p"],
        values["t_P"],
        values["w_P0"],
        (values["k_0"], values["k_1"], values["k_2"]),
    )
    if not (math.isfinite(J) and J > 0.0):
        raise ModelError(
            "no propeller speed balances the resistance straight ahead: K_T(J) / J^2 never reaches "
            "R_0' L d / (2 (1 - t_P) (1 - w_P0)^2 D_P^2) (set n_P, or change R_0 or k_0..k_2)",
            field="R_0",
        )
    n = speed * (1.0 - values["w_P0"]) / (J * values["D_p"])
    if not (math.isfinite(n) and n > 0.0):
        raise ModelError(
            f"the self-propulsion propeller speed is {n:g} rps, not a finite positive speed: a size or "
            "coefficient is far outside its physical scale (set n_P)",
            field="R_0",
        )
    return n


def propeller_speed(values: Values, speed: float) -> float:
    """``n_P``, or the self-propulsion point at ``speed`` when it is 0."""
    return values["n_P"] if values["n_P"] > 0.0 else self_propulsion_speed(values, speed)


def build(values: Values, approach_speed: float) -> Built:
    P = np.zeros(N_P)
    P[0:3] = steering_si(values)
    L, d, rho = values["L_pp"], values["T"], values["rho"]
    P[LENGTH], P[Q_X], P[Q_N], P[RHO] = L, 0.5 * rho * L * d, 0.5 * rho * L * L * d, rho
    H = mass_matrix(values)
    check_mass_matrix(H, ("u", "v", "r"), _MASS_TERMS)
    P[MINV : MINV + 9] = np.linalg.inv(H).ravel()
    m = values["m"]
    P[M_MY], P[M_MX], P[XG_M] = H[1, 1], H[0, 0], values["x_G"] * m
    P[PROP : PROP + 8] = (
        propeller_speed(values, approach_speed),
        values["D_p"],
        values["t_P"],
        values["w_P0"],
        values["x_P"],
        values["k_0"],
        values["k_1"],
        values["k_2"],
    )
    P[RUD : RUD + 12] = (
        values["A_R"],
        values["f_alpha"],
        values["epsilon"],
        values["kappa"],
        values["D_p"] / values["H_R"],
        values["gamma_R_minus"],
        values["gamma_R_plus"],
        values["l_R"],
        values["t_R"],
        values["a_H"],
        values["x_R"] * L,
        values["x_H"] * L,
    )
    P[HULL:N_P] = [values[n] for n in mmg.HULL_NAMES]
    x0 = np.zeros(len(STATE_NAMES))
    x0[0] = approach_speed
    check_finite(P, x0)
    return Built(P=P, S=np.zeros((0, 4), dtype=np.int64), x0=x0)


@compiled(nogil=True)
def components(
    u: float, v: float, r: float, delta: float, P: np.ndarray
) -> tuple[float, float, float, float]:
    """(X, Y_H, Y_R, N) (N, N m): the surge force and yaw moment of hull, propeller and rudder, and the side
    force split into the hull's Y_H and the rudder's Y_R = -(1 + a_H) F_N cos(delta_MMG) (a family with roll
    puts them at their own heights, ``mmg4``), at u, v, r and RudderLab rudder ``delta``; ``P`` in this
    module's layout."""
    L = P[LENGTH]
    U = math.sqrt(u * u + v * v)
    beta = math.asin(-v / U)
    vp = v / U
    rp = r * L / U
    xh, yh, nh = mmg.hull_forces(vp, rp, P[HULL:])
    qu = U * U
    n, d_p, t_p, w_p0, x_p = P[PROP], P[PROP + 1], P[PROP + 2], P[PROP + 3], P[PROP + 4]
    w_p = mmg.wake_fraction(beta, rp, w_p0, x_p)
    u_p = u * (1.0 - w_p)
    load = mmg.thrust_load(u_p, n, d_p, P[PROP + 5], P[PROP + 6], P[PROP + 7])
    xp = mmg.propeller_thrust(load, P[RHO], d_p, t_p)
    u_r, v_r = mmg.rudder_inflow(
        u_p, load, U, beta, rp, P[RUD + 2], P[RUD + 3], P[RUD + 4], P[RUD + 5], P[RUD + 6], P[RUD + 7]
    )
    dm = -delta  # the MMG rudder angle: positive to starboard
    fn = mmg.rudder_normal_force(u_r, v_r, dm, P[RHO], P[RUD], P[RUD + 1])
    s, c = math.sin(dm), math.cos(dm)
    a_h = P[RUD + 9]
    X = P[Q_X] * qu * xh + xp - (1.0 - P[RUD + 8]) * fn * s
    y_h = P[Q_X] * qu * yh
    y_r = -(1.0 + a_h) * fn * c
    N = P[Q_N] * qu * nh - (P[RUD + 10] + a_h * P[RUD + 11]) * fn * c
    return X, y_h, y_r, N


@compiled(nogil=True)
def forces(x: np.ndarray, delta: float, P: np.ndarray) -> tuple[float, float, float]:
    """(X, Y, N) (N, N m) of hull, propeller and rudder at state ``x`` and RudderLab rudder ``delta``
    (Y = Y_H + Y_R: equal, bit for bit, to the sum written as one expression)."""
    X, y_h, y_r, N = components(x[0], x[1], x[2], delta, P)
    return X, y_h + y_r, N


@compiled(nogil=True, error_model="numpy")
def rhs(x: np.ndarray, delta: float, P: np.ndarray, S: np.ndarray, dx: np.ndarray, work: np.ndarray) -> None:
    """dx/dt of the MMG model (module doc)."""
    u, v, r, psi = x[0], x[1], x[2], x[3]
    X, Y, N = forces(x, delta, P)
    fx = X + P[M_MY] * v * r + P[XG_M] * r * r
    fy = Y - P[M_MX] * u * r
    fn = N - P[XG_M] * u * r
    mi = P[MINV : MINV + 9]
    dx[0] = mi[0] * fx + mi[1] * fy + mi[2] * fn
    dx[1] = mi[3] * fx + mi[4] * fy + mi[5] * fn
    dx[2] = mi[6] * fx + mi[7] * fy + mi[8] * fn
    dx[3] = r
    dx[4] = u * math.cos(psi) - v * math.sin(psi)
    dx[5] = u * math.sin(psi) + v * math.cos(psi)


def linear_terms(values: Values, speed: float) -> dict[str, float]:
    """The force derivatives of :func:`analytic` about straight running at ``speed`` (N, N m per m/s, rad/s,
    rad), kept apart by where they act: the hull's side force ``yh_v``, ``yh_r``; the rudder's ``yr_v``,
    ``yr_r``, ``yr_d`` (Y_R = -(1 + a_H) F_N cos(delta_MMG)); the yaw moments of both, ``n_v``, ``n_r``,
    ``n_d``; the Coriolis terms ``c_y`` = -(m + m_x) U, ``c_n`` = -x_G m U (per r)."""
    L, d, rho, U = values["L_pp"], values["T"], values["rho"], speed
    q2 = 0.5 * rho * L * L * d
    m, xg = values["m"], values["x_G"]
    n = propeller_speed(values, speed)
    u_p = U * (1.0 - values["w_P0"])
    load = mmg.thrust_load(u_p, n, values["D_p"], values["k_0"], values["k_1"], values["k_2"])
    eta, kappa = values["D_p"] / values["H_R"], values["kappa"]
    a = u_p + kappa * (math.sqrt(max(0.0, u_p * u_p + 8.0 * load / math.pi)) - u_p)
    u_r0 = values["epsilon"] * math.sqrt(max(0.0, eta * a * a + (1.0 - eta) * u_p * u_p))
    gamma = 0.5 * (values["gamma_R_minus"] + values["gamma_R_plus"])
    q_r = 0.5 * rho * values["A_R"] * values["f_alpha"]
    lever_y = 1.0 + values["a_H"]
    lever_n = (values["x_R"] + values["a_H"] * values["x_H"]) * L
    side = q_r * u_r0 * gamma  # dF_N/dv; dF_N/dr = side l'_R L
    l_r = values["l_R"] * L
    hull = 0.5 * rho * L * d * U
    return {
        "yh_v": hull * values["Y_v"],
        "yh_r": hull * L * values["Y_r"],
        "yr_v": -lever_y * side,
        "yr_r": -lever_y * side * l_r,
        "yr_d": lever_y * q_r * u_r0 * u_r0,  # delta_MMG = -delta
        "n_v": hull * L * values["N_v"] - lever_n * side,
        "n_r": hull * L * L * values["N_r"] - lever_n * side * l_r,
        "n_d": lever_n * q_r * u_r0 * u_r0,
        "c_y": -(m + values["m_x"] * q2) * U,
        "c_n": -xg * m * U,
    }


def analytic(values: Values, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The equations linearised by hand about straight running at ``speed``, in z = [v, r, psi].

    Straight ahead the wake's correction has zero slope (exp(-4 beta_P^2)), so u_R keeps its straight-running
    value u_R0 to first order; v_R = -gamma (v + l'_R L r) and F_N = q_R (u_R0^2 delta_MMG - u_R0 v_R),
    q_R = 1/2 rho A_R f_alpha. gamma_R is not differentiable at beta_R = 0 (gamma_R- on one side, gamma_R+ on
    the other); this takes their mean, the slope a central difference sees. With the hull's Y'_v, Y'_r,
    N'_v, N'_r and the Coriolis terms -(m + m_x) U r, -x_G m U r (:func:`linear_terms`):

        [m + m_y, x_G m; x_G m, I_zG + x_G^2 m + J_z] [v_dot; r_dot]
            = [Y_v Y_r; N_v N_r] [v; r] + [Y_d; N_d] delta
    """
    t = linear_terms(values, speed)
    y_v = t["yh_v"] + t["yr_v"]
    y_r = t["yh_r"] + t["yr_r"] + t["c_y"]
    M = mass_matrix(values)[1:, 1:]
    Minv = np.linalg.inv(M)
    A = np.zeros((3, 3))
    A[:2, :2] = Minv @ np.array([[y_v, y_r], [t["n_v"], t["n_r"] + t["c_n"]]])
    A[2, 1] = 1.0
    B = np.zeros(3)
    B[:2] = Minv @ np.array([t["yr_d"], t["n_d"]])
    return A, B


def _loads(windage: Windage) -> Callable[[Values, float], LoadModel]:
    def loads(values: Values, speed: float) -> LoadModel:
        """Wind and wave loads through the inverse of the (constant) mass matrix over (u, v, r); no roll:
        the roll moment is dropped."""
        gain = np.zeros((3, 4))
        gain[:, [0, 1, 3]] = np.linalg.inv(mass_matrix(values))
        return LoadModel(
            targets=("u", "v", "r"),
            gain=gain,
            rho=values["rho"],
            g=9.81,
            length=values["L_pp"],
            roll_stiffness=0.0,
            windage=windage,
            displacement=values["displacement"],
        )

    return loads


PARTICULARS = ("L_pp", "T", "displacement", "x_G", "rho", "m", "I_zG", "U_nom", "D_p", "H_R", "A_R")
PROPELLER = ("k_0", "k_1", "k_2", "t_P", "w_P0", "x_P", "n_P")
RUDDER = ("f_alpha", "epsilon", "kappa", "gamma_R_minus", "gamma_R_plus", "l_R", "t_R", "a_H", "x_H", "x_R")
REQUIRED = (*PARTICULARS, *STEERING, "m_x", "m_y", "J_z", *mmg.HULL_NAMES, *PROPELLER, *RUDDER)
OPTIONAL = ("B", "k_zz")  # the 3D hull's breadth; the radius of gyration, an input of I_zG


def bind(definition: Definition) -> Model:
    windage = windage_of(definition)
    return Model(
        build=build,
        equations=docs.MMG,
        analytic=analytic,
        loads=None if windage is None else _loads(windage),
    )


FAMILY = Family(
    name="mmg",
    title="MMG standard method, 3 DOF, single screw and rudder (Yasukawa & Yoshimura 2015)",
    dof=3,
    rhs=rhs,
    state_names=STATE_NAMES,
    channels={n: i for i, n in enumerate(STATE_NAMES)},
    required=lambda options: REQUIRED,
    bind=bind,
    optional=OPTIONAL,
)
