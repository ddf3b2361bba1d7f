"""A ship's main particulars (:class:`Particulars`): the regressions' inputs, checked for physical sense.

The names and units are the API's (``api-contract.md``, "Stored vessels"): ``length_m`` (L_pp),
``beam_m``, ``draught_m`` (mean, moulded), ``block_coefficient``, ``lcg_m`` (forward of midships),
``yaw_gyration_radius_m``, ``gm_m``, ``speed_m_s`` (the service speed: the regressions' and the
self-propulsion's), ``rudder_area_m2`` (movable part), ``rudder_height_m`` (span),
``propeller_diameter_m``; optional: ``pitch_ratio``, ``blade_area_ratio``, ``blades`` (the B-series
propeller), ``trim_m`` (aft minus fore draught, > 0 by the stern), ``rudder_aspect_ratio`` (effective;
default span^2 / area), ``water_density_kg_m3``, ``rudder_rate_deg_s``, ``max_rudder_deg``,
``rudder_time_constant_s``; for the wind loads (``windage.py``): ``depth_m`` (moulded depth),
``frontal_area_m2`` and ``lateral_area_m2`` (projected areas above the waterline); for the roll DOF of
the MMG model (``regressions.roll``): ``roll_period_s`` (the natural roll period), ``roll_damping_ratio``
(fraction of critical) and ``kg_m`` (the CG's height above the keel).

A value outside physical sense (a size that is not positive, C_b outside (0, 1), a beam larger than the
length, a propeller larger than the draught, ...) raises :class:`~backend.ships.errors.DefinitionError`
naming ``particulars.<name>`` and the allowed range. A value inside physics but outside the data a regression
was fitted on is accepted: :func:`range_warnings` names the regression and its range.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from backend.ships.errors import DefinitionError

# SOLAS II-1/29.3.2: from 35 deg on one side to 30 deg on the other in 28 s, 65/28 = 2.32 deg/s
SOLAS_RUDDER_RATE = 65.0 / 28.0
# a typical merchant propeller, used when the optional propeller particulars are not given (a warning says so)
DEFAULT_PROPELLER = {"pitch_ratio": 0.8, "blade_area_ratio": 0.55, "blades": 4}


@dataclass(frozen=True)
class Particulars:
    """Main particulars, SI units (module doc). ``None``: not given (the documented default is used)."""

    length_m: float
    beam_m: float
    draught_m: float
    block_coefficient: float
    lcg_m: float
    yaw_gyration_radius_m: float
    gm_m: float
    speed_m_s: float
    rudder_area_m2: float
    rudder_height_m: float
    propeller_diameter_m: float
    pitch_ratio: float | None = None
    blade_area_ratio: float | None = None
    blades: int | None = None
    trim_m: float = 0.0
    rudder_aspect_ratio: float | None = None
    water_density_kg_m3: float = 1025.0
    rudder_rate_deg_s: float = SOLAS_RUDDER_RATE
    max_rudder_deg: float = 35.0
    rudder_time_constant_s: float = 1.0
    depth_m: float | None = None
    frontal_area_m2: float | None = None
    lateral_area_m2: float | None = None
    roll_period_s: float | None = None
    roll_damping_ratio: float | None = None
    kg_m: float | None = None

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            if f.name == "blades":
                if isinstance(value, bool) or not isinstance(value, int):
                    _refuse("blades", value, "an integer >= 2")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                _refuse(f.name, value, "a finite number")
            object.__setattr__(self, f.name, float(value))
        _check(self)

    @classmethod
    def from_json(cls, data: Any) -> Particulars:
        """The particulars of a JSON object (the API's names); unknown and missing names are refused."""
        if not isinstance(data, Mapping):
            raise DefinitionError("particulars must be a JSON object", "particulars")
        names = [f.name for f in dataclasses.fields(cls)]
        for key in data:
            if key not in names:
                raise DefinitionError(
                    f"unknown particular {str(key)[:40]!r}; particulars: {', '.join(names)}",
                    f"particulars.{key}",
                    tuple(names),
                )
        required = [f.name for f in dataclasses.fields(cls) if f.default is dataclasses.MISSING]
        for name in required:
            if name not in data:
                raise DefinitionError(f"particulars need {name}", f"particulars.{name}", tuple(required))
        return cls(**data)

    def to_json(self) -> dict[str, Any]:
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}

    # -- derived quantities ---------------------------------------------------------------------------
    @property
    def volume(self) -> float:
        """Displacement volume C_b L B d (m^3)."""
        return self.block_coefficient * self.length_m * self.beam_m * self.draught_m

    @property
    def aspect_ratio(self) -> float:
        """The rudder's aspect ratio: the given one, else span^2 / area."""
        if self.rudder_aspect_ratio is not None:
            return self.rudder_aspect_ratio
        return self.rudder_height_m**2 / self.rudder_area_m2

    def propeller(self) -> tuple[float, float, int]:
        """(P/D, A_E/A_0, Z): the given ones, else :data:`DEFAULT_PROPELLER`'s."""
        return (
            self.pitch_ratio if self.pitch_ratio is not None else DEFAULT_PROPELLER["pitch_ratio"],
            self.blade_area_ratio
            if self.blade_area_ratio is not None
            else DEFAULT_PROPELLER["blade_area_ratio"],
            self.blades if self.blades is not None else int(DEFAULT_PROPELLER["blades"]),
        )


