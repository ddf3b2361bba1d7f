"""Jobs on SQLite and PostgreSQL: rows in order, status and cancel across processes, and the jobs of a
dead process ended ``interrupted`` with their rows so far."""

from __future__ import annotations

import threading

import pytest
import sqlalchemy as sa

from backend.store import JobFinishedError, Store, TooManyJobsError, UnknownJobError
from backend.store.jobs import process_owner
from backend.store.schema import jobs
from tests.store import data, procs


def new_job(store: Store, kind: str = "sensitivity") -> str:
    return store.jobs.create(kind, '{"vessel":"naval_vessel"}', data.VERSION, data.DIGEST).id


def test_create_job_is_queued_and_owned_by_this_process(store: Store) -> None:
    job = store.jobs.get(new_job(store))
    assert job is not None
    assert (job.status, job.progress, job.n_rows, job.rows, job.cancel_requested) == (
        "queued",
        0.0,
        0,
        (),
        False,
    )
    assert job.owner == process_owner() and job.finished_at is None
    assert store.jobs.get("nope") is None


def test_job_rows_are_numbered_in_order_and_read_from_an_offset(store: Store) -> None:
    job_id = new_job(store)
    store.jobs.set_status(job_id, "running")
    assert store.jobs.append_rows(job_id, [b"r0", b"r1"], progress=0.25) == 0
    assert store.jobs.append_rows(job_id, [], progress=0.3) == 2
    assert store.jobs.append_rows(job_id, [b"r2", b"r3", b"r4"]) == 2
    job = store.jobs.get(job_id)
    assert job is not None and job.n_rows == 5 and job.progress == 0.3
    assert [(r.seq, r.payload) for r in job.rows] == [(i, f"r{i}".encode()) for i in range(5)]
    tail = store.jobs.get(job_id, rows_from=3)
    assert tail is not None and [r.seq for r in tail.rows] == [3, 4]


