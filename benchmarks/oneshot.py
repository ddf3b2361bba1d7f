"""``python -m benchmarks.oneshot``: wall time of a one-shot process, start to exit.

Each sample is a fresh interpreter (``python -c``) that imports the physics and runs P&B test 1 once (the
naval vessel, a 10 deg step, 150 s at 0.1 s samples), timed from outside; ``--what warm_up`` runs
:func:`backend.ships.simulate.warm_up` instead (what the service does at start). Three cases:

- cached (default): one untimed process fills the numba cache, then ``--repeat`` timed processes load it;
- ``--cold``: every timed process gets a fresh copy of ``backend/`` without any cache (``__pycache__``
  left behind) and no ``NUMBA_CACHE_DIR``: the first-ever run on a fresh clone;
- ``--cache-dir DIR``: the children use ``NUMBA_CACHE_DIR=DIR`` (a read-only install, say).

``--root`` times another checkout (an older commit, say) with the same method.

Prints the median, min and max wall time, the children's own import and run times and whether the RK4
kernel came from the cache, the load average before and after (the machine may be busy), and as a yardstick
the numba floor: the median wall time of a process that calls one trivial cached numba function, what
any such process pays whatever it computes (numba's import, its first-call set-up, which imports
scipy.linalg, and the interpreter's exit after it).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

CHILD = {
    "run": (
        "import math\n"
        "from backend.ships import commands, simulate\n"
        "simulate.simulate('naval_vessel', commands.Step(math.radians(10)), duration=150, sample_time=0.1)\n"
    ),
    "warm_up": "from backend.ships import simulate\nsimulate.warm_up()\n",
}
# around the child's work: its own import and run times, and whether run() was loaded or compiled
_WRAP = """import json, time
t0 = time.perf_counter()
import backend.ships.simulate
t1 = time.perf_counter()
{body}t2 = time.perf_counter()
from backend.ships import integrate
s = getattr(getattr(integrate, "run", None), "stats", None)  # None: a tree without module-level kernels
hits = None if s is None else sum(s.cache_hits.values())
misses = None if s is None else sum(s.cache_misses.values())
print(json.dumps({{"import_s": t1 - t0, "work_s": t2 - t1, "cache_hits": hits, "cache_misses": misses}}))
"""


def _load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def one_shot(root: Path, what: str = "run", cache_dir: str | None = None) -> dict[str, Any]:
    """One fresh interpreter importing ``backend`` from ``root``: wall seconds and the child's report."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = os.pathsep.join([str(root), *filter(None, [os.environ.get("PYTHONPATH")])])
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", _WRAP.format(body=CHILD[what])],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    wall = time.perf_counter() - t0
    return {"wall_s": wall, **json.loads(proc.stdout.strip().splitlines()[-1])}


FLOOR_MODULE = "from numba import njit\n\n\n@njit(cache=True)\ndef f(x):\n    return x + 1.0\n"


def floor_s(repeat: int) -> float:
    """Median wall time of the numba floor: a process that calls one trivial cached numba function (its
    cache filled first); numba's import and first-call set-up, and the interpreter's exit after it."""
    walls = []
    with tempfile.TemporaryDirectory(prefix="rudderlab-floor-") as tmp:
        Path(tmp, "floor_module.py").write_text(FLOOR_MODULE)
        cmd = [sys.executable, "-c", "import floor_module; floor_module.f(1.0)"]
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
        subprocess.run(cmd, cwd=tmp, env=env, check=True)
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, cwd=tmp, env=env, check=True)
            walls.append(time.perf_counter() - t0)
    return statistics.median(walls)


def fresh_copy(root: Path, dest: Path) -> Path:
    """``root/backend`` copied to ``dest`` without caches: a fresh clone as far as numba is concerned."""
    shutil.copytree(root / "backend", dest / "backend", ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def measure(
    repeat: int = 5,
    what: str = "run",
    cold: bool = False,
    cache_dir: str | None = None,
    root: Path = ROOT,
) -> dict[str, Any]:
    """``repeat`` one-shot processes (see the module doc); the median, min and max of their wall time."""
    load_before = _load()
    samples = []
    if cold:
        for _ in range(repeat):
            with tempfile.TemporaryDirectory(prefix="rudderlab-fresh-") as tmp:
                samples.append(one_shot(fresh_copy(root, Path(tmp)), what))
    else:
        one_shot(root, what, cache_dir)  # fills the cache if it is empty
        samples = [one_shot(root, what, cache_dir) for _ in range(repeat)]
    walls = [s["wall_s"] for s in samples]
    floor = floor_s(repeat)
    return {
        "what": what,
        "case": "cold: a fresh copy, no cache" if cold else f"cached in {cache_dir or 'numba default place'}",
        "repeat": repeat,
        "wall_median_s": round(statistics.median(walls), 3),
        "wall_min_s": round(min(walls), 3),
        "wall_max_s": round(max(walls), 3),
        "child_import_median_s": round(statistics.median(s["import_s"] for s in samples), 3),
        "child_work_median_s": round(statistics.median(s["work_s"] for s in samples), 3),
        "kernel_from_cache": [None if s["cache_hits"] is None else s["cache_misses"] == 0 for s in samples],
        "numba_floor_median_s": round(floor, 3),
        "load_average_before": load_before,
        "load_average_after": _load(),
        "cpus": os.cpu_count(),
    }


def main() -> None:
    raw = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=raw)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--what", choices=sorted(CHILD), default="run")
    parser.add_argument("--cold", action="store_true", help="a fresh copy without caches for every sample")
    parser.add_argument("--cache-dir", help="NUMBA_CACHE_DIR for the children")
    parser.add_argument("--root", type=Path, default=ROOT, help="the checkout to time (default: this one)")
    parser.add_argument("--json", help="also write the result to this file")
    args = parser.parse_args()
    result = measure(args.repeat, args.what, args.cold, args.cache_dir, args.root.resolve())
    print(json.dumps(result, indent=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)


if __name__ == "__main__":
    main()