def _refuse(name: str, value: object, allowed: str) -> None:
    raise DefinitionError(f"particulars.{name} must be {allowed}, got {value!r:.40}", f"particulars.{name}")


def _check(p: Particulars) -> None:
    """Physical sense, each check naming the particular and its allowed range."""
    L, B, d = p.length_m, p.beam_m, p.draught_m
    checks: list[tuple[str, bool, str]] = [
        ("length_m", L > 0.0, "> 0 m"),
        ("beam_m", 0.0 < B < L, f"in (0, length_m = {L:g}) m: a ship is longer than it is wide"),
        ("draught_m", 0.0 < d < L, f"in (0, length_m = {L:g}) m"),
        (
            "block_coefficient",
            0.0 < p.block_coefficient < 1.0,
            "in (0, 1): the hull inside its L x B x d box",
        ),
        ("lcg_m", abs(p.lcg_m) < 0.5 * L, f"in (-{0.5 * L:g}, {0.5 * L:g}) m: the CG inside the hull"),
        (
            "yaw_gyration_radius_m",
            0.0 < p.yaw_gyration_radius_m < 0.5 * L,
            f"in (0, {0.5 * L:g}) m (half the length: no hull's mass lies further out)",
        ),
        ("gm_m", p.gm_m > 0.0, "> 0 m (an upright ship)"),
        ("speed_m_s", p.speed_m_s > 0.0, "> 0 m/s (the service speed)"),
        ("rudder_area_m2", 0.0 < p.rudder_area_m2 < L * d, f"in (0, L d = {L * d:g}) m^2"),
        ("rudder_height_m", 0.0 < p.rudder_height_m <= d, f"in (0, draught_m = {d:g}] m: a submerged rudder"),
        (
            "propeller_diameter_m",
            0.0 < p.propeller_diameter_m <= d,
            f"in (0, draught_m = {d:g}] m: a submerged propeller",
        ),
        ("trim_m", abs(p.trim_m) < d, f"in (-{d:g}, {d:g}) m (less than the draught)"),
        ("water_density_kg_m3", 950.0 <= p.water_density_kg_m3 <= 1100.0, "in [950, 1100] kg/m^3"),
        ("rudder_rate_deg_s", p.rudder_rate_deg_s > 0.0, "> 0 deg/s"),
        ("max_rudder_deg", 0.0 < p.max_rudder_deg <= 90.0, "in (0, 90] deg"),
        ("rudder_time_constant_s", p.rudder_time_constant_s >= 0.01, ">= 0.01 s"),
    ]
    if p.pitch_ratio is not None:
        checks.append(("pitch_ratio", p.pitch_ratio > 0.0, "> 0"))
    if p.blade_area_ratio is not None:
        checks.append(("blade_area_ratio", 0.0 < p.blade_area_ratio < 2.0, "in (0, 2)"))
    if p.blades is not None:
        checks.append(("blades", p.blades >= 2, "an integer >= 2"))
    if p.rudder_aspect_ratio is not None:
        checks.append(("rudder_aspect_ratio", p.rudder_aspect_ratio > 0.0, "> 0"))
    if p.depth_m is not None:
        checks.append(
            ("depth_m", d < p.depth_m < L, f"in (draught_m = {d:g}, length_m = {L:g}) m: a freeboard")
        )
    if p.frontal_area_m2 is not None:
        checks.append(("frontal_area_m2", 0.0 < p.frontal_area_m2 < L * B, f"in (0, L B = {L * B:g}) m^2"))
    if p.lateral_area_m2 is not None:
        checks.append(("lateral_area_m2", 0.0 < p.lateral_area_m2 < L * L, f"in (0, L^2 = {L * L:g}) m^2"))
    if p.roll_period_s is not None:
        checks.append(("roll_period_s", p.roll_period_s > 0.0, "> 0 s (the natural roll period)"))
    if p.roll_damping_ratio is not None:
        checks.append(
            (
                "roll_damping_ratio",
                0.0 < p.roll_damping_ratio < 1.0,
                "in (0, 1) (a fraction of critical damping: an underdamped roll)",
            )
        )
    if p.kg_m is not None:
        checks.append(("kg_m", 0.0 < p.kg_m < L, f"in (0, length_m = {L:g}) m above the keel"))
    for name, ok, allowed in checks:
        if not ok:
            _refuse(name, getattr(p, name), allowed)
