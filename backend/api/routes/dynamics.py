"""POST /dynamics: model exchange for other tools' integrators."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response

from backend.api.convert import dynamics as convert
from backend.api.routes.deps import ERRORS, GateDep, body_doc, parse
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
    openapi_extra=body_doc(DynamicsRequest, EXAMPLE),
)
async def evaluate_dynamics(request: Request, gate: GateDep) -> Response:
    raw = await request.body()

    def compute(_: object) -> bytes:
        return convert.run_dynamics(parse(DynamicsRequest, raw)).model_dump_json().encode()

    return Response(await gate.run(request, compute), media_type="application/json")
