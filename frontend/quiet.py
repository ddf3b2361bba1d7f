"""Values the dashboard sets on its own controls must not re-run anything: their callbacks check
:func:`is_quiet`. Setting ``handle.value`` from Python runs the callbacks synchronously in the same thread,
so a thread-local flag is enough."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator

_local = threading.local()


def is_quiet() -> bool:
    return bool(getattr(_local, "on", False))


@contextlib.contextmanager
def quietly() -> Iterator[None]:
    """Values set inside are the dashboard's own: their callbacks must not re-run anything."""
    before = is_quiet()
    _local.on = True
    try:
        yield
    finally:
        _local.on = before
