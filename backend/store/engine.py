"""The engine factory, and the one place database faults become :class:`StoreUnavailable`.

SQLite: the file and its directory are created on first use; each connection turns on foreign keys (the
study -> results cascade depends on it), WAL (readers never wait for a writer, a crash leaves the last
committed state) and a busy timeout (a writer waits for another writer instead of failing at once).
Transactions are the database's own (pysqlite's implicit BEGIN is turned off, SQLAlchemy's recipe), and a
write transaction starts with ``BEGIN IMMEDIATE``: it takes the write lock first, so two writers queue on
the busy timeout instead of one failing on a lock upgrade.

An existing SQLite file on a read-only file system (or whose directory cannot be written) is opened
read-only (``mode=ro&immutable=1``: nobody can write it there, so SQLite needs neither its lock files nor
its WAL index); reads answer, writes are refused as :class:`StoreUnavailable` saying so, and /health shows
``read_only``.

PostgreSQL: ``postgresql://`` and ``postgres://`` URLs use psycopg 3; connections are checked before use
(a restarted server costs one failed ping, not an error). Every peer call has a deadline, ``timeout_s``
(``RUDDERLAB_DB_TIMEOUT_S``, 5 s by default): the connection (libpq's ``connect_timeout``), the server's
``statement_timeout`` and ``lock_timeout``, TCP keepalives and ``tcp_user_timeout`` (a peer host or network
gone), the pool's checkout wait, and, for a server that is there but stalled (which none of those bound: its
kernel still acknowledges), a client-side deadline on every transaction (``deadline.py``). A bulk write
(a study's results) has :data:`BULK_TIMEOUT_S`.
"""

from __future__ import annotations

import contextlib
import math
import os
import sqlite3
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import sqlalchemy as sa
from sqlalchemy import event, exc
from sqlalchemy.engine import URL, Connection, Engine, make_url

from backend.store.deadline import WATCHDOG, Watch
from backend.store.errors import StoreUnavailable

SQLITE_BUSY_TIMEOUT_S = 60.0  # the service's request deadline: a busy machine made racing writers wait > 10 s
PG_TIMEOUT_S = 5.0  # every PostgreSQL call: connect, statement, lock, checkout, the client-side deadline
GRACE_S = 1.0  # the client-side deadline: the server's timeouts plus this
BULK_TIMEOUT_S = 60.0  # a write that moves a study's results (up to 2 million samples): the request deadline
WRITE = "rudderlab_write"  # execution option: this transaction writes (SQLite: BEGIN IMMEDIATE)
TIMEOUT = "rudderlab_timeout_s"  # engine execution option: the deadline of its transactions (PostgreSQL)
READ_ONLY = "rudderlab_read_only"  # engine execution option: an SQLite file opened read-only

# the database's own faults; IntegrityError and ProgrammingError are bugs and stay as they are
_UNAVAILABLE = (exc.OperationalError, exc.InterfaceError, exc.InternalError, exc.TimeoutError, OSError)


def normalise_url(url: str | URL) -> URL:
    """``postgres://`` / ``postgresql://`` -> ``postgresql+psycopg://``; only SQLite and PostgreSQL pass."""
    u = make_url(url) if isinstance(url, str) else url
    if u.drivername in ("postgres", "postgresql"):
        u = u.set(drivername="postgresql+psycopg")
    if u.get_backend_name() not in ("sqlite", "postgresql"):
        raise ValueError(
            f"RUDDERLAB_DATABASE_URL: {u.render_as_string(hide_password=True)!r} is neither an SQLite nor a "
            "PostgreSQL URL (sqlite:///path/file.sqlite3 or postgresql://user:password@host:5432/database)"
        )
    return u


def describe(url: str | URL) -> str:
    """The URL with its password hidden, for messages and /health."""
    return normalise_url(url).render_as_string(hide_password=True)


def sqlite_path(url: str | URL) -> Path | None:
    """The file of an SQLite URL (None for in-memory databases, URI filenames and other backends)."""
    u = normalise_url(url)
    db = u.database
    if u.get_backend_name() != "sqlite" or not db or db == ":memory:":
        return None
    if db.startswith("file:"):  # a URI filename: only the read-only one this module makes names a file
        return Path(db[5:]) if u.query.get("immutable") == "1" else None
    return Path(db)


