"""KVLCC2 with the MMG standard method (Yasukawa & Yoshimura 2015): 3 DOF, surge, sway, yaw.

Two vessels of one family: ``kvlcc2_l7``, the 7.00 m tank model whose coefficients Y&Y publish (the KVLCC2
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
from backend.ships.forces import mmg
from backend.ships.jit import compiled
from backend.ships.loads import LoadModel, windage
from backend.ships.params import (
    ANY,
    HULL_ONLY,
    NON_NEGATIVE,
    POSITIVE,
    Parameter,
    ParameterTable,
    Range,
    Values,
)
from backend.ships.vessels.base import Built, Vessel, steering_si, steering_table

YY = "Yasukawa & Yoshimura (2015), KVLCC2 L7"
SHIPMMG = "shipmmg 0.0.11 (MIT), KVLCC2 L7 parameter set"
SOURCE = f"{YY}; {SHIPMMG}"
STEERING_SOURCE = "SIMMAN 2020 case 1.2 (KVLCC2 deep water, trajectories): rudder rate; RudderLab (servo)"
STATE_NAMES = ("u", "v", "r", "psi", "north", "east")
L7 = 7.0  # m, the model's L_pp
FULL = 320.0  # m, the ship's L_pp
U_MODEL = 1.179  # m/s, the model's approach speed (15.5 kn at full scale, Froude-scaled)
RUDDER_RATE_MODEL = 15.68  # deg/s

# --- layout of P -----------------------------------------------------------------------------------------
LENGTH, Q_X, Q_N, RHO = 3, 4, 5, 6  # L (m), 1/2 rho L d, 1/2 rho L^2 d, rho
MINV = 7  # 9 entries: inverse of the mass matrix over (u, v, r), row-major
M_MY, M_MX, XG_M = 16, 17, 18  # m + m_y, m + m_x, x_G m
PROP = 19  # n (rps), D_P, t_P, w_P0, x'_P, k_0, k_1, k_2
RUD = 27  # A_R, f_alpha, eps, kappa, eta, gamma_R-, gamma_R+, l'_R, t_R, a_H, x_R (m), x_H (m)
HULL = 39  # the 17 prime hull coefficients, mmg.HULL_NAMES order
N_P = HULL + mmg.N_HULL


def _p(
    name: str,
    symbol: str,
    value: float,
    unit: str,
    desc: str,
    group: str,
    source: str = SOURCE,
    admissible: Range = ANY,
    unused: str | None = None,
) -> Parameter:
    return Parameter(name, symbol, value, unit, desc, source, group, admissible=admissible, unused=unused)


FRACTION = Range(-math.inf, 1.0, hi_open=True)  # 1 - t and 1 - w divide or multiply: below 1


def _particulars(scale: float) -> tuple[Parameter, ...]:
    """The L7 model's particulars (Y&Y Table 1) times ``scale`` (lambda) in length."""
    lam = scale
    full = lam != 1.0
    how = f" Froude-scaled from the L7 model's {{:g}} {{}} (x lambda = {FULL:g}/{L7:g})." if full else ""

    def s(value: float, power: int, unit: str) -> tuple[float, str]:
        return value * lam**power, how.format(value, unit) if full else ""

    L, t_l = s(L7, 1, "m")
    B, t_b = s(1.27, 1, "m")
    d, t_d = s(0.46, 1, "m")
    vol, t_v = s(3.27, 3, "m^3")
    xg, t_x = s(0.25, 1, "m")
    dp, t_dp = s(0.216, 1, "m")
    hr, t_hr = s(0.345, 1, "m")
    ar, t_ar = s(0.0539, 2, "m^2")
    u0 = U_MODEL * math.sqrt(lam)
    t_u = f" {U_MODEL:g} m/s x sqrt(lambda): 15.5 kn, KVLCC2's service speed." if full else " Fn = 0.142."
    src = f"{SOURCE}; Froude scaling" if full else SOURCE
    return (
        _p(
            "L_pp",
            "L_pp",
            L,
            "m",
            "Length between perpendiculars; the prime system's L." + t_l,
            "particulars",
            src,
            POSITIVE,
        ),
        _p(
            "B",
            "B",
            B,
            "m",
            "Breadth (used by the 3D hull and the wave loads, not by the manoeuvring model)." + t_b,
            "particulars",
            src,
            POSITIVE,
            HULL_ONLY,
        ),
        _p(
            "T",
            "d",
            d,
            "m",
            "Draught, even keel: the MMG prime system's d (forces over 1/2 rho L d U^2); named T as for the "
            "other vessels." + t_d,
            "particulars",
            src,
            POSITIVE,
        ),
        _p("displacement", "∇", vol, "m^3", "Displacement volume." + t_v, "particulars", src, POSITIVE),
        _p(
            "x_G",
            "x_G",
            xg,
            "m",
            "Longitudinal position of the CG, forward of midships." + t_x,
            "particulars",
            src,
        ),
        _p(
            "rho",
            "ρ",
            1025.0,
            "kg/m^3",
            "Water density (shipmmg's default).",
            "particulars",
            SHIPMMG,
            POSITIVE,
        ),
        Parameter(
            "m",
            "m",
            1025.0 * vol,
            "kg",
            "Mass m = rho nabla.",
            src,
            "mass",
            derived=lambda p: p["rho"] * p["displacement"],
            admissible=POSITIVE,
        ),
        _p(
            "k_zz",
            "k_zz/L",
            0.25,
            "1",
            "Yaw radius of gyration over L_pp: I_zG = m (k_zz L)^2 (shipmmg).",
            "mass",
            SHIPMMG,
            POSITIVE,
        ),
        Parameter(
            "I_zG",
            "I_zG",
            1025.0 * vol * (0.25 * L) ** 2,
            "kg m^2",
            "Yaw inertia about the CG, m (k_zz L_pp)^2.",
            SHIPMMG,
            "mass",
            derived=lambda p: p["m"] * (p["k_zz"] * p["L_pp"]) ** 2,
            admissible=POSITIVE,
        ),
        _p(
            "U_nom",
            "U_0",
            u0,
            "m/s",
            "Approach speed of the free-running tests." + t_u,
            "particulars",
            src,
            POSITIVE,
        ),
        _p("D_p", "D_P", dp, "m", "Propeller diameter." + t_dp, "propeller", src, POSITIVE),
        _p("H_R", "H_R", hr, "m", "Rudder span; eta = D_P / H_R." + t_hr, "rudder", src, POSITIVE),
        _p("A_R", "A_R", ar, "m^2", "Rudder profile area (movable part)." + t_ar, "rudder", src, POSITIVE),
    )


