from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

from backend.api.convert import vessels as convert
from backend.api.convert.common import vessel_for
from backend.ships.vessels import VESSELS
from shared_models import ErrorBody, VesselDetail, VesselSummary

router = APIRouter(prefix="/vessels", tags=["vessels"])


@router.get("", summary="List the vessels")
def list_vessels() -> list[VesselSummary]:
    return [convert.vessel_summary(v) for v in VESSELS.values()]


@router.get("/{vessel_id}", summary="One vessel with every parameter", responses={404: {"model": ErrorBody}})
def read_vessel(
    vessel_id: Annotated[
        str, Path(description="Vessel id, see GET /api/v1/vessels.", examples=list(VESSELS))
    ],
) -> VesselDetail:
    return convert.vessel_detail(vessel_for(vessel_id))
