"""Background sensitivity studies: an in-memory, thread-safe registry of jobs run one at a time.

A job integrates its study chunk by chunk (:func:`backend.ships.sensitivity.iter_study`); between chunks
it publishes its rows and progress. Its :class:`~backend.ships.work.Budget` is looked at between chunks of
RK4 steps inside each batch too, so a DELETE stops it within about 40 ms of compute, whatever the study.
The registry is bounded: at most ``max_pending`` jobs queued or running (more are refused), at most
``max_jobs`` kept in all; a finished job is forgotten ``ttl_s`` after it ends, or earlier (oldest first)
when room is needed. One registry per application: nothing is shared between apps or requests.
"""

from __future__ import annotations

import logging
import os
import queue
import threading
import time
import uuid
from dataclasses import dataclass, field

from backend.ships import sensitivity, work
from backend.ships.errors import CancelledError

log = logging.getLogger("rudderlab.jobs")

MAX_JOBS = 32
MAX_PENDING = 4
TTL_S = 900.0
JOB_CHUNK_STEPS = 64 * 1500  # RK4 steps per published chunk: 64 runs of 150 s, ~0.2 s on 2 cores

FINISHED = ("done", "cancelled", "failed")


SYNC_MAX_RUNS = 2000  # the "say over 2 000 runs"
SYNC_MAX_STEPS = SYNC_MAX_RUNS * 1500  # ... of 150 s at 0.1 s: about 6 s on 2 cores
SYNC_MAX_RUNS_ENV = "RUDDERLAB_SENSITIVITY_SYNC_MAX_RUNS"


@dataclass(frozen=True)
class SensitivitySettings:
    """Which studies are answered at once: at most ``sync_max_runs`` runs and ``sync_max_steps`` RK4
    steps; larger ones become jobs. ``from_env`` reads ``RUDDERLAB_SENSITIVITY_SYNC_MAX_RUNS``."""

    sync_max_runs: int = SYNC_MAX_RUNS
    sync_max_steps: int = SYNC_MAX_STEPS

    @classmethod
    def from_env(cls) -> SensitivitySettings:
        raw = os.environ.get(SYNC_MAX_RUNS_ENV)
        if raw is None:
            return cls()
        runs = int(raw)
        if runs < 0:
            raise ValueError(f"{SYNC_MAX_RUNS_ENV} must be >= 0, got {raw!r}")
        return cls(runs, runs * 1500)


class JobsFullError(Exception):
    """Too many jobs queued or running."""


@dataclass
class Job:
    """One study in the background. Mutable fields change under ``lock`` only; read them via
    :meth:`snapshot`."""

    id: str
    study: sensitivity.Study
    rank_by: str
    status: str = "queued"
    runs_done: int = 0
    baselines: list[sensitivity.Baseline] = field(default_factory=list)
    rows: list[sensitivity.Row] = field(default_factory=list)
    message: str | None = None
    compute_s: float = 0.0
    finished_at: float | None = None  # time.monotonic()
    budget: work.Budget = field(default_factory=work.Budget)
    finished: threading.Event = field(default_factory=threading.Event)
    lock: threading.Lock = field(default_factory=threading.Lock)

    def snapshot(self, rows_from: int = 0) -> JobView:
        with self.lock:
            return JobView(
                id=self.id,
                study=self.study,
                rank_by=self.rank_by,
                status=self.status,
                runs_done=self.runs_done,
                baselines=tuple(self.baselines),
                rows=tuple(self.rows),
                rows_from=rows_from,
                message=self.message,
                compute_s=self.compute_s,
                finished_at=self.finished_at,
            )


@dataclass(frozen=True)
class JobView:
    """A consistent copy of a job's state (all rows, for the summary; ``rows_from`` for the answer)."""

    id: str
    study: sensitivity.Study
    rank_by: str
    status: str
    runs_done: int
    baselines: tuple[sensitivity.Baseline, ...]
    rows: tuple[sensitivity.Row, ...]
    rows_from: int
    message: str | None
    compute_s: float
    finished_at: float | None

    @property
    def progress(self) -> float:
        return min(1.0, self.runs_done / self.study.n_runs)


