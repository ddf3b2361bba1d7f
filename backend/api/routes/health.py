"""GET /health: answers at once (on the event loop, never behind a computation), with the limits."""

from __future__ import annotations

from fastapi import APIRouter

from backend import __version__
from backend.api.errors import MAX_BODY_BYTES
from backend.api.routes.deps import GateDep
from backend.ships.work import LIMITS
from shared_models import Health
from shared_models.common import Limits

router = APIRouter(tags=["health"])


@router.get("/health", summary="Service health and the published limits of a request")
async def get_health(gate: GateDep) -> Health:
    conf = gate.settings
    limits = Limits(
        max_body_bytes=MAX_BODY_BYTES,
        max_duration_s=LIMITS.max_duration_s,
        min_sample_time_s=LIMITS.min_sample_time_s,
        max_samples_per_run=LIMITS.max_samples_per_run,
        max_steps_per_run=LIMITS.max_steps_per_run,
        max_batch_runs=LIMITS.max_batch_runs,
        max_batch_samples=LIMITS.max_batch_samples,
        max_batch_steps=LIMITS.max_batch_steps,
        compute_slots=conf.slots,
        compute_queue=conf.queue,
        request_deadline_s=conf.deadline_s,
    )
    return Health(status="ok", version=__version__, limits=limits)
