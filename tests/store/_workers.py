"""Other processes on the same database: ``python -m tests.store._workers COMMAND URL ...``.

A worker that takes part in a race prints ``ready`` once imported and connected, then waits for a line on
stdin: the parent releases every worker at once only after all are ready (a barrier, not a sleep).
"""

from __future__ import annotations

import os
import signal
import sys

import sqlalchemy as sa

from backend.store import Store, migrate
from tests.store import data


def barrier() -> None:
    print("ready", flush=True)
    sys.stdin.readline()


def main(argv: list[str]) -> None:
    cmd, url, *args = argv
    if cmd == "migrate":  # race: migrate a fresh database
        barrier()
        print(migrate(url), flush=True)
        return
    store = Store.open(url)
    if cmd == "put":  # race: put the same study; prints created/existing
        kwargs = data.study(int(args[0]))
        store.studies.get(str(kwargs["study_id"]))  # a connection is open before the race starts
        barrier()
        print("created" if store.studies.put(**kwargs) else "existing", flush=True)  # type: ignore[arg-type]
    elif cmd == "create_jobs":  # race: create jobs until the limit refuses; prints how many were created
        from backend.store import TooManyJobsError

        store.jobs.list("sensitivity")  # a connection is open before the race starts
        barrier()
        created = 0
        for _ in range(int(args[0])):
            try:
                store.jobs.create("sensitivity", "{}", data.VERSION, data.DIGEST, max_pending=int(args[1]))
                created += 1
            except TooManyJobsError:
                pass
        print(created, flush=True)
    elif cmd == "crash_put":  # die inside the put's transaction, after the study row, at the results
        kwargs = data.study(int(args[0]))

        @sa.event.listens_for(store.engine, "before_cursor_execute")
        def _die(*a: object) -> None:
            if "INSERT INTO study_results" in str(a[2]):
                os.kill(os.getpid(), signal.SIGKILL)

        store.studies.put(**kwargs)  # type: ignore[arg-type]
    elif cmd == "job_dies":  # a job with 3 rows at 30 %, then the process is killed
        job = store.jobs.create("sensitivity", '{"vessel":"naval_vessel"}', data.VERSION, data.DIGEST)
        store.jobs.set_status(job.id, "running")
        store.jobs.append_rows(job.id, [b"row0", b"row1", b"row2"], progress=0.3)
        print(job.id, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
    elif cmd == "job_lives":  # a running job with 2 rows; ends it done on a line from stdin
        job = store.jobs.create("sensitivity", '{"vessel":"naval_vessel"}', data.VERSION, data.DIGEST)
        store.jobs.set_status(job.id, "running")
        store.jobs.append_rows(job.id, [b"a", b"b"], progress=0.5)
        print(job.id, flush=True)
        sys.stdin.readline()
        store.jobs.append_rows(job.id, [b"c"], progress=1.0)
        store.jobs.set_status(job.id, "done", result=b'{"summary":[]}')
        print("done", flush=True)
    else:
        raise SystemExit(f"unknown command {cmd!r}")
    store.close()


if __name__ == "__main__":
    main(sys.argv[1:])
