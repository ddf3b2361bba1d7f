from __future__ import annotations

from fastapi import APIRouter, HTTPException

from backend.api import convert
from backend.ships.vessels import VESSELS, UnknownVesselError, get_vessel
from shared_models import ErrorBody, VesselDetail, VesselSummary

router = APIRouter(prefix="/vessels", tags=["vessels"])


@router.get("", summary="List the vessels")
def list_vessels() -> list[VesselSummary]:
    return [convert.vessel_summary(v) for v in VESSELS.values()]


@router.get("/{vessel_id}", summary="One vessel with every parameter", responses={404: {"model": ErrorBody}})
def read_vessel(vessel_id: str) -> VesselDetail:
    try:
        return convert.vessel_detail(get_vessel(vessel_id))
    except UnknownVesselError as err:
        raise HTTPException(status_code=404, detail=str(err)) from None
