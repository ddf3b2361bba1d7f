"""Standard manoeuvres (turning circle, zig-zag, initial turning, pull-out, spiral) and the IMO criteria.

Distances are measured from the midship position at the rudder order, along and across the heading at
that instant; heading changes from that heading. See docs/manoeuvres.md for every definition.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field

from shared_models.common import (
    MIN_SPEED_NOTE,
    Finite,
    ParameterName,
    Schema,
    VesselId,
    overrides_field,
    unit,
)
from shared_models.environment import EnvironmentSpec
from shared_models.simulation import Series, SteeringOverride

ManoeuvreKind = Literal["turning_circle", "zigzag", "initial_turning", "pullout", "spiral", "course_change"]
Side = Literal["port", "starboard"]


def _opt(description: str, units: str, **kw: Any) -> Any:
    return Field(None, description=description, json_schema_extra=unit(units), **kw)


class ManoeuvreSettings(Schema):
    """What every manoeuvre request shares: approach speed, sampling and the what-if parameters."""

    vessel: VesselId
    speed_m_s: float | None = Field(
        None,
        ge=0.1,
        le=50.0,
        allow_inf_nan=False,
        description="Approach speed (null: the vessel's nominal speed)." + MIN_SPEED_NOTE,
        json_schema_extra=unit("m/s"),
    )
    approach_s: float = Field(
        10.0,
        ge=0.0,
        le=600.0,
        allow_inf_nan=False,
        description="Straight running before the rudder order (the execute point).",
        json_schema_extra=unit("s"),
    )
    sample_time_s: float = Field(
        0.2,
        ge=0.05,
        le=2.0,
        allow_inf_nan=False,
        description="Interval between samples; the metrics are measured on these samples.",
        json_schema_extra=unit("s"),
    )
    steering: SteeringOverride | None = Field(
        None, description="Steering machine settings (null: the vessel's). Its max angle bounds rudder_deg."
    )
    parameters: dict[ParameterName, Finite] = overrides_field("Absolute values, in each unit.")
    parameter_scale: dict[ParameterName, Finite] = overrides_field("Multipliers.")
    environment: EnvironmentSpec | None = Field(
        None,
        description="Current, wind and waves; the metrics are then measured over ground. Null, or every "
        "speed and height zero: calm water, as IMO's criteria assume.",
    )


class ManoeuvreRequest(ManoeuvreSettings):
    kind: ManoeuvreKind = Field(description="Which standard manoeuvre.")
    rudder_deg: float | None = Field(
        None,
        gt=0.0,
        le=90.0,
        allow_inf_nan=False,
        description=(
            "Rudder angle magnitude, at most the steering machine's limit. Null: 35 deg or the limit "
            "(turning circle), 10 deg (zig-zag, initial turning), 20 deg (pull-out), the largest of "
            "spiral_angles_deg (spiral)."
        ),
        json_schema_extra=unit("deg"),
    )
    heading_deg: float | None = Field(
        None,
        gt=0.0,
        lt=180.0,
        allow_inf_nan=False,
        description="Zig-zag: heading change at which the rudder is reversed, below 90 deg (null: equal to "
        "rudder_deg). Course change: the ordered heading change towards `side` under the autopilot, "
        "below 180 deg (null: 20 deg).",
        json_schema_extra=unit("deg"),
    )
    side: Side = Field("port", description="Side of the first rudder deflection (port: heading decreasing).")
    hold_s: float | None = Field(
        None,
        ge=10.0,
        le=3600.0,
        allow_inf_nan=False,
        description=(
            "Pull-out: time the rudder is held before it returns to 0 (and the time after); spiral: time "
            "per rudder step. Null: 20 L/V (pull-out) or 10 L/V (spiral), at least 120 s."
        ),
        json_schema_extra=unit("s"),
    )
    spiral_angles_deg: list[float] | None = Field(
        None,
        min_length=1,
        max_length=30,
        description=(
            "Spiral: rudder magnitudes of one side (null: 25, 20, 15, 10, 5, 3, 1, 0). They are swept from "
            "the first side to the other and back."
        ),
        json_schema_extra=unit("deg"),
    )


class HeadingMark(Schema):
    heading_change_deg: float = Field(
        description="Heading change from the rudder order.", json_schema_extra=unit("deg")
    )
    time_s: float = Field(description="Time after the rudder order.", json_schema_extra=unit("s"))
    speed_m_s: float = Field(description="Speed there.", json_schema_extra=unit("m/s"))
    advance_m: float = Field(description="Distance along the original heading.", json_schema_extra=unit("m"))
    transfer_m: float = Field(
        description="Distance across it, towards the turn.", json_schema_extra=unit("m")
    )


class Overshoot(Schema):
    index: int = Field(description="1 after the first rudder reversal, 2 after the second, ...")
    angle_deg: float = Field(
        description="How far the heading went past the switching heading.", json_schema_extra=unit("deg")
    )
    time_s: float = Field(
        description="Time after the rudder order of the heading's extremum.", json_schema_extra=unit("s")
    )
    heading_change_deg: float = Field(
        description="Heading change from the rudder order at the extremum.", json_schema_extra=unit("deg")
    )


class SpiralPoint(Schema):
    rudder_deg: float = Field(
        description="Rudder angle of the step (> 0 port).", json_schema_extra=unit("deg")
    )
    yaw_rate_deg_s: float = Field(
        description="Yaw rate averaged over the last fifth of the step.", json_schema_extra=unit("deg/s")
    )
    branch: Literal["down", "up"] = Field(
        description="down: the sweep away from the first side; up: the sweep back."
    )
    drift_deg_s: float = Field(
        description="Change of the yaw rate over that averaging window (near 0: steady).",
        json_schema_extra=unit("deg/s"),
    )


class ManoeuvreMetrics(Schema):
    """The manoeuvre's measured values; null where the manoeuvre does not define or did not reach them."""

    advance_m: float | None = _opt("Turning circle: advance at 90 deg heading change.", "m")
    transfer_m: float | None = _opt("Turning circle: transfer at 90 deg heading change.", "m")
    tactical_diameter_m: float | None = _opt("Turning circle: transfer at 180 deg heading change.", "m")
    steady_turning_diameter_m: float | None = _opt(
        "Turning circle: diameter of the least-squares circle through the last full turn.", "m"
    )
    steady_turning_diameter_from_rates_m: float | None = _opt(
        "Turning circle: 2 U / |r| averaged over the last full turn (a cross-check).", "m"
    )
    steady_yaw_rate_deg_s: float | None = _opt(
        "Turning circle: mean yaw rate over the last full turn.", "deg/s"
    )
    steady_speed_m_s: float | None = _opt("Turning circle: mean speed over the last full turn.", "m/s")
    speed_loss_percent: float | None = _opt(
        "Turning circle: 100 (1 - steady speed / speed at the rudder order).", "%"
    )
    steady_drift_angle_deg: float | None = _opt(
        "Turning circle: mean of atan2(v, u) over the last full turn.", "deg"
    )
    steady_heel_deg: float | None = _opt("Turning circle: mean heel over the last full turn.", "deg")
    steady_pivot_point_m: float | None = _opt(
        "Turning circle: pivot point -v/r of the steady turn, forward of the body origin (Fossen 7.64).", "m"
    )
    max_heel_deg: float | None = _opt("Largest heel (signed) after the rudder order.", "deg")
    max_heel_time_s: float | None = _opt("When the largest heel occurs, after the rudder order.", "s")
    heading_marks: list[HeadingMark] = Field(
        default_factory=list,
        description="Turning circle: the ship at 90, 180, 270 and 360 deg of heading change.",
    )
    initial_turning_time_s: float | None = _opt(
        "Initial turning: time from the rudder order to 10 deg heading change.", "s"
    )
    initial_turning_distance_m: float | None = _opt(
        "Initial turning: distance travelled along the track by 10 deg heading change.", "m"
    )
    initial_turning_advance_m: float | None = _opt(
        "Initial turning: distance along the original heading by 10 deg heading change.", "m"
    )
    first_overshoot_deg: float | None = _opt("Zig-zag: first overshoot angle.", "deg")
    second_overshoot_deg: float | None = _opt("Zig-zag: second overshoot angle.", "deg")
    third_overshoot_deg: float | None = _opt("Zig-zag: third overshoot angle.", "deg")
    overshoots: list[Overshoot] = Field(
        default_factory=list, description="Zig-zag: every overshoot measured."
    )
    reversal_times_s: list[float] = Field(
        default_factory=list,
        description="Zig-zag: times of the rudder reversals after the rudder order.",
        json_schema_extra=unit("s"),
    )
    zigzag_initial_turning_time_s: float | None = _opt(
        "Zig-zag: time from the rudder order to the first reversal.", "s"
    )
    time_to_check_yaw_s: float | None = _opt(
        "Zig-zag: time from the first reversal to the first heading extremum.", "s"
    )
    zigzag_period_s: float | None = _opt("Zig-zag: time from the first to the third reversal.", "s")
    pullout_steady_yaw_rate_deg_s: float | None = _opt(
        "Pull-out: yaw rate of the steady turn before the rudder returns to 0.", "deg/s"
    )
    residual_yaw_rate_deg_s: float | None = _opt(
        "Pull-out: yaw rate at the end, with the rudder at 0 (0 for a directionally stable, symmetric ship).",
        "deg/s",
    )
    spiral: list[SpiralPoint] = Field(
        default_factory=list, description="Spiral: the r-delta curve, in run order."
    )
    hysteresis_width_deg: float | None = _opt(
        "Spiral: span of the rudder angles at which the two branches turn opposite ways (0: no loop).", "deg"
    )
    hysteresis_height_deg_s: float | None = _opt(
        "Spiral: largest yaw-rate gap between the branches at one rudder angle.", "deg/s"
    )
    hysteresis_rudder_deg: list[float] = Field(
        default_factory=list,
        description="Spiral: rudder angles inside the loop.",
        json_schema_extra=unit("deg"),
    )
    hysteresis_unsettled_rudder_deg: list[float] = Field(
        default_factory=list,
        description="Spiral: rudder angles where a branch had not settled within the hold (not judged).",
        json_schema_extra=unit("deg"),
    )
    course_change_overshoot_deg: float | None = _opt(
        "Course change: largest heading excursion beyond the order (>= 0).", "deg"
    )
    course_change_reach_time_s: float | None = _opt(
        "Course change: time from the order to first within +-0.5 deg of the ordered heading.", "s"
    )
    course_change_settling_time_s: float | None = _opt(
        "Course change: time from the order to within +-0.5 deg for good (null: not at the end).", "s"
    )
    course_change_predicted_settling_s: float | None = _opt(
        "Course change: the settling time the autopilot's design predicts (its linear design model).", "s"
    )
    course_change_max_rudder_deg: float | None = _opt(
        "Course change: the largest |rudder angle| used.", "deg"
    )