_SHAFT = (
    "Propeller speed, rps. 0 (published): the self-propulsion point at the approach speed, where the "
    "thrust balances the resistance straight ahead (root of the K_T balance, computed for each run); "
    "any other value holds the propeller at that speed. shipmmg's KVLCC2 examples run at {pub} rps, "
    "which does not balance this coefficient set (the ship speeds up)."
)


def _coefficients(scale: float) -> tuple[Parameter, ...]:
    """Y&Y's KVLCC2 L7 manoeuvring coefficients (prime: Froude scaling leaves them as they are)."""
    mass = (
        ("m_x", "m'_x", 0.022, "Added mass in surge (prime, / (1/2 rho L^2 d))."),
        ("m_y", "m'_y", 0.223, "Added mass in sway (prime, / (1/2 rho L^2 d))."),
        ("J_z", "J'_z", 0.011, "Added yaw inertia (prime, / (1/2 rho L^4 d))."),
    )
    hull = (
        ("R_0", "R'_0", 0.022, "Resistance coefficient in straight running: X'_H = -R'_0 + ..."),
        ("X_vv", "X'_vv", -0.040, "Hull surge coefficient; multiplies v'^2."),
        ("X_vr", "X'_vr", 0.002, "Hull surge coefficient; multiplies v' r'."),
        ("X_rr", "X'_rr", 0.011, "Hull surge coefficient; multiplies r'^2."),
        ("X_vvvv", "X'_vvvv", 0.771, "Hull surge coefficient; multiplies v'^4."),
        ("Y_v", "Y'_v", -0.315, "Hull sway coefficient; multiplies v'."),
        ("Y_r", "Y'_r", 0.083, "Hull sway coefficient; multiplies r'."),
        ("Y_vvv", "Y'_vvv", -1.607, "Hull sway coefficient; multiplies v'^3."),
        ("Y_vvr", "Y'_vvr", 0.379, "Hull sway coefficient; multiplies v'^2 r'."),
        ("Y_vrr", "Y'_vrr", -0.391, "Hull sway coefficient; multiplies v' r'^2."),
        ("Y_rrr", "Y'_rrr", 0.008, "Hull sway coefficient; multiplies r'^3."),
        ("N_v", "N'_v", -0.137, "Hull yaw coefficient; multiplies v'."),
        ("N_r", "N'_r", -0.049, "Hull yaw coefficient; multiplies r'."),
        ("N_vvv", "N'_vvv", -0.030, "Hull yaw coefficient; multiplies v'^3."),
        ("N_vvr", "N'_vvr", -0.294, "Hull yaw coefficient; multiplies v'^2 r'."),
        ("N_vrr", "N'_vrr", 0.055, "Hull yaw coefficient; multiplies v' r'^2."),
        ("N_rrr", "N'_rrr", -0.013, "Hull yaw coefficient; multiplies r'^3."),
    )
    prop = (
        ("k_0", "k_0", 0.2931, "1", "K_T(J) = k_0 + k_1 J + k_2 J^2: constant term.", ANY),
        ("k_1", "k_1", -0.2753, "1", "K_T(J): linear term.", ANY),
        ("k_2", "k_2", -0.1385, "1", "K_T(J): quadratic term.", ANY),
        ("t_P", "t_P", 0.220, "1", "Thrust deduction factor: X_P = (1 - t_P) T.", FRACTION),
        ("w_P0", "w_P0", 0.40, "1", "Wake fraction at the propeller in straight running.", FRACTION),
        (
            "x_P",
            "x'_P",
            -0.650,
            "1",
            "Effective propeller position over L in beta_P = beta - x'_P r' "
            "(the wake's correction w_P = w_P0 exp(-4 beta_P^2)); shipmmg's value.",
            ANY,
        ),
    )
    rudder = (
        (
            "f_alpha",
            "f_α",
            2.747,
            "Rudder lift gradient coefficient: F_N = 1/2 rho A_R f_alpha U_R^2 sin(alpha_R).",
            ANY,
        ),
        (
            "epsilon",
            "ε",
            1.09,
            "Ratio of the wake fractions at rudder and propeller: u_R = eps u (1 - w_P) sqrt(...).",
            POSITIVE,
        ),
        ("kappa", "κ", 0.50, "Experimental constant of the propeller-accelerated inflow u_R.", ANY),
        (
            "gamma_R_minus",
            "γ_R-",
            0.395,
            "Flow-straightening coefficient for beta_R < 0: v_R = U gamma_R beta_R.",
            ANY,
        ),
        ("gamma_R_plus", "γ_R+", 0.640, "Flow-straightening coefficient for beta_R > 0.", ANY),
        ("l_R", "l'_R", -0.710, "Effective rudder position over L in beta_R = beta - l'_R r'.", ANY),
        ("t_R", "t_R", 0.387, "Steering resistance deduction factor: X_R = -(1 - t_R) F_N sin(delta).", ANY),
        ("a_H", "a_H", 0.312, "Rudder force increase factor: Y_R = -(1 + a_H) F_N cos(delta).", ANY),
        ("x_H", "x'_H", -0.464, "Position over L of the hull's lateral force induced by steering.", ANY),
        ("x_R", "x'_R", -0.500, "Rudder position over L: N_R = -(x_R + a_H x_H) F_N cos(delta).", ANY),
    )
    out: list[Parameter] = [_p(n, s, v, "1", d, "added_mass") for n, s, v, d in mass]
    for name, symbol, value, desc in hull:
        group = "resistance" if name == "R_0" else "hydrodynamic"
        out.append(_p(name, symbol, value, "1", f"{desc} (prime)", group))
    out += [_p(n, s, v, u, d, "propeller", admissible=a) for n, s, v, u, d, a in prop]
    out += [_p(n, s, v, "1", d, "rudder", admissible=a) for n, s, v, d, a in rudder]
    published = 17.95 / math.sqrt(scale)
    out.append(
        Parameter(
            "n_P",
            "n_P",
            0.0,
            "1/s",
            _SHAFT.format(pub=f"{published:.4g}"),
            f"RudderLab (self-propulsion); {SHIPMMG} for the {published:.4g} rps",
            "propeller",
            admissible=NON_NEGATIVE,
            # a factor on 0 would silently leave the propeller at the self-propulsion point: refused
            zero_means="the self-propulsion point of the approach speed",
        )
    )
    return tuple(out)


