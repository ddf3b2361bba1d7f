"""POST /manoeuvres (one standard manoeuvre) and POST /manoeuvres/report (all of them, with IMO verdicts)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from backend.api import convert
from shared_models import ErrorBody
from shared_models.manoeuvres import ManoeuvreRequest, ManoeuvreResponse, ReportRequest, ReportResponse

router = APIRouter(prefix="/manoeuvres", tags=["manoeuvres"])
ERRORS: dict[int | str, dict[str, Any]] = {404: {"model": ErrorBody}, 422: {"model": ErrorBody}}


@router.post(
    "",
    summary="Run one standard manoeuvre",
    description=(
        "turning_circle, zigzag, initial_turning, pullout or spiral from straight running: the time history "
        "(as simulations), the metrics (advance, transfer and tactical diameter from the position and "
        "heading at the rudder order; overshoots; residual yaw rate; the r-delta curve) and the IMO "
        "MSC.137(76) criteria the manoeuvre bears on."
    ),
    responses=ERRORS,
    openapi_extra={
        "requestBody": {
            "content": {
                "application/json": {
                    "example": {
                        "vessel": "naval_vessel",
                        "kind": "zigzag",
                        "rudder_deg": 10,
                        "heading_deg": 10,
                    }
                }
            }
        }
    },
)
def create_manoeuvre(request: ManoeuvreRequest) -> ManoeuvreResponse:
    return convert.run_manoeuvre(request)


@router.post(
    "/report",
    summary="The standard-manoeuvre report of a vessel",
    description=(
        "Turning circles (35 deg or the rudder limit), initial turning, 10/10 and 20/20 zig-zags and "
        "pull-outs to both sides, and a direct spiral; the IMO MSC.137(76) 5.3 verdicts on the worse side. "
        "Stopping ability is not assessed (no astern propulsion in the models). A few seconds of compute."
    ),
    responses=ERRORS,
    openapi_extra={"requestBody": {"content": {"application/json": {"example": {"vessel": "naval_vessel"}}}}},
)
def create_report(request: ReportRequest) -> ReportResponse:
    return convert.run_report(request)
