"""What the routers share: the compute gate as a dependency and the documented error answers."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Depends, Request

from backend.api.compute import Gate
from shared_models import ErrorBody


def gate(request: Request) -> Gate:
    g: Gate = request.app.state.gate
    return g


GateDep = Annotated[Gate, Depends(gate)]

ERRORS: dict[int | str, dict[str, Any]] = {
    404: {"model": ErrorBody, "description": "Unknown vessel (the message lists the known ids)."},
    408: {"model": ErrorBody, "description": "The request body did not arrive within 30 s."},
    413: {"model": ErrorBody, "description": "Request body over 2 MB."},
    422: {"model": ErrorBody, "description": "Invalid input, or work beyond a published limit."},
    503: {
        "model": ErrorBody,
        "description": "Every compute slot is busy and the queue is full (see Retry-After), or the "
        "computation passed its deadline.",
        "headers": {"Retry-After": {"description": "Seconds to wait", "schema": {"type": "integer"}}},
    },
}
