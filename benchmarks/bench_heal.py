"""Benchmark: the default 25-day run and remodelling to day 400, against the paper's method.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_heal.py            # about 30 s
    .venv/bin/python benchmarks/bench_heal.py --json     # machine-readable

Everything is measured in this process, in this run: medians of repeated runs,
the speed ratio, each solver's error in a(25) against a tight-tolerance fine-grid
run, and the peak resident memory of a whole ``morphowound heal`` process.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import morphowound as mw
from morphowound.paper_method import simulate_paper
from morphowound.reference_state import _cached as reference_cache


def _median_time(fn, repeats: int, cold_reference: bool = False) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(repeats):
        if cold_reference:
            reference_cache.cache_clear()
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def _heal_process_peak_mb() -> float:
    """Peak RSS [MB] of one `morphowound heal` process (console script of this venv)."""
    exe = Path(sys.executable).with_name("morphowound")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "morphowound"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    subprocess.run([*cmd, "heal", "--json"], check=True, capture_output=True)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(peak, before) / 1024.0  # ru_maxrss is in KiB on Linux


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15, help="runs of the fast solver")
    ap.add_argument("--paper-repeats", type=int, default=1, help="runs of the paper method")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    p = mw.parameters()
    times = [25.0]
    mw.simulate(p, times=times)  # compile the kernel, fill caches
    converged = mw.simulate(p, times=times, rtol=1e-11, atol=1e-13, nodes=64, cluster=1e-3,
                            resolution="fixed").wound_radius[-1]

    backend = "compiled"
    fast_t, fast = _median_time(lambda: mw.simulate(p, times=times), args.repeats)
    halt = mw.Protocol((mw.Halt(25.0),))
    remodel = {}
    for mode in ("paper", "equilibrium"):
        q = p.with_values(remodel=mode)
        remodel[mode] = _median_time(
            lambda q=q: mw.simulate(q, halt, until=400.0, times=[400.0]), args.repeats)
    cold_t, _ = _median_time(lambda: mw.simulate(p, times=times), 5, cold_reference=True)
    numpy_t, numpy_run = _median_time(
        lambda: mw.simulate(p, times=times, backend="interpreted"), 5)
    series_t, _ = _median_time(lambda: mw.simulate(p), 5)  # 101 output times
    paper_t, paper = _median_time(lambda: simulate_paper(p, times=times), args.paper_repeats)
    peak = _heal_process_peak_mb()

    report = {
        "converged_a25_mm": converged,
        "fast_backend": backend,
        "fast_median_s": fast_t,
        "fast_cold_reference_median_s": cold_t,
        "fast_101_outputs_median_s": series_t,
        "numpy_backend_median_s": numpy_t,
        "paper_method_median_s": paper_t,
        "speed_ratio_paper_over_fast": paper_t / fast_t,
        "speed_ratio_paper_over_numpy_backend": paper_t / numpy_t,
        "fast_error_mm": abs(fast.wound_radius[-1] - converged),  # type: ignore[attr-defined]
        "numpy_backend_error_mm": abs(numpy_run.wound_radius[-1] - converged),  # type: ignore[attr-defined]
        "paper_error_mm": abs(paper.wound_radius[-1] - converged),  # type: ignore[attr-defined]
        "fast_stats": fast.stats,  # type: ignore[attr-defined]
        **{f"remodel_{m}_400d_median_s": t for m, (t, _) in remodel.items()},
        **{f"remodel_{m}_400d_over_25d_ratio": t / fast_t for m, (t, _) in remodel.items()},
        **{f"remodel_{m}_steady_state_day": r.steady_state_time  # type: ignore[attr-defined]
           for m, (_, r) in remodel.items()},
        "heal_process_peak_rss_mb": peak,
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(f"converged a(25)                  {converged:.10f} mm")
    print(f"fast solver ({backend:5s}), median   {1e3 * fast_t:8.1f} ms   "
          f"error {report['fast_error_mm']:.1e} mm")
    print(f"  with a cold reference state     {1e3 * cold_t:8.1f} ms")
    print(f"  with 101 output times           {1e3 * series_t:8.1f} ms")
    for m, (t, r) in remodel.items():
        print(f"halt at 25, {m:11s} to day 400 {1e3 * t:8.1f} ms   {t / fast_t:.2f}x the 25-day "
              f"run; steady state at {r.steady_state_time:.2f} day")  # type: ignore[attr-defined]
    print(f"fast solver (interpreted), median     {1e3 * numpy_t:8.1f} ms   "
          f"error {report['numpy_backend_error_mm']:.1e} mm")
    print(f"paper method (dx 0.1, dt 0.05)   {1e3 * paper_t:8.1f} ms   "
          f"error {report['paper_error_mm']:.1e} mm")
    print(f"speed ratio paper / fast         {report['speed_ratio_paper_over_fast']:8.0f} x")
    ratio_numpy = report["speed_ratio_paper_over_numpy_backend"]
    print(f"speed ratio paper / numpy path   {ratio_numpy:8.0f} x")
    print(f"peak RSS of `morphowound heal`   {peak:8.0f} MB")
    print(f"fast solver statistics           {fast.stats}")  # type: ignore[attr-defined]


if __name__ == "__main__":
    main()
