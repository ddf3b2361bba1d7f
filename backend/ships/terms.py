"""Hydrodynamic coefficients as monomials: each coefficient multiplies the monomial its name spells.

The seeds' series expansions (P&B eqs. (15)-(19), (21)-(25) and the RPMM rudder (41)) are sums of
coefficient x monomial, and the coefficient's name spells the monomial: ``Y_v|r|`` multiplies v|r|,
``Y_pu|pu|`` multiplies (pu)|pu|, ``Y_dddu`` multiplies d^3 u, ``Y_0u`` multiplies u and ``Y_0`` is a
constant. Parsing the names (rather than writing each sum out by hand) keeps the vessel tables the single
source of truth: a coefficient added to a table is in the model, and none can be forgotten.

Factor indices (the variables a monomial is built from). What ``u`` means is the vessel's choice: the
relative surge speed u'_a of eq. (13) for the container ship, the surge velocity u for the naval vessel.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

# Index of each variable in the factor vector assembled by the force function. Index 0 is the constant 1.
ONE, V, R, P, PHI, D, U, ABS_V, ABS_R, ABS_P, ABS_PHI, ABS_D, ABS_U = range(13)
N_FACTORS = 13
MAX_FACTORS = 4

_VARIABLES = {"v": V, "r": R, "p": P, "phi": PHI, "d": D, "u": U}
_ABS = {V: ABS_V, R: ABS_R, P: ABS_P, PHI: ABS_PHI, D: ABS_D, U: ABS_U}
FORCES = {"X": 0, "Y": 1, "K": 2, "N": 3}
_SYMBOLS = {"phi": "φ", "d": "δ"}


@dataclass(frozen=True)
class Monomial:
    """A parsed coefficient name: the force it enters (0..3 for X, Y, K, N) and its factor indices."""

    force: int
    factors: tuple[int, ...]


def _tokens(term: str) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(term):
        if term.startswith("phi", i):
            out.append("phi")
            i += 3
        elif term[i] in "vrpdu|0":
            out.append(term[i])
            i += 1
        else:
            raise ValueError(f"cannot parse {term!r} at {term[i:]!r}")
    return out


def parse_monomial(name: str) -> Monomial:
    """Parse ``F_term`` into a :class:`Monomial`.

    ``|..|`` takes the modulus of every variable inside (|uv| = |u||v|); ``0`` stands for 1 (``Y_0``,
    ``Y_0u``). Names ending in ``dot`` are added masses, not force terms, and raise ``ValueError``.
    """
    force, sep, term = name.partition("_")
    if not sep or force not in FORCES or not term:
        raise ValueError(f"{name!r} is not a force coefficient name (F_term with F in X, Y, K, N)")
    if term.endswith("dot"):
        raise ValueError(f"{name!r} is an added mass, not a force term")
    factors: list[int] = []
    inside = False
    for tok in _tokens(term):
        if tok == "|":
            inside = not inside
        elif tok == "0":
            if inside:
                raise ValueError(f"{name!r}: 0 inside a modulus")
        else:
            idx = _VARIABLES[tok]
            factors.append(_ABS[idx] if inside else idx)
    if inside:
        raise ValueError(f"{name!r}: unbalanced modulus bars")
    if len(factors) > MAX_FACTORS:
        raise ValueError(f"{name!r}: more than {MAX_FACTORS} factors")
    return Monomial(FORCES[force], tuple(factors))


def is_force_term(name: str) -> bool:
    """True if ``name`` parses as a force coefficient (not an added mass or a particular)."""
    try:
        parse_monomial(name)
    except ValueError:
        return False
    return True


def symbol_for(name: str, prime: bool) -> str:
    """A readable symbol such as ``Y'_{v|r|}`` or ``N_{φu|u|}`` for a coefficient name."""
    force, _, term = name.partition("_")
    dot = term.endswith("dot")
    if dot:
        term = term[:-3]
    for ascii_name, greek in _SYMBOLS.items():
        term = term.replace(ascii_name, greek)
    if dot:
        term = term + "\u0307"  # combining dot above, as in Y_v̇
    return f"{force}{chr(39) if prime else ''}_{{{term}}}"


@dataclass(frozen=True)
class TermTable:
    """The distinct monomials of a list of coefficient names and where each coefficient goes.

    ``factors`` (n_mono, 4) int: each monomial's factor indices, padded with ``ONE``.
    ``slot`` (n_names,) int: index of each name's coefficient in the flattened (n_mono, 4) block whose
    column is the force (X, Y, K, N). A monomial shared by several forces (v|r| in Y, K and N) is then
    computed once per evaluation.
    """

    factors: np.ndarray
    slot: np.ndarray

    @property
    def n_coefficients(self) -> int:
        return 4 * int(self.factors.shape[0])

    def coefficients(self, values: np.ndarray) -> np.ndarray:
        """The flattened (n_mono * 4) coefficient block for ``values`` given in the order of the names."""
        block = np.zeros(self.n_coefficients)
        np.add.at(block, self.slot, values)
        return block


@functools.lru_cache(maxsize=64)
def term_table(names: tuple[str, ...]) -> TermTable:
    """Group ``names`` by monomial (see :class:`TermTable`); cached, the arrays are read-only."""
    monomials: dict[tuple[int, ...], int] = {}
    slots = []
    for name in names:
        mono = parse_monomial(name)
        key = tuple(sorted(mono.factors))
        row = monomials.setdefault(key, len(monomials))
        slots.append(4 * row + mono.force)
    factors = np.full((len(monomials), MAX_FACTORS), ONE, dtype=np.int64)
    for key, row in monomials.items():
        factors[row, : len(key)] = key
    slot = np.array(slots, dtype=np.int64)
    factors.setflags(write=False)
    slot.setflags(write=False)
    return TermTable(factors=factors, slot=slot)