class JobRegistry:
    def __init__(
        self,
        max_jobs: int = MAX_JOBS,
        max_pending: int = MAX_PENDING,
        ttl_s: float = TTL_S,
        chunk_steps: int = JOB_CHUNK_STEPS,
    ) -> None:
        self.max_jobs = max_jobs
        self.max_pending = max_pending
        self.ttl_s = ttl_s
        self.chunk_steps = chunk_steps
        self._jobs: dict[str, Job] = {}  # insertion order = age
        self._lock = threading.Lock()
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self._worker: threading.Thread | None = None

    def submit(self, study: sensitivity.Study, rank_by: str) -> Job:
        """Queue ``study``; raises :class:`JobsFullError` when ``max_pending`` jobs are already pending."""
        with self._lock:
            self._expire()
            pending = sum(1 for j in self._jobs.values() if j.status not in FINISHED)
            if pending >= self.max_pending:
                raise JobsFullError(
                    f"{pending} sensitivity jobs are queued or running (at most {self.max_pending})"
                )
            while len(self._jobs) >= self.max_jobs:  # room: forget the oldest finished job
                oldest = next(k for k, j in self._jobs.items() if j.status in FINISHED)
                del self._jobs[oldest]
            job = Job(uuid.uuid4().hex, study, rank_by)
            self._jobs[job.id] = job
            if self._worker is None or not self._worker.is_alive():
                # a daemon thread: a running job never holds up the server's shutdown
                self._worker = threading.Thread(target=self._work, name="rudderlab-sensitivity", daemon=True)
                self._worker.start()
        self._queue.put(job)
        return job

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            self._expire()
            return self._jobs.get(job_id)

    def cancel(self, job_id: str) -> Job | None:
        """Ask a queued or running job to stop (a queued one stops at once); a finished one is unchanged."""
        job = self.get(job_id)
        if job is None:
            return None
        job.budget.cancel("the job was cancelled")
        with job.lock:
            if job.status == "queued":
                job.status = "cancelled"
                job.finished_at = time.monotonic()
                job.finished.set()
        return job

    def expires_in(self, view: JobView) -> float | None:
        if view.finished_at is None:
            return None
        return max(0.0, self.ttl_s - (time.monotonic() - view.finished_at))

    def shutdown(self) -> None:
        """Cancel every job and stop the worker after its current chunk."""
        with self._lock:
            jobs = list(self._jobs.values())
        for job in jobs:
            self.cancel(job.id)
        self._queue.put(None)

    def _expire(self) -> None:
        now = time.monotonic()
        for key in [
            k for k, j in self._jobs.items() if j.finished_at is not None and now - j.finished_at > self.ttl_s
        ]:
            del self._jobs[key]

    def _work(self) -> None:
        work.lower_priority()
        while True:
            job = self._queue.get()
            if job is None:
                return
            self._run(job)

    def _run(self, job: Job) -> None:
        with job.lock:
            if job.status != "queued":
                return  # cancelled while queued
            job.status = "running"
        t0 = time.perf_counter()
        try:
            chunk_runs = max(1, self.chunk_steps // max(1, job.study.steps_per_run))
            for chunk in sensitivity.iter_study(job.study, chunk_runs, job.budget):
                with job.lock:
                    if chunk.baseline is not None:
                        job.baselines.append(chunk.baseline)
                    job.rows.extend(chunk.rows)
                    job.runs_done += chunk.runs
                    job.compute_s = time.perf_counter() - t0
                if job.budget.cancelled:
                    break
            stopped = job.budget.cancelled and job.runs_done < job.study.n_runs
            status, message = ("cancelled" if stopped else "done"), None
        except CancelledError:
            status, message = "cancelled", None
        except Exception as err:  # a bug: report it as failed, log it, keep the worker alive
            log.error("sensitivity job %s failed", job.id, exc_info=err)
            status, message = "failed", f"internal error ({type(err).__name__}); the job id is {job.id}"
        with job.lock:
            job.status = status
            job.message = message
            job.compute_s = time.perf_counter() - t0
            job.finished_at = time.monotonic()
        job.finished.set()
