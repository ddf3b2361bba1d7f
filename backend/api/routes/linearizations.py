"""POST /linearizations: the linear model about straight running and everything derived from it."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse, Response

from backend.api.convert import linearizations as convert
from backend.api.routes.deps import ERRORS, GateDep, body_doc, parse
from shared_models.linearization import LinearizationRequest, LinearizationResponse

router = APIRouter(prefix="/linearizations", tags=["linearizations"])


@router.post(
    "",
    summary="Linearise about straight running",
    description=(
        "A, B in z = [v, p, r, phi, psi] (SI, rad), eigenvalues, the roll mode beside T0, transfer functions "
        "delta -> phi, r, psi, v, Nomoto constants, pivot point, Fossen's decoupled subsystems, Bode data "
        "and "
        "the other method's matrices with the difference."
    ),
    response_model=LinearizationResponse,
    response_class=JSONResponse,
    responses=ERRORS,
    openapi_extra=body_doc(LinearizationRequest, {"vessel": "naval_vessel", "speed_m_s": 8.0}),
)
async def create_linearization(request: Request, gate: GateDep) -> Response:
    raw = await request.body()

    def compute(_: object) -> bytes:
        return convert.run_linearization(parse(LinearizationRequest, raw)).model_dump_json().encode()

    return Response(await gate.run(request, compute), media_type="application/json")
