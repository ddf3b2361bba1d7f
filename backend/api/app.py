"""The FastAPI application: routers under /api/v1, errors as {"detail", "errors"}."""

from __future__ import annotations

from fastapi import FastAPI, HTTPException, Request
from fastapi.responses import JSONResponse

from backend import __version__
from backend.api.routes import health, vessels

API_PREFIX = "/api/v1"


def create_app() -> FastAPI:
    app = FastAPI(
        title="RudderLab",
        version=__version__,
        description="Ship manoeuvring simulations and linearised models (Perez & Blanke, Fossen ch. 7).",
    )
    for module in (health, vessels):
        app.include_router(module.router, prefix=API_PREFIX)

    @app.exception_handler(HTTPException)
    async def http_error(_: Request, exc: HTTPException) -> JSONResponse:
        return JSONResponse(status_code=exc.status_code, content={"detail": str(exc.detail), "errors": []})

    return app


app = create_app()
