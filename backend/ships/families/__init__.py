"""The vessel families: the equations vessels share, by name, and the right-hand sides the kernels call.

A family (:class:`~backend.ships.families.base.Family`, one module here each) is the code of a kind of ship
model: ``rpmm4`` (Perez & Blanke 4-DOF: both P&B ships), ``son_nomoto``, ``mariner``, ``nomoto`` (Table
7.1's cargo ship and tanker), ``mmg`` (both KVLCC2 scales), ``mmg4`` (the MMG with roll, 4 DOF: ships
from main particulars with ``"model": "mmg"``), ``sway_yaw`` (ships from main particulars, Clarke's linear
model: it runs the ``linear`` branch); ``linear`` is the right-hand side of every linear
twin (``linear_model.py``) and has no definitions of its own. A vessel is data: a family's name, its options
and a parameter table (``backend/ships/vessels/``).

The kernels of ``integrate.py`` are module-level functions cached on disk (``jit.py``); a kernel that took
the right-hand side as an argument or closed over it would be keyed on the dispatcher object, new in every
process, and never load from the cache. So a family's right-hand side is an integer (:data:`FAMILIES`,
:func:`family_of`) and :func:`family_rhs` calls it through an if/elif chain (numba cannot index a tuple of
functions). Vessels take numbers: a new definition of an existing family compiles nothing.

A new family: its module (a :class:`~backend.ships.families.base.Family` as ``FAMILY``) in
:data:`REGISTRY`, its right-hand side in :data:`FAMILIES` and a branch in :func:`family_rhs`, all here.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from backend.ships.dynamics import pb4_rhs
from backend.ships.errors import DefinitionError
from backend.ships.families import mariner, mmg, mmg4, nomoto, rpmm4, son_nomoto, sway_yaw
from backend.ships.families.base import Family
from backend.ships.families.linear import linear_rhs
from backend.ships.jit import compiled

__all__ = ["FAMILIES", "REGISTRY", "Family", "family_of", "family_rhs", "get_family"]

PB4, SON_NOMOTO, MARINER, NOMOTO, LINEAR, MMG, MMG4 = range(7)

FAMILIES: dict[Callable[..., Any], int] = {
    pb4_rhs: PB4,
    son_nomoto.rhs: SON_NOMOTO,
    mariner.rhs: MARINER,
    nomoto.rhs: NOMOTO,
    linear_rhs: LINEAR,
    mmg.rhs: MMG,
    mmg4.rhs: MMG4,
}

REGISTRY: dict[str, Family] = {
    f.name: f
    for f in (
        rpmm4.FAMILY,
        son_nomoto.FAMILY,
        mariner.FAMILY,
        nomoto.FAMILY,
        mmg.FAMILY,
        mmg4.FAMILY,
        sway_yaw.FAMILY,
    )
}


def get_family(name: str) -> Family:
    """The family named ``name``; :class:`~backend.ships.errors.DefinitionError` (field ``family``, listing
    the known names) for another."""
    family = REGISTRY.get(name) if isinstance(name, str) else None
    if family is None:
        shown = repr(name) if len(repr(name)) <= 40 else repr(name)[:40] + "..."
        raise DefinitionError(
            f"unknown family {shown}; families: {', '.join(REGISTRY)}", "family", tuple(REGISTRY)
        )
    return family


def family_of(rhs: Callable[..., Any]) -> int:
    """The family number of a right-hand side; ``ValueError`` for one that is not in :data:`FAMILIES`."""
    try:
        return FAMILIES[rhs]
    except KeyError:
        raise ValueError(f"{rhs!r} is not a vessel family: add it to backend/ships/families/") from None


# inlined into the caller (numba IR; integrate.deriv is inlined into integrate.run too): called through the
# if/elif chain, the right-hand sides were no longer inlined by LLVM and a run was up to 10 % slower
@compiled(nogil=True, inline="always")
def family_rhs(
    family: int, x: np.ndarray, delta: float, P: np.ndarray, S: np.ndarray, dx: np.ndarray, work: np.ndarray
) -> None:
    """``rhs(x, delta, P, S, dx, work)`` of the family numbered ``family``."""
    if family == PB4:
        pb4_rhs(x, delta, P, S, dx, work)
    elif family == SON_NOMOTO:
        son_nomoto.rhs(x, delta, P, S, dx, work)
    elif family == MARINER:
        mariner.rhs(x, delta, P, S, dx, work)
    elif family == NOMOTO:
        nomoto.rhs(x, delta, P, S, dx, work)
    elif family == LINEAR:
        linear_rhs(x, delta, P, S, dx, work)
    elif family == MMG:
        mmg.rhs(x, delta, P, S, dx, work)
    elif family == MMG4:
        mmg4.rhs(x, delta, P, S, dx, work)
    else:
        raise ValueError("unknown vessel family")
