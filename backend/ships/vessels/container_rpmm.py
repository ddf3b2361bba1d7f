"""Container ship (P&B section 3.1, Appendix B, Tables 5-6): the non-dimensional 4-DOF RPMM model.

Hull: eqs. (15)-(19) with every coefficient of Table 6 (each multiplies the monomial its name spells,
``terms.py``); rudder: the RPMM rudder model (41), whose delta terms are Table 6's as well; restoring:
Gz of eq. (20). Prime system of Appendix A with U = sqrt(u^2 + v^2), L = L_pp, rho = 1014 kg/m^3; the
relative surge speed u'_a = (U - U_nom) / U of eq. (13) is the ``u`` of the coefficient names.

The model is a perturbation about U_nom = 12.7 m/s (X = 0 in straight running there); at another approach
speed a constant thrust balances the surge force (the large-signal idea of eq. (16)).

Readings adopted (see docs/model.md): names whose bars were lost are read as Y_v|v|, Y_r|v|, ...; the
second ``Y_dv`` of the table (0.0) is Y_d|v|; eq. (41)'s "Y_dv dv + Y_vd vd" is the single term Y_dv.
Table 5 gives no rudder time constant: the default servo is two pumps (4.6 deg/s) and 1 s.
"""

from __future__ import annotations

import numpy as np

from backend.ships import docs, dynamics, pb_analytic, terms
from backend.ships.loads import LoadModel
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
from backend.ships.vessels.base import (
    DELTA_DOT_MAX_RANGE,
    DELTA_MAX_RANGE,
    T_DELTA_RANGE,
    Built,
    Vessel,
    steering_si,
)

# Table 6, values x 1e-5, column by column as printed. (name, value x 1e-5)
_TABLE6 = {
    "X": """X_v -24.0; X_vv -1.0; X_d -1.4; X_dd -116.8; X_u -226.2; X_uu -64.5; X_uuu -137.2; X_0 0.0;
        X_vd 124.5; X_vdd -341.0; X_vvd 0.0; X_du -17.2; X_ddu 224.9; X_phi -5.9; X_phiphi -42.2;
        X_vphi 108.1; X_vphiphi 0.0; X_phivv 0.0; X_r 43.1; X_rr 4.4; X_vr -24.0; X_udot -124.4;
        X_pp 7.2; X_ppu 3.9""",
    "Y": """Y_v -725.0; Y_vv 98.6; Y_v|v| -5801.5; Y_d 248.1; Y_dd 13.4; Y_ddd -193.0; Y_du -379.4;
        Y_ddu -55.6; Y_dddu 232.3; Y_0 4.7; Y_0u -5.3; Y_dv -100.0; Y_dvv 189.2; Y_d|v| 0.0;
        Y_phi 37.7; Y_phiphi 0.0; Y_vphi 144.9; Y_vphiphi 2459.3; Y_phivv 177.2; Y_r 118.2;
        Y_r|r| 0.0; Y_rrr -158.0; Y_r|v| -409.4; Y_rvv -994.6; Y_v|r| -1192.7; Y_vrr -1107.9;
        Y_rdot -48.1; Y_vdot -878.0; Y_p -3.4; Y_p|p| 0.0; Y_ppp -9.3; Y_pu 23.6; Y_pu|pu| -52.5;
        Y_pdot 23.3""",
    "N": """N_v -300; N_vv 0.6; N_v|v| -712.9; N_d -128.9; N_dd -11.9; N_ddd 101.4; N_du 196.9;
        N_ddu 12.8; N_dddu -125.4; N_0 -0.6; N_0u 6.5; N_dv -24.6; N_dvv -349.1; N_d|v| 0.0;
        N_phi -17.9; N_phiphi 0.0; N_vphi 17.8; N_vphiphi -0.9; N_phivv -933.9; N_r -290.0;
        N_r|r| 0.0; N_rrr -224.5; N_r|v| -778.8; N_rvv -1287.2; N_v|r| -174.7; N_vrr 36.8;
        N_rdot -30.0; N_vdot 42.3; N_p -8.0; N_p|p| 0.0; N_ppp 0.0; N_pu 12.8; N_pu|pu| 0.0;
        N_pdot 0.2""",
    "K": """K_v 25.0; K_vv 0.0; K_v|v| 99.2; K_d -6.5; K_dd -0.8; K_ddd 4.1; K_du 8.9; K_ddu 1.3;
        K_dddu -4.8; K_0 -0.1; K_0u 1.1; K_dv 5.4; K_dvv -0.9; K_d|v| 0.0; K_vphi -14.7;
        K_vphiphi -103.9; K_phivv -6.2; K_r 0.8; K_r|r| -20.0; K_rrr 0.0; K_r|v| 41.1; K_rvv -34.6;
        K_v|r| 10.4; K_vrr 22.2; K_rdot -1.0; K_vdot 0.0; K_p -3.0; K_p|p| -1.0; K_ppp 0.0; K_pu 0.0;
        K_pu|pu| 0.0; K_pdot -0.7""",
}

