"""Benchmark: peak memory and time of a `morphowound heal` process against its end time.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_memory.py          # about a minute
    .venv/bin/python benchmarks/bench_memory.py --json

Issue 10 measured 0.25 GB at 25 days, 1.67 GB at 5,000 and 3.15 GB at 10,000 days with
outputs every 0.25 day. Output spacing now defaults to 0.25 day or until/400, whichever
is wider, so the output (and the memory) stays bounded. Each row is one fresh process,
measured by its own ``getrusage``: remodelling after a halt on day 25 (it stops at steady
state), and healing that goes on to the end time; the ratios are against the 25-day run
measured in the same invocation.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

SNIPPET = r"""
import json, resource, sys, time
from morphowound.cli import main
args = json.loads(sys.argv[1])
start = time.perf_counter()
try:
    main(args, standalone_mode=False)
    code = 0
except SystemExit as exc:
    code = int(exc.code or 0)
except Exception as exc:  # a refusal (ParameterError) is a measured outcome too
    code = 2
print(json.dumps({"wall_s": time.perf_counter() - start, "exit": code,
                  "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}),
      file=sys.stderr)
"""

CASES = [
    ("25 days", ["--until", "25"]),
    ("400 days, halt at 25", ["--halt-at", "25", "--until", "400"]),
    ("5,000 days, halt at 25", ["--halt-at", "25", "--until", "5000"]),
    ("10,000 days, halt at 25", ["--halt-at", "25", "--until", "10000"]),
    ("36,500 days (the maximum)", ["--halt-at", "25", "--until", "36500"]),
    ("10,000 days, no halt", ["--until", "10000"]),
    ("36,500 days, no halt", ["--until", "36500"]),
]


def measure(args: list[str]) -> dict[str, float]:
    done = subprocess.run([sys.executable, "-c", SNIPPET, json.dumps(["heal", "--json", *args])],
                          capture_output=True, text=True, timeout=1800)
    last = done.stderr.strip().splitlines()[-1]
    return json.loads(last)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    opts = parser.parse_args()
    measure(["--until", "3"])  # warm the numba cache
    rows = []
    start = time.perf_counter()
    for label, args in CASES:
        rows.append({"case": label, **measure(args)})
    base = rows[0]["peak_mb"]
    for row in rows:
        row["peak_ratio"] = row["peak_mb"] / base
    if opts.json:
        print(json.dumps(rows, indent=1))
        return
    print(f"{'case':<28} {'exit':>4} {'peak MB':>8} {'x 25 d':>7} {'wall s':>7}")
    for row in rows:
        print(f"{row['case']:<28} {row['exit']:>4} {row['peak_mb']:8.0f} {row['peak_ratio']:7.2f} "
              f"{row['wall_s']:7.2f}")
    print(f"({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
