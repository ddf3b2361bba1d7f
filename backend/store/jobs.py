"""Background jobs in the database (``kind``: "sensitivity" now, "uncertainty" later), so a job posted to
one server process can be polled and cancelled from another, and outlives a restart.

A job is created ``queued`` and owned by the creating process (``owner``: host, pid and a token drawn once
per process). Its worker moves it to ``running``, appends rows (numbered 0, 1, 2 ... in order of appending,
whatever process reads them), sets progress, and ends it ``done``, ``failed`` or ``cancelled``; every write
also refreshes ``heartbeat_at``. A cancel request (from any process) sets a flag the worker reads between
chunks; a queued job is cancelled at once. A process that dies leaves its jobs ``queued``/``running``:
:meth:`JobRepository.mark_interrupted`, called at start-up, ends them ``interrupted`` with their rows so far
(they are not resumed: a new request starts the study again). Writes to an ended job raise
:class:`JobFinishedError`; the worker stops there.
"""

from __future__ import annotations

import os
import socket
import uuid
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta

import sqlalchemy as sa
from sqlalchemy.engine import Connection, Engine

from backend.store import clock
from backend.store.engine import read, write
from backend.store.errors import JobFinishedError, TooManyJobsError, UnknownJobError
from backend.store.schema import job_rows, jobs
from backend.store.space import freeing

LIVE = ("queued", "running")
ENDED = ("done", "cancelled", "failed", "interrupted")
STATUSES = LIVE + ENDED
_PG_JOBS_LOCK = 0x4A4F4253 << 32  # "JOBS": advisory lock keys of the job limit, one per kind
STALE_AFTER_S = 300.0  # a job of another host whose worker has not written for this long is taken as dead


def _new_token() -> None:
    global _TOKEN
    _TOKEN = uuid.uuid4().hex[:12]


_TOKEN = ""
_new_token()
os.register_at_fork(after_in_child=_new_token)  # a forked child is another owner


def process_owner() -> str:
    """``host:pid:token`` of this process; the token tells this process from an earlier one with the same pid
    (a container restarted: pid 1 again)."""
    return f"{socket.gethostname()}:{os.getpid()}:{_TOKEN}"


def owner_is_dead(owner: str) -> bool | None:
    """True: the owning process is gone for certain (this host, and its pid is free or is ours with another
    token); False: it is this process; None: cannot tell (another host, or the pid is taken)."""
    host, _, rest = owner.partition(":")
    pid_text, _, token = rest.partition(":")
    if host != socket.gethostname() or not pid_text.isdigit():
        return None
    pid = int(pid_text)
    if pid == os.getpid():
        return token != _TOKEN
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    except PermissionError:  # a live process of another user
        return None
    return None


@dataclass(frozen=True)
class JobRow:
    seq: int
    payload: bytes


@dataclass(frozen=True)
class JobRecord:
    """A job as stored; ``rows``: those with ``seq >= rows_from`` of the read, in order."""

    id: str
    kind: str
    request_json: str
    status: str
    progress: float
    message: str | None
    result: bytes | None
    n_rows: int
    cancel_requested: bool
    owner: str
    created_at: datetime
    heartbeat_at: datetime
    finished_at: datetime | None
    rudderlab_version: str
    physics_digest: str
    cancel_token_sha256: str | None = None
    rows: tuple[JobRow, ...] = ()

    @property
    def ended(self) -> bool:
        return self.status in ENDED


