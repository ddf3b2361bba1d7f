"""GET /vessels and /vessels/{id}: each vessel's summary and its parameter table."""

from __future__ import annotations

import math

from backend.ships.params import Parameter
from backend.ships.vessels.base import Vessel
from shared_models import ParameterInfo, SteeringInfo, VesselDetail, VesselSummary


def vessel_summary(v: Vessel) -> VesselSummary:
    return VesselSummary(
        id=v.id,
        name=v.name,
        description=v.description,
        length_m=v.length,
        nominal_speed_m_s=v.nominal_speed,
        dof=v.dof,
        source=v.source,
        hull_style=v.hull_style,  # type: ignore[arg-type]  # one of the Literal's values (a test checks)
    )


def _finite(x: float) -> float | None:
    return x if math.isfinite(x) else None


def parameter_info(p: Parameter, value: float) -> ParameterInfo:
    r = p.admissible
    return ParameterInfo(
        name=p.name,
        symbol=p.symbol,
        value=value,
        unit=p.unit,
        description=p.description,
        source=p.source,
        group=p.group,
        derived=p.derived is not None,
        admissible=r.text,
        minimum=_finite(r.lo),
        minimum_exclusive=r.lo_open and math.isfinite(r.lo),
        maximum=_finite(r.hi),
        maximum_exclusive=r.hi_open and math.isfinite(r.hi),
        unused=p.unused,
    )


def vessel_detail(v: Vessel) -> VesselDetail:
    published = v.table.published
    max_angle, max_rate, tau = v.steering_defaults()
    return VesselDetail(
        **vessel_summary(v).model_dump(),
        parameters=[parameter_info(p, published[p.name]) for p in v.table],
        steering=SteeringInfo(max_angle_deg=max_angle, max_rate_deg_s=max_rate, time_constant_s=tau),
        references=list(v.references),
    )
