"""A ship from its main particulars as an MMG definition with roll (family ``mmg4``, the KVLCC2 code path
with a roll DOF).

:func:`mmg_definition` gives a :class:`~backend.ships.vessels.definition.VesselDefinition` of family
``mmg4`` with the built-in ``kvlcc2``'s parameter names, symbols, units and admissible ranges (its JSON is the
template) followed by the roll parameters (:data:`ROLL_PARAMETERS`), every value from the particulars or a
regression of :mod:`backend.ships.particulars.regressions` with its source, and ``n_P = 0``: the family runs
the propeller at the self-propulsion point of the approach speed (the speed at the service speed is in the
notes).

Always ``mmg4``: GM is a required particular, and the roll period, damping and KG have documented defaults
(each taken with a warning naming it), so the data allow a roll DOF for every such ship. The roll inertia,
the damping moment and the heights of the side forces are derived parameters (formulas of the others): a
change of KG, T_roll or zeta_roll in a table moves them with it.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math

from backend.ships.errors import DefinitionError, ModelError
from backend.ships.families import mmg as mmg_family
from backend.ships.families import mmg4
from backend.ships.formula import Formula
from backend.ships.params import ANY, NON_NEGATIVE, POSITIVE, Parameter, Range
from backend.ships.particulars import regressions as reg
from backend.ships.particulars.inputs import Particulars
from backend.ships.particulars.windage import windage_of
from backend.ships.vessels import DATA
from backend.ships.vessels.definition import VesselDefinition, parameter_from_json

__all__ = ["mmg_definition"]

GIVEN = "given: particulars.{}"
ROLL_COUPLING = (
    "Yasukawa, Sakuno & Yoshimura (2019), Practical maneuvering simulation method of ships considering the "
    "roll-coupling effect, J. Mar. Sci. Technol. 24, 1280-1296 (the roll equation; its roll-dependent hull "
    "forces are not used)"
)
BEAM_UNUSED = (
    "used by the 3D hull, not by the dynamics: the regressions read it when the definition was made (make "
    "a new definition to change it)"
)


# name, symbol, unit, group, admissible range, formula (None: a value of regressions.roll)
ROLL_PARAMETERS: tuple[tuple[str, str, str, str, Range, str | None], ...] = (
    ("g", "g", "m/s^2", "particulars", POSITIVE, None),
    ("GM", "GM", "m", "particulars", POSITIVE, None),
    ("KG", "KG", "m", "particulars", POSITIVE, None),
    ("BM", "BM", "m", "particulars", NON_NEGATIVE, None),
    ("T_roll", "T_φ", "s", "particulars", POSITIVE, None),
    ("zeta_roll", "ζ_φ", "1", "hydrodynamic", Range(0.0, 1.0, lo_open=True, hi_open=True), None),
    ("I_xx", "I_xx + J_xx", "kg m^2", "mass", POSITIVE, "m * g * GM * (T_roll / (2 * pi)) ** 2"),
    ("K_p", "K_p", "N m s", "hydrodynamic", NON_NEGATIVE, "4 * pi * zeta_roll * I_xx / T_roll"),
    ("z_H", "z_H", "m", "hydrodynamic", ANY, "KG - T / 2"),
    ("z_R", "z_R", "m", "rudder", ANY, "KG - H_R / 2"),
)
DERIVED_TEXT = {
    "I_xx": (
        "Roll inertia about the CG with the added inertia, from the natural period: (I_xx + J_xx) = m g GM "
        "(T_roll / 2 pi)^2 (the undamped period of (I_xx + J_xx) phi_dot_dot + m g GM phi = 0).",
        "RudderLab: the definition of the natural roll period",
    ),
    "K_p": (
        "Linear roll damping moment per roll rate: 2 zeta (2 pi / T_roll) (I_xx + J_xx), zeta of critical.",
        "RudderLab: the definition of the damping ratio",
    ),
    "z_H": (
        "Depth of the hull's side force below the CG (> 0 below): KG - d/2, the lateral-resistance centre "
        "at half the draught (Yasukawa et al. 2019 measure it; this is the estimate without tests).",
        "estimate: the centre of the underwater lateral area of a wall-sided hull (d/2 below the waterline)",
    ),
    "z_R": (
        "Depth of the rudder's side force below the CG: KG - H_R/2, the centre of a rudder whose lower edge "
        "is at the keel line (its span H_R measured up from the keel).",
        "geometry: the rudder's centre of area, lower edge at the keel (no regression)",
    ),
}
assert tuple(r[0] for r in ROLL_PARAMETERS) == mmg4.ROLL_NAMES


@functools.cache
def _template() -> tuple[Parameter, ...]:
    data = json.loads((DATA / "kvlcc2.json").read_text(encoding="utf-8"))
    return tuple(parameter_from_json(p, i) for i, p in enumerate(data["parameters"]))


def hull_style(block_coefficient: float) -> str:
    """How a viewer draws the hull: a full ship as a tanker, a fine one as a container ship."""
    if block_coefficient >= 0.78:
        return "tanker"
    return "cargo" if block_coefficient >= 0.65 else "container"


def estimates(p: Particulars) -> dict[str, reg.Estimate]:
    """Every parameter of the family ``mmg`` for these particulars (the table's values and texts)."""
    L, d = p.length_m, p.draught_m
    given = [
        ("L_pp", L, "length_m", "Length between perpendiculars; the prime system's L."),
        ("B", p.beam_m, "beam_m", "Breadth (the regressions' B and the 3D hull's)."),
        ("T", d, "draught_m", "Mean draught: the MMG prime system's d (forces over 1/2 rho L d U^2)."),
        ("x_G", p.lcg_m, "lcg_m", "Longitudinal position of the CG, forward of midships."),
        ("rho", p.water_density_kg_m3, "water_density_kg_m3", "Water density."),
        ("U_nom", p.speed_m_s, "speed_m_s", "Service speed: the approach speed and the regressions' speed."),
        ("D_p", p.propeller_diameter_m, "propeller_diameter_m", "Propeller diameter."),
        ("H_R", p.rudder_height_m, "rudder_height_m", "Rudder span; eta = D_P / H_R."),
        ("A_R", p.rudder_area_m2, "rudder_area_m2", "Rudder profile area (movable part)."),
        ("delta_max", p.max_rudder_deg, "max_rudder_deg", "Rudder angle limit."),
        ("delta_dot_max", p.rudder_rate_deg_s, "rudder_rate_deg_s", "Rudder rate limit (SOLAS: 2.32 deg/s)."),
        ("T_delta", p.rudder_time_constant_s, "rudder_time_constant_s", "Steering servo time constant."),
    ]
    out = {name: reg.Estimate(value, text, GIVEN.format(src)) for name, value, src, text in given}
    out["displacement"] = reg.Estimate(
        p.volume, "Displacement volume C_b L B d.", "given: block_coefficient x length_m x beam_m x draught_m"
    )
    out["k_zz"] = reg.Estimate(
        p.yaw_gyration_radius_m / L,
        "Yaw radius of gyration over L_pp: I_zG = m (k_zz L)^2.",
        GIVEN.format("yaw_gyration_radius_m") + " / length_m",
    )
    masses = reg.added_masses(p)
    out.update(masses)
    out["R_0"] = reg.resistance(p)
    out.update(reg.hull(p, masses["m_x"].value, masses["m_y"].value))
    out.update(reg.propulsion(p))
    out.update(reg.rudder(p, out["w_P0"].value))
    return out


def mmg_definition(
    particulars: Particulars, name: str, vessel_id: str = "own_ship"
) -> tuple[VesselDefinition, list[str]]:
    """The MMG definition of a ship from its particulars, and the warnings (a particular outside the data
    a regression was fitted on, a default taken)."""
    p = particulars
    values = estimates(p)
    params = []
    for t in _template():
        if t.name in ("m", "I_zG"):  # derived, as the built-in's: rho * displacement, m (k_zz L_pp)^2
            params.append(dataclasses.replace(t, value=math.nan, source="derived"))
            continue
        if t.name == "n_P":
            params.append(dataclasses.replace(t, source="RudderLab: the self-propulsion point"))
            continue
        e = values[t.name]
        unused = (
            t.unused if t.name != "B" else "used by the 3D hull, not by the dynamics (an input of X_vv ...)"
        )
        params.append(
            dataclasses.replace(
                t, value=float(e.value), description=e.description, source=e.source, unused=unused
            )
        )
    roll, roll_warnings = reg.roll(p)
    for pname, symbol, unit, group, admissible, formula in ROLL_PARAMETERS:
        if formula is None:
            e = roll[pname]
            params.append(
                Parameter(
                    pname, symbol, float(e.value), unit, e.description, e.source, group, None, admissible
                )
            )
        else:
            text, source = DERIVED_TEXT[pname]
            params.append(
                Parameter(pname, symbol, math.nan, unit, text, source, group, Formula(formula), admissible)
            )
    windage, windage_warnings = windage_of(p)
    # the wind's roll moment is about the origin, which the family puts at the CG's height
    windage = {**windage, "origin_below_waterline": p.draught_m - roll["KG"].value}
    warnings = [*reg.range_warnings(p, p.speed_m_s), *windage_warnings, *roll_warnings]
    definition = VesselDefinition(
        id=vessel_id,
        name=name,
        family="mmg4",
        parameters=tuple(params),
        description=(
            f"{name}: L_pp {p.length_m:g} m, B {p.beam_m:g} m, d {p.draught_m:g} m, C_b "
            f"{p.block_coefficient:g}, GM {p.gm_m:g} m, service speed {p.speed_m_s:g} m/s; the MMG standard "
            "method (Yasukawa & Yoshimura 2015) with a roll DOF (after Yasukawa, Sakuno & Yoshimura 2019), "
            "every coefficient from a published regression on these main particulars (docs/own-ship.md)."
        ),
        source="RudderLab from main particulars: Yoshimura & Masumoto (2012), Kijima et al. (1990), "
        "Clarke et al. (1983), Holtrop & Mennen (1982), Wageningen B-series",
        references=(
            reg.KIJIMA,
            reg.YM,
            reg.CLARKE,
            reg.SODING,
            reg.HOLTROP,
            reg.TAYLOR,
            reg.FUJII,
            reg.ITTC,
            ROLL_COUPLING,
            reg.IMO_ROLL,
            reg.MORRISH,
            reg.SCHNEEKLUTH_CWP,
        ),
        hull_style=hull_style(p.block_coefficient),
        windage=windage,
        notes=(
            "MMG standard method (Yasukawa & Yoshimura 2015) with roll, 4 DOF: the heel moments of the "
            "hull's and the rudder's side forces at their estimated heights, linear roll damping, GM "
            "restoring; no roll-dependent hull forces (docs/own-ship.md, 'The roll DOF').",
            "Coefficients from regressions on main particulars, not from tests: docs/own-ship.md.",
            "n_P = 0 runs the propeller at the self-propulsion point of the approach speed.",
            "Positive rudder turns to port (RudderLab's convention).",
        ),
    )
    try:
        n = mmg_family.self_propulsion_speed(definition.table.published, p.speed_m_s)
    except ModelError as err:
        raise DefinitionError(f"particulars give no self-propulsion point: {err}", "particulars") from None
    note = f"Self-propulsion at the service speed {p.speed_m_s:g} m/s: {n:.4g} rps ({60 * n:.4g} rpm)."
    return dataclasses.replace(definition, notes=(*definition.notes, note)), warnings
