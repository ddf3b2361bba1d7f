"""Sum a fuzz log (``RUDDERLAB_FUZZ_LOG`` of ``test_openapi_fuzz.py``): cases per operation and status.

python -m tests.api.fuzz_counts /tmp/fuzz.log [more logs...]
"""

from __future__ import annotations

import sys
from collections import Counter, defaultdict


def main(paths: list[str]) -> None:
    per_op: dict[str, Counter[str]] = defaultdict(Counter)
    seeds: set[str] = set()
    slowest: dict[str, float] = defaultdict(float)
    for path in paths:
        with open(path, encoding="utf-8") as f:
            for line in f:
                parts = line.split()
                if len(parts) not in (4, 5):
                    continue
                s, method, op, status = parts[:4]
                if len(parts) == 5:
                    slowest[f"{method} {op}"] = max(slowest[f"{method} {op}"], float(parts[4]))
                seeds.add(s)
                per_op[f"{method} {op}"][status] += 1
    total = sum(sum(c.values()) for c in per_op.values())
    print(f"{total} cases, seeds {', '.join(sorted(seeds, key=int))}")
    for op in sorted(per_op):
        c = per_op[op]
        detail = " ".join(f"{k}:{v}" for k, v in sorted(c.items()))
        slow = f"  slowest {slowest[op]:.1f} s" if op in slowest else ""
        print(f"{sum(c.values()):7d}  {op:45s} {detail}{slow}")
    fives = sum(v for c in per_op.values() for k, v in c.items() if k.startswith("5") and k != "503")
    print(f"5xx other than 503: {fives}")


if __name__ == "__main__":
    main(sys.argv[1:])