def test_job_rows_from_racing_appenders_are_gapless(store: Store) -> None:
    job_id = new_job(store)
    store.jobs.set_status(job_id, "running")
    go = threading.Barrier(4)

    def worker(w: int) -> None:
        go.wait()
        for i in range(10):
            store.jobs.append_rows(job_id, [f"{w}:{i}".encode()])

    threads = [threading.Thread(target=worker, args=(w,)) for w in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    job = store.jobs.get(job_id)
    assert job is not None and [r.seq for r in job.rows] == list(range(40))
    for w in range(4):  # each writer's rows in its own order
        mine = [r.payload for r in job.rows if r.payload.startswith(f"{w}:".encode())]
        assert mine == [f"{w}:{i}".encode() for i in range(10)]


def test_job_ends_once_and_refuses_later_writes(store: Store) -> None:
    job_id = new_job(store)
    store.jobs.set_status(job_id, "running")
    store.jobs.set_status(job_id, "done", progress=1.0, result=b'{"summary": [1, 2]}')
    job = store.jobs.get(job_id)
    assert job is not None and job.status == "done" and job.result == b'{"summary": [1, 2]}'
    assert job.finished_at is not None and job.ended
    with pytest.raises(JobFinishedError, match="already ended"):
        store.jobs.append_rows(job_id, [b"late"])
    with pytest.raises(JobFinishedError):
        store.jobs.set_status(job_id, "failed", message="no")
    with pytest.raises(UnknownJobError):
        store.jobs.set_progress("nope", 0.5)
    with pytest.raises(ValueError, match="progress"):
        store.jobs.set_progress(new_job(store), 1.5)
    job = store.jobs.get(job_id)
    assert job is not None and job.status == "done" and job.n_rows == 0  # the refused writes left nothing


def test_cancel_queued_job_ends_it_and_running_job_gets_the_flag(store: Store) -> None:
    queued, running = new_job(store), new_job(store)
    store.jobs.set_status(running, "running")
    q = store.jobs.request_cancel(queued)
    assert q is not None and q.status == "cancelled" and q.cancel_requested
    r = store.jobs.request_cancel(running)
    assert r is not None and r.status == "running" and store.jobs.cancel_requested(running)
    store.jobs.set_status(running, "cancelled")
    assert store.jobs.request_cancel("nope") is None
    with pytest.raises(UnknownJobError):
        store.jobs.cancel_requested("nope")


def test_list_jobs_by_kind_with_total(store: Store) -> None:
    ids = [new_job(store, "sensitivity") for _ in range(3)] + [new_job(store, "uncertainty")]
    items, total = store.jobs.list(kind="sensitivity", limit=2)
    assert total == 3 and len(items) == 2 and {j.kind for j in items} == {"sensitivity"}
    everything, total_all = store.jobs.list(limit=10)
    assert total_all == 4 and {j.id for j in everything} == set(ids)


def test_jobs_of_a_killed_process_are_interrupted_with_their_rows(store: Store, db_url: str) -> None:
    res = procs.run("job_dies", db_url)
    assert res.returncode == -9, res.stderr
    job_id = res.stdout.strip()
    before = store.jobs.get(job_id)
    assert before is not None and before.status == "running"  # what a dead process leaves behind
    mine = new_job(store)  # a job of this live process is not touched
    assert store.jobs.mark_interrupted() == (job_id,)
    job = store.jobs.get(job_id)
    assert job is not None and job.status == "interrupted" and job.finished_at is not None
    assert [r.payload for r in job.rows] == [b"row0", b"row1", b"row2"] and job.progress == 0.3
    assert "stopped" in (job.message or "")
    live = store.jobs.get(mine)
    assert live is not None and live.status == "queued"
    assert store.jobs.mark_interrupted() == ()  # a second start-up finds nothing more


def test_job_of_another_live_process_is_polled_and_cancelled_from_here(store: Store, db_url: str) -> None:
    proc = procs.spawn("job_lives", db_url)
    try:
        job_id = procs.line(proc)
        job = store.jobs.get(job_id)
        assert job is not None and job.status == "running" and [r.payload for r in job.rows] == [b"a", b"b"]
        assert job.owner != process_owner()
        assert store.jobs.mark_interrupted() == ()  # its process is alive
        store.jobs.request_cancel(job_id)  # the flag reaches the other process's worker
        assert proc.stdin is not None
        proc.stdin.write("go\n")
        proc.stdin.flush()
        assert procs.line(proc) == "done"
        assert proc.wait(timeout=procs.TIMEOUT_S) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    job = store.jobs.get(job_id, rows_from=2)
    assert job is not None and job.status == "done" and job.cancel_requested and job.progress == 1.0
    assert [(r.seq, r.payload) for r in job.rows] == [(2, b"c")] and job.result == b'{"summary":[]}'


def test_job_of_another_host_is_interrupted_only_once_stale(store: Store) -> None:
    job_id = new_job(store)
    with store.engine.begin() as conn:  # as a worker on another machine left it
        conn.execute(sa.update(jobs).where(jobs.c.id == job_id).values(owner="elsewhere:1234:abc"))
    assert store.jobs.mark_interrupted(stale_after_s=3600) == ()
    assert store.jobs.mark_interrupted(stale_after_s=0) == (job_id,)


def test_job_left_by_an_earlier_process_with_our_pid_is_interrupted(store: Store) -> None:
    """A restarted container's server is pid 1 again: the token tells the two apart."""
    job_id = new_job(store)
    host, pid, _ = process_owner().split(":")
    with store.engine.begin() as conn:
        conn.execute(sa.update(jobs).where(jobs.c.id == job_id).values(owner=f"{host}:{pid}:earlier"))
    assert store.jobs.mark_interrupted() == (job_id,)


def test_the_job_limit_holds_across_racing_processes(store: Store, db_url: str) -> None:
    """Four processes released together, each creating jobs until refused, on a limit of 4: exactly 4 are
    created in all (count and insert are one locked transaction, not a read and a later write)."""
    created = procs.race(4, "create_jobs", db_url, "3", "4")
    assert sum(int(n) for n in created) == 4
    records, total = store.jobs.list("sensitivity")
    assert total == 4 and all(r.status == "queued" for r in records)
    with pytest.raises(TooManyJobsError, match="4 sensitivity jobs are queued or running"):
        store.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST, max_pending=4)
    store.jobs.request_cancel(records[0].id)  # an ended job frees its place
    assert store.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST, max_pending=4).status == "queued"
    assert store.jobs.create("uncertainty", "{}", data.VERSION, data.DIGEST, max_pending=4)  # per kind