class JobRepository:
    def __init__(self, engine: Engine) -> None:
        self.engine = engine

    def create(
        self,
        kind: str,
        request_json: str,
        rudderlab_version: str,
        physics_digest: str,
        job_id: str | None = None,
        *,
        cancel_token_sha256: str | None = None,
        max_pending: int | None = None,
    ) -> JobRecord:
        """A new ``queued`` job owned by this process. With ``max_pending``, raises
        :class:`TooManyJobsError` when that many jobs of ``kind`` are queued or running: counted in the
        inserting transaction under a lock (PostgreSQL: an advisory lock per kind; SQLite: the write lock
        ``BEGIN IMMEDIATE`` takes), so two processes never both take the last place."""
        now = clock.now()
        row = {
            "id": job_id or uuid.uuid4().hex,
            "kind": kind,
            "request": request_json,
            "status": "queued",
            "progress": 0.0,
            "message": None,
            "result": None,
            "n_rows": 0,
            "cancel_requested": False,
            "owner": process_owner(),
            "created_at": now,
            "heartbeat_at": now,
            "finished_at": None,
            "rudderlab_version": rudderlab_version,
            "physics_digest": physics_digest,
            "cancel_token_sha256": cancel_token_sha256,
        }
        with write(self.engine) as conn:
            if max_pending is not None:
                if conn.dialect.name == "postgresql":
                    key = _PG_JOBS_LOCK + zlib.crc32(kind.encode())
                    conn.execute(sa.text("SELECT pg_advisory_xact_lock(:key)"), {"key": key})
                pending = conn.execute(
                    sa.select(sa.func.count())
                    .select_from(jobs)
                    .where(jobs.c.kind == kind, jobs.c.status.in_(LIVE))
                ).scalar_one()
                if pending >= max_pending:
                    raise TooManyJobsError(kind, int(pending), max_pending)
            conn.execute(jobs.insert().values(row))
        return _record(row)

    def set_status(
        self,
        job_id: str,
        status: str,
        *,
        message: str | None = None,
        progress: float | None = None,
        result: bytes | None = None,
    ) -> None:
        """Move a live job to ``status`` (``running`` or an end), with an optional message, progress and
        result body (e.g. a summary). Raises :class:`UnknownJobError` or, for a job already ended,
        :class:`JobFinishedError`."""
        if status not in STATUSES or status == "queued":
            raise ValueError(f"status must be one of {STATUSES[1:]}, got {status!r}")
        now = clock.now()
        values: dict[str, object] = {"status": status, "heartbeat_at": now}
        if status in ENDED:
            values["finished_at"] = now
        if message is not None:
            values["message"] = message
        if progress is not None:
            values["progress"] = _fraction(progress)
        if result is not None:
            values["result"] = bytes(result)
        with write(self.engine) as conn:
            _update_live(conn, job_id, values)

    def set_progress(self, job_id: str, progress: float) -> None:
        with write(self.engine) as conn:
            _update_live(conn, job_id, {"progress": _fraction(progress), "heartbeat_at": clock.now()})

    def heartbeat(self, job_id: str) -> None:
        """Say the worker is alive without other news (for chunks longer than a few minutes)."""
        with write(self.engine) as conn:
            _update_live(conn, job_id, {"heartbeat_at": clock.now()})

    def append_rows(self, job_id: str, payloads: Sequence[bytes], progress: float | None = None) -> int:
        """Append rows after the job's last one, in one transaction with the progress; returns the ``seq`` of
        the first appended row."""
        k = len(payloads)
        values: dict[str, object] = {"n_rows": jobs.c.n_rows + k, "heartbeat_at": clock.now()}
        if progress is not None:
            values["progress"] = _fraction(progress)
        with write(self.engine) as conn:
            # the UPDATE takes the job's row lock first: two appenders number their rows one after the other
            _update_live(conn, job_id, values)
            end = conn.execute(sa.select(jobs.c.n_rows).where(jobs.c.id == job_id)).scalar_one()
            first = end - k
            rows = [{"job_id": job_id, "seq": first + i, "payload": bytes(p)} for i, p in enumerate(payloads)]
            if rows:
                conn.execute(job_rows.insert(), rows)
        return int(end - k)

    def get(self, job_id: str, rows_from: int = 0) -> JobRecord | None:
        """The job and its rows from ``rows_from`` on, read in one snapshot; None for an unknown id."""
        with read(self.engine) as conn:
            row = conn.execute(sa.select(jobs).where(jobs.c.id == job_id)).one_or_none()
            if row is None:
                return None
            rows = conn.execute(
                sa.select(job_rows.c.seq, job_rows.c.payload)
                .where(job_rows.c.job_id == job_id, job_rows.c.seq >= rows_from)
                .order_by(job_rows.c.seq)
            ).all()
        return _record(row._asdict(), tuple(JobRow(int(s), bytes(p)) for s, p in rows))

    def list(self, kind: str | None = None, limit: int = 50, offset: int = 0) -> tuple[list[JobRecord], int]:
        """A page of jobs (without rows, and without their results: ``result`` is None), newest first, and
        the total count."""
        if limit < 0 or offset < 0:
            raise ValueError(f"limit and offset must be >= 0, got limit={limit}, offset={offset}")
        where = [] if kind is None else [jobs.c.kind == kind]
        with read(self.engine) as conn:
            total = conn.execute(sa.select(sa.func.count()).select_from(jobs).where(*where)).scalar_one()
            rows = conn.execute(
                sa.select(*_LISTED)  # never the results: a listing would load every stored answer
                .where(*where)
                .order_by(jobs.c.created_at.desc(), jobs.c.id)
                .limit(limit)
                .offset(offset)
            ).all()
        return [_record({**r._asdict(), "result": None}) for r in rows], int(total)

    def request_cancel(self, job_id: str) -> JobRecord | None:
        """Ask a job to stop: the flag for its worker, and a queued job ends ``cancelled`` at once. An ended
        job is unchanged. Returns the job as it now is, or None for an unknown id."""
        now = clock.now()
        with write(self.engine) as conn:
            conn.execute(
                sa.update(jobs)
                .where(jobs.c.id == job_id, jobs.c.status.in_(LIVE))
                .values(cancel_requested=True)
            )
            conn.execute(
                sa.update(jobs)
                .where(jobs.c.id == job_id, jobs.c.status == "queued")
                .values(status="cancelled", finished_at=now, heartbeat_at=now)
            )
        return self.get(job_id, rows_from=2**31 - 1)

    def cancel_requested(self, job_id: str) -> bool:
        with read(self.engine) as conn:
            flag = conn.execute(sa.select(jobs.c.cancel_requested).where(jobs.c.id == job_id)).scalar()
        if flag is None:
            raise UnknownJobError(f"no job {job_id!r}")
        return bool(flag)

    def delete(self, job_id: str) -> bool:
        return freeing(  # on a full disk too (space.py)
            self.engine, lambda conn: conn.execute(sa.delete(jobs).where(jobs.c.id == job_id)).rowcount == 1
        )

    def mark_interrupted(self, stale_after_s: float = STALE_AFTER_S) -> tuple[str, ...]:
        """End ``interrupted`` every queued or running job whose process is gone: on this host, a pid that is
        free (or ours with another token); elsewhere, no write for ``stale_after_s``. Its rows and progress
        stay. Returns the ids marked. A job whose worker writes meanwhile is left alone."""
        now = clock.now()
        cutoff = now - timedelta(seconds=stale_after_s)
        marked: list[str] = []
        with read(self.engine) as conn:
            live = conn.execute(
                sa.select(jobs.c.id, jobs.c.owner, jobs.c.heartbeat_at).where(jobs.c.status.in_(LIVE))
            ).all()
        for job_id, owner, beat in live:
            dead = owner_is_dead(owner)
            if dead is False or (dead is None and clock.utc(beat) > cutoff):
                continue
            with write(self.engine) as conn:
                done = conn.execute(
                    sa.update(jobs)
                    .where(jobs.c.id == job_id, jobs.c.status.in_(LIVE), jobs.c.heartbeat_at == beat)
                    .values(
                        status="interrupted",
                        finished_at=now,
                        message="the server process running this job stopped; its rows so far are kept",
                    )
                ).rowcount
            if done:
                marked.append(job_id)
        return tuple(marked)


