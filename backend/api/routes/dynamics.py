"""POST /dynamics: model exchange for other tools' integrators."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from backend.api import convert
from shared_models import ErrorBody
from shared_models.dynamics import DynamicsRequest, DynamicsResponse

router = APIRouter(prefix="/dynamics", tags=["dynamics"])
ERRORS: dict[int | str, dict[str, Any]] = {404: {"model": ErrorBody}, 422: {"model": ErrorBody}}
EXAMPLE = {
    "vessel": "naval_vessel",
    "state": {"u_m_s": 8.0, "v_m_s": 0.2, "p_rad_s": 0.0, "r_rad_s": -0.01, "phi_rad": 0.02, "psi_rad": 0.0},
    "rudder_rad": 0.1,
}


@router.post(
    "",
    summary="Evaluate the right-hand side",
    description="dx/dt and the hull forces at a state, for an integrator of your own.",
    responses=ERRORS,
    openapi_extra={"requestBody": {"content": {"application/json": {"example": EXAMPLE}}}},
)
def evaluate_dynamics(request: DynamicsRequest) -> DynamicsResponse:
    return convert.run_dynamics(request)