class Criterion(Schema):
    name: str = Field(description="What is judged.")
    value: float | None = Field(description="The measured value (null: the manoeuvre did not produce it).")
    limit: float = Field(description="The limit; the criterion passes when value <= limit.")
    unit: str = Field(description="Unit of value and limit.")
    passed: bool | None = Field(description="Verdict (null without a value).")
    reference: str = Field(description="Where the limit comes from.")


class ManoeuvreResponse(Schema):
    vessel: str = Field(description="Vessel id.")
    kind: ManoeuvreKind = Field(description="The manoeuvre.")
    side: Side = Field(description="Side of the first rudder deflection.")
    rudder_deg: float = Field(description="Rudder angle magnitude used.", json_schema_extra=unit("deg"))
    heading_deg: float | None = Field(description="Zig-zag switching heading.", json_schema_extra=unit("deg"))
    speed_m_s: float = Field(description="Approach speed.", json_schema_extra=unit("m/s"))
    length_m: float = Field(description="Length between perpendiculars L.", json_schema_extra=unit("m"))
    l_over_v_s: float = Field(
        description="L / V, which sets the zig-zag limits.", json_schema_extra=unit("s")
    )
    execute_s: float = Field(description="Time of the rudder order in time_s.", json_schema_extra=unit("s"))
    status: Literal["ok", "diverged"] = Field(description="'diverged' if the state blew up (see message).")
    messages: list[str] = Field(
        description="What limits the result: divergence, a turn that never completed."
    )
    time_s: list[float] | None = Field(
        description="Sample times (null in a report without series).", json_schema_extra=unit("s")
    )
    series: Series | None = Field(
        description="Time histories as in simulations (null in a report without series)."
    )
    metrics: ManoeuvreMetrics = Field(description="The measured values.")
    criteria: list[Criterion] = Field(description="IMO criteria this single manoeuvre bears on.")
    compute_ms: float = Field(description="Server compute time.", json_schema_extra=unit("ms"))


class ReportRequest(ManoeuvreSettings):
    include_series: bool = Field(False, description="Return every manoeuvre's time history too.")


class ReportResponse(Schema):
    vessel: str = Field(description="Vessel id.")
    speed_m_s: float = Field(description="Approach speed.", json_schema_extra=unit("m/s"))
    length_m: float = Field(description="Length between perpendiculars L.", json_schema_extra=unit("m"))
    l_over_v_s: float = Field(description="L / V.", json_schema_extra=unit("s"))
    manoeuvres: list[ManoeuvreResponse] = Field(
        description=(
            "Turning circles, initial turning, 10/10 and 20/20 zig-zags and pull-outs to port and starboard, "
            "and a spiral."
        )
    )
    criteria: list[Criterion] = Field(description="IMO MSC.137(76) 5.3, each on the worse side.")
    notes: list[str] = Field(description="What is not assessed and why; the pull-out verdict.")
    compute_ms: float = Field(description="Server compute time.", json_schema_extra=unit("ms"))
