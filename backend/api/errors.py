"""Every error leaves as HTTP 4xx with ``{"detail": ..., "errors": [{"field", "message"}]}``."""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

MAX_BODY_BYTES = 2 * 1024 * 1024


class ApiError(Exception):
    def __init__(self, status: int, detail: str, errors: list[dict[str, str]] | None = None) -> None:
        super().__init__(detail)
        self.status = status
        self.detail = detail
        self.errors = errors or []


def field_error(status: int, field: str, message: str) -> ApiError:
    return ApiError(status, f"{field}: {message}", [{"field": field, "message": message}])


def _loc(loc: tuple[Any, ...]) -> str:
    parts = [str(p) for p in loc if p not in ("body",)]
    # drop the union tag pydantic inserts for discriminated unions (rudder.step.angle_deg -> rudder.angle_deg)
    tags = {"step", "sine", "chirp", "zigzag", "timeseries"}
    out = [p for i, p in enumerate(parts) if not (i > 0 and parts[i - 1] == "rudder" and p in tags)]
    return ".".join(out) or "body"


_HTTP_METHODS = {"get", "put", "post", "delete", "options", "head", "patch", "trace"}


def _allowed_methods(request: Request) -> str | None:
    """Every documented method of every path template matching the request's path (None: no match).
    Starlette's own 405 names only the first route's (GET /sensitivity/{id} hid DELETE /sensitivity/{id})."""
    parts = request.url.path.rstrip("/").split("/")
    methods: set[str] = set()
    for template, operations in request.app.openapi().get("paths", {}).items():
        pattern = template.rstrip("/").split("/")
        if len(pattern) == len(parts) and all(
            t == p or (t.startswith("{") and t.endswith("}") and p != "")
            for t, p in zip(pattern, parts, strict=True)
        ):
            methods |= {m.upper() for m in operations if m in _HTTP_METHODS}
    return ", ".join(sorted(methods)) if methods else None


def install(app: FastAPI) -> None:
    @app.exception_handler(ApiError)
    async def api_error(_: Request, exc: ApiError) -> JSONResponse:
        return JSONResponse(status_code=exc.status, content={"detail": exc.detail, "errors": exc.errors})

    @app.exception_handler(RequestValidationError)
    async def validation_error(_: Request, exc: RequestValidationError) -> JSONResponse:
        errors = []
        for e in exc.errors():
            field = _loc(tuple(e.get("loc", ())))
            message = str(e.get("msg", "invalid"))
            if e.get("type") == "missing" and field == "body":
                message = "a JSON request body is required"
            errors.append({"field": field, "message": message})
        summary = "; ".join(f"{e['field']}: {e['message']}" for e in errors[:5])
        return JSONResponse(
            status_code=422, content={"detail": f"invalid request: {summary}", "errors": errors}
        )

    @app.exception_handler(StarletteHTTPException)
    async def http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        if exc.status_code == 400 and "parsing the body" in str(exc.detail):
            # FastAPI's 400 for a body it cannot decode (not UTF-8): the same 422 as any malformed JSON
            message = "the body is not valid JSON (UTF-8 text expected)"
            return JSONResponse(
                status_code=422,
                content={
                    "detail": f"invalid request: body: {message}",
                    "errors": [{"field": "body", "message": message}],
                },
            )
        # keep the exception's headers: a 405 must say which methods are allowed (RFC 9110)
        headers = getattr(exc, "headers", None)
        allow = _allowed_methods(request) if exc.status_code == 405 else None
        if allow is not None:
            headers = {**(headers or {}), "Allow": allow}
        return JSONResponse(
            status_code=exc.status_code,
            content={"detail": str(exc.detail), "errors": []},
            headers=headers,
        )

    @app.exception_handler(Exception)
    async def unexpected(_: Request, exc: Exception) -> JSONResponse:  # pragma: no cover - a bug guard
        return JSONResponse(
            status_code=500, content={"detail": f"internal error: {type(exc).__name__}", "errors": []}
        )


class BodySizeLimit:
    """Reject bodies over ``MAX_BODY_BYTES`` with 413, by Content-Length or while streaming."""

    def __init__(self, app: ASGIApp, limit: int = MAX_BODY_BYTES) -> None:
        self.app = app
        self.limit = limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        for name, value in scope.get("headers", []):
            if name == b"content-length" and value.isdigit() and int(value) > self.limit:
                await self._reject(send)
                return
        seen = 0

        async def limited() -> Message:
            nonlocal seen
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.limit:
                    raise _BodyTooLargeError
            return message

        try:
            await self.app(scope, limited, send)
        except _BodyTooLargeError:
            await self._reject(send)

    async def _reject(self, send: Send) -> None:
        body = (
            b'{"detail":"request body too large: at most 2 MB (2097152 bytes)",'
            b'"errors":[{"field":"body","message":"at most 2 MB"}]}'
        )
        await send(
            {
                "type": "http.response.start",
                "status": 413,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})


class _BodyTooLargeError(Exception):
    pass
