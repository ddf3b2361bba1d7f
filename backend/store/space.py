"""A full disk must not stop the one thing that frees it: deleting (SQLite; PostgreSQL manages its own disk).

In WAL mode even a DELETE appends its pages to the write-ahead log first, so on a full file system it fails
like any write ("database or disk is full"), and nothing could be deleted through the API. Two measures:

- **A reserve file** beside the database (``<file>.reserve``, :data:`RESERVE_BYTES`), made when the store is
  opened and again after a delete while there is room. A delete that meets a full disk removes it and runs
  once more in the room it leaves.
- **Space given back.** A new database is created with ``auto_vacuum = INCREMENTAL`` (it must be set before
  its first table); after a delete, ``PRAGMA incremental_vacuum`` returns the freed pages to the file system
  and ``wal_checkpoint(TRUNCATE)`` empties the log. A database made before keeps its size, and its freed
  pages are reused by the next studies. ``secure_delete`` is ``FAST``: freed pages are not overwritten with
  zeros (which would write a whole study's size to the log to delete it).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from sqlalchemy.engine import Connection, Engine

from backend.store.engine import is_read_only, sqlite_path, write
from backend.store.errors import StoreUnavailable

T = TypeVar("T")

RESERVE_BYTES = 16 * 1024 * 1024  # room for the log of a delete: a study's b-tree and freelist pages
FREE_MARGIN = 2  # the reserve is made only while the file system has this many times its size free


def reserve_path(engine: Engine) -> Path | None:
    path = sqlite_path(engine.url)
    return None if path is None or is_read_only(engine) else path.with_name(path.name + ".reserve")


def ensure_reserve(engine: Engine, size: int = RESERVE_BYTES) -> bool:
    """Make the reserve file if it is missing and there is room; True if it is there now."""
    path = reserve_path(engine)
    if path is None or size <= 0:
        return False
    if path.exists():
        return True
    try:
        st = os.statvfs(path.parent)
        if st.f_bavail * st.f_frsize < FREE_MARGIN * size:
            return False
        with open(path, "wb") as f:  # real blocks (not a sparse file): the room is taken, so it can be given
            os.posix_fallocate(f.fileno(), 0, size)
    except OSError:
        with contextlib.suppress(OSError):
            path.unlink()
        return False
    return True


def _disk_full(err: StoreUnavailable) -> bool:
    text = f"{err} {err.__cause__}".lower()
    return "full" in text or "no space" in text


def freeing(engine: Engine, work: Callable[[Connection], T], reserve: int = RESERVE_BYTES) -> T:
    """``work`` in a write transaction that frees space (a delete): on a full disk, once more after the
    reserve file is removed; then the freed pages go back to the file system and the reserve is made again
    when there is room."""
    try:
        with write(engine) as conn:
            result = work(conn)
    except StoreUnavailable as err:
        path = reserve_path(engine)
        if path is None or not path.exists() or not _disk_full(err):
            raise
        path.unlink()
        with write(engine) as conn:
            result = work(conn)
    if sqlite_path(engine.url) is not None and not is_read_only(engine):
        with contextlib.suppress(Exception):  # best effort: the delete is done whatever happens here
            raw = engine.raw_connection()  # outside any transaction (pysqlite's autocommit: engine.py)
            try:
                cur = raw.cursor()
                cur.execute("PRAGMA incremental_vacuum").fetchall()  # each freed page is a step
                cur.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
                cur.close()
            finally:
                raw.close()
        ensure_reserve(engine, reserve)
    return result
