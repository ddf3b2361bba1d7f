"""What the routers share: the compute gate, the settings and the job registries as dependencies, a job's
202 answer and its cancel, and the documented error answers."""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Annotated, Any, TypeVar

from fastapi import APIRouter, Depends, Path, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, TypeAdapter, ValidationError
from starlette.concurrency import run_in_threadpool

from backend.api import errors, security
from backend.api.compute import Gate
from backend.services.jobs import FINISHED, Jobs
from backend.settings import SecuritySettings, Settings
from shared_models import ErrorBody

M = TypeVar("M", bound=BaseModel)

BODY_MODELS: list[type[BaseModel]] = []
"""Request bodies validated in a compute thread (:func:`parse`); ``app.py`` adds their schemas to the
OpenAPI document, which FastAPI would otherwise only know from a body parameter."""


def body_doc(model: type[BaseModel], example: Any) -> dict[str, Any]:
    """``openapi_extra`` documenting ``model`` as the JSON request body, with an example."""
    BODY_MODELS.append(model)
    schema = {"$ref": f"#/components/schemas/{model.__name__}"}
    return {
        "requestBody": {
            "required": True,
            "content": {"application/json": {"schema": schema, "example": example}},
        }
    }


def parse(model: type[M] | TypeAdapter[Any], body: bytes, tags: tuple[str, ...] = ()) -> Any:
    """The request body as ``model`` (a model, or a :class:`~pydantic.TypeAdapter` of a tagged union),
    validated by pydantic-core straight from the bytes. Call it in a compute thread: a 2 MB batch takes
    0.1 s to validate, which on the event loop would stall /health. Errors are the same 422 as FastAPI's own
    validation (``errors.py``); in a tagged union (``tags``: its members' tags), a bad or missing tag names
    the tag's field and a member's field is named without its tag (``table.parameters`` -> ``parameters``)."""
    if not body.strip():
        raise RequestValidationError([{"type": "missing", "loc": ("body",), "msg": "Field required"}])
    try:
        if isinstance(model, TypeAdapter):
            return model.validate_json(body)
        return model.model_validate_json(body)
    except ValidationError as err:
        raise RequestValidationError(
            [{**e, "loc": ("body", *_union_loc(e, tags))} for e in err.errors(include_url=False)]
        ) from None


def _union_loc(error: Any, tags: tuple[str, ...]) -> tuple[Any, ...]:
    loc = tuple(error["loc"])
    if error["type"] in ("union_tag_invalid", "union_tag_not_found"):  # ctx: "'from_' | 'from'"
        names = re.findall(r"'([^']+)'", str((error.get("ctx") or {}).get("discriminator", "")))
        return (*loc, names[-1]) if names else loc
    return loc[1:] if loc and loc[0] in tags else loc


def gate(request: Request) -> Gate:
    g: Gate = request.app.state.gate
    return g


GateDep = Annotated[Gate, Depends(gate)]


def settings(request: Request) -> Settings:
    conf: Settings = request.app.state.settings
    return conf


SettingsDep = Annotated[Settings, Depends(settings)]


def jobs_of(kind: str) -> Callable[[Request], Jobs[Any, Any]]:
    """The dependency giving the registry of ``kind``'s jobs (``app.state.jobs``, built in ``app.py``)."""

    def registry(request: Request) -> Jobs[Any, Any]:
        reg: Jobs[Any, Any] = request.app.state.jobs[kind]
        return reg

    return registry


CANCEL_WAIT_S = 10.0  # DELETE waits this long for a running job to stop (it stops within one chunk)


def no_job(kind: str, job_id: str) -> errors.ApiError:
    return errors.field_error(404, "job_id", f"no {kind} job {job_id!r} (unknown, or finished and expired)")


async def submit(reg: Jobs[Any, Any], request_json: str, plan: Any) -> tuple[Any, str]:
    """A new job of ``reg``'s kind (a few small writes to the store: in a thread, never on the event loop):
    its view and the cancel token, given once, to its creator. Too many jobs: 429 (``errors.py``)."""
    token = security.new_token()
    view = await run_in_threadpool(reg.submit, request_json, plan, security.digest(token))
    return view, token