_RHO = 1014.0
_L = 230.66
_HALF_RHO_L5 = 0.5 * _RHO * _L**5


def _coefficients() -> list[Parameter]:
    out: list[Parameter] = []
    for force, text in _TABLE6.items():
        for item in text.replace("\n", " ").split(";"):
            name, printed = item.split()
            value = float(printed) * 1e-5
            if name.endswith("dot"):
                group, what = "added_mass", "added mass/inertia (prime)"
            elif "d" in name.split("_", 1)[1]:
                group, what = "rudder", "RPMM rudder coefficient, eq. (41) (prime)"
            else:
                group, what = "hydrodynamic", "hydrodynamic derivative (prime)"
            if not name.endswith("dot"):
                mono = terms.parse_monomial(name)
                what += f"; multiplies {_monomial_text(mono)}"
            out.append(
                Parameter(
                    name=name,
                    symbol=terms.symbol_for(name, prime=True),
                    value=value,
                    unit="1",
                    description=f"{what}. Table 6 prints {printed} (x 1e-5).",
                    source=f"P&B Table 6, {force} column",
                    group=group,
                )
            )
    return out


_FACTOR_TEXT = {
    terms.V: "v'",
    terms.R: "r'",
    terms.P: "p'",
    terms.PHI: "φ",
    terms.D: "δ",
    terms.U: "u'_a",
    terms.ABS_V: "|v'|",
    terms.ABS_R: "|r'|",
    terms.ABS_P: "|p'|",
    terms.ABS_PHI: "|φ|",
    terms.ABS_D: "|δ|",
    terms.ABS_U: "|u'_a|",
}


def _monomial_text(mono: terms.Monomial) -> str:
    return " ".join(_FACTOR_TEXT[f] for f in mono.factors) or "1"


def _p(
    name: str,
    symbol: str,
    value: float,
    unit: str,
    desc: str,
    source: str,
    group: str,
    admissible: Range = ANY,
    unused: str | None = None,
) -> Parameter:
    return Parameter(name, symbol, value, unit, desc, source, group, admissible=admissible, unused=unused)


