"""POST /identifications (a ship's coefficients from trial records, at once or as a job); GET/DELETE of its
jobs."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Request
from fastapi.responses import Response
from starlette.concurrency import run_in_threadpool

from backend.api import errors, security
from backend.api.convert import identifications as convert
from backend.api.routes import deps
from backend.api.routes.deps import (
    ERRORS,
    GateDep,
    SettingsDep,
    body_doc,
    parse,
)
from backend.services import identification_job
from backend.services.identification_job import NAME, JobView
from backend.services.jobs import Jobs
from backend.ships import work
from shared_models import ErrorBody
from shared_models.identification import IdentificationJob, IdentificationRequest, IdentificationResponse

router = APIRouter(prefix="/identifications", tags=["identifications"])

# a 10 deg rudder step of the naval vessel with N_|u|r x1.2, 40 s sampled every 2 s (a record as the
# service's CSV export writes it, with fewer columns)
_HEADING = (0, -0.761, -2.621, -4.776, -6.999, -9.249, -11.49, -13.718, -15.948, -18.177, -20.398, -22.615,
            -24.832, -27.047, -29.258, -31.468, -33.678, -35.886, -38.093, -40.299, -42.504)  # fmt: skip
EXAMPLE = {
    "vessel": "naval_vessel",
    "parameters": ["N_|u|r"],
    "records": [
        {
            "label": "step 10 deg",
            "csv": "time_s,rudder_deg,heading_deg\n"
            + "".join(f"{2 * i},{0 if i == 0 else 10},{h}\n" for i, h in enumerate(_HEADING)),
        }
    ],
    "save_as": "naval vessel from trials",
}

JobsDep = Annotated[Jobs[int, JobView], Depends(deps.jobs_of(NAME))]


def job_view(view: JobView | None, job_id: str) -> IdentificationJob:
    if view is None:
        raise deps.no_job(NAME, job_id)
    record = view.record
    result = IdentificationResponse.model_validate_json(record.result) if record.result else None
    return IdentificationJob(
        job_id=record.id,
        status=record.status,  # type: ignore[arg-type]
        progress=record.progress,
        message=record.message,
        result=result,
    )


def save_of(request: Request) -> convert.Saver:
    return convert.saver(request.app.state.store, request.app.state.settings.vessels)


@router.post(
    "",
    summary="Identify a ship from trial records: estimates with intervals, the fit, a held-out validation",
    description=(
        "Output-error least squares: the base vessel driven by each record's measured rudder (no steering "
        "machine), from the record's initial state, its parameters (factors on the base's values, within "
        "their admissible ranges) fitted to every measured channel weighted by its noise level. The answer: "
        "each estimate with its standard error and 95 % interval, the correlation matrix, warnings for "
        "parameters the records cannot separate, the fit per record and channel, the validation records' "
        "errors and manoeuvre metrics, and `vessel_id`, the identified ship stored. A small identification "
        "is answered at once (200); a larger one, or `mode: job`, returns 202 with a job "
        "(GET/DELETE /identifications/{job_id})."
    ),
    response_model=IdentificationResponse,
    responses={
        **ERRORS,
        202: {"model": IdentificationJob, "description": "Accepted as a job; `Location` is its URL."},
        429: {"model": ErrorBody, "description": "Too many jobs queued or running."},
    },
    openapi_extra=body_doc(IdentificationRequest, EXAMPLE),
)
async def create_identification(request: Request, reg: JobsDep, gate: GateDep, conf: SettingsDep) -> Response:
    raw = await request.body()
    save = save_of(request)
    token = security.new_token()

    def compute(budget: work.Budget) -> convert.Fitted | tuple[str, int]:
        body = parse(IdentificationRequest, raw)
        p = convert.plan(body)
        small = convert.small(p)
        if body.mode == "job" or (body.mode == "auto" and not small):
            return body.model_dump_json(), p.typical_runs
        if not small:
            raise errors.field_error(
                422,
                "mode",
                f"the identification would take about {convert.typical_steps(p)} RK4 steps; at most "
                f"{convert.SYNC_MAX_STEPS} are answered at once: use mode auto or job",
            )
        return convert.fit(body, p, budget, None)

    outcome = await gate.run(request, compute)
    digest = security.digest(token)
    if isinstance(outcome, convert.Fitted):  # the ship stored outside the compute slot
        answer = await run_in_threadpool(convert.finish, outcome, save, digest, token)
        return Response(answer, media_type="application/json")
    request_json, runs = outcome
    stored = identification_job.wrap(request_json, digest)
    view = await run_in_threadpool(reg.submit, stored, runs, digest)
    job = job_view(view, view.record.id).model_copy(update={"cancel_token": token})  # given once, here
    return deps.accepted(request, view.record.id, job)


deps.job_routes(router, NAME, "An identification", job_view, IdentificationJob, "/identifications")
