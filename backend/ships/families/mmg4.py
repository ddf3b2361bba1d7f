"""The MMG standard method with a roll DOF (surge, sway, roll, yaw): family ``mmg4``, after Yasukawa, Sakuno
& Yoshimura (2019), "Practical maneuvering simulation method of ships considering the roll-coupling
effect", J. Mar. Sci. Technol. 24, 1280-1296.

The surge, sway and yaw equations and every force are the ``mmg`` family's (``families/mmg.py``, the
forces of :mod:`backend.ships.forces.mmg` through :func:`backend.ships.families.mmg.components`: nothing is
copied, and the P layout is ``mmg``'s with a roll block after it). Roll adds the heel moments of the hull's
and the rudder's side forces at their heights, a linear roll damping and the restoring moment:

    (I_xx + J_xx) p_dot = K_H + K_R - K_p p + K_rest(phi)
    K_H = -z_H Y_H,   K_R = -z_R Y_R = (1 + a_H) z_R F_N cos(delta_MMG)
    K_rest = -rho g nabla (GM + BM tan^2(phi) / 2) sin(phi)   (forces/restoring.py, P&B eq. (20))

The origin of the body axes is at midships, at the height of the CG (x forward, y starboard, z down:
SNAME), so z_G = 0 and the rigid body's inertia terms m z_G (v_dot + u r) of Yasukawa et al.'s roll
equation vanish; z_H and z_R are the depths of the hull's and the rudder's side forces below the CG
(> 0 below it). A force Y to starboard at depth z has the roll moment K = -z Y. The added-mass and
Coriolis forces of the sway equation act at the CG's height (no roll moment of their own), and the roll
inertia I_xx + J_xx is one number (no added-mass coupling of sway and roll).

Sign: the MMG rudder angle is positive to starboard, RudderLab's to port; ``mmg.components`` converts it
(delta_MMG = -delta). Y_R as Yasukawa & Yoshimura (2015) write it, -(1 + a_H) F_N cos(delta), so the
rudder's heel moment is -z_R Y_R = +(1 + a_H) z_R F_N cos(delta): a rudder below the CG pushing the stern
to starboard heels the ship to port (phi < 0) at first, and in the steady turn to port that follows the
hull's side force to port, below the CG, heels it outward to starboard (phi > 0), as the ``son_nomoto`` and
``rpmm4`` ships do.

Kinematics as the other 4-DOF families: phi_dot = p, psi_dot = r cos(phi), the track with v cos(phi).
State ``[u, v, p, r, phi, psi, north, east]`` (SI, rad), son_nomoto's order without the shaft speed.

Not in it (docs/own-ship.md, "The roll DOF"): the roll-dependent hull forces Y_phi, N_phi, K_phi (the
roll-coupling derivatives of Yasukawa et al. 2019's captive tests), the roll rate's hull forces (Y_p,
N_p), a nonlinear roll damping; the heights are estimates.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from backend.ships import docs
from backend.ships.dynamics import check_finite
from backend.ships.families import mmg
from backend.ships.families.base import Built, Definition, Family, Model, windage_of
from backend.ships.forces.restoring import restoring_moment_sc
from backend.ships.jit import compiled
from backend.ships.loads import LoadModel, Windage
from backend.ships.params import Values

STATE_NAMES = ("u", "v", "p", "r", "phi", "psi", "north", "east")

# --- layout of P: mmg's, then the roll block --------------------------------------------------------------
ROLL = mmg.N_P
Z_H, Z_R, INV_IXX, K_P, RHO_G_DISP, GM, BM = range(ROLL, ROLL + 7)
N_P = ROLL + 7

# the roll parameters, after mmg's (the order of a table: a derived one reads those before it)
ROLL_NAMES = ("g", "GM", "KG", "BM", "T_roll", "zeta_roll", "I_xx", "K_p", "z_H", "z_R")


def roll_inertia(values: Values) -> float:
    """I_xx + J_xx (kg m^2), the parameter ``I_xx``."""
    return float(values["I_xx"])


def lateral_mass(values: Values) -> np.ndarray:
    """The dimensional mass matrix over (v, p, r): mmg's sway-yaw block, the roll inertia uncoupled."""
    M = mmg.mass_matrix(values)
    out = np.zeros((3, 3))
    out[np.ix_([0, 2], [0, 2])] = M[1:, 1:]
    out[1, 1] = roll_inertia(values)
    return out


def build(values: Values, approach_speed: float) -> Built:
    base = mmg.build(values, approach_speed)
    P = np.zeros(N_P)
    P[:ROLL] = base.P
    P[Z_H], P[Z_R] = values["z_H"], values["z_R"]
    P[INV_IXX] = 1.0 / roll_inertia(values)
    P[K_P] = values["K_p"]
    P[RHO_G_DISP] = values["rho"] * values["g"] * values["displacement"]
    P[GM], P[BM] = values["GM"], values["BM"]
    x0 = np.zeros(len(STATE_NAMES))
    x0[0] = approach_speed
    check_finite(P, x0)
    return Built(P=P, S=base.S, x0=x0)


