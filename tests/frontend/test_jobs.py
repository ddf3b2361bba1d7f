"""The dashboard's one way of following a backend job (frontend/jobs.py), on constructed job states: each
running state seen once and then fetched, the ended job returned, an answer given at once passed through;
how a job that did not finish is said; a cancel of a job already gone is no error."""

from __future__ import annotations

import threading
from dataclasses import dataclass

from frontend import jobs
from frontend.client import ApiError


@dataclass
class FakeJob:
    job_id: str
    status: str
    progress: float
    message: str | None = None


def closed() -> threading.Event:
    """A closed tab's flag: the pause between two looks returns at once (the test waits for nothing)."""
    flag = threading.Event()
    flag.set()
    return flag


def test_a_job_is_followed_until_it_ends() -> None:
    states = [FakeJob("j", "running", 0.5), FakeJob("j", "running", 0.75), FakeJob("j", "done", 1.0)]
    seen: list[float] = []
    fetched: list[float] = []

    def fetch(job: FakeJob) -> FakeJob:
        fetched.append(job.progress)
        return states.pop(0)

    final = jobs.follow(
        FakeJob("j", "queued", 0.0), FakeJob, fetch, lambda j: seen.append(j.progress), closed()
    )
    assert final == FakeJob("j", "done", 1.0) and not states
    assert seen == fetched == [0.0, 0.5, 0.75]  # every running state shown, then asked after; the end not


def test_an_answer_given_at_once_or_a_job_already_ended_is_returned_as_it_is() -> None:
    def fetch(job: FakeJob) -> FakeJob:
        raise AssertionError("nothing to fetch")

    def seen(job: FakeJob) -> None:
        raise AssertionError("nothing to show")

    answer = {"result": 1}  # a small study answered at once: not a job
    assert jobs.follow(answer, FakeJob, fetch, seen, closed()) is answer
    failed = FakeJob("j", "failed", 0.3, "the backend stopped")
    assert jobs.follow(failed, FakeJob, fetch, seen, closed()) is failed


def test_how_a_job_ended_is_said() -> None:
    assert jobs.ended("Study", FakeJob("j", "cancelled", 0.4)) == "Study cancelled"
    assert (
        jobs.ended("Identification", FakeJob("j", "failed", 0.4, "no convergence"))
        == "Identification failed: no convergence"
    )


class Said:
    def __init__(self) -> None:
        self.failures: list[tuple[int | None, str | None]] = []

    def failed(self, err: Exception, refused: str | None = None) -> str:
        assert isinstance(err, ApiError)
        self.failures.append((err.status, refused))
        return str(err)


def test_a_cancel_of_a_job_already_gone_is_no_error_another_refusal_is_said() -> None:
    said = Said()
    calls: list[int] = []

    def gone() -> None:
        calls.append(404)
        raise ApiError("no such job", status=404)

    def forbidden() -> None:
        calls.append(403)
        raise ApiError("wrong token", status=403)

    jobs.cancel(gone, said, "Cancelling failed")  # type: ignore[arg-type]
    assert calls == [404] and said.failures == []
    jobs.cancel(forbidden, said, "Cancelling failed")  # type: ignore[arg-type]
    assert calls == [404, 403] and said.failures == [(403, "Cancelling failed")]
