"""``python -m benchmarks.mss``: RudderLab beside MSS's ``navalvessel.m`` under GNU Octave, the same RK4 loop.

The case is P&B test 1's integration: 150 s at a step of 0.1 s, 1 500 classic RK4 steps of the naval
vessel from straight running at 8 m/s.

- RudderLab, warm: the median of ``--repeat`` in-process runs of ``simulate.execute`` (the naval vessel with
  its two rudders, the steering machine and a 10 deg step: more work per step than MSS's model).
- MSS, warm: Fossen's Marine Systems Simulator ``VESSELS/navalvessel.m`` (the same P&B/Blanke hull, without
  a rudder model: the input forces are zero), stepped by the same RK4 loop written in Octave and timed with
  ``tic``/``toc`` inside one Octave process: the median of ``--repeat`` loops after one untimed loop.
- One-shot, both: a fresh process that does one such run and exits, timed from outside, start to exit
  (RudderLab's with numba's cache filled, as ``benchmarks.oneshot``; Octave's with ``--norc``).

``--octave`` is the Octave executable (default: ``octave-cli`` or ``octave`` on the PATH) and ``--mss`` a
checkout of MSS (default: ``$MSS_DIR``), the folder holding ``VESSELS/navalvessel.m``. Without either the
benchmark says which is missing and times RudderLab alone. MSS is not shipped with RudderLab.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks import oneshot

STEPS = 1500
STEP_S = 0.1

OCTAVE_LOOP = """addpath(fullfile('{mss}', 'VESSELS'));
function x = rk4_loop(x, n, h)
  tau = zeros(4, 1);
  for k = 1:n
    k1 = navalvessel(x, tau);
    k2 = navalvessel(x + 0.5 * h * k1, tau);
    k3 = navalvessel(x + 0.5 * h * k2, tau);
    k4 = navalvessel(x + h * k3, tau);
    x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  end
end
x0 = [8; 0; 0; 0; 0; 0];
x = rk4_loop(x0, {steps}, {h});
for i = 1:{repeat}
  tic; x = rk4_loop(x0, {steps}, {h}); printf('loop_s %.6f\\n', toc);
end
printf('final_u %.9f\\n', x(1));
"""


def find_octave(given: str | None) -> str | None:
    if given:
        return shutil.which(given) or (given if Path(given).is_file() else None)
    return shutil.which("octave-cli") or shutil.which("octave")


def find_mss(given: str | None) -> Path | None:
    root = given or os.environ.get("MSS_DIR")
    if root and (Path(root) / "VESSELS" / "navalvessel.m").is_file():
        return Path(root).resolve()
    return None


def _octave(octave: str, mss: Path, repeat: int) -> tuple[list[float], float]:
    """(warm loop seconds, one-shot process wall seconds)."""
    with tempfile.TemporaryDirectory(prefix="rudderlab-mss-") as tmp:
        warm = Path(tmp, "warm.m")
        warm.write_text("1;\n" + OCTAVE_LOOP.format(mss=mss, steps=STEPS, h=STEP_S, repeat=repeat))
        cmd = [octave, "--no-gui", "--norc", "--quiet"]
        out = subprocess.run([*cmd, str(warm)], capture_output=True, text=True, check=True).stdout
        loops = [float(line.split()[1]) for line in out.splitlines() if line.startswith("loop_s")]
        once = Path(tmp, "once.m")
        once.write_text("1;\n" + OCTAVE_LOOP.format(mss=mss, steps=STEPS, h=STEP_S, repeat=0))
        walls = []
        for _ in range(max(3, repeat // 4)):
            t0 = time.perf_counter()
            subprocess.run([*cmd, str(once)], capture_output=True, check=True)
            walls.append(time.perf_counter() - t0)
    return loops, statistics.median(walls)


def rudderlab_warm_ms(repeat: int) -> float:
    from backend.ships import commands, simulate

    run = simulate.prepare(
        "naval_vessel", commands.Step(math.radians(10)), duration=STEPS * STEP_S, sample_time=STEP_S
    )
    simulate.execute(run)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate.execute(run)
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def measure(octave: str | None, mss: str | None, repeat: int = 20) -> dict[str, Any]:
    result: dict[str, Any] = {
        "case": f"naval vessel, {STEPS} RK4 steps of {STEP_S} s",
        "load_average_before": oneshot._load(),
        "rudderlab_warm_median_ms": round(rudderlab_warm_ms(max(repeat, 50)), 3),
    }
    shot = oneshot.measure(repeat=5)
    result["rudderlab_one_shot_median_s"] = shot["wall_median_s"]
    exe, root = find_octave(octave), find_mss(mss)
    if exe is None or root is None:
        missing = [what for what, found in (("GNU Octave", exe), ("an MSS checkout", root)) if found is None]
        result["mss"] = (
            f"skipped: {' and '.join(missing)} not found "
            "(--octave PATH, --mss DIR holding VESSELS/navalvessel.m)"
        )
    else:
        version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout.splitlines()
        loops, once = _octave(exe, root, repeat)
        warm_ms = 1e3 * statistics.median(loops)
        result["mss"] = {
            "octave": version[0] if version else exe,
            "navalvessel_m_warm_median_ms": round(warm_ms, 1),
            "one_shot_process_median_s": round(once, 3),
            "warm_ratio_mss_over_rudderlab": round(warm_ms / result["rudderlab_warm_median_ms"], 1),
            "one_shot_ratio_mss_over_rudderlab": round(once / result["rudderlab_one_shot_median_s"], 2),
        }
    result["load_average_after"] = oneshot._load()
    return result


def main() -> None:
    raw = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=raw)
    parser.add_argument("--octave", help="the Octave executable (default: octave-cli or octave on the PATH)")
    parser.add_argument("--mss", help="an MSS checkout, holding VESSELS/navalvessel.m (default: $MSS_DIR)")
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--json", help="also write the result to this file")
    args = parser.parse_args()
    result = measure(args.octave, args.mss, args.repeat)
    print(json.dumps(result, indent=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2)


if __name__ == "__main__":
    main()