def _table(scale: float) -> ParameterTable:
    rate = RUDDER_RATE_MODEL / math.sqrt(scale)
    servo = 0.1 * math.sqrt(scale)
    note = (
        f"35 deg limit and {RUDDER_RATE_MODEL:g} deg/s at model scale, 2.32 deg/s at full scale (the "
        f"SIMMAN KVLCC2 free-running cases; {RUDDER_RATE_MODEL:g} / sqrt(lambda) here); the servo time "
        "constant is RudderLab's choice (the sources give a rate-limited rudder), 0.1 s at model scale, "
        "Froude-scaled."
    )
    steering = steering_table(35.0, rate, servo, STEERING_SOURCE, note)
    return ParameterTable((*_particulars(scale), *steering, *_coefficients(scale)))


TABLE_L7 = _table(1.0)
TABLE_FULL = _table(FULL / L7)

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
def forces(x: np.ndarray, delta: float, P: np.ndarray) -> tuple[float, float, float]:
    """(X, Y, N) (N, N m) of hull, propeller and rudder at state ``x`` and RudderLab rudder ``delta``."""
    u, v, r = x[0], x[1], x[2]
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
    Y = P[Q_X] * qu * yh - (1.0 + a_h) * fn * c
    N = P[Q_N] * qu * nh - (P[RUD + 10] + a_h * P[RUD + 11]) * fn * c
    return X, Y, N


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


