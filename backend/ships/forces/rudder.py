"""Physical rudder/fin lift model, P&B sections 5.1-5.2, eqs. (30)-(40)."""

from __future__ import annotations

import math

import numpy as np

from backend.ships.jit import compiled


@compiled(nogil=True)
def fin_force(delta_attack: float, f_max: float, delta_stall: float) -> float:
    """Normal force magnitude of eq. (30): f_max sin(pi/2 a/a_stall) below stall, f_max sign(a) beyond.

    ``f_max`` is 1/2 rho C_L A_r V_av^2 (N).
    """
    if abs(delta_attack) < delta_stall:
        return f_max * math.sin(0.5 * math.pi * delta_attack / delta_stall)
    return f_max if delta_attack > 0.0 else -f_max


@compiled(nogil=True)
def add_fin_forces(
    u: float,
    v: float,
    r: float,
    delta: float,
    sin_delta: float,
    cos_delta: float,
    lever: np.ndarray,
    cos_tilt: float,
    sin_tilt: float,
    f_max: float,
    delta_stall: float,
    out: np.ndarray,
) -> None:
    """Add one fin's X, Y, K, N (SI) to ``out``.

    Parameters
    ----------
    u, v, r : surge (m/s), sway (m/s), yaw rate (rad/s).
    delta : fin angle (rad), delta > 0 gives Y > 0 (port turn for a rudder behind the CG); sin_delta and
        cos_delta are its sine and cosine (computed once for all fins).
    lever : (3,) CP - CG (m), body axes: the flow angle (31) and the moments (40) use it.
    cos_tilt, sin_tilt : of the tilt angle theta_tilt about lambda = [1, 0, 0], eq. (38) as printed
        (-sin theta S(lambda)).
    f_max : 1/2 rho C_L A_r V_av^2 (N); delta_stall : stall angle (rad).
    """
    flow = math.atan2(v + lever[0] * r, u)  # eq. (31); atan2 keeps the sign for u > 0 and is finite at u=0
    force = fin_force(delta - flow, f_max, delta_stall)
    xf = -force * sin_delta  # eq. (36)
    yf = force * cos_delta
    # eq. (37)-(39) with lambda = e_x: Rot = [[1, 0, 0], [0, c, s], [0, -s, c]]
    x = xf
    y = cos_tilt * yf
    z = -sin_tilt * yf
    out[0] += x
    out[1] += y
    out[2] += lever[1] * z - lever[2] * y  # eq. (40): (CP - CG) x F, x component
    out[3] += lever[0] * y - lever[1] * x  # z component
