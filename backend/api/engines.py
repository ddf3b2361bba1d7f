"""Where Monte Carlo samples are evaluated: threads of this process (default), or a Dask distributed
cluster when ``RUDDERLAB_DASK_SCHEDULER`` names its scheduler (``tcp://host:8786``; scheduler and workers
started with Dask's own ``dask scheduler`` / ``dask worker`` commands, docker-compose runs one).

Both evaluate the study's own chunks (:attr:`backend.ships.uncertainty.Plan.chunks`, fixed by the study)
with :func:`backend.ships.uncertainty.evaluate_chunk` and hand each chunk, as it arrives, to the caller's
``consume`` in the calling thread: the caller keeps what it needs (``convert/uncertainty.py``) and the
chunk goes. The numbers are identical whatever the engine and the number of workers (each sample draws
from its own seed; what depends on the order of arrival is put back in index order).
"""

from __future__ import annotations

import logging
import os
import threading
import uuid
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from typing import Any, Protocol

from backend.ships import uncertainty, work

log = logging.getLogger("rudderlab.engines")

DASK_ENV = "RUDDERLAB_DASK_SCHEDULER"
DASK_CONNECT_TIMEOUT_S = 10.0

Chunk = Any  # uncertainty.SeriesChunk, or a list of uncertainty.SampleMetrics
Consume = Callable[[Chunk], None]


class EngineUnavailableError(Exception):
    """The configured engine cannot be reached (a Dask scheduler down, or without workers)."""


class Engine(Protocol):
    name: str

    def run(
        self,
        plan: uncertainty.Plan,
        summarise: uncertainty.Summarise | None,
        budget: work.Budget,
        consume: Consume,
    ) -> int:
        """Every chunk of ``plan``, each handed to ``consume`` (in this thread) as it arrives; returns the
        number of workers that computed them."""
        ...


class LocalEngine:
    """The chunks on a pool of threads of this process (numba releases the interpreter while it steps)."""

    name = "local"

    def __init__(self, threads: int | None = None) -> None:
        self.threads = threads or os.cpu_count() or 1

    def run(
        self,
        plan: uncertainty.Plan,
        summarise: uncertainty.Summarise | None,
        budget: work.Budget,
        consume: Consume,
    ) -> int:
        with ThreadPoolExecutor(
            self.threads, thread_name_prefix="rudderlab-mc", initializer=work.lower_priority
        ) as pool:
            pending: set[Future[Chunk]] = {
                pool.submit(uncertainty.evaluate_chunk, plan, list(c), summarise, budget) for c in plan.chunks
            }
            try:
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    while done:  # each future, and its chunk with it, goes once consumed
                        consume(done.pop().result())
                    budget.check()  # cancelled or past the deadline: stop here
            finally:
                for f in pending:
                    f.cancel()
        return self.threads


def _evaluate_chunk(
    plan: uncertainty.Plan, indices: list[int], summarise: uncertainty.Summarise | None
) -> Chunk:
    """A Dask task: one chunk, on a worker (no budget there: a cancel drops the futures)."""
    return uncertainty.evaluate_chunk(plan, indices, summarise)


class DaskEngine:
    """The chunks as tasks on a Dask distributed cluster; connected on first use, again after a failure."""

    name = "dask"

    def __init__(self, address: str) -> None:
        self.address = address
        self._client: Any = None
        self._lock = threading.Lock()

    def client(self) -> Any:
        with self._lock:
            if self._client is None:
                from distributed import Client  # only a Dask deployment needs the package loaded

                try:
                    self._client = Client(  # type: ignore[no-untyped-call]
                        self.address, timeout=DASK_CONNECT_TIMEOUT_S, set_as_default=False
                    )
                except (OSError, TimeoutError) as err:
                    raise EngineUnavailableError(
                        f"the Dask scheduler at {self.address} is unavailable: {err}"
                    ) from err
            return self._client

    def workers(self) -> int:
        try:
            n = len(self.client().scheduler_info(n_workers=-1)["workers"])
        except EngineUnavailableError:
            raise
        except Exception as err:
            self.close()
            raise EngineUnavailableError(
                f"the Dask scheduler at {self.address} is unavailable: {err}"
            ) from err
        if n == 0:
            raise EngineUnavailableError(f"the Dask scheduler at {self.address} has no workers")
        return n

    def run(
        self,
        plan: uncertainty.Plan,
        summarise: uncertainty.Summarise | None,
        budget: work.Budget,
        consume: Consume,
    ) -> int:
        from distributed import as_completed

        workers = self.workers()
        client = self.client()
        run = uuid.uuid4().hex
        futures = [
            client.submit(
                _evaluate_chunk, plan, list(c), summarise, pure=False, key=f"rudderlab-mc-{run}-{k}"
            )
            for k, c in enumerate(plan.chunks)
        ]
        try:
            for f in as_completed(futures, loop=client.loop):  # type: ignore[no-untyped-call]
                consume(f.result())
                budget.check()
        finally:
            client.cancel([f for f in futures if not f.done()])
        return workers

    def close(self) -> None:
        with self._lock:
            if self._client is not None:
                try:
                    self._client.close()
                except Exception:  # closing a client of a scheduler that is gone
                    log.debug("closing the Dask client failed", exc_info=True)
                self._client = None


def from_env(environ: dict[str, str] | None = None) -> LocalEngine | DaskEngine:
    env = os.environ if environ is None else environ
    address = env.get(DASK_ENV, "").strip()
    return DaskEngine(address) if address else LocalEngine()
