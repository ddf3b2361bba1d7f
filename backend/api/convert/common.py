"""What several resources share: the vessel lookup, parameter overrides with the steering block, series."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
from pydantic import BaseModel

from backend.api import errors
from backend.ships import simulate
from backend.ships.environment import Current, Environment, Waves, Wind
from backend.ships.vessels import get_vessel
from backend.ships.vessels.base import Vessel
from shared_models.environment import EnvironmentSpec
from shared_models.simulation import SteeringOverride

DEG = 180.0 / math.pi

STEERING_PARAMETERS = {  # the steering block's fields -> the vessel parameters they set
    "max_angle_deg": "delta_max",
    "max_rate_deg_s": "delta_dot_max",
    "time_constant_s": "T_delta",
}
SERIES = {  # API series name -> (physics series, factor)
    "surge_m_s": ("u", 1.0),
    "sway_m_s": ("v", 1.0),
    "speed_m_s": ("speed", 1.0),
    "roll_rate_deg_s": ("p", DEG),
    "yaw_rate_deg_s": ("r", DEG),
    "heel_deg": ("phi", DEG),
    "heading_deg": ("psi", DEG),
    "north_m": ("north", 1.0),
    "east_m": ("east", 1.0),
    "shaft_speed_rpm": ("n", 60.0),
    "rudder_deg": ("delta", DEG),
    "rudder_command_deg": ("delta_c", DEG),
    "heading_command_deg": ("psi_d", DEG),
    "wave_elevation_m": ("zeta", 1.0),
}


def vessel_for(vessel_id: str) -> Vessel:
    """The vessel; 404 naming ``vessel`` (and the known ids) for an unknown one."""
    with errors.physics():
        return get_vessel(vessel_id)


def overrides(
    parameters: Mapping[str, float], steering: SteeringOverride | None
) -> tuple[dict[str, float], dict[str, str]]:
    """Absolute overrides with the ``steering`` block mapped onto the steering parameters, and the field
    names to report for them (``parameters.T_delta`` given as ``steering.time_constant_s``)."""
    out = dict(parameters)
    fields: dict[str, str] = {}
    if steering is not None:
        for api_name, param in STEERING_PARAMETERS.items():
            value = getattr(steering, api_name)
            if value is None:
                continue
            if param in out:
                raise errors.field_error(
                    422, f"steering.{api_name}", f"also given as parameters[{param!r}]; give it once"
                )
            out[param] = value
            fields[f"parameters.{param}"] = f"steering.{api_name}"
    return out, fields


def series_arrays(result: simulate.SimulationResult) -> dict[str, np.ndarray]:
    """The API series (degrees) of a run, in the schema's order; a channel the vessel lacks is absent."""
    return {
        api_name: result.series[name] * factor
        for api_name, (name, factor) in SERIES.items()
        if name in result.series
    }


ENVIRONMENT_FIELDS = {  # physics names -> request fields
    "current": "environment.current",
    "current.speed": "environment.current.speed_m_s",
    "current.towards": "environment.current.towards_deg",
    "wind": "environment.wind",
    "wind.speed": "environment.wind.speed_m_s",
    "wind.from": "environment.wind.from_deg",
    "waves": "environment.waves",
    **{
        f"waves.{name}": f"environment.waves.{field}"
        for name, field in (
            ("significant_height", "significant_height_m"),
            ("peak_period", "peak_period_s"),
            ("from", "from_deg"),
            ("spectrum", "spectrum"),
            ("gamma", "gamma"),
            ("components", "components"),
            ("seed", "seed"),
        )
    },
}


def environment(spec: EnvironmentSpec | None) -> Environment | None:
    """The physics environment of a request's ``environment`` (degrees -> radians)."""
    if spec is None:
        return None
    current, wind, waves = spec.current, spec.wind, spec.waves
    return Environment(
        current=None if current is None else Current(current.speed_m_s, math.radians(current.towards_deg)),
        wind=None if wind is None else Wind(wind.speed_m_s, math.radians(wind.from_deg)),
        waves=None
        if waves is None
        else Waves(
            waves.significant_height_m,
            waves.peak_period_s,
            math.radians(waves.from_deg),
            waves.spectrum,
            waves.gamma,
            waves.components,
            waves.seed,
        ),
    )


def non_finite(value: Any, path: str = "") -> Iterator[str]:
    """The dotted paths of every float in ``value`` (a model, a mapping, a sequence) that is not finite:
    JSON has no inf or NaN, and a response would carry them as nulls where a number is expected."""
    if isinstance(value, BaseModel):
        for name in type(value).model_fields:
            yield from non_finite(getattr(value, name), f"{path}.{name}" if path else name)
    elif isinstance(value, Mapping):
        for key, item in value.items():
            yield from non_finite(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            yield from non_finite(item, f"{path}.{i}")
    elif isinstance(value, float) and not math.isfinite(value):
        yield path


def refuse_non_finite(response: BaseModel, what: str) -> None:
    """422 naming ``parameters`` where ``response`` holds a number that is not finite: the parameters, each
    admissible, give ``what`` outside floating point (a product overflows, a pole sits at 0)."""
    bad = list(non_finite(response))
    if bad:
        shown = ", ".join(bad[:3]) + (f" and {len(bad) - 3} more" if len(bad) > 3 else "")
        raise errors.field_error(
            422,
            "parameters",
            f"these parameters give {what} that is not finite ({shown}): a size, mass or coefficient is far "
            "outside its physical scale",
        )
