"""GET /vessels and /vessels/{id}: each vessel's summary and its parameter table."""

from __future__ import annotations

import functools
import math

from backend.ships import commands, simulate
from backend.ships.params import Parameter
from backend.ships.vessels import VesselDefinition, is_stored_id
from backend.ships.vessels.base import Vessel
from shared_models import ParameterInfo, SteeringInfo, VesselDetail, VesselSummary
from shared_models.stored_vessels import StoredVessel
from shared_models.vessels import EquationInfo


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
        family=v.family,
        origin="stored" if is_stored_id(v.id) else "builtin",
    )


def definition_summary(d: VesselDefinition) -> VesselSummary:
    """A stored ship's summary from its definition alone (GET /vessels binds no model to list it)."""
    published = d.table.published
    return VesselSummary(
        id=d.id,
        name=d.name,
        description=d.description,
        length_m=published["L_pp"],
        nominal_speed_m_s=published["U_nom"],
        dof=d.dof,
        source=d.source,
        hull_style=d.hull_style,  # type: ignore[arg-type]  # one of the Literal's values (checked on load)
        family=d.family,
        origin="stored" if is_stored_id(d.id) else "builtin",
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


ZERO_RUDDER_S = 120.0
ZERO_RUDDER_DEG = 0.5  # a heading change beyond this after 120 s at zero rudder is a turn


@functools.lru_cache(maxsize=64)
def zero_rudder_turn(vessel_id: str) -> str | None:
    """The side the vessel turns to at zero rudder: a straight run at its nominal speed (a positive yaw
    rate, heading increasing, turns to starboard). None: it keeps its heading within 0.5 deg."""
    result = simulate.simulate(vessel_id, commands.Step(0.0), duration=ZERO_RUDDER_S, sample_time=1.0)
    psi = result.series.get("psi")
    if psi is None or not psi.size or not math.isfinite(float(psi[-1])):
        return None
    heading = math.degrees(float(psi[-1]))
    if abs(heading) <= ZERO_RUDDER_DEG:
        return None
    return "starboard" if heading > 0.0 else "port"


def vessel_detail(v: Vessel) -> VesselDetail:
    published = v.table.published
    max_angle, max_rate, tau = v.steering_defaults()
    return VesselDetail(
        **vessel_summary(v).model_dump(),
        parameters=[parameter_info(p, published[p.name]) for p in v.table],
        steering=SteeringInfo(max_angle_deg=max_angle, max_rate_deg_s=max_rate, time_constant_s=tau),
        references=list(v.references),
        equations=[EquationInfo(title=e.title, latex=list(e.latex), source=e.source) for e in v.equations],
        notes=list(v.notes),
        zero_rudder_turn=zero_rudder_turn(v.id),  # type: ignore[arg-type]  # "port", "starboard" or None
        linear_note=v.linear_note,
        min_speed_m_s=v.min_speed(),
        min_speed_fraction=v.min_speed_fraction,
        min_speed_reason=v.min_speed_reason,
    )


def stored_detail(v: Vessel, warnings: list[str]) -> StoredVessel:
    """A stored ship as POST /vessels and GET /vessels/{id} answer it: its detail, model, warnings and
    definition (no token: the POST adds its own)."""
    assert v.definition is not None
    return StoredVessel(
        **vessel_detail(v).model_dump(),
        model={"sway_yaw": "linear", "mmg4": "mmg"}.get(v.family, v.family),  # the API's model names
        warnings=warnings,
        definition=v.definition.to_json(),
    )