def accepted(request: Request, job_id: str, answer: BaseModel) -> JSONResponse:
    """The 202 of a job, ``Location`` its URL."""
    return JSONResponse(
        status_code=202,
        content=answer.model_dump(mode="json"),
        headers={"Location": f"{request.url.path.rstrip('/')}/{job_id}"},
    )


def cancel(reg: Jobs[Any, Any], job_id: str, token: str | None, conf: SecuritySettings) -> Any:
    """DELETE of a job: its creator's token or the admin's (401/403), the cancel, and a wait of at most
    :data:`CANCEL_WAIT_S` for it to stop; the job's view as it then is."""
    current = reg.record(job_id)
    if current is None:
        raise no_job(reg.kind.name, job_id)
    security.authorize(conf, token, current.cancel_token_sha256, "cancelling this job")
    record = reg.cancel(job_id)
    if record is not None and record.status not in FINISHED:
        reg.wait(job_id, CANCEL_WAIT_S)
    view = reg.get(job_id)
    if view is None:
        raise no_job(reg.kind.name, job_id)
    return view


ERRORS: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "Unknown vessel (the message lists the known ids)."},
    408: {"model": ErrorBody, "description": "The request body did not arrive within 30 s."},
    413: {"model": ErrorBody, "description": "Request body over 2 MB."},
    415: {"model": ErrorBody, "description": "A body that is not JSON (Content-Type application/json)."},
    422: {"model": ErrorBody, "description": "Invalid input, or work beyond a published limit."},
    503: {
        "model": ErrorBody,
        "description": "Every compute slot is busy and the queue is full (see Retry-After), or the "
        "computation passed its deadline.",
        "headers": {"Retry-After": {"description": "Seconds to wait", "schema": {"type": "integer"}}},
    },
}


BearerDep = security.BearerDep
SecurityDep = Annotated[SecuritySettings, Depends(security.settings)]

TOKEN_ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorBody, "description": "No `Authorization: Bearer <token>` header."},
    403: {"model": ErrorBody, "description": "A token that is neither its creator's nor the admin's."},
}


def job_routes(
    router: APIRouter,
    kind: str,
    noun: str,
    view: Callable[[Any, str], M],
    model: type[M],
    post: str,
) -> None:
    """GET and DELETE ``/{job_id}`` on ``router`` for the jobs of ``kind`` whose answer (``model``) is
    ``view(job view, job id)``: the job's status and answer, and its cancel by the creator's or the
    admin's token. ``noun`` names the kind in the summaries ("an uncertainty job"), ``post`` the
    resource whose 202 answer gave the id. The routes keep the names ``get_<kind>_job`` and
    ``cancel_<kind>_job`` (the OpenAPI operation ids)."""
    jobs = Depends(jobs_of(kind))
    job_id_doc = Path(description=f"Job id from the 202 answer of POST {post}.")

    @router.get(
        "/{job_id}",
        summary=f"{noun} job: status, progress, the answer when done",
        responses={404: {"model": ErrorBody}},
        response_model=model,
        name=f"get_{kind}_job",
    )
    def get_job(job_id: str = job_id_doc, reg: Jobs[Any, Any] = jobs) -> Any:
        return view(reg.get(job_id), job_id)

    @router.delete(
        "/{job_id}",
        summary=f"Cancel {noun[0].lower() + noun[1:]} job (its creator's token, or the admin's)",
        description="Stops a queued or running job, whichever server process on the database runs it. "
        "Needs `Authorization: Bearer <cancel_token>` (the 202 answer's) or the admin token: 401 without, "
        "403 with another.",
        responses={404: {"model": ErrorBody}, **TOKEN_ERRORS},
        response_model=model,
        name=f"cancel_{kind}_job",
    )
    def cancel_job(
        token: BearerDep,
        conf: SecurityDep,
        job_id: str = job_id_doc,
        reg: Jobs[Any, Any] = jobs,
    ) -> Any:
        return view(cancel(reg, job_id, token, conf), job_id)
