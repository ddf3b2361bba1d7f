from __future__ import annotations

from fastapi import APIRouter

from backend import __version__
from shared_models import Health

router = APIRouter(tags=["health"])


@router.get("/health", summary="Service health")
def get_health() -> Health:
    return Health(status="ok", version=__version__)
