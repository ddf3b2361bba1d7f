"""The MMG standard method's force components (Yasukawa & Yoshimura 2015), as pure compiled functions.

Hull, propeller and rudder of a single-screw, single-rudder ship in 3 DOF, in the MMG convention: axes at
midships (x forward, y starboard), the drift angle beta = asin(-v_m / U) (v_m the sway velocity at
midships), v' = v_m / U, r' = r L / U, and the rudder angle delta > 0 to starboard (F_N > 0 then pushes
the stern to port: the ship turns to starboard). The vessel module converts RudderLab's rudder sign.

    hull:       X_H = 1/2 rho L d U^2 (-R_0' + X'_vv v'^2 + X'_vr v' r' + X'_rr r'^2 + X'_vvvv v'^4)
                Y_H = 1/2 rho L d U^2 (Y'_v v' + Y'_r r' + Y'_vvv v'^3 + Y'_vvr v'^2 r' + Y'_vrr v' r'^2
                                       + Y'_rrr r'^3)
                N_H = 1/2 rho L^2 d U^2 (N'_v v' + ... the same monomials)
    propeller:  X_P = (1 - t_P) rho n^2 D_P^4 K_T(J),  K_T = k_0 + k_1 J + k_2 J^2,
                J = u (1 - w_P) / (n D_P),  w_P = w_P0 exp(-4 beta_P^2),  beta_P = beta - x'_P r'
    rudder:     u_R = eps u (1 - w_P) sqrt(eta {1 + kappa (sqrt(1 + 8 K_T / (pi J^2)) - 1)}^2 + 1 - eta)
                v_R = U gamma_R beta_R,  beta_R = beta - l'_R r',  gamma_R by the sign of beta_R
                F_N = 1/2 rho A_R f_alpha (u_R^2 + v_R^2) sin(delta - atan(v_R / u_R))
                X_R = -(1 - t_R) F_N sin(delta),  Y_R = -(1 + a_H) F_N cos(delta),
                N_R = -(x_R + a_H x_H) F_N cos(delta)

The propeller terms are written with u_P = u (1 - w_P) and the product K_T n^2 D_P^2 = k_0 n^2 D_P^2 +
k_1 n D_P u_P + k_2 u_P^2, which equals the formulas above for n > 0 and u_P >= 0 and stays finite at
J = 0 (n D_P / u_P = 0) and n = 0 (the formula's J is then infinite).
"""

from __future__ import annotations

import math

import numpy as np

from backend.ships.jit import compiled

# --- layout of the hull coefficient block (prime): X, then Y and N over the same six monomials ----------
R_0, X_VV, X_VR, X_RR, X_VVVV = range(5)
Y0 = 5  # Y'_v, Y'_r, Y'_vvv, Y'_vvr, Y'_vrr, Y'_rrr
N0 = 11  # N'_v, ... in the same order
N_HULL = 17
HULL_NAMES = (
    "R_0",
    "X_vv",
    "X_vr",
    "X_rr",
    "X_vvvv",
    "Y_v",
    "Y_r",
    "Y_vvv",
    "Y_vvr",
    "Y_vrr",
    "Y_rrr",
    "N_v",
    "N_r",
    "N_vvv",
    "N_vvr",
    "N_vrr",
    "N_rrr",
)


@compiled(nogil=True)
def hull_forces(vp: float, rp: float, c: np.ndarray) -> tuple[float, float, float]:
    """(X'_H, Y'_H, N'_H) at v', r' from the coefficient block ``c`` (:data:`HULL_NAMES` order).

    X'_H and Y'_H multiply 1/2 rho L d U^2, N'_H multiplies 1/2 rho L^2 d U^2."""
    vv = vp * vp
    rr = rp * rp
    x = -c[R_0] + c[X_VV] * vv + c[X_VR] * vp * rp + c[X_RR] * rr + c[X_VVVV] * vv * vv
    y = (
        c[Y0] * vp
        + c[Y0 + 1] * rp
        + c[Y0 + 2] * vv * vp
        + c[Y0 + 3] * vv * rp
        + c[Y0 + 4] * vp * rr
        + c[Y0 + 5] * rr * rp
    )
    n = (
        c[N0] * vp
        + c[N0 + 1] * rp
        + c[N0 + 2] * vv * vp
        + c[N0 + 3] * vv * rp
        + c[N0 + 4] * vp * rr
        + c[N0 + 5] * rr * rp
    )
    return x, y, n