_LISTED = [c for c in jobs.c if c.name != "result"]


def _update_live(conn: Connection, job_id: str, values: dict[str, object]) -> None:
    n = conn.execute(
        sa.update(jobs).where(jobs.c.id == job_id, jobs.c.status.in_(LIVE)).values(**values)
    ).rowcount
    if n == 1:
        return
    status = conn.execute(sa.select(jobs.c.status).where(jobs.c.id == job_id)).scalar()
    if status is None:
        raise UnknownJobError(f"no job {job_id!r}")
    raise JobFinishedError(f"job {job_id} has already ended ({status})")


def _fraction(progress: float) -> float:
    if not 0.0 <= progress <= 1.0:
        raise ValueError(f"progress must be in [0, 1], got {progress!r}")
    return float(progress)


def _record(row: dict[str, object], rows: tuple[JobRow, ...] = ()) -> JobRecord:
    r = dict(row)
    r["request_json"] = r.pop("request")
    for key in ("created_at", "heartbeat_at", "finished_at"):
        if isinstance(r[key], datetime):
            r[key] = clock.utc(r[key])  # type: ignore[arg-type]
    if isinstance(r["result"], memoryview):  # psycopg's bytea
        r["result"] = bytes(r["result"])
    r["cancel_requested"] = bool(r["cancel_requested"])
    return JobRecord(rows=rows, **r)  # type: ignore[arg-type]
