"""Roll restoring moment, P&B eq. (20): K = -rho g nabla Gz(phi), Gz = (GM + BM/2 tan^2 phi) sin phi."""

from __future__ import annotations

import math

from backend.ships.jit import compiled


@compiled(nogil=True)
def restoring_moment(phi: float, rho_g_disp: float, gm: float, bm: float) -> float:
    """Restoring roll moment (N m) at heel ``phi`` (rad): -rho g nabla (GM + BM tan^2(phi) / 2) sin(phi).

    The tan^2 term is the wall-sided correction of eq. (20); dK/dphi at 0 is -rho g nabla GM.
    """
    t = math.tan(phi)
    return -rho_g_disp * (gm + 0.5 * bm * t * t) * math.sin(phi)


@compiled(nogil=True, inline="always")
def restoring_moment_sc(sin_phi: float, cos_phi: float, rho_g_disp: float, gm: float, bm: float) -> float:
    """:func:`restoring_moment` from the heel's sine and cosine (tan = sin / cos), which the equations of
    motion compute anyway: one transcendental call fewer per evaluation; equal to round-off."""
    t = sin_phi / cos_phi
    return -rho_g_disp * (gm + 0.5 * bm * t * t) * sin_phi
