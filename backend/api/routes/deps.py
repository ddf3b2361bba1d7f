"""What the routers share: the compute gate as a dependency and the documented error answers."""

from __future__ import annotations

from typing import Annotated, Any, TypeVar

from fastapi import Depends, Request
from fastapi.exceptions import RequestValidationError
from pydantic import BaseModel, ValidationError

from backend.api import security
from backend.api.compute import Gate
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


def parse(model: type[M], body: bytes) -> M:
    """The request body as ``model``, validated by pydantic-core straight from the bytes. Call it in a
    compute thread: a 2 MB batch takes 0.1 s to validate, which on the event loop would stall /health.
    Errors are the same 422 as FastAPI's own validation (``errors.py``)."""
    if not body.strip():
        raise RequestValidationError([{"type": "missing", "loc": ("body",), "msg": "Field required"}])
    try:
        return model.model_validate_json(body)
    except ValidationError as err:
        raise RequestValidationError(
            [{**e, "loc": ("body", *e["loc"])} for e in err.errors(include_url=False)]
        ) from None


def gate(request: Request) -> Gate:
    g: Gate = request.app.state.gate
    return g


GateDep = Annotated[Gate, Depends(gate)]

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
SecurityDep = Annotated[security.SecuritySettings, Depends(security.settings)]

TOKEN_ERRORS: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorBody, "description": "No `Authorization: Bearer <token>` header."},
    403: {"model": ErrorBody, "description": "A token that is neither its creator's nor the admin's."},
}
