"""The RK4 kernels are module-level, one set for every vessel family, and cached on disk: a family is an
integer dispatching to its right-hand side; a new process loads the kernels instead of compiling them; an
edit anywhere in ``backend/ships`` makes them compile again; no writable cache directory only costs time.
(The one-shot wall time is measured by ``python -m benchmarks.oneshot``, not here.)"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from backend.ships import families, integrate, jit, linear_model
from backend.ships.particulars import Particulars, mmg_definition
from backend.ships.vessels import VESSELS, Vessel
from backend.ships.vessels.base import WORK_SIZE
from shared_models.particulars import EXAMPLE

ROOT = Path(__file__).resolve().parents[2]


def from_particulars() -> Vessel:
    """A ship from main particulars (family mmg4, which no built-in ship has): the api-contract's feeder."""
    return Vessel.from_definition(mmg_definition(Particulars(**EXAMPLE), "feeder")[0])


@pytest.mark.parametrize("vessel_id", [*sorted(VESSELS), "from particulars"])
def test_every_family_calls_its_own_right_hand_side(vessel_id: str) -> None:
    vessel = VESSELS[vessel_id] if vessel_id in VESSELS else from_particulars()
    for v in (vessel, linear_model.linear_twin(vessel)):
        built = v.build(dict(v.table.published), vessel.nominal_speed)
        x = built.x0 + np.linspace(0.01, 0.02, built.x0.size)  # off the equilibrium
        direct, dispatched = np.zeros(x.size), np.zeros(x.size)
        v.rhs(x, math.radians(5.0), built.P, built.S, direct, np.zeros(WORK_SIZE))
        family = families.family_of(v.rhs)
        families.family_rhs(family, x, math.radians(5.0), built.P, built.S, dispatched, np.zeros(WORK_SIZE))
        assert direct.tobytes() == dispatched.tobytes()


def test_the_families_are_distinct_and_an_unknown_rhs_is_refused() -> None:
    assert sorted(families.FAMILIES.values()) == list(range(len(families.FAMILIES)))
    vessels = [*VESSELS.values(), from_particulars()]
    assert {v.rhs for v in vessels} | {linear_model.linear_rhs} == set(families.FAMILIES)
    with pytest.raises(ValueError, match="not a vessel family"):
        integrate.kernels(lambda *args: None)


def test_the_cache_stamp_covers_the_whole_package(tmp_path: Path) -> None:
    copy = tmp_path / "ships"
    shutil.copytree(jit.PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert jit.sources_digest(copy) == jit.SOURCES_DIGEST
    with (copy / "families" / "mariner.py").open("a") as fh:
        fh.write("# an edit in a right-hand side's module, not in integrate.py\n")
    assert jit.sources_digest(copy) != jit.SOURCES_DIGEST
    if jit.STAMPED:
        locator = integrate.run._cache._impl.locator  # numba's locator, with the package digest added
        assert locator.get_source_stamp()[1] == jit.SOURCES_DIGEST


def test_no_writable_cache_directory_compiles_in_process(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(fn: object) -> None:
        raise RuntimeError("cannot cache function: no locator available")  # what numba raises

    monkeypatch.setattr(jit, "_StampedCache", refuse)
    monkeypatch.setattr(jit, "STAMPED", True)

    @jit.compiled(nogil=True)
    def twice(x: float) -> float:
        return 2.0 * x

    assert twice(1.5) == 3.0


CHILD = """import json, math
from backend.ships import commands, integrate, simulate
res = simulate.simulate("mariner", commands.ZigZag(math.radians(10), math.radians(10)), duration=60)
s = integrate.run.stats
print(json.dumps({"hits": sum(s.cache_hits.values()), "misses": sum(s.cache_misses.values()),
                  "psi": res.series["psi"].tolist()}))
"""


def test_a_new_process_loads_the_kernels_and_an_edit_recompiles_them(tmp_path: Path) -> None:
    # numba's default place, __pycache__ beside the sources: a process in this checkout fills it if need
    # be; a copy of the package with its caches loads them (the stamps are content digests); after an edit
    # of another module than integrate.py (which numba alone would not notice) the copy compiles again
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}

    def child(root: Path) -> dict[str, object]:
        out = subprocess.run(
            [sys.executable, "-c", CHILD],
            cwd=root,
            env=dict(env, PYTHONPATH=str(root)),
            capture_output=True,
            text=True,
            check=True,
        )
        return json.loads(out.stdout.splitlines()[-1])  # type: ignore[no-any-return]

    here = child(ROOT)
    shutil.copytree(ROOT / "backend", tmp_path / "backend")
    loaded = child(tmp_path)
    assert (loaded["hits"], loaded["misses"]) == (1, 0)
    with (tmp_path / "backend" / "ships" / "vessels" / "mariner.py").open("a") as fh:
        fh.write("# edited\n")
    edited = child(tmp_path)
    assert (edited["hits"], edited["misses"]) == (0, 1)
    assert here["psi"] == loaded["psi"] == edited["psi"]
