"""The main particulars of ``POST /vessels {"from": "particulars"}``: each one's name, unit, meaning, default
and physical range, for a client that asks for them (the dashboard's Ship tab labels its fields with these).

The backend checks the same ranges (``backend/ships/particulars/inputs.py``, whose refusals name
``particulars.<name>``); ``tests/frontend/test_ship_tab.py`` checks that this table and the backend's
checks agree at both ends of every range (just inside accepted, just outside refused, on the same field),
and that the names, required ones and defaults are the backend's. A bound may be another particular times a
factor (the beam below the length, the rudder's area below L d): :func:`refusal` evaluates it with the
other values given.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

# SOLAS II-1/29.3.2: 35 deg one side to 30 deg the other in 28 s
SOLAS_RUDDER_RATE_DEG_S = 65.0 / 28.0


@dataclass(frozen=True)
class Bound:
    """``factor`` × the product of the particulars ``of`` (none: ``factor`` itself); ``exclusive``: the
    bound itself is refused."""

    factor: float
    exclusive: bool = True
    of: tuple[str, ...] = ()

    def value(self, values: Mapping[str, float]) -> float | None:
        """The bound for ``values`` (None: a particular it depends on is not given yet)."""
        x = self.factor
        for name in self.of:
            if name not in values:
                return None
            x *= values[name]
        return x

    def text(self) -> str:
        if not self.of:
            return f"{self.factor:g}"
        product = " ".join(SYMBOLS[n] for n in self.of)
        if self.factor == 1.0:
            return product
        if self.factor == -1.0:
            return f"−{product}"
        if abs(self.factor) == 0.5:
            return f"{'−' if self.factor < 0 else ''}{product}/2"
        return f"{self.factor:g} {product}"


@dataclass(frozen=True)
class Particular:
    name: str  # the API's, with its unit
    label: str  # what a form calls it
    symbol: str
    unit: str  # "" for a number without a unit
    meaning: str
    lower: Bound | None
    upper: Bound | None
    required: bool = True
    default: float | None = None  # the value the backend takes when an optional one is not given
    default_text: str = ""  # the default in words, when it is not a constant
    integer: bool = False

    def allowed(self) -> str:
        """The range in words: "> 0", "in (0, L_pp)", "in [950, 1100]", "a whole number ≥ 2"."""
        lo, hi = self.lower, self.upper
        if lo is not None and hi is not None:
            return f"in {'(' if lo.exclusive else '['}{lo.text()}, {hi.text()}{')' if hi.exclusive else ']'}"
        if lo is not None:
            rel = ">" if lo.exclusive else "≥"
            return f"{'a whole number ' if self.integer else ''}{rel} {lo.text()}"
        if hi is not None:
            return f"{'<' if hi.exclusive else '≤'} {hi.text()}"
        return "any finite value"


def _p(name: str, label: str, symbol: str, unit: str, meaning: str, lo: Bound | None, hi: Bound | None,
       **kw: object) -> Particular:  # fmt: skip
    return Particular(name, label, symbol, unit, meaning, lo, hi, **kw)  # type: ignore[arg-type]


POSITIVE = Bound(0.0)
PARTICULARS: tuple[Particular, ...] = (
    _p("length_m", "Length", "L_pp", "m", "Length between perpendiculars: the regressions' length.",
       POSITIVE, None),
    _p("beam_m", "Beam", "B", "m", "Moulded breadth.", POSITIVE, Bound(1.0, of=("length_m",))),
    _p("draught_m", "Draught", "d", "m", "Mean (moulded) draught.", POSITIVE, Bound(1.0, of=("length_m",))),
    _p("block_coefficient", "Block coefficient", "C_b", "",
       "Displacement volume over L_pp B d: how full the hull is in its box.", POSITIVE, Bound(1.0)),
    _p("lcg_m", "LCG", "x_G", "m", "Longitudinal centre of gravity, forward of midships (> 0 forward).",
       Bound(-0.5, of=("length_m",)), Bound(0.5, of=("length_m",))),
    _p("yaw_gyration_radius_m", "Yaw radius of gyration", "k_zz", "m",
       "Radius of gyration in yaw about the CG (typically 0.25 L_pp).", POSITIVE,
       Bound(0.5, of=("length_m",))),
    _p("gm_m", "GM", "GM", "m",
       "Metacentric height: the MMG model's roll stiffness (the linear model has no roll).", POSITIVE, None),
    _p("speed_m_s", "Service speed", "U_0", "m/s",
       "The regressions' speed and the approach speed (the propeller self-propels at it).", POSITIVE, None),
    _p("rudder_area_m2", "Rudder area", "A_R", "m²", "Profile area of the movable rudder.", POSITIVE,
       Bound(1.0, of=("length_m", "draught_m"))),
    _p("rudder_height_m", "Rudder height", "H_R", "m", "Rudder span (submerged).", POSITIVE,
       Bound(1.0, exclusive=False, of=("draught_m",))),
    _p("propeller_diameter_m", "Propeller diameter", "D_P", "m", "Diameter of the single propeller.",
       POSITIVE, Bound(1.0, exclusive=False, of=("draught_m",))),
    _p("pitch_ratio", "Pitch ratio", "P/D", "", "Propeller pitch over diameter (the B-series K_T).",
       POSITIVE, None, required=False, default=0.8),
    _p("blade_area_ratio", "Blade area ratio", "A_E/A_0", "", "Expanded blade area ratio (the B-series K_T).",
       POSITIVE, Bound(2.0), required=False, default=0.55),
    _p("blades", "Number of blades", "Z", "", "Propeller blades (the B-series K_T).",
       Bound(2.0, exclusive=False), None, required=False, default=4.0, integer=True),
    _p("trim_m", "Trim", "τ", "m", "Aft minus fore draught, > 0 by the stern (corrects Kijima's linear "
       "derivatives).", Bound(-1.0, of=("draught_m",)), Bound(1.0, of=("draught_m",)), required=False,
       default=0.0),
    _p("rudder_aspect_ratio", "Rudder aspect ratio", "Λ", "", "Effective aspect ratio of the rudder "
       "(its lift slope).", POSITIVE, None, required=False, default_text="H_R²/A_R"),
    _p("water_density_kg_m3", "Water density", "ρ", "kg/m³", "Density of the water the ship sails in.",
       Bound(950.0, exclusive=False), Bound(1100.0, exclusive=False), required=False, default=1025.0),
    _p("rudder_rate_deg_s", "Rudder rate", "δ̇_max", "°/s", "Steering machine's largest rudder rate.",
       POSITIVE, None, required=False, default=SOLAS_RUDDER_RATE_DEG_S, default_text="SOLAS 65°/28 s"),
    _p("max_rudder_deg", "Rudder limit", "δ_max", "°", "Largest rudder angle.", POSITIVE,
       Bound(90.0, exclusive=False), required=False, default=35.0),
    _p("rudder_time_constant_s", "Rudder time constant", "T_δ", "s", "Steering servo's time constant.",
       Bound(0.01, exclusive=False), None, required=False, default=1.0),
    _p("depth_m", "Depth", "D", "m", "Moulded depth: the freeboard D − d above the waterline takes the wind "
       "(docs/own-ship.md, 'Wind and waves').", Bound(1.0, of=("draught_m",)), Bound(1.0, of=("length_m",)),
       required=False, default_text="d/0.7"),
    _p("frontal_area_m2", "Frontal wind area", "A_F", "m²", "Projected area above the waterline, seen from "
       "ahead.", POSITIVE, Bound(1.0, of=("length_m", "beam_m")), required=False,
       default_text="estimated from B and the freeboard"),
    _p("lateral_area_m2", "Lateral wind area", "A_L", "m²", "Projected area above the waterline, seen from "
       "the side.", POSITIVE, Bound(1.0, of=("length_m", "length_m")), required=False,
       default_text="estimated from L_oa and the freeboard"),
    _p("roll_period_s", "Roll period", "T_φ", "s", "Natural (undamped) roll period of the MMG model's roll "
       "DOF: its roll inertia.", POSITIVE, None, required=False,
       default_text="IMO IS Code 2008: 2 C B/√GM"),
    _p("roll_damping_ratio", "Roll damping ratio", "ζ_φ", "", "Linear roll damping as a fraction of critical "
       "(the MMG model's roll DOF).", POSITIVE, Bound(1.0), required=False,
       default_text="0.05, a typical value"),
    _p("kg_m", "KG", "KG", "m", "Height of the centre of gravity above the keel: the heights of the hull's "
       "and rudder's side forces below it.", POSITIVE, Bound(1.0, of=("length_m",)), required=False,
       default_text="KB + BM − GM, estimated"),
)  # fmt: skip
BY_NAME = {p.name: p for p in PARTICULARS}
SYMBOLS = {p.name: p.symbol for p in PARTICULARS}
MODELS = {
    "mmg": "MMG standard method with roll (4 DOF: surge, sway, roll, yaw), every coefficient from published "
    "regressions",
    "linear": "Clarke et al. (1983) linear sway-yaw derivatives with a rudder lift (2 DOF, constant speed)",
}
# the api-contract's example ship ("Stored vessels"): a 140 m feeder
EXAMPLE = {
    "length_m": 140.0,
    "beam_m": 22.5,
    "draught_m": 8.0,
    "block_coefficient": 0.68,
    "lcg_m": -1.5,
    "yaw_gyration_radius_m": 35.0,
    "gm_m": 1.2,
    "speed_m_s": 8.5,
    "rudder_area_m2": 22.0,
    "rudder_height_m": 6.5,
    "propeller_diameter_m": 5.2,
}


def refusal(name: str, value: float, values: Mapping[str, float]) -> str | None:
    """Why ``value`` of the particular ``name`` is refused given the other ``values`` (None: accepted)."""
    p = BY_NAME[name]
    unit = f" {p.unit}" if p.unit else ""
    if not math.isfinite(value):
        return "must be a finite number"
    if p.integer and value != int(value):
        return "must be a whole number"
    for bound, below in ((p.lower, True), (p.upper, False)):
        if bound is None:
            continue
        limit = bound.value(values)
        if limit is None:
            continue
        bad = (value <= limit if bound.exclusive else value < limit) if below else (
            value >= limit if bound.exclusive else value > limit
        )  # fmt: skip
        if bad:
            where = f" ({bound.text()} = {limit:g}{unit})" if bound.of else ""
            return f"must be {p.allowed()}{unit}{where}, got {value:g}{unit}"
    return None
