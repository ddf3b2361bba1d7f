"""POST /linearizations: the linear model about straight running and everything derived from it."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from backend.api import convert
from shared_models import ErrorBody
from shared_models.linearization import LinearizationRequest, LinearizationResponse

router = APIRouter(prefix="/linearizations", tags=["linearizations"])
ERRORS: dict[int | str, dict[str, Any]] = {404: {"model": ErrorBody}, 422: {"model": ErrorBody}}


@router.post(
    "",
    summary="Linearise about straight running",
    description=(
        "A, B in z = [v, p, r, phi, psi] (SI, rad), eigenvalues, the roll mode beside T0, transfer functions "
        "delta -> phi, r, psi, v, Nomoto constants, pivot point, Fossen's decoupled subsystems, Bode data "
        "and "
        "the other method's matrices with the difference."
    ),
    responses=ERRORS,
    openapi_extra={
        "requestBody": {
            "content": {"application/json": {"example": {"vessel": "naval_vessel", "speed_m_s": 8.0}}}
        }
    },
)
def create_linearization(request: LinearizationRequest) -> LinearizationResponse:
    return convert.run_linearization(request)