PARTICULARS = (
    _p(
        "L_pp",
        "L_pp",
        _L,
        "m",
        "Length between perpendiculars; the prime system's L.",
        "P&B Table 5",
        "particulars",
        POSITIVE,
    ),
    _p(
        "B",
        "B",
        32.0,
        "m",
        "Beam (used by the 3D hull, not by the dynamics).",
        "P&B Table 5",
        "particulars",
        POSITIVE,
        HULL_ONLY,
    ),
    _p(
        "T",
        "T",
        10.7,
        "m",
        "Draught, even keel (used by the 3D hull, not by the dynamics).",
        "P&B Table 5",
        "particulars",
        POSITIVE,
        HULL_ONLY,
    ),
    _p("displacement", "∇", 46070.0, "m^3", "Displacement volume.", "P&B Table 5", "particulars", POSITIVE),
    _p(
        "U_nom",
        "U_nom",
        12.7,
        "m/s",
        "Nominal speed: the RPMM model's expansion point, eq. (13).",
        "P&B Table 5",
        "particulars",
        POSITIVE,
    ),
    _p("x_G", "x_G", -0.46, "m", "x coordinate of the CG.", "P&B Table 5", "particulars"),
    _p(
        "z_G",
        "z_G",
        -3.54,
        "m",
        "z coordinate of the CG (z down: negative is above the waterline).",
        "P&B Table 5",
        "particulars",
    ),
    _p("GM", "GM", 0.83, "m", "Transverse metacentric height.", "P&B Table 5", "particulars"),
    _p("KM", "KM", 15.18, "m", "Transverse metacentre above keel.", "P&B Table 5", "particulars"),
    _p("KB", "KB", 6.18, "m", "Centre of buoyancy above keel.", "P&B Table 5", "particulars"),
    Parameter(
        "BM",
        "BM",
        15.18 - 6.18,
        "m",
        "Metacentric radius BM = KM - KB (eq. (20)).",
        "P&B Table 5",
        "particulars",
        derived=lambda p: p["KM"] - p["KB"],
        admissible=NON_NEGATIVE,
    ),
    _p("rho", "ρ", _RHO, "kg/m^3", "Sea water density.", "P&B Appendix A", "particulars", POSITIVE),
    _p(
        "g",
        "g",
        9.80665,
        "m/s^2",
        "Gravity (not printed for this ship; Table 8's value).",
        "P&B Table 8",
        "particulars",
        POSITIVE,
    ),
    Parameter(
        "m",
        "m",
        _RHO * 46070.0,
        "kg",
        "Mass m = rho * displacement; equals Table 5's m' = 750.81e-5 x 1/2 rho L^3 to 3e-6.",
        "P&B Table 5",
        "particulars",
        derived=lambda p: p["rho"] * p["displacement"],
        admissible=POSITIVE,
    ),
    _p(
        "I_xx",
        "I_xx",
        1.30e-5 * _HALF_RHO_L5,
        "kg m^2",
        "Roll inertia; Table 5 prints I'_xx = 1.30 (x 1e-5, prime), here x 1/2 rho L^5.",
        "P&B Table 5",
        "particulars",
        POSITIVE,
    ),
    _p(
        "I_zz",
        "I_zz",
        43.25e-5 * _HALF_RHO_L5,
        "kg m^2",
        "Yaw inertia; Table 5 prints I'_zz = 43.25 (x 1e-5, prime), here x 1/2 rho L^5.",
        "P&B Table 5",
        "particulars",
        POSITIVE,
    ),
)

STEERING = (
    _p("delta_max", "δ_max", 35.0, "deg", "Rudder angle limit.", "P&B Table 5", "steering", DELTA_MAX_RANGE),
    _p(
        "delta_dot_max",
        "δ̇_max",
        4.6,
        "deg/s",
        "Rudder rate limit, 2 pumps (1 pump: 2.3 deg/s).",
        "P&B Table 5",
        "steering",
        DELTA_DOT_MAX_RANGE,
    ),
    _p(
        "T_delta",
        "T_δ",
        1.0,
        "s",
        "Steering servo time constant in the linear zone. Not published for this ship: RudderLab's "
        "default (see docs/model.md).",
        "RudderLab default",
        "steering",
        T_DELTA_RANGE,
    ),
)

TABLE = ParameterTable((*PARTICULARS, *STEERING, *_coefficients()))
TERM_NAMES = tuple(p.name for p in TABLE if terms.is_force_term(p.name))
_ADDED = ("X_udot", "Y_vdot", "Y_pdot", "Y_rdot", "K_vdot", "K_pdot", "K_rdot", "N_vdot", "N_pdot", "N_rdot")