@compiled(nogil=True, error_model="numpy")
def rhs(x: np.ndarray, delta: float, P: np.ndarray, S: np.ndarray, dx: np.ndarray, work: np.ndarray) -> None:
    """dx/dt of the MMG model with roll (module doc)."""
    u, v, p, r, phi, psi = x[0], x[1], x[2], x[3], x[4], x[5]
    X, y_h, y_r, N = mmg.components(u, v, r, delta, P)
    fx = X + P[mmg.M_MY] * v * r + P[mmg.XG_M] * r * r
    fy = y_h + y_r - P[mmg.M_MX] * u * r
    fn = N - P[mmg.XG_M] * u * r
    mi = P[mmg.MINV : mmg.MINV + 9]
    sphi, cphi = math.sin(phi), math.cos(phi)
    k = (
        -P[Z_H] * y_h
        - P[Z_R] * y_r
        - P[K_P] * p
        + restoring_moment_sc(sphi, cphi, P[RHO_G_DISP], P[GM], P[BM])
    )
    dx[0] = mi[0] * fx + mi[1] * fy + mi[2] * fn
    dx[1] = mi[3] * fx + mi[4] * fy + mi[5] * fn
    dx[2] = k * P[INV_IXX]
    dx[3] = mi[6] * fx + mi[7] * fy + mi[8] * fn
    dx[4] = p
    dx[5] = r * cphi
    dx[6] = u * math.cos(psi) - v * math.sin(psi) * cphi
    dx[7] = u * math.sin(psi) + v * math.cos(psi) * cphi


def analytic(values: Values, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The equations linearised by hand about straight running, in z = [v, p, r, phi, psi]: mmg's sway and
    yaw rows (:func:`backend.ships.families.mmg.analytic`, which roll does not enter to first order: no
    Y_phi, N_phi and cos(phi) = 1 - phi^2/2) and the roll row

        (I_xx + J_xx) p_dot = -z_H (Y_H,v v + Y_H,r r) - z_R (Y_R,v v + Y_R,r r + Y_R,delta delta)
                              - K_p p - rho g nabla GM phi
    """
    t = mmg.linear_terms(values, speed)
    a3, b3 = mmg.analytic(values, speed)  # in [v, r, psi]
    z_h, z_r = values["z_H"], values["z_R"]
    inv_i = 1.0 / roll_inertia(values)
    A = np.zeros((5, 5))
    B = np.zeros(5)
    v, p, r, phi, psi = range(5)
    for i, row in ((0, v), (1, r)):
        A[row, v], A[row, r] = a3[i, 0], a3[i, 1]
        B[row] = b3[i]
    A[p, v] = -(z_h * t["yh_v"] + z_r * t["yr_v"]) * inv_i
    A[p, r] = -(z_h * t["yh_r"] + z_r * t["yr_r"]) * inv_i
    A[p, p] = -values["K_p"] * inv_i
    A[p, phi] = -values["rho"] * values["g"] * values["displacement"] * values["GM"] * inv_i
    B[p] = -z_r * t["yr_d"] * inv_i
    A[phi, p] = 1.0
    A[psi, r] = 1.0
    return A, B


def _loads(windage: Windage) -> Callable[[Values, float], LoadModel]:
    def loads(values: Values, speed: float) -> LoadModel:
        """Wind and wave loads through the inverse of the constant mass matrix: mmg's over (u, v, r) and
        1 / (I_xx + J_xx) in roll; the roll stiffness rho g nabla GM (the restoring moment's slope)."""
        gain = np.zeros((4, 4))
        uvr = [0, 1, 3]
        gain[np.ix_(uvr, uvr)] = np.linalg.inv(mmg.mass_matrix(values))
        gain[2, 2] = 1.0 / roll_inertia(values)
        return LoadModel(
            targets=("u", "v", "p", "r"),
            gain=gain,
            rho=values["rho"],
            g=values["g"],
            length=values["L_pp"],
            roll_stiffness=values["rho"] * values["g"] * values["displacement"] * values["GM"],
            windage=windage,
            displacement=values["displacement"],
        )

    return loads


REQUIRED = (*mmg.REQUIRED, *ROLL_NAMES)
OPTIONAL = mmg.OPTIONAL


def bind(definition: Definition) -> Model:
    windage = windage_of(definition)
    return Model(
        build=build,
        equations=docs.MMG4,
        lateral_mass=lateral_mass,
        analytic=analytic,
        loads=None if windage is None else _loads(windage),
    )


FAMILY = Family(
    name="mmg4",
    title="MMG with roll, 4 DOF (Yasukawa & Yoshimura 2015; roll after Yasukawa, Sakuno & Yoshimura 2019)",
    dof=4,
    rhs=rhs,
    state_names=STATE_NAMES,
    channels={n: i for i, n in enumerate(STATE_NAMES)},
    required=lambda options: REQUIRED,
    bind=bind,
    optional=OPTIONAL,
)
