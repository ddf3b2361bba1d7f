"""The equations each vessel's model integrates, as documentation: LaTeX lines with the equation of their
source. Data only (no physics runs from here); ``GET /vessels/{id}`` serves them with the vessel, and the
dashboard's Model tab renders them. Each family (``backend/ships/families``) lists its own
(``Vessel.equations``)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Equation:
    title: str
    latex: tuple[str, ...]  # one displayed line each (a renderer need not break a long line)
    source: str


STEERING = Equation(
    "Steering machine: rate and angle limited servo",
    (
        r"\dot{δ} = \operatorname{sat}_{\dot{δ}_{\mathrm{max}}}"
        r"\left(\frac{\operatorname{sat}_{δ_{\mathrm{max}}}(δ_c) - δ}{T_δ}\right)",
    ),
    "P&B section 6 (van Amerongen)",
)
KINEMATICS_4DOF = Equation(
    "Kinematics: heel, heading and the track over ground",
    (
        r"\dot{φ} = p, \quad \dot{ψ} = r \cos φ",
        r"\dot{x}_N = u \cos ψ - v \sin ψ \cos φ",
        r"\dot{y}_E = u \sin ψ + v \cos ψ \cos φ",
    ),
    "P&B eq. (10)",
)
RESTORING = Equation(
    "Roll restoring moment",
    (r"K_{\mathrm{rest}} = -ρ g ∇ \left(\mathrm{GM} + \frac{1}{2} \mathrm{BM} \tan^2 φ\right) \sin φ",),
    "P&B eq. (20)",
)
HULL_SERIES = Equation(
    "Hull forces: each coefficient multiplies the monomial its name spells",
    (
        r"\mathbf{τ}_{\mathrm{hyd}} = \sum_k c_k \, m_k(u, v, p, r, φ, δ)",
        r"\text{e.g.} \quad N_{v|r|} \, v|r|, \quad Y_{δδδu} \, δ^3 u",
    ),
    "docs/model.md, backend/ships/terms.py",
)
RPMM = (
    Equation(
        "Rigid body with added mass in surge, sway, roll and yaw",
        (
            r"\mathbf{H} \, \dot{\mathbf{ν}} = \mathbf{τ}_{\mathrm{hyd}} + \mathbf{τ}_{\mathrm{rudder}}"
            r" + \mathbf{τ}_{\mathrm{C}}",
            r"\mathbf{ν} = [u, v, p, r]^{T}",
        ),
        "P&B eqs. (11), (44)-(46)",
    ),
    HULL_SERIES,
    RESTORING,
    KINEMATICS_4DOF,
    STEERING,
)
PRIME_SYSTEM = Equation(
    "Prime (non-dimensional) system of the coefficients",
    (
        r"X = \frac{1}{2} ρ U^2 L^2 X', \quad N = \frac{1}{2} ρ U^2 L^3 N'",
        r"U = \sqrt{u^2 + v^2}, \quad u_a^{′} = \frac{U - U_{\mathrm{nom}}}{U}",
    ),
    "Fossen eqs. (7.80)-(7.81), P&B eq. (13)",
)
NAVAL_RUDDER = Equation(
    "Rudder lift with stall, per rudder (two tilted rudders)",
    (
        r"F = \frac{Y_{δuu}}{2} \, \frac{2 δ_{\mathrm{stall}}}{π} \, U^2"
        r" \sin\left(\frac{π}{2} \frac{α}{δ_{\mathrm{stall}}}\right)",
    ),
    "P&B eqs. (30)-(38), Table 8",
)
SON_NOMOTO = (
    Equation(
        "Rigid body with added mass in surge, sway, roll and yaw",
        (
            r"\mathbf{M} \, \dot{\mathbf{ν}} = \mathbf{τ}_{\mathrm{hull}} + \mathbf{τ}_{R} + \mathbf{τ}_{P}"
            r" + \mathbf{τ}_{\mathrm{C}}, \quad \mathbf{ν} = [u, v, p, r]^{T}",
        ),
        "Fossen eqs. (7.154)-(7.161)",
    ),
    HULL_SERIES,
    Equation(
        "Propeller thrust and the shaft speed",
        (r"T' = \frac{2 D^4 K_T \, n|n|}{U^2 L^2}", r"\dot{n} = \frac{n_c - n}{T_m}"),
        "Fossen 7.4.1, MSS container.m",
    ),
    Equation("Roll restoring moment", (r"K'_{\mathrm{rest}} = -W' \, \mathrm{GM}' \, φ",), "Fossen 7.4.1"),
    KINEMATICS_4DOF,
    STEERING,
)
MARINER = (
    Equation(
        "Surge, sway and yaw (no roll) in the prime system",
        (
            r"(m' - X_{\dot{u}}^{′}) \, \dot{u}' = X'",
            r"(m' - Y_{\dot{v}}^{′}) \, \dot{v}' + (m' x'_G - Y_{\dot{r}}^{′}) \, \dot{r}' = Y'",
            r"(m' x'_G - N_{\dot{v}}^{′}) \, \dot{v}' + (I'_z - N_{\dot{r}}^{′}) \, \dot{r}' = N'",
        ),
        "Fossen 7.1.3, example 7.2 (MSS mariner.m)",
    ),
    HULL_SERIES,
    Equation(
        "Kinematics: heading and the track over ground",
        (r"\dot{ψ} = r", r"\dot{x}_N = u \cos ψ - v \sin ψ, \quad \dot{y}_E = u \sin ψ + v \cos ψ"),
        "Fossen eq. (7.30)",
    ),
    STEERING,
)
NOMOTO = (
    Equation(
        "Second-order Nomoto model (order 2)",
        (r"T_1 T_2 \, \dddot{ψ} + (T_1 + T_2) \, \ddot{ψ} + \dot{ψ} = K (δ + T_3 \, \dot{δ})",),
        "Fossen eq. (7.46)",
    ),
    Equation(
        "First-order Nomoto model (order 1) and its time constant",
        (r"T \, \dot{r} + r = K δ, \quad T = T_1 + T_2 - T_3",),
        "Fossen eqs. (7.48)-(7.49)",
    ),
    Equation(
        "Norrbin's nonlinear yaw term (n₃ > 0)",
        (r"T \, \dot{r} + H(r) = K δ, \quad H(r) = n_3 r^3 + n_1 r",),
        "Fossen eqs. (7.54)-(7.60)",
    ),
    Equation(
        "Track at the constant approach speed",
        (r"\dot{x}_N = u_0 \cos ψ, \quad \dot{y}_E = u_0 \sin ψ",),
        "RudderLab: a Nomoto model has no surge or sway",
    ),
    STEERING,
)
CONTAINER_RPMM = (*RPMM[:1], PRIME_SYSTEM, *RPMM[1:])
NAVAL_VESSEL = (*RPMM[:2], NAVAL_RUDDER, *RPMM[2:])
MMG = (
    Equation(
        "MMG: surge, sway and yaw at midship, with added mass (no roll)",
        (
            r"(m + m_x) \, \dot{u} - (m + m_y) \, v_m r - x_G m r^2 = X_H + X_R + X_P",
            r"(m + m_y) \, \dot{v}_m + (m + m_x) \, u r + x_G m \, \dot{r} = Y_H + Y_R",
            r"(I_{zG} + x_G^2 m + J_z) \, \dot{r} + x_G m (\dot{v}_m + u r) = N_H + N_R",
        ),
        "Yasukawa & Yoshimura (2015) eqs. (4)-(6)",
    ),
    Equation(
        "Hull forces: polynomials in the non-dimensional sway and yaw rate",
        (
            r"Y'_H = Y'_v v' + Y'_R r' + Y'_{vvv} v'^3 + Y'_{vvr} v'^2 r' + Y'_{vrr} v' r'^2 + Y'_{rrr} r'^3",
            r"N'_H = N'_v v' + N'_R r' + N'_{vvv} v'^3 + N'_{vvr} v'^2 r' + N'_{vrr} v' r'^2 + N'_{rrr} r'^3",
        ),
        "Yasukawa & Yoshimura (2015) eqs. (8)-(10)",
    ),
    Equation(
        "Propeller thrust: K_T(J) with the wake fraction in sway and yaw",
        (
            r"X_P = (1 - t_P) \, ρ \, n_P^2 D_P^4 K_T(J_P), \quad K_T = k_0 + k_1 J_P + k_2 J_P^2",
            r"J_P = \frac{u (1 - w_P)}{n_P D_P}, \quad 1 - w_P = (1 - w_{P0}) e^{-4 β_P^2}",
        ),
        "Yasukawa & Yoshimura (2015) eqs. (11)-(15)",
    ),
    Equation(
        "Rudder normal force with flow straightening",
        (
            r"F_N = \frac{1}{2} ρ A_R U_R^2 f_α \sin α_R, \quad α_R = δ - γ_R β_R",
            r"X_R = -(1 - t_R) F_N \sin δ, \quad Y_R = -(1 + a_H) F_N \cos δ",
            r"N_R = -(x_R + a_H x_H) F_N \cos δ",
        ),
        "Yasukawa & Yoshimura (2015) eqs. (16)-(25)",
    ),
    Equation(
        "Kinematics: heading and the track over ground",
        (r"\dot{ψ} = r", r"\dot{x}_N = u \cos ψ - v \sin ψ, \quad \dot{y}_E = u \sin ψ + v \cos ψ"),
        "Fossen eq. (7.30)",
    ),
    STEERING,
)


MMG4 = (
    Equation(
        "MMG with roll: surge, sway, roll and yaw, the origin at midships at the CG's height",
        (
            r"(m + m_x) \, \dot{u} - (m + m_y) \, v r - x_G m r^2 = X_H + X_R + X_P",
            r"(m + m_y) \, \dot{v} + (m + m_x) \, u r + x_G m \, \dot{r} = Y_H + Y_R",
            r"(I_{xx} + J_{xx}) \, \dot{p} = -z_H Y_H - z_R Y_R - K_p \, p + K_{\mathrm{rest}}(φ)",
            r"(I_{zG} + x_G^2 m + J_z) \, \dot{r} + x_G m (\dot{v} + u r) = N_H + N_R",
        ),
        "Yasukawa & Yoshimura (2015) eqs. (4)-(6); roll after Yasukawa, Sakuno & Yoshimura (2019), "
        "without their roll-dependent hull forces",
    ),
    MMG[1],
    MMG[2],
    MMG[3],
    Equation(
        "Roll inertia and damping from the natural period and damping ratio",
        (
            r"I_{xx} + J_{xx} = ρ g ∇ \, \mathrm{GM} \left(\frac{T_φ}{2π}\right)^2, \quad "
            r"K_p = 2 ζ_φ \frac{2π}{T_φ} (I_{xx} + J_{xx})",
        ),
        "the undamped natural roll period; docs/own-ship.md",
    ),
    RESTORING,
    KINEMATICS_4DOF,
    STEERING,
)
