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


@compiled(nogil=True, inline="always")
def fin_normal_force(
    u: float, v: float, r: float, delta: float, lever_x: float, f_max: float, delta_stall: float
) -> float:
    """Normal force (N) of a fin at ``lever_x`` (m, CP - CG) and angle ``delta`` (rad): the flow angle of
    eq. (31) (atan2 keeps the sign for u > 0 and is finite at u = 0) and eq. (30) at the attack angle.
    ``f_max`` is 1/2 rho C_L A_r V_av^2 (N), ``delta_stall`` the stall angle (rad)."""
    flow = math.atan2(v + lever_x * r, u)
    return fin_force(delta - flow, f_max, delta_stall)


@compiled(nogil=True, inline="always")
def add_fin_forces(
    force: float,
    sin_delta: float,
    cos_delta: float,
    lever: np.ndarray,
    cos_tilt: float,
    sin_tilt: float,
    out: np.ndarray,
) -> None:
    """Add the X, Y, K, N (SI) of a fin's normal force ``force`` (N, :func:`fin_normal_force`) to ``out``.

    Parameters
    ----------
    force : the normal force (N); delta > 0 gives Y > 0 (port turn for a rudder behind the CG).
    sin_delta, cos_delta : of the fin angle (computed once for all fins).
    lever : (3,) CP - CG (m), body axes: the moments (40) use it.
    cos_tilt, sin_tilt : of the tilt angle theta_tilt about lambda = [1, 0, 0], eq. (38) as printed
        (-sin theta S(lambda)).
    """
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
