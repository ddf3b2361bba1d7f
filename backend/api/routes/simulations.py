"""POST /simulations (JSON, CSV or .mat) and POST /simulations/batch."""

from __future__ import annotations

import csv
import io
from typing import Annotated, Any, Literal

import numpy as np
import scipy.io
from fastapi import APIRouter, Header, Query
from fastapi.responses import Response

from backend.api import convert, errors
from shared_models import ErrorBody
from shared_models.simulation import BatchRequest, BatchResponse, SimulationRequest, SimulationResponse

router = APIRouter(prefix="/simulations", tags=["simulations"])

EXAMPLE = {
    "vessel": "naval_vessel",
    "duration_s": 150,
    "sample_time_s": 0.1,
    "rudder": {"kind": "step", "angle_deg": 10, "start_s": 0},
    "parameter_scale": {"N_|u|r": 1.5},
}
ERRORS: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody},
    413: {"model": ErrorBody},
    422: {"model": ErrorBody},
}
Format = Literal["json", "csv", "mat"]


def _csv(table: dict[str, list[float]]) -> bytes:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    names = list(table)
    writer.writerow(names)
    writer.writerows(zip(*(table[n] for n in names), strict=True))
    return buf.getvalue().encode()


def _mat(table: dict[str, list[float]]) -> bytes:
    buf = io.BytesIO()
    scipy.io.savemat(
        buf,  # type: ignore[arg-type]  # scipy accepts file objects
        {n: np.asarray(v, dtype=float).reshape(-1, 1) for n, v in table.items()},
    )
    return buf.getvalue()


@router.post(
    "",
    summary="Simulate one run",
    description=(
        "A time history from straight running. `?format=csv` (or `Accept: text/csv`) returns CSV with one "
        "header row; `?format=mat` a MATLAB/Octave .mat file with `time_s` and every series."
    ),
    response_model=SimulationResponse,
    responses={**ERRORS, 200: {"content": {"text/csv": {}, "application/x-matlab-data": {}}}},
    openapi_extra={"requestBody": {"content": {"application/json": {"example": EXAMPLE}}}},
)
def create_simulation(
    request: SimulationRequest,
    format: Annotated[Format | None, Query(description="json (default), csv or mat")] = None,
    accept: Annotated[str | None, Header()] = None,
) -> SimulationResponse | Response:
    resp = convert.run_simulation(request)
    fmt = format or ("csv" if accept and "text/csv" in accept else "json")
    if fmt == "csv":
        return Response(_csv(convert.series_table(resp)), media_type="text/csv")
    if fmt == "mat":
        return Response(
            _mat(convert.series_table(resp)),
            media_type="application/x-matlab-data",
            headers={"Content-Disposition": f'attachment; filename="{resp.vessel}.mat"'},
        )
    return resp


@router.post(
    "/batch",
    summary="Simulate many runs",
    description="Up to 1000 runs in one request; results in the order of `runs`.",
    responses=ERRORS,
    openapi_extra={
        "requestBody": {"content": {"application/json": {"example": {"runs": [EXAMPLE, EXAMPLE]}}}}
    },
)
def create_simulation_batch(request: BatchRequest) -> BatchResponse:
    results = []
    for i, run in enumerate(request.runs):
        try:
            results.append(convert.run_simulation(run))
        except errors.ApiError as err:
            err.errors = [{"field": f"runs.{i}.{e['field']}", "message": e["message"]} for e in err.errors]
            err.detail = f"runs[{i}]: {err.detail}"
            raise
    return BatchResponse(results=results)
