"""The dashboard's side of a backend job (a sensitivity study, a Monte Carlo study, an identification):
follow it while it runs (:func:`follow`), take a POST's answer to its end (:func:`result_of`), say how it
ended when it did not finish (:func:`ended`), cancel it (:func:`cancel`). One way for every kind, used by
the worker (:mod:`frontend.worker`) and its Identify part (:mod:`frontend.identifying`); it calls the
backend and never touches a GUI handle."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, Protocol, TypeVar

from frontend.client import ApiError
from frontend.notices import Notices

POLL_S = 0.2  # between two looks at a job's progress
RUNNING = ("queued", "running")


class Job(Protocol):
    job_id: str
    status: str
    message: str | None


class ResultJob(Job, Protocol):
    """A job whose answer, once done, is its ``result`` (an uncertainty study, an identification)."""

    progress: float
    result: Any
    cancel_token: str | None


J = TypeVar("J", bound=Job)
R = TypeVar("R", bound=ResultJob)
A = TypeVar("A")


def follow(
    answer: A | J,
    kind: type[J],
    fetch: Callable[[J], A | J],
    seen: Callable[[J], None],
    closed: threading.Event,
) -> A | J:
    """While ``answer`` is a job of ``kind`` still queued or running: ``seen(job)`` (its progress noted and
    announced), a pause of :data:`POLL_S` (cut short once the tab has closed: ``closed``), then
    ``fetch(job)``, its next state. Returns the first answer that is not a running job: the job as it
    ended, or the answer itself when the backend gave it at once."""
    while isinstance(answer, kind) and answer.status in RUNNING:
        seen(answer)
        closed.wait(POLL_S)
        answer = fetch(answer)
    return answer


def result_of(
    answer: A | R,
    kind: type[R],
    fetch: Callable[[R], A | R],
    seen: Callable[[R], None],
    closed: threading.Event,
    keep_token: Callable[[str | None], None],
    progress: list[float],
    what: str,
) -> tuple[A | None, str | None]:
    """A POST's answer taken to its end: ``(the answer, None)`` when the backend gave it at once or the job
    finished with it, ``(None, how it ended)`` otherwise (:func:`ended`, ``what`` naming it). A job's cancel
    token, given only in the 202 that started it, goes to ``keep_token``; it is followed (:func:`follow`)
    and its last progress appended to ``progress``."""
    if isinstance(answer, kind):
        keep_token(answer.cancel_token or None)
    answer = follow(answer, kind, fetch, seen, closed)
    if not isinstance(answer, kind):
        return answer, None
    progress.append(answer.progress)
    if answer.status != "done" or answer.result is None:
        return None, ended(what, answer)
    result: A = answer.result
    return result, None


def ended(what: str, job: Job) -> str:
    """How a job that did not finish ended: "Study cancelled", "Identification failed: <its message>"."""
    return f"{what} {job.status}" + (f": {job.message}" if job.message else "")


def cancel(call: Callable[[], object], notices: Notices, refused: str) -> None:
    """Cancel a job (``call``: the DELETE with its cancel token); a job already gone (404) is no error,
    another refusal is said under ``refused``."""
    try:
        call()
    except ApiError as err:
        if err.status != 404:  # 404: the job is gone already, nothing to cancel
            notices.failed(err, refused=refused)