def analytic(values: Values, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The equations linearised by hand about straight running at ``speed``, in z = [v, r, psi].

    Straight ahead the wake's correction has zero slope (exp(-4 beta_P^2)), so u_R keeps its straight-running
    value u_R0 to first order; v_R = -gamma (v + l'_R L r) and F_N = q_R (u_R0^2 delta_MMG - u_R0 v_R),
    q_R = 1/2 rho A_R f_alpha. gamma_R is not differentiable at beta_R = 0 (gamma_R- on one side, gamma_R+ on
    the other); this takes their mean, the slope a central difference sees. With the hull's Y'_v, Y'_r,
    N'_v, N'_r and the Coriolis terms -(m + m_x) U r, -x_G m U r:

        [m + m_y, x_G m; x_G m, I_zG + x_G^2 m + J_z] [v_dot; r_dot]
            = [Y_v Y_r; N_v N_r] [v; r] + [Y_d; N_d] delta
    """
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
    y_v = hull * values["Y_v"] - lever_y * side
    y_r = hull * L * values["Y_r"] - lever_y * side * l_r - (m + values["m_x"] * q2) * U
    n_v = hull * L * values["N_v"] - lever_n * side
    n_r = hull * L * L * values["N_r"] - lever_n * side * l_r - xg * m * U
    y_d, n_d = lever_y * q_r * u_r0 * u_r0, lever_n * q_r * u_r0 * u_r0  # delta_MMG = -delta
    M = mass_matrix(values)[1:, 1:]
    Minv = np.linalg.inv(M)
    A = np.zeros((3, 3))
    A[:2, :2] = Minv @ np.array([[y_v, y_r], [n_v, n_r]])
    A[2, 1] = 1.0
    B = np.zeros(3)
    B[:2] = Minv @ np.array([y_d, n_d])
    return A, B


def _loads(vessel_id: str) -> Callable[[Values, float], LoadModel]:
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
            windage=windage(vessel_id),
            displacement=values["displacement"],
        )

    return loads


REFERENCES = (
    "H. Yasukawa and Y. Yoshimura, Introduction of MMG standard method for ship maneuvering predictions, "
    "J. Mar. Sci. Technol. 20 (2015) 37-52, doi:10.1007/s00773-014-0293-y (the model and the KVLCC2 L7 "
    "coefficients).",
    "T. Mitsuyuki et al., shipmmg: a Python package of ship maneuvering simulation, version 0.0.11, MIT "
    "licence (the KVLCC2 L7 parameter set as used here; the independent oracle of the tests).",
    "SIMMAN 2008 / 2014 workshops on verification and validation of ship manoeuvring simulation methods: "
    "KVLCC2 free-running tests (MARIN, HSVA); docs/kvlcc2.md.",
)
NOTES = (
    "MMG standard method (Yasukawa & Yoshimura 2015), 3 DOF: no roll.",
    "n_P = 0 (published) runs the propeller at the self-propulsion point of the approach speed.",
    "Positive rudder turns to port (RudderLab's convention); the MMG sources' positive rudder is starboard.",
)


def _vessel(vessel_id: str, name: str, description: str, table: ParameterTable) -> Vessel:
    loads = _loads(vessel_id)
    return Vessel(
        equations=docs.MMG,
        id=vessel_id,
        name=name,
        description=description,
        dof=3,
        source="Yasukawa & Yoshimura (2015), MMG standard method, KVLCC2 L7; shipmmg (MIT)",
        references=REFERENCES,
        table=table,
        build=build,
        rhs=rhs,
        channels={n: i for i, n in enumerate(STATE_NAMES)},
        state_names=STATE_NAMES,
        hull_style="tanker",
        notes=NOTES,
        analytic=analytic,
        loads=loads,
        min_speed_reason=(
            "the MMG standard method is a model of a ship under way: hull forces in v' = v/U and r' = rL/U, "
            "the propeller at its advance ratio; below a fifth of the test speed (3 kn at full scale, "
            "Froude-scaled for the tank model) a ship has no steerage way"
        ),
    )


L7_VESSEL = _vessel(
    "kvlcc2_l7",
    "KVLCC2 tank model L7 (MMG standard method)",
    "The 7.00 m model (scale 1:45.7) of KVLCC2, KRISO's 320 m very large crude carrier, in the MMG "
    "standard method of Yasukawa & Yoshimura (2015) with their captive-test coefficients: hull, propeller "
    "and rudder forces in 3 DOF. Approach speed 1.179 m/s (Fn 0.142).",
    TABLE_L7,
)
FULL_VESSEL = _vessel(
    "kvlcc2",
    "KVLCC2 very large crude carrier (MMG standard method)",
    "KVLCC2, the 320 m very large crude carrier of the SIMMAN workshops, in the MMG standard method of "
    "Yasukawa & Yoshimura (2015): the L7 model's coefficients Froude-scaled to full scale (no scale "
    "effects). Approach speed 15.5 kn (7.97 m/s).",
    TABLE_FULL,
)
