"""A client-side deadline on every PostgreSQL transaction: what the server's own timeouts cannot bound.

``statement_timeout`` is enforced by the server, and TCP keepalives and ``tcp_user_timeout`` by the peer's
kernel: a server that is stalled (stopped with SIGSTOP, swapping, its disk hung) still has a kernel that
acknowledges every packet, so a query waits on its socket for as long as the stall lasts (90-100 s were
seen, with no bound). The :class:`Watchdog` bounds it from this side: every transaction registers the
sockets it uses, and when its deadline passes the watchdog shuts those sockets down. The blocked read
returns at once, psycopg raises ``OperationalError``, SQLAlchemy throws the connection away, and the store
reports :class:`~backend.store.errors.StoreUnavailable` ("did not answer within N s").

One thread for every engine; a transaction costs a dict entry, not a timer thread.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import socket
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field


@dataclass
class Watch:
    """One transaction under a deadline: the sockets (file descriptors) it has used so far."""

    timeout_s: float
    deadline: float
    fds: set[int] = field(default_factory=set)
    expired: bool = False


class Watchdog:
    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._watches: dict[int, Watch] = {}
        self._ids = itertools.count()
        self._thread: threading.Thread | None = None
        self._local = threading.local()

    @contextlib.contextmanager
    def watch(self, timeout_s: float) -> Iterator[Watch]:
        """The block under a deadline of ``timeout_s``; :meth:`use` adds the sockets it reads and writes."""
        w = Watch(timeout_s, time.monotonic() + timeout_s)
        key = next(self._ids)
        with self._cond:
            self._watches[key] = w
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._run, name="rudderlab-db-watchdog", daemon=True)
                self._thread.start()
            self._cond.notify()
        previous = getattr(self._local, "watch", None)
        self._local.watch = w
        try:
            yield w
        finally:
            self._local.watch = previous
            with self._cond:  # under the lock: the watchdog never shuts a socket this block has let go
                self._watches.pop(key, None)

    def current(self) -> Watch | None:
        """The current thread's transaction under a deadline, if any."""
        w: Watch | None = getattr(self._local, "watch", None)
        return w

    def use(self, fd: int) -> None:
        """The current thread's transaction (if any) uses socket ``fd``."""
        w: Watch | None = getattr(self._local, "watch", None)
        if w is not None and fd >= 0:
            with self._cond:
                w.fds.add(fd)
                if w.expired:  # registered after the deadline passed: cut it now
                    _shutdown(fd)

    def _run(self) -> None:
        while True:
            with self._cond:
                now = time.monotonic()
                for w in self._watches.values():
                    if not w.expired and w.deadline <= now:
                        w.expired = True
                        for fd in w.fds:
                            _shutdown(fd)
                pending = [w.deadline for w in self._watches.values() if not w.expired]
                self._cond.wait(max(0.0, min(pending) - now) if pending else None)


def _shutdown(fd: int) -> None:
    """Shut the socket ``fd`` down (both ways) without closing the descriptor its owner still holds."""
    try:
        dup = os.dup(fd)
    except OSError:
        return
    try:
        s = socket.socket(fileno=dup)
    except OSError:
        os.close(dup)  # not a socket (any more): nothing to cut
        return
    with s, contextlib.suppress(OSError):  # closes the duplicate only
        s.shutdown(socket.SHUT_RDWR)


WATCHDOG = Watchdog()