@compiled(nogil=True)
def wake_fraction(beta: float, rp: float, w_p0: float, x_p: float) -> float:
    """w_P = w_P0 exp(-4 beta_P^2), beta_P = beta - x'_P r' (the wake's sway/yaw correction)."""
    beta_p = beta - x_p * rp
    return w_p0 * math.exp(-4.0 * beta_p * beta_p)


@compiled(nogil=True)
def thrust_load(u_p: float, n: float, d_p: float, k0: float, k1: float, k2: float) -> float:
    """K_T(J) n^2 D_P^2 (m^2/s^2) with J = u_P / (n D_P): k_0 n^2 D_P^2 + k_1 n D_P u_P + k_2 u_P^2."""
    nd = n * d_p
    return k0 * nd * nd + k1 * nd * u_p + k2 * u_p * u_p


@compiled(nogil=True)
def propeller_thrust(load: float, rho: float, d_p: float, t_p: float) -> float:
    """X_P = (1 - t_P) rho n^2 D_P^4 K_T (N) from :func:`thrust_load`."""
    return (1.0 - t_p) * rho * d_p * d_p * load


@compiled(nogil=True)
def rudder_inflow(
    u_p: float,
    load: float,
    big_u: float,
    beta: float,
    rp: float,
    eps: float,
    kappa: float,
    eta: float,
    gamma_minus: float,
    gamma_plus: float,
    l_r: float,
) -> tuple[float, float]:
    """(u_R, v_R) (m/s): the propeller-accelerated axial inflow and the flow-straightened lateral one.

    u_R = eps sqrt(eta (u_P + kappa (sqrt(u_P^2 + 8 K_T n^2 D_P^2 / pi) - u_P))^2 + (1 - eta) u_P^2), which
    is Y&Y's u_R for u_P >= 0 (u_P sqrt(1 + 8 K_T / (pi J^2)) = sqrt(u_P^2 + 8 K_T n^2 D_P^2 / pi));
    v_R = U gamma_R beta_R with gamma_R = ``gamma_minus`` for beta_R < 0, else ``gamma_plus``."""
    slip = math.sqrt(max(0.0, u_p * u_p + 8.0 * load / math.pi))
    a = u_p + kappa * (slip - u_p)
    u_r = eps * math.sqrt(max(0.0, eta * a * a + (1.0 - eta) * u_p * u_p))
    beta_r = beta - l_r * rp
    gamma = gamma_minus if beta_r < 0.0 else gamma_plus
    return u_r, big_u * gamma * beta_r


@compiled(nogil=True)
def rudder_normal_force(
    u_r: float, v_r: float, delta: float, rho: float, a_r: float, f_alpha: float
) -> float:
    """F_N = 1/2 rho A_R f_alpha U_R^2 sin(alpha_R), alpha_R = delta - atan2(v_R, u_R) (N)."""
    alpha = delta - math.atan2(v_r, u_r)
    return 0.5 * rho * a_r * f_alpha * (u_r * u_r + v_r * v_r) * math.sin(alpha)


def self_propulsion_advance_ratio(
    r_0: float, length: float, draught: float, d_p: float, t_p: float, w_p0: float, k: tuple[float, ...]
) -> float:
    """The advance ratio J at which the propeller balances the resistance in straight running, or nan.

    Straight ahead (v = r = 0, delta = 0: no rudder drag) X_H + X_P = 0 is
    (1 - t_P) K_T(J) / J^2 (1 - w_P0)^2 D_P^2 = R_0' L d / 2, a quadratic in x = 1/J:
    k_0 x^2 + k_1 x + k_2 - C = 0 with C = R_0' L d / (2 (1 - t_P) (1 - w_P0)^2 D_P^2); its positive root
    (the one where K_T falls with J). The shaft speed is then n = u (1 - w_P0) / (J D_P) at any speed u."""
    k0, k1, k2 = k
    try:  # products and quotients: a float power or division of extreme admissible values would raise
        wake = (1.0 - w_p0) * (1.0 - w_p0)
        c = r_0 * length * draught / (2.0 * (1.0 - t_p) * wake * d_p * d_p)
        disc = k1 * k1 - 4.0 * k0 * (k2 - c)
        if not (k0 > 0.0 and disc >= 0.0 and math.isfinite(disc)):
            return math.nan
        x = (-k1 + math.sqrt(disc)) / (2.0 * k0)
        j = 1.0 / x if x > 0.0 else math.nan
        # k_0 = 5e-324 overflows x to inf, and J to 0: no propeller speed either way
        return j if math.isfinite(j) and j > 0.0 else math.nan
    except (ZeroDivisionError, OverflowError):
        return math.nan
