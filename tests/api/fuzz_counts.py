"""Sum a fuzz log (``RUDDERLAB_FUZZ_LOG`` of ``test_openapi_fuzz.py``): cases per operation and status.

python -m tests.api.fuzz_counts /tmp/fuzz.log [more logs...]
"""

from __future__ import annotations

import sys
from collections import Counter, defaultdict


def main(paths: list[str]) -> None:
    per_op: dict[str, Counter[str]] = defaultdict(Counter)
    seeds: set[str] = set()
    for path in paths:
        with open(path, encoding="utf-8") as f:
            for line in f:
                parts = line.split()
                if len(parts) != 4:
                    continue
                s, method, op, status = parts
                seeds.add(s)
                per_op[f"{method} {op}"][status] += 1
    total = sum(sum(c.values()) for c in per_op.values())
    print(f"{total} cases, seeds {', '.join(sorted(seeds, key=int))}")
    for op in sorted(per_op):
        c = per_op[op]
        detail = " ".join(f"{k}:{v}" for k, v in sorted(c.items()))
        print(f"{sum(c.values()):7d}  {op:45s} {detail}")
    fives = sum(v for c in per_op.values() for k, v in c.items() if k.startswith("5") and k != "503")
    print(f"5xx other than 503: {fives}")


if __name__ == "__main__":
    main(sys.argv[1:])