def create_engine(
    url: str | URL,
    *,
    sqlite_busy_timeout_s: float = SQLITE_BUSY_TIMEOUT_S,
    pg_timeout_s: float = PG_TIMEOUT_S,
    **kwargs: Any,
) -> Engine:
    """An engine for ``url`` as the module says. Raises :class:`StoreUnavailable` when an SQLite file's
    directory cannot be created; a server that is down shows on first use, not here."""
    u = normalise_url(url)
    if u.get_backend_name() == "sqlite":
        path = sqlite_path(u)
        read_only = path is not None and _read_only(path)
        if path is not None and not read_only:
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as err:
                raise StoreUnavailable(
                    f"the database {describe(u)} is unavailable: cannot create its directory "
                    f"{path.parent} ({err.strerror or err}); set RUDDERLAB_DATA_DIR or RUDDERLAB_DATABASE_URL"
                ) from err
        if read_only:
            assert path is not None
            # a URI filename (pysqlite: uri=true), immutable: nothing can change it on a read-only mount
            u = u.set(database=f"file:{path}", query={"mode": "ro", "immutable": "1", "uri": "true"})
        engine = sa.create_engine(u, **kwargs).execution_options(**{READ_ONLY: read_only})
        _sqlite_events(engine, sqlite_busy_timeout_s, read_only)
        return engine
    if not (math.isfinite(pg_timeout_s) and pg_timeout_s > 0):
        raise ValueError(f"the database timeout must be > 0 s, got {pg_timeout_s!r}")
    ms = max(1, round(1000 * pg_timeout_s))
    kwargs.setdefault("pool_pre_ping", True)
    kwargs.setdefault("pool_timeout", pg_timeout_s)  # waiting for a free pooled connection
    connect_args = dict(kwargs.pop("connect_args", {}))
    connect_args.setdefault("connect_timeout", max(1, math.ceil(pg_timeout_s)))  # libpq: whole seconds
    connect_args.setdefault("application_name", "rudderlab")
    # the server's own bounds on a statement and on a lock wait (a bulk write raises its own: SET LOCAL)
    connect_args.setdefault("options", f"-c statement_timeout={ms} -c lock_timeout={ms}")
    # a peer host or network gone: keepalive probes, and unacknowledged data, end the connection
    connect_args.setdefault("keepalives", 1)
    connect_args.setdefault("keepalives_idle", max(1, math.ceil(pg_timeout_s)))
    connect_args.setdefault("keepalives_interval", 1)
    connect_args.setdefault("keepalives_count", 3)
    connect_args.setdefault("tcp_user_timeout", ms)
    engine = sa.create_engine(u, connect_args=connect_args, **kwargs).execution_options(
        **{TIMEOUT: pg_timeout_s}
    )
    _pg_events(engine)
    return engine


def _read_only(path: Path) -> bool:
    """An existing file that cannot be written, or whose directory cannot (SQLite writes lock files beside
    it): on a read-only mount, or without the permission."""
    if not path.is_file():
        return False
    try:
        if os.statvfs(path).f_flag & os.ST_RDONLY:
            return True
    except OSError:
        return False
    return not (os.access(path, os.W_OK) and os.access(path.parent, os.W_OK))


def is_read_only(engine: Engine) -> bool:
    return bool(engine.get_execution_options().get(READ_ONLY, False))


def _pg_events(engine: Engine) -> None:
    """Every socket a transaction touches goes under its deadline: new connections, and pooled ones from
    their pre-ping on (the ping runs before the pool's checkout event, so the dialect's ``do_ping``)."""

    @event.listens_for(engine, "do_connect")
    def _do_connect(_dialect: object, _record: object, _cargs: object, cparams: dict[str, Any]) -> None:
        # a new connection inside a transaction under a deadline has what is left of it, not a fresh 5 s
        w = WATCHDOG.current()
        if w is None:
            return
        left = w.deadline - time.monotonic()
        if left <= 0 or w.expired:
            import psycopg  # only a PostgreSQL engine gets here

            raise psycopg.OperationalError(f"no answer within {w.timeout_s:g} s")
        cparams["connect_timeout"] = max(1, min(int(cparams.get("connect_timeout", 1)), math.ceil(left)))

    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn: Any, _record: object) -> None:
        WATCHDOG.use(dbapi_conn.fileno())

    ping = engine.dialect.do_ping

    def do_ping(dbapi_connection: Any) -> bool:
        WATCHDOG.use(dbapi_connection.fileno())
        return bool(ping(dbapi_connection))

    setattr(engine.dialect, "do_ping", do_ping)  # noqa: B010 - an instance's method, this engine's only


