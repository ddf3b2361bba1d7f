"""POST /uncertainty (Monte Carlo over the coefficients, at once or as a job); GET/DELETE of its jobs."""

from __future__ import annotations

from collections.abc import AsyncIterator
from typing import Annotated

from fastapi import APIRouter, Depends, Request
from fastapi.responses import JSONResponse, Response, StreamingResponse

from backend.api import errors
from backend.api.compute import REMOTE
from backend.api.convert import uncertainty as convert
from backend.api.routes import deps
from backend.api.routes.deps import (
    ERRORS,
    GateDep,
    SettingsDep,
    body_doc,
    parse,
)
from backend.services.engines import Engine
from backend.services.jobs import Jobs
from backend.services.uncertainty_job import NAME, JobView
from backend.ships import uncertainty, work
from shared_models import ErrorBody
from shared_models.uncertainty import UncertaintyJob, UncertaintyRequest, UncertaintyResponse

router = APIRouter(prefix="/uncertainty", tags=["uncertainty"])

EXAMPLE = {
    "vessel": "container_rpmm",
    "samples": 200,
    "seed": 1,
    "spread": {"distribution": "normal", "percent": 10},
    "manoeuvre": {"kind": "turning_circle"},
}


def engine(request: Request) -> Engine:
    eng: Engine = request.app.state.engine
    return eng


JobsDep = Annotated[Jobs[int, JobView], Depends(deps.jobs_of(NAME))]
EngineDep = Annotated[Engine, Depends(engine)]


def job_view(view: JobView | None, job_id: str) -> UncertaintyJob:
    if view is None:
        raise deps.no_job(NAME, job_id)
    record, samples = view.record, view.samples
    result = UncertaintyResponse.model_validate_json(record.result) if record.result else None
    return UncertaintyJob(
        job_id=record.id,
        status=record.status,  # type: ignore[arg-type]
        progress=record.progress,
        samples_done=round(record.progress * samples),
        samples=samples,
        message=record.message,
        result=result,
    )


@router.post(
    "",
    summary="Monte Carlo over the coefficients: bands of a run, or the spread of a manoeuvre's metrics",
    description=(
        "N samples of the chosen coefficients (normal or uniform, in percent of each value), each from its "
        "own seed. `simulation`: 5/50/95 % bands of every series on the run's time grid. `manoeuvre`: "
        "percentiles, mean and its 95 % confidence interval of each metric, and the probability of passing "
        "each IMO criterion. Small studies are answered at once (200); large ones, or `mode: job`, return "
        "202 with a job (GET/DELETE /uncertainty/{job_id}). With RUDDERLAB_DASK_SCHEDULER set the samples "
        "run on that Dask cluster; the numbers are the same on any engine."
    ),
    response_model=UncertaintyResponse,
    response_class=JSONResponse,
    responses={
        **ERRORS,
        202: {"model": UncertaintyJob, "description": "Accepted as a job; `Location` is its URL."},
        429: {"model": ErrorBody, "description": "Too many jobs queued or running."},
    },
    openapi_extra=body_doc(UncertaintyRequest, EXAMPLE),
)
async def create_uncertainty(
    request: Request, reg: JobsDep, eng: EngineDep, gate: GateDep, conf: SettingsDep
) -> Response:
    raw = await request.body()

    def compute(budget: work.Budget) -> list[bytes] | tuple[str, int] | convert.Planned:
        body = parse(UncertaintyRequest, raw)
        p = convert.plan(body)
        small = convert.small(p, conf.uncertainty)
        if body.mode == "job" or (body.mode == "auto" and not small):
            return body.model_dump_json(), p.samples
        if not small:
            raise errors.field_error(
                422,
                "mode",
                f"{p.samples} samples are more than a study answered at once may have "
                f"({convert.SYNC_MAX_SAMPLES} runs and {conf.uncertainty.sync_max_output} output samples in "
                f"all, or {convert.SYNC_MAX_MANOEUVRES} manoeuvres); "
                "use mode auto or job",
            )
        if eng.remote:  # planned in the slot; the cluster is waited for outside it
            return convert.Planned(p, budget)
        return run_plan(p, eng, budget)

    outcome = await gate.run(request, compute)
    if isinstance(outcome, convert.Planned):
        planned = outcome
        collected = await REMOTE.run(
            request, planned.budget, lambda: convert.collect(planned.plan, eng, planned.budget)
        )
        outcome = await gate.run(request, lambda _: convert.finish(planned.plan, collected, eng.name))
    if isinstance(outcome, list):
        return answer(outcome)
    stored, samples = outcome
    job, token = await deps.submit(reg, stored, samples)
    view = job_view(job, job.record.id).model_copy(update={"cancel_token": token})  # given once, here
    return deps.accepted(request, job.record.id, view)


STREAM_ABOVE = 1 << 20  # bytes: a larger answer is sent part by part, each part freed once sent


def answer(parts: list[bytes]) -> Response:
    """The answer's parts as one response: a large one streamed (the event loop sends a part when the
    socket has room, so the answer is never in memory twice), a small one at once."""
    size = sum(len(b) for b in parts)
    if size <= STREAM_ABOVE:
        return Response(b"".join(parts), media_type="application/json")
    parts.reverse()

    async def body() -> AsyncIterator[bytes]:
        try:
            while parts:
                yield parts.pop()
        finally:
            convert.trim()  # the parts were freed here, in the event loop's thread (its arena)

    return StreamingResponse(body(), media_type="application/json", headers={"Content-Length": str(size)})


def run_plan(p: uncertainty.Plan, eng: Engine, budget: work.Budget) -> list[bytes]:
    """A study answered at once on ``eng``, in this thread: the answer's JSON in parts."""
    return convert.finish(p, convert.collect(p, eng, budget), eng.name)


deps.job_routes(router, NAME, "An uncertainty", job_view, UncertaintyJob, "/uncertainty")
