"""POST /simulations (JSON, CSV or .mat) and POST /simulations/batch."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Header, Query, Request
from fastapi.responses import JSONResponse, Response

from backend.api.convert import simulations as convert
from backend.api.routes.deps import ERRORS, GateDep, body_doc, parse
from backend.ships import work
from shared_models.simulation import BatchRequest, BatchResponse, SimulationRequest, SimulationResponse

router = APIRouter(prefix="/simulations", tags=["simulations"])

EXAMPLE = {
    "vessel": "naval_vessel",
    "duration_s": 150,
    "sample_time_s": 0.1,
    "rudder": {"kind": "step", "angle_deg": 10, "start_s": 0},
    "parameter_scale": {"N_|u|r": 1.5},
}


@router.post(
    "",
    summary="Simulate one run",
    description=(
        "A time history from straight running. `?format=csv` (or `Accept: text/csv`) returns CSV with one "
        "header row; `?format=mat` a MATLAB/Octave .mat file with `time_s` and every series."
    ),
    response_model=SimulationResponse,
    responses={**ERRORS, 200: {"content": {"text/csv": {}, "application/x-matlab-data": {}}}},
    response_class=JSONResponse,
    openapi_extra=body_doc(SimulationRequest, EXAMPLE),
)
async def create_simulation(
    request: Request,
    gate: GateDep,
    format: Annotated[convert.Format | None, Query(description="json (default), csv or mat")] = None,
    accept: Annotated[str | None, Header()] = None,
) -> Response:
    fmt: convert.Format = format or ("csv" if accept and "text/csv" in accept else "json")
    raw = await request.body()

    def compute(budget: work.Budget) -> Response:
        body = parse(SimulationRequest, raw)
        content, media = convert.run(body, fmt, budget)
        disposition = {"Content-Disposition": f'attachment; filename="{body.vessel}.mat"'}
        return Response(content, media_type=media, headers=disposition if fmt == "mat" else None)

    return await gate.run(request, compute)


@router.post(
    "/batch",
    summary="Simulate many runs",
    description=(
        "Up to 1000 runs in one request; results in the order of `runs`. Every run is checked and its work "
        "counted before the first starts: at most 2 000 000 output samples and 20 000 000 RK4 steps in all "
        "(GET /health lists the limits)."
    ),
    response_model=BatchResponse,
    response_class=JSONResponse,
    responses=ERRORS,
    openapi_extra=body_doc(BatchRequest, {"runs": [EXAMPLE, EXAMPLE]}),
)
async def create_simulation_batch(request: Request, gate: GateDep) -> Response:
    raw = await request.body()
    content = await gate.run(request, lambda budget: convert.run_batch(parse(BatchRequest, raw), budget))
    return Response(content, media_type="application/json")