def _sqlite_events(engine: Engine, busy_timeout_s: float, read_only: bool = False) -> None:
    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn: sqlite3.Connection, _record: object) -> None:
        dbapi_conn.isolation_level = None  # no implicit BEGIN: the "begin" hook below starts transactions
        cur = dbapi_conn.cursor()
        try:
            cur.execute(f"PRAGMA busy_timeout = {int(busy_timeout_s * 1000)}")
            cur.execute("PRAGMA foreign_keys = ON")
            if not read_only:  # the journal mode is the file's: a read-only one keeps what it has
                # a new file gives deleted studies' pages back to the file system (space.py); an existing
                # one keeps its mode (it is fixed once the first table exists)
                if cur.execute("PRAGMA page_count").fetchone()[0] == 0:
                    cur.execute("PRAGMA auto_vacuum = INCREMENTAL")
                cur.execute("PRAGMA secure_delete = FAST")  # a delete writes no zeros over a whole study
                cur.execute("PRAGMA journal_mode = WAL")
        finally:
            cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn: Connection) -> None:
        conn.exec_driver_sql("BEGIN IMMEDIATE" if conn.get_execution_options().get(WRITE) else "BEGIN")


@contextlib.contextmanager
def guard(url: str | URL, watch: Watch | None = None) -> Iterator[None]:
    """Turn the database's own faults inside the block into one :class:`StoreUnavailable`."""
    try:
        yield
    except _UNAVAILABLE as err:
        cause = _cause(err)
        if watch is not None and (watch.expired or "timeout expired" in cause):  # the deadline, either way
            cause = f"no answer within {watch.timeout_s:g} s (the server is stalled or overloaded)"
        raise StoreUnavailable(f"the database {describe(url)} is unavailable: {cause}") from err


def _cause(err: BaseException) -> str:
    orig = getattr(err, "orig", None) or err
    text = str(orig).strip().splitlines()
    return text[0] if text else type(orig).__name__


@contextlib.contextmanager
def _deadline(engine: Engine, timeout_s: float | None) -> Iterator[Watch | None]:
    """PostgreSQL: the block under the engine's deadline (or ``timeout_s``); SQLite: nothing to watch."""
    default = engine.get_execution_options().get(TIMEOUT)
    if default is None:
        yield None
        return
    # a second after the server's own statement_timeout: a server that answers cancels the statement itself
    # (the connection stays usable); only one that does not is cut
    with WATCHDOG.watch((timeout_s or float(default)) + GRACE_S) as w:
        yield w


def _enter(conn: Connection, watch: Watch | None, timeout_s: float | None) -> None:
    if watch is None:
        return
    dbapi = conn.connection.dbapi_connection
    if dbapi is not None:
        WATCHDOG.use(dbapi.fileno())
    if timeout_s is not None:  # this transaction's own server-side bound (a bulk write)
        conn.exec_driver_sql(f"SET LOCAL statement_timeout = {max(1, round(1000 * timeout_s))}")


@contextlib.contextmanager
def write(engine: Engine, timeout_s: float | None = None) -> Iterator[Connection]:
    """One write transaction: committed when the block ends, rolled back (nothing written) if it raises.
    ``timeout_s``: its deadline, if not the engine's (PostgreSQL)."""
    if is_read_only(engine):
        path = sqlite_path(engine.url)
        raise StoreUnavailable(
            f"the database {describe(engine.url)} is read-only ({path} is on a read-only file system or "
            "cannot be written): studies and jobs can be read, not stored or deleted"
        )
    with _deadline(engine, timeout_s) as w, guard(engine.url, w), engine.connect() as conn:
        conn.execution_options(**{WRITE: True})
        with conn.begin():
            _enter(conn, w, timeout_s)
            yield conn


@contextlib.contextmanager
def read(engine: Engine, timeout_s: float | None = None) -> Iterator[Connection]:
    """One read transaction (a consistent snapshot)."""
    with _deadline(engine, timeout_s) as w, guard(engine.url, w), engine.connect() as conn, conn.begin():
        _enter(conn, w, timeout_s)
        yield conn
