"""The sensitivity job registry and settings in-process (no server): queue, cancel, bounds, expiry."""

from __future__ import annotations

import time

import pytest

from backend.api import jobs
from backend.ships import sensitivity
from backend.ships.vessels import get_vessel

NAVAL = get_vessel("naval_vessel")


def tiny(changes: tuple[float, ...] = (10.0,)) -> sensitivity.Study:
    return sensitivity.plan(NAVAL, ["K_p"], changes, ["step"], duration=2.0)


def test_job_runs_in_chunks_to_done() -> None:
    reg = jobs.JobRegistry(chunk_steps=40)  # 2 s runs = 20 steps: 2 runs per chunk
    submitted = time.monotonic()
    job = reg.submit(tiny((-50.0, -10.0, 10.0, 50.0)), "max")
    assert job.finished.wait(120)
    view = job.snapshot()
    assert view.status == "done" and view.runs_done == 5 and view.progress == 1.0
    assert [r.change_percent for r in view.rows] == [-50.0, -10.0, 10.0, 50.0]
    assert len(view.baselines) == 1 and view.baselines[0].status == "ok"
    # the job finished after `submitted`: at most the time since then has run off its TTL, however slow
    expires_in = reg.expires_in(view)
    since_submit = time.monotonic() - submitted
    assert expires_in is not None and jobs.TTL_S - since_submit <= expires_in <= jobs.TTL_S
    assert job.snapshot(rows_from=3).rows_from == 3
    reg.shutdown()


def test_queued_job_is_cancelled_at_once_and_skipped() -> None:
    reg = jobs.JobRegistry(max_pending=3)
    big = sensitivity.plan(NAVAL, None, tuple(float(c) for c in range(1, 31)), ["step"])  # 811 runs
    first = reg.submit(big, "max")
    second = reg.submit(tiny(), "max")
    reg.cancel(second.id)
    assert second.snapshot().status == "cancelled" and second.finished.is_set()
    reg.cancel(first.id)
    assert first.finished.wait(30)
    assert first.snapshot().status == "cancelled" and first.snapshot().runs_done < big.n_runs
    assert second.snapshot().runs_done == 0
    reg.shutdown()


def test_registry_bounds_pending_and_kept_jobs() -> None:
    reg = jobs.JobRegistry(max_jobs=3, max_pending=2)
    done = reg.submit(tiny(), "max")
    assert done.finished.wait(30)
    for _ in range(2):  # two more, finished: the registry is full of finished jobs
        j = reg.submit(tiny(), "max")
        assert j.finished.wait(30)
    newest = reg.submit(tiny(), "max")  # evicts the oldest finished one
    assert reg.get(done.id) is None and reg.get(newest.id) is newest
    assert newest.finished.wait(30)
    slow = sensitivity.plan(NAVAL, None, tuple(float(c) for c in range(1, 31)), ["step"])
    a, b = reg.submit(slow, "max"), reg.submit(slow, "max")
    with pytest.raises(jobs.JobsFullError):
        reg.submit(tiny(), "max")
    reg.shutdown()  # cancels both
    assert a.finished.wait(30) and b.finished.wait(30)
    assert {a.snapshot().status, b.snapshot().status} == {"cancelled"}


def test_finished_jobs_expire() -> None:
    reg = jobs.JobRegistry(ttl_s=0.0)
    job = reg.submit(tiny(), "max")
    assert job.finished.wait(30)
    assert reg.get(job.id) is None and reg.cancel(job.id) is None
    reg.shutdown()


def test_failed_job_reports_its_error_and_the_worker_goes_on(monkeypatch: pytest.MonkeyPatch) -> None:
    reg = jobs.JobRegistry()

    def broken(study: sensitivity.Study, max_chunk_runs: int | None = None, budget: object = None) -> object:
        raise ValueError("no model")

    monkeypatch.setattr(sensitivity, "iter_study", broken)
    bad = reg.submit(tiny(), "max")
    assert bad.finished.wait(30)
    view = bad.snapshot()  # a failure is a bug: logged, and reported without the internals
    assert view.status == "failed" and view.message == f"internal error (ValueError); the job id is {bad.id}"
    monkeypatch.undo()
    good = reg.submit(tiny(), "max")
    assert good.finished.wait(30) and good.snapshot().status == "done"
    reg.shutdown()


def test_settings_from_env(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(jobs.SYNC_MAX_RUNS_ENV, raising=False)
    assert jobs.SensitivitySettings.from_env() == jobs.SensitivitySettings(2000, 2000 * 1500)
    monkeypatch.setenv(jobs.SYNC_MAX_RUNS_ENV, "10")
    assert jobs.SensitivitySettings.from_env() == jobs.SensitivitySettings(10, 15000)
    monkeypatch.setenv(jobs.SYNC_MAX_RUNS_ENV, "-1")
    with pytest.raises(ValueError, match=jobs.SYNC_MAX_RUNS_ENV):
        jobs.SensitivitySettings.from_env()
