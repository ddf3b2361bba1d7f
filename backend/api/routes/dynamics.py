"""POST /dynamics: model exchange for other tools' integrators."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response

from backend.api.convert import dynamics as convert
from backend.api.routes.deps import ERRORS, GateDep
from shared_models.dynamics import DynamicsRequest, DynamicsResponse

router = APIRouter(prefix="/dynamics", tags=["dynamics"])
EXAMPLE = {
    "vessel": "naval_vessel",
    "state": {"u_m_s": 8.0, "v_m_s": 0.2, "p_rad_s": 0.0, "r_rad_s": -0.01, "phi_rad": 0.02, "psi_rad": 0.0},
    "rudder_rad": 0.1,
}


@router.post(
    "",
    summary="Evaluate the right-hand side",
    description="dx/dt and the hull forces at a state, for an integrator of your own.",
    response_model=DynamicsResponse,
    response_class=JSONResponse,
    responses=ERRORS,
    openapi_extra={"requestBody": {"content": {"application/json": {"example": EXAMPLE}}}},
)
async def evaluate_dynamics(body: DynamicsRequest, request: Request, gate: GateDep) -> Response:
    content = await gate.run(request, lambda _: convert.run_dynamics(body).model_dump_json().encode())
    return Response(content, media_type="application/json")