def build(values: Values, approach_speed: float) -> Built:
    """Pack resolved values into the integrator's arrays (prime added masses made dimensional)."""
    rho, length = values["rho"], values["L_pp"]
    q3 = 0.5 * rho * length * length * length  # products, not powers: an overflow is inf, refused below
    q4, q5 = q3 * length, q3 * length * length
    scale = {
        "X_udot": q3,
        "Y_vdot": q3,
        "Y_rdot": q4,
        "Y_pdot": q4,
        "K_vdot": q4,
        "N_vdot": q4,
        "K_pdot": q5,
        "K_rdot": q5,
        "N_pdot": q5,
        "N_rdot": q5,
    }
    added = {name: values[name] * scale[name] for name in _ADDED}
    body = dynamics.RigidBody(
        m=values["m"],
        x_g=values["x_G"],
        z_g=values["z_G"],
        i_xx=values["I_xx"],
        i_zz=values["I_zz"],
        x_udot=added["X_udot"],
        y_vdot=added["Y_vdot"],
        y_pdot=added["Y_pdot"],
        y_rdot=added["Y_rdot"],
        k_vdot=added["K_vdot"],
        k_pdot=added["K_pdot"],
        k_rdot=added["K_rdot"],
        n_vdot=added["N_vdot"],
        n_pdot=added["N_pdot"],
        n_rdot=added["N_rdot"],
    )
    P, S = dynamics.pb4_pack(
        steering=steering_si(values),
        body=body,
        prime=True,
        length=length,
        rho=rho,
        u_nom=values["U_nom"],
        rho_g_disp=rho * values["g"] * values["displacement"],
        gm=values["GM"],
        bm=values["BM"],
        fins=(),
        term_names=TERM_NAMES,
        term_values=np.array([values[n] for n in TERM_NAMES]),
        approach_speed=approach_speed,
    )
    return Built(P=P, S=S, x0=dynamics.straight_running(approach_speed))


def loads(values: Values, speed: float) -> LoadModel:
    """Wind and wave loads through the model's inverse mass matrix (``dynamics.pb4_loads``)."""
    return dynamics.pb4_loads("container_rpmm", build(values, speed).P, values)


def lateral_mass(values: Values) -> np.ndarray:
    """The (v, p, r) block of the mass matrix H (eq. (45)), dimensional."""
    return pb_analytic.mass_matrix_vpr(build(values, values["U_nom"]).P)


def analytic(values: Values, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """The report's linear model (``pb_analytic.container``) in z = [v, p, r, phi, psi]."""
    return pb_analytic.container(values, speed, lateral_mass(values))


VESSEL = Vessel(
    equations=docs.CONTAINER_RPMM,
    id="container_rpmm",
    name="Container ship (Perez & Blanke RPMM model)",
    description=(
        "A 230.66 m container ship of the late 1970s with a low metacentric height (GM = 0.83 m), so "
        "steering and roll interact strongly. Non-dimensional 4-DOF RPMM model from roll planar motion "
        "mechanism tests at the Danish Maritime Institute; nominal speed 12.7 m/s (24.7 kn)."
    ),
    dof=4,
    source="Perez & Blanke, Mathematical Ship Modeling for Control Applications, section 3.1, App. B",
    references=(
        "T. Perez and M. Blanke, Mathematical Ship Modeling for Control Applications, Technical Report, "
        "2002, section 3.1 and Appendix B (Tables 5-6).",
        "M. Blanke and A. G. Jensen, Dynamic properties of container vessel with low metacentric height, "
        "1997.",
    ),
    table=TABLE,
    build=build,
    rhs=dynamics.pb4_rhs,
    forces=dynamics.hydro_forces,
    channels={name: i for i, name in enumerate(dynamics.STATE_NAMES)},
    state_names=dynamics.STATE_NAMES,
    lateral_mass=lateral_mass,
    analytic=analytic,
    hull_style="container",
    loads=loads,
    min_speed_reason=(
        "P&B's hull series is a Taylor expansion about U_nom in u'_a = (U - U_nom)/U (eq. 13), already -4 at "
        "a fifth of U_nom and unbounded towards 0; below a fifth a ship has no steerage way (about 5 kn here)"
    ),
)
