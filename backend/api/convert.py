"""The single seam between ``shared_models`` (degrees, API names) and ``backend.ships`` (SI, radians)."""

from __future__ import annotations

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
    )


def vessel_detail(v: Vessel) -> VesselDetail:
    published = v.table.published
    max_angle, max_rate, tau = v.steering_defaults()
    return VesselDetail(
        **vessel_summary(v).model_dump(),
        parameters=[
            ParameterInfo(
                name=p.name,
                symbol=p.symbol,
                value=published[p.name],
                unit=p.unit,
                description=p.description,
                source=p.source,
                group=p.group,
                derived=p.derived is not None,
            )
            for p in v.table
        ],
        steering=SteeringInfo(max_angle_deg=max_angle, max_rate_deg_s=max_rate, time_constant_s=tau),
        references=list(v.references),
    )
