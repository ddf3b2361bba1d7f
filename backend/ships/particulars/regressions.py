"""The published regressions that turn main particulars into MMG coefficients (prime, Y&Y 2015's system).

Each estimate is a :class:`Estimate`: its value, what it is, and its source (paper and equation; where the
formula was read from a public implementation rather than the paper, that too). ``docs/own-ship.md`` lists
them with the choice of regression and what is left out.

Notation: L = L_pp, B, d (mean draught), C_b, k = 2d/L, c = C_b B/L (Y&M's C_b/(L/B)), tau' = trim/d,
x'_G = x_G/L, primes over 1/2 rho L d (forces), 1/2 rho L^2 d (masses, moments), 1/2 rho L^4 d (J_z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from backend.ships.errors import DefinitionError
from backend.ships.particulars import bseries
from backend.ships.particulars.inputs import Particulars

KIJIMA = (
    "Kijima, Katsuno, Nakiri & Furukawa (1990), On the manoeuvring performance of a ship with the parameter "
    "of loading condition, J. Soc. Nav. Archit. Japan 168"
)
YM = (
    "Yoshimura & Masumoto (2012), Hydrodynamic database and manoeuvring prediction method with medium "
    "high-speed merchant ships and fishing vessels, MARSIM 2012"
)
YM_READ = (
    " (eqs. 14-16, written in beta = -v': the terms odd in beta change sign here); read from public MMG "
    "implementations of the paper, not from its PDF (docs/own-ship.md)"
)
YM_LINEAR = " eq. 11 (Kijima's linear derivatives)"
YM_INTERACTION = " eqs. 17-18 (merchant ships); read from public implementations of the paper"
# Y&M (2012) p. 9: the ships of the database (the linear derivatives hold for full ships too, they say)
YM_RANGE = {"L/B": (2.6, 7.1), "d/B": (0.25, 0.46), "C_b": (0.51, 0.65)}
CLARKE = (
    "Clarke, Gedling & Hine (1983), The application of manoeuvring criteria in hull design using linear "
    "theory, Trans. RINA 125, as in MSS clarke83.m (Fossen, MIT)"
)
SODING = (
    "Söding (1982), Prediction of ship steering capabilities, Schiffstechnik 29: "
    "A11 = 2.7 rho nabla^(5/3) / L^2 (as MSS addedMassSurge.m)"
)
HOLTROP = (
    "Holtrop & Mennen (1982), An approximate power prediction method, Int. Shipbuild. Prog. 29: "
    "single-screw thrust deduction"
)
TAYLOR = "Taylor's wake formula w = 0.5 C_b - 0.05 (single screw), as used by Kijima et al. (1990)"
FUJII = (
    "Fujii & Tsuda (1961), rudder normal-force gradient f_alpha = 6.13 Lambda / (Lambda + 2.25), as "
    "Yasukawa & Yoshimura (2015) quote it"
)
ITTC = (
    "ITTC-1957 friction line C_F = 0.075 / (log10 Re - 2)^2; Watanabe's form factor k = -0.095 + "
    "25.6 C_b / ((L/B)^2 sqrt(B/d)); wetted surface S = 1.7 L d + nabla / d (Denny-Mumford)"
)
NU_SEA = 1.1883e-6  # m^2/s, sea water at 15 deg C (ITTC 7.5-02-01-03)


@dataclass(frozen=True)
class Estimate:
    value: float
    description: str
    source: str


def added_masses(p: Particulars) -> dict[str, Estimate]:
    """m'_x (Söding), m'_y and J'_z (Clarke 1983's Y_vdot, N_rdot made MMG-prime: x L/d)."""
    L, B, d, cb = p.length_m, p.beam_m, p.draught_m, p.block_coefficient
    s = math.pi * (d / L) ** 2
    y_vdot = -s * (1.0 + 0.16 * cb * B / d - 5.1 * (B / L) ** 2)
    n_rdot = -s * (1.0 / 12.0 + 0.017 * cb * B / d - 0.33 * B / L)
    return {
        "m_x": Estimate(
            5.4 * p.volume ** (5.0 / 3.0) / (L**4 * d),
            "Added mass in surge (prime, / (1/2 rho L^2 d)): Söding's A11 = 2.7 rho nabla^(5/3) / L^2.",
            SODING,
        ),
        "m_y": Estimate(
            -y_vdot * L / d,
            "Added mass in sway (prime, / (1/2 rho L^2 d)): -Y'_vdot L/d, Y'_vdot = -pi (d/L)^2 "
            "(1 + 0.16 C_b B/d - 5.1 (B/L)^2).",
            CLARKE + ", eq. for Y'_vdot",
        ),
        "J_z": Estimate(
            -n_rdot * L / d,
            "Added yaw inertia (prime, / (1/2 rho L^4 d)): -N'_rdot L/d, N'_rdot = -pi (d/L)^2 "
            "(1/12 + 0.017 C_b B/d - 0.33 B/L).",
            CLARKE + ", eq. for N'_rdot",
        ),
    }


def hull(p: Particulars, m_x: float, m_y: float) -> dict[str, Estimate]:
    """The 16 hull derivatives: Yoshimura & Masumoto (2012)'s set, the MMG standard method's cubic
    polynomial; its linear Y'_v, N'_v, N'_r are Kijima et al. (1990)'s (with Kijima's trim factors)."""
    L, B, d, cb = p.length_m, p.beam_m, p.draught_m, p.block_coefficient
    k, c, lb = 2.0 * d / L, cb * B / L, L / B
    tau = p.trim_m / d
    yv0 = 0.5 * math.pi * k + 1.4 * c
    lv = k / yv0  # l'_v = N'_v / Y'_v even keel
    xg = p.lcg_m / L
    trim = f" x (1 + {0.67:g} tau')" if tau else ""

    def e(value: float, what: str, formula: str, source: str) -> Estimate:
        return Estimate(value, f"Hull {what} coefficient (prime): {formula}.", source)

    ym = YM + YM_READ
    return {
        "X_vv": e(1.15 * c - 0.18, "surge", "X'_vv = 1.15 C_b/(L/B) - 0.18", ym),
        "X_vr": e(-m_y + 1.91 * c - 0.08, "surge", "X'_vr = -(m'_y - 1.91 C_b/(L/B) + 0.08)", ym),
        "X_rr": e(-0.085 * c + 0.008 - xg * m_y, "surge", "X'_rr + x'_G m'_y = -0.085 C_b/(L/B) + 0.008", ym),
        "X_vvvv": e(-6.68 * c + 1.1, "surge", "X'_vvvv = -6.68 C_b/(L/B) + 1.1", ym),
        "Y_v": e(
            -yv0 * (1.0 + 0.67 * tau), "sway", f"Y'_v = -(pi/2 k + 1.4 C_b B/L){trim}, k = 2d/L", KIJIMA
        ),
        "Y_r": e(m_x + 0.5 * c, "sway", "Y'_r - m'_x = 0.5 C_b/(L/B) (even keel)", YM + YM_LINEAR),
        "Y_vvv": e(-(0.185 * lb + 0.48), "sway", "Y'_vvv = -(0.185 L/B + 0.48)", ym),
        "Y_vvr": e(-0.75, "sway", "Y'_vvr = -0.75", ym),
        "Y_vrr": e(-(0.26 * (1.0 - cb) * lb + 0.11), "sway", "Y'_vrr = -(0.26 (1 - C_b) L/B + 0.11)", ym),
        "Y_rrr": e(-0.051, "sway", "Y'_rrr = -0.051", ym),
        "N_v": e(
            -k * (1.0 - 0.27 * tau / lv),
            "yaw",
            "N'_v = -k" + (" (1 - 0.27 tau'/l'_v), l'_v = k/(pi/2 k + 1.4 C_b B/L)" if tau else ""),
            KIJIMA,
        ),
        "N_r": e(
            -(0.54 * k - k * k) * (1.0 + 0.30 * tau),
            "yaw",
            "N'_r = -(0.54 k - k^2)" + (" (1 + 0.30 tau')" if tau else ""),
            KIJIMA,
        ),
        "N_vvv": e(0.69 * cb - 0.66, "yaw", "N'_vvv = -(-0.69 C_b + 0.66)", ym),
        "N_vvr": e(1.55 * c - 0.76, "yaw", "N'_vvr = 1.55 C_b/(L/B) - 0.76", ym),
        "N_vrr": e(-(0.075 * (1.0 - cb) * lb - 0.098), "yaw", "N'_vrr = -(0.075 (1 - C_b) L/B - 0.098)", ym),
        "N_rrr": e(0.25 * c - 0.056, "yaw", "N'_rrr = 0.25 C_b/(L/B) - 0.056", ym),
    }


def resistance(p: Particulars) -> Estimate:
    """R'_0 = (1 + k) C_F S / (L d) at the service speed, full scale; no wave resistance."""
    L, B, d = p.length_m, p.beam_m, p.draught_m
    re = p.speed_m_s * L / NU_SEA
    cf = 0.075 / (math.log10(re) - 2.0) ** 2
    k = -0.095 + 25.6 * p.block_coefficient / ((L / B) ** 2 * math.sqrt(B / d))
    wetted = 1.7 * L * d + p.volume / d
    return Estimate(
        (1.0 + k) * cf * wetted / (L * d),
        f"Resistance coefficient in straight running (prime): (1 + k) C_F S/(L d) at the service speed, "
        f"Re = {re:.3g}, C_F = {cf:.5f}, k = {k:.3f}, S = {wetted:.5g} m^2; viscous only (no wave "
        "resistance, no roughness or air allowance).",
        ITTC,
    )


def propulsion(p: Particulars) -> dict[str, Estimate]:
    """w_P0 (Taylor), t_P (Holtrop & Mennen, C_p taken as C_b, lcb as the LCG, C_stern = 0), x'_P and the
    B-series K_T quadratic."""
    L, B, d, cb = p.length_m, p.beam_m, p.draught_m, p.block_coefficient
    lcb = 100.0 * p.lcg_m / L
    t_p = 0.25014 * (B / L) ** 0.28956 * (math.sqrt(B * d) / p.propeller_diameter_m) ** 0.2624
    t_p /= (1.0 - cb + 0.0225 * lcb) ** 0.01762
    pd, ae, z = p.propeller()
    k0, k1, k2, err = bseries.quadratic(pd, ae, z)
    fit = (
        f"B-series P/D = {pd:g}, A_E/A_0 = {ae:g}, Z = {z}: the least-squares quadratic on J in [0, J_0] "
        f"(largest error {err:.4f})"
    )
    return {
        "w_P0": Estimate(
            0.5 * cb - 0.05, "Wake fraction at the propeller in straight running: 0.5 C_b - 0.05.", TAYLOR
        ),
        "t_P": Estimate(
            t_p,
            "Thrust deduction factor: 0.25014 (B/L)^0.28956 (sqrt(B d)/D)^0.2624 / "
            "(1 - C_p + 0.0225 lcb)^0.01762 with C_p taken as C_b (C_m = 1) and lcb (% L forward of "
            "midships) as the LCG; the exponent "
            "0.01762 makes both choices worth < 1 %.",
            HOLTROP,
        ),
        "x_P": Estimate(
            -0.5,
            "Propeller position over L in beta_P = beta - x'_P r': at the aft perpendicular (geometry; the "
            "effective value of a captive test differs, KVLCC2's is -0.65).",
            "geometry (no regression)",
        ),
        "k_0": Estimate(k0, f"K_T(J) = k_0 + k_1 J + k_2 J^2, constant term; {fit}.", bseries.SOURCE),
        "k_1": Estimate(k1, f"K_T(J): linear term; {fit}.", bseries.SOURCE),
        "k_2": Estimate(k2, f"K_T(J): quadratic term; {fit}.", bseries.SOURCE),
    }


def rudder(p: Particulars, w_p0: float) -> dict[str, Estimate]:
    """f_alpha (Fujii); t_R, a_H, x'_H, gamma_R, l'_R, epsilon and kappa of Yoshimura & Masumoto (2012)
    eqs. 17-18 (merchant ships, even keel); x'_R (geometry)."""
    c = p.block_coefficient * p.beam_m / p.length_m
    lam = p.aspect_ratio
    eps = 2.26 - 1.82 * (1.0 - w_p0)
    gamma = 2.06 * c + 0.14
    ym = YM + YM_INTERACTION
    return {
        "f_alpha": Estimate(
            6.13 * lam / (lam + 2.25),
            f"Rudder lift gradient coefficient: 6.13 Lambda/(Lambda + 2.25), Lambda = {lam:.4g}.",
            FUJII,
        ),
        "epsilon": Estimate(
            eps, "Ratio of the wake fractions at rudder and propeller: 2.26 - 1.82 (1 - w_P0).", ym
        ),
        "kappa": Estimate(
            0.55 / eps, "Experimental constant of the propeller-accelerated inflow u_R: 0.55 / epsilon.", ym
        ),
        "gamma_R_minus": Estimate(
            gamma,
            "Flow-straightening coefficient (one value for both signs of beta_R): 2.06 C_b/(L/B) + 0.14.",
            ym,
        ),
        "gamma_R_plus": Estimate(gamma, "Flow-straightening coefficient, as gamma_R_minus.", ym),
        "l_R": Estimate(-0.9, "Effective rudder position over L in beta_R = beta - l'_R r': -0.9.", ym),
        "t_R": Estimate(0.39, "Steering resistance deduction factor: 1 - t_R = 0.61 (even keel).", ym),
        "a_H": Estimate(3.6 * c, "Rudder force increase factor: a_H = 3.6 C_b/(L/B).", ym),
        "x_H": Estimate(-0.4, "Position over L of the hull's lateral force induced by steering: -0.4.", ym),
        "x_R": Estimate(
            -0.5, "Rudder position over L: at the aft perpendicular.", "geometry (no regression)"
        ),
    }


def range_warnings(p: Particulars, speed: float) -> list[str]:
    """Particulars inside physics but outside the data a regression was fitted on (or a default taken)."""
    out: list[str] = []
    pd, ae, z = p.propeller()
    if p.pitch_ratio is None or p.blade_area_ratio is None or p.blades is None:
        out.append(
            "propeller: pitch_ratio, blade_area_ratio or blades not given; the B-series K_T uses "
            f"P/D {pd:g}, A_E/A_0 {ae:g}, Z {z} (a typical merchant propeller)"
        )
    for name, value in (("pitch_ratio", pd), ("blade_area_ratio", ae), ("blades", float(z))):
        lo, hi = bseries.RANGE[name]
        if not lo <= value <= hi:
            out.append(
                f"{name} {value:g} is outside the Wageningen B-series range [{lo:g}, {hi:g}] "
                "(Oosterveld & van Oossanen 1975): K_T is extrapolated"
            )
    L, B, d, cb = p.length_m, p.beam_m, p.draught_m, p.block_coefficient
    ratios = {"L/B": L / B, "d/B": d / B, "C_b": cb}
    outside = [
        f"{k} {ratios[k]:.3g} not in [{lo:g}, {hi:g}]"
        for k, (lo, hi) in YM_RANGE.items()
        if not lo <= ratios[k] <= hi
    ]
    if outside:
        out.append(
            f"{'; '.join(outside)}: outside the ships of Yoshimura & Masumoto (2012)'s database (L/B "
            "2.6-7.1, d/B 0.25-0.46, C_b 0.51-0.65): the nonlinear hull derivatives and the rudder-hull "
            "interaction are extrapolated (the linear derivatives hold for full ships too, the paper says)"
        )
    for what, value, lo, hi in (
        ("C_p (taken as C_b)", cb, 0.55, 0.85),
        ("L/B", L / B, 3.9, 9.5),
        ("B/d", B / d, 2.1, 4.0),
    ):
        if not lo <= value <= hi:
            out.append(
                f"{what} {value:.3g} is outside the Holtrop & Mennen (1982) range [{lo:g}, {hi:g}]: t_P is "
                "extrapolated"
            )
    fn = speed / math.sqrt(9.81 * L)
    if fn > 0.25:
        out.append(
            f"Froude number {fn:.3f} > 0.25: R_0 has no wave resistance (ITTC-1957 friction with Watanabe's "
            "form factor only), so the self-propulsion propeller speed is too low"
        )
    if p.trim_m != 0.0:
        out.append(
            "trim: Kijima et al. (1990)'s trim factors correct Y'_v, N'_v and N'_r only; Y'_r and the "
            "nonlinear derivatives are the even-keel regressions"
        )
    return out


IMO_ROLL = (
    "IMO International Code on Intact Stability (IS Code 2008), Part A 2.3.4, weather criterion: "
    "T = 2 C B / sqrt(GM), C = 0.373 + 0.023 B/d - 0.043 L_wl/100 (L_wl taken as L_pp)"
)
MORRISH = "Morrish's (Normand's) formula KB = d (5/6 - nabla / (3 A_WP)), with A_WP = C_WP L B"
SCHNEEKLUTH_CWP = "C_WP = (1 + 2 C_b)/3, Schneekluth & Bertram (1998), Ship Design for Efficiency and Economy"
SCHNEEKLUTH_CI = (
    "BM = I_T / nabla, I_T = C_I L B^3 with C_I = 0.1216 C_WP - 0.0410, an approximation of the transverse "
    "waterplane inertia as Schneekluth & Bertram (1998) quote it"
)
TYPICAL_ROLL_DAMPING = 0.05
G = 9.81


def roll(p: Particulars) -> tuple[dict[str, Estimate], list[str]]:
    """The roll DOF's inputs (family ``mmg4``): GM (given), the waterplane's KB and BM, KG (given, else
    KB + BM - GM), the natural roll period (given, else the IMO weather criterion's) and the damping ratio
    (given, else a typical value), and the warnings naming each default taken."""
    L, B, d, cb = p.length_m, p.beam_m, p.draught_m, p.block_coefficient
    c_wp = (1.0 + 2.0 * cb) / 3.0
    kb = d * (5.0 / 6.0 - cb / (3.0 * c_wp))
    c_i = 0.1216 * c_wp - 0.0410
    bm = c_i * L * B**3 / p.volume
    out = {
        "g": Estimate(G, "Gravitational acceleration.", "standard value"),
        "GM": Estimate(
            p.gm_m,
            "Transverse metacentric height: the roll stiffness rho g nabla GM.",
            "given: particulars.gm_m",
        ),
        "BM": Estimate(
            bm,
            "Transverse metacentric radius (the wall-sided restoring term (BM/2) tan^2 phi): C_I L B^3 / "
            f"nabla, C_I = 0.1216 C_WP - 0.0410 = {c_i:.4f}, C_WP = (1 + 2 C_b)/3 = {c_wp:.4f}.",
            f"{SCHNEEKLUTH_CI}; {SCHNEEKLUTH_CWP}",
        ),
    }
    warnings: list[str] = []
    if p.kg_m is not None:
        out["KG"] = Estimate(p.kg_m, "Height of the CG above the keel.", "given: particulars.kg_m")
    else:
        kg = kb + bm - p.gm_m
        out["KG"] = Estimate(
            kg,
            f"Height of the CG above the keel: KB + BM - GM with KB = {kb:.4g} m, BM = {bm:.4g} m (estimated "
            "waterplane) and the given GM.",
            f"{MORRISH}; {SCHNEEKLUTH_CWP}; {SCHNEEKLUTH_CI}",
        )
        warnings.append(
            f"kg_m not given: KG = KB + BM - GM = {kg:.3g} m from an estimated waterplane (Morrish's KB, "
            "Schneekluth & Bertram's C_WP and C_I); it sets the heights of the side forces below the CG"
        )
        if kg <= 0.0:
            raise DefinitionError(
                f"particulars.gm_m {p.gm_m:g} m exceeds the estimated KM = KB + BM = {kb + bm:.3g} m: KG = "
                f"{kg:.3g} m would not be above the keel (give kg_m)",
                "particulars.gm_m",
            )
    if p.roll_period_s is not None:
        out["T_roll"] = Estimate(
            p.roll_period_s, "Natural (undamped) roll period.", "given: particulars.roll_period_s"
        )
    else:
        c = 0.373 + 0.023 * B / d - 0.043 * L / 100.0
        t = 2.0 * c * B / math.sqrt(p.gm_m)
        out["T_roll"] = Estimate(
            t,
            f"Natural roll period: 2 C B / sqrt(GM), C = 0.373 + 0.023 B/d - 0.043 L/100 = {c:.4f}.",
            IMO_ROLL,
        )
        warnings.append(
            f"roll_period_s not given: T = {t:.3g} s from the IMO IS Code 2008 weather criterion's formula "
            "(an estimate for the roll inertia)"
        )
    if p.roll_damping_ratio is not None:
        out["zeta_roll"] = Estimate(
            p.roll_damping_ratio,
            "Linear roll damping, a fraction of critical.",
            "given: particulars.roll_damping_ratio",
        )
    else:
        out["zeta_roll"] = Estimate(
            TYPICAL_ROLL_DAMPING,
            "Linear roll damping, a fraction of critical: a typical value for a merchant hull with bilge "
            "keels at small heel, not an estimate for this hull.",
            "RudderLab: a typical value (no published simplified method is implemented: docs/own-ship.md)",
        )
        warnings.append(
            f"roll_damping_ratio not given: {TYPICAL_ROLL_DAMPING:g} of critical, a typical value, not an "
            "estimate for this hull (the simplified Ikeda method needs bilge keels, midship coefficient and "
            "a roll amplitude, which the particulars do not have)"
        )
    return out, warnings
