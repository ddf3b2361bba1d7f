"""IMO Resolution MSC.137(76), Standards for ship manoeuvrability, section 5.3: the limits and verdicts.

L is the length between perpendiculars and V the approach speed, so L/V is in seconds. The standards assess
the worse of the two sides. Stopping ability (5.3.4, track reach in a full astern stop) is not assessed:
the models here have no astern propulsion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

REFERENCE = "IMO MSC.137(76) 5.3"
STOPPING_NOTE = (
    "Stopping ability (MSC.137(76) 5.3.4) is not assessed: the models have no astern propulsion, so a "
    "full-astern crash stop cannot be simulated."
)


@dataclass(frozen=True)
class Criterion:
    name: str
    value: float | None  # None: the manoeuvre did not produce the value (e.g. the turn never reached 90 deg)
    limit: float
    unit: str
    reference: str

    @property
    def passed(self) -> bool | None:
        return None if self.value is None or not math.isfinite(self.value) else self.value <= self.limit


def first_overshoot_limit_10(l_over_v: float) -> float:
    """10/10 zig-zag first overshoot limit (deg), 5.3.3.1."""
    if l_over_v < 10.0:
        return 10.0
    if l_over_v < 30.0:
        return 5.0 + 0.5 * l_over_v
    return 20.0


def second_overshoot_limit_10(l_over_v: float) -> float:
    """10/10 zig-zag second overshoot limit (deg), 5.3.3.2."""
    if l_over_v < 10.0:
        return 25.0
    if l_over_v < 30.0:
        return 17.5 + 0.75 * l_over_v
    return 40.0


FIRST_OVERSHOOT_LIMIT_20 = 25.0  # deg, 5.3.3.3


def advance(value_m: float | None, length: float) -> Criterion:
    return Criterion("advance", value_m, 4.5 * length, "m", f"{REFERENCE}.1 (4.5 L)")


def tactical_diameter(value_m: float | None, length: float) -> Criterion:
    return Criterion("tactical diameter", value_m, 5.0 * length, "m", f"{REFERENCE}.1 (5 L)")


def initial_turning(value_m: float | None, length: float) -> Criterion:
    return Criterion(
        "initial turning: distance travelled to 10 deg heading change",
        value_m,
        2.5 * length,
        "m",
        f"{REFERENCE}.2 (2.5 L)",
    )


def zigzag_10_first(value_deg: float | None, l_over_v: float) -> Criterion:
    return Criterion(
        "10/10 zig-zag first overshoot",
        value_deg,
        first_overshoot_limit_10(l_over_v),
        "deg",
        f"{REFERENCE}.3.1 (L/V = {l_over_v:.2f} s)",
    )


def zigzag_10_second(value_deg: float | None, l_over_v: float) -> Criterion:
    return Criterion(
        "10/10 zig-zag second overshoot",
        value_deg,
        second_overshoot_limit_10(l_over_v),
        "deg",
        f"{REFERENCE}.3.2 (L/V = {l_over_v:.2f} s)",
    )


def zigzag_20_first(value_deg: float | None) -> Criterion:
    return Criterion(
        "20/20 zig-zag first overshoot", value_deg, FIRST_OVERSHOOT_LIMIT_20, "deg", f"{REFERENCE}.3.3"
    )


def worst(values: list[float | None]) -> float | None:
    """The larger of the sides' values (None when any side lacks one: that side failed to produce it)."""
    if not values or any(v is None for v in values):
        return None
    return max(v for v in values if v is not None)
