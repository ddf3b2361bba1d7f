"""The dashboard's state for one browser tab, and the requests it implies. No viser imports.

Everything the user can set lives in :class:`Settings` (degrees and SI, as in the API); :func:`to_request`
turns it into the ``SimulationRequest`` the backend gets. Parameter edits are kept per vessel as either a
percentage change (sent as ``parameter_scale``) or an absolute value (sent as ``parameters``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

from shared_models.simulation import (
    ChirpCommand,
    SimulationRequest,
    SineCommand,
    SteeringOverride,
    StepCommand,
    TimeSeriesCommand,
    ZigZagCommand,
)

Kind = Literal["step", "sine", "chirp", "zigzag", "timeseries"]
KINDS: tuple[Kind, ...] = ("step", "sine", "chirp", "zigzag", "timeseries")


@dataclass(frozen=True)
class ParameterEdit:
    """A change of one parameter: ``percent`` (-50..+50 from the slider) or an ``absolute`` value."""

    percent: float = 0.0
    absolute: float | None = None


@dataclass(frozen=True)
class Settings:
    vessel: str = "naval_vessel"
    speed_m_s: float | None = None  # None: nominal
    duration_s: float = 150.0
    sample_time_s: float = 0.1
    kind: Kind = "step"
    angle_deg: float = 10.0  # step angle, sine/chirp amplitude, zig-zag rudder angle
    start_s: float = 0.0
    period_s: float = 8.0  # sine
    bias_deg: float = 0.0  # sine
    period_start_s: float = 10.0  # chirp
    period_end_s: float = 6.0  # chirp
    heading_deg: float = 10.0  # zig-zag
    first: Literal["port", "starboard"] = "port"
    series_text: str = "0 0; 10 10; 30 -10; 60 0"  # time series: "t angle; t angle; ..."
    max_angle_deg: float | None = None
    max_rate_deg_s: float | None = None
    time_constant_s: float | None = None
    edits: tuple[tuple[str, ParameterEdit], ...] = ()

    def with_edit(self, name: str, edit: ParameterEdit | None) -> Settings:
        rest = tuple((n, e) for n, e in self.edits if n != name)
        if edit is None or (edit.absolute is None and edit.percent == 0.0):
            return replace(self, edits=rest)
        return replace(self, edits=(*rest, (name, edit)))


class SettingsError(ValueError):
    """A control holds a value the API would reject; ``field`` names the control."""

    def __init__(self, message: str, field: str) -> None:
        super().__init__(message)
        self.field = field


def parse_series(text: str) -> tuple[list[float], list[float]]:
    """``"t a; t a; ..."`` -> (times, angles). Raises :class:`SettingsError` with the problem."""
    times: list[float] = []
    angles: list[float] = []
    for i, chunk in enumerate(c for c in text.replace("\n", ";").split(";") if c.strip()):
        parts = chunk.replace(",", " ").split()
        if len(parts) != 2:
            raise SettingsError(f"point {i + 1} ({chunk.strip()!r}) needs a time and an angle", "series")
        try:
            times.append(float(parts[0]))
            angles.append(float(parts[1]))
        except ValueError:
            raise SettingsError(f"point {i + 1} ({chunk.strip()!r}) is not two numbers", "series") from None
    if not times:
        raise SettingsError("enter at least one point 'time angle'", "series")
    return times, angles


def command(s: Settings) -> StepCommand | SineCommand | ChirpCommand | ZigZagCommand | TimeSeriesCommand:
    if s.kind == "step":
        return StepCommand(angle_deg=s.angle_deg, start_s=s.start_s)
    if s.kind == "sine":
        return SineCommand(
            amplitude_deg=s.angle_deg, period_s=s.period_s, bias_deg=s.bias_deg, start_s=s.start_s
        )
    if s.kind == "chirp":
        return ChirpCommand(
            amplitude_deg=s.angle_deg,
            period_start_s=s.period_start_s,
            period_end_s=s.period_end_s,
            start_s=s.start_s,
        )
    if s.kind == "zigzag":
        return ZigZagCommand(
            angle_deg=abs(s.angle_deg), heading_deg=s.heading_deg, first=s.first, start_s=s.start_s
        )
    times, angles = parse_series(s.series_text)
    return TimeSeriesCommand(time_s=times, angle_deg=angles)


def overrides(s: Settings) -> tuple[dict[str, float], dict[str, float]]:
    """(parameters, parameter_scale) from the edits."""
    absolute = {n: e.absolute for n, e in s.edits if e.absolute is not None}
    scale = {n: 1.0 + e.percent / 100.0 for n, e in s.edits if e.absolute is None and e.percent != 0.0}
    return absolute, scale


def to_request(s: Settings, model: Literal["nonlinear", "linear"] = "nonlinear") -> SimulationRequest:
    """The simulation request for these settings (pydantic validates; errors name the field)."""
    parameters, scale = overrides(s)
    steering = None
    if s.max_angle_deg is not None or s.max_rate_deg_s is not None or s.time_constant_s is not None:
        steering = SteeringOverride(
            max_angle_deg=s.max_angle_deg, max_rate_deg_s=s.max_rate_deg_s, time_constant_s=s.time_constant_s
        )
    return SimulationRequest(
        vessel=s.vessel,
        duration_s=s.duration_s,
        sample_time_s=s.sample_time_s,
        initial_speed_m_s=s.speed_m_s,
        rudder=command(s),
        steering=steering,
        parameters=parameters,
        parameter_scale=scale,
        model=model,
    )


@dataclass
class Playback:
    """Where the animation is: time (s) into the current run, speed factor, playing, camera follow."""

    time_s: float = 0.0
    speed: float = 5.0
    playing: bool = True
    follow: bool = True


@dataclass
class Pinned:
    """A run kept as the baseline overlay, with a label saying what it was."""

    label: str
    time_s: list[float] = field(default_factory=list)
    series: dict[str, list[float]] = field(default_factory=dict)
