"""Benchmark: the stability analysis of a 25-day run, 100 output times, modes 2-120.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_stability.py          # about 30 s
    .venv/bin/python benchmarks/bench_stability.py --json

The run (Table 1 defaults) is simulated once; then ``mw.stability(run, "2:120")`` is
timed in a fresh child process (cold: SymPy derives the law's moduli, numba loads its
cached solver) and in this process repeatedly (warm: median and quartiles). The target
is under 5 s on a 2-core machine. Also reported: the time per (output, mode) problem,
and the answer (onset time and mode).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import morphowound as mw

TARGET_S = 5.0
COLD = r"""
import sys, time
import morphowound as mw
t0 = time.perf_counter()
st = mw.stability(sys.argv[1], "2:120")
print(time.perf_counter() - t0)
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    res = mw.simulate(mw.parameters(), until=25.0, times=np.linspace(0.0, 25.0, 100))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.nc"
        res.to_netcdf(path)
        cold = float(subprocess.run([sys.executable, "-c", COLD, str(path)], check=True,
                                    capture_output=True, text=True).stdout.split()[-1])
        mw.stability(path, "2:120")  # warm up this process
        warm = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            st = mw.stability(path, "2:120")
            warm.append(time.perf_counter() - t0)
    q = statistics.quantiles(warm, n=4) if len(warm) > 1 else [warm[0]] * 3
    out = {
        "outputs": int(st.time.size), "modes": int(st.mode.size),
        "cold_s": cold, "warm_median_s": statistics.median(warm), "warm_quartiles_s": [q[0], q[2]],
        "per_problem_us": 1e6 * statistics.median(warm) / (st.time.size * st.mode.size),
        "target_s": TARGET_S, "onset_time_day": float(st["onset_time"]),
        "onset_mode": float(st["onset_mode"]),
    }
    out["within_target"] = bool(out["warm_median_s"] < TARGET_S and cold < TARGET_S)
    if args.json:
        print(json.dumps(out))
        return
    print(f"stability of a 25-day run: {out['outputs']} outputs x {out['modes']} modes")
    print(f"  cold (fresh process)  {cold:6.2f} s")
    print(f"  warm median           {out['warm_median_s']:6.2f} s "
          f"(quartiles {q[0]:.2f}-{q[2]:.2f}; {out['per_problem_us']:.0f} us per problem)")
    print(f"  target                {TARGET_S:6.2f} s: "
          f"{'met' if out['within_target'] else 'NOT met'}")
    print(f"  onset {out['onset_time_day']:.3f} day, mode {out['onset_mode']:.0f}")


if __name__ == "__main__":
    main()
