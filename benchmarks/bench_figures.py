"""Benchmark: `morphowound figures --out DIR` (Figs 3-16 with data and index), against its goal.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_figures.py           # about 30 s
    .venv/bin/python benchmarks/bench_figures.py --json

Measured in this run: the whole command as a new user runs it (a fresh process, so
imports and kernel loading count), the time of each figure inside one process, and,
as the baseline, one 25-day run of the paper's own method (solve_bvp + Euler). The
goal of issue 7 is under 60 s on this project's 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GOAL_S = 60.0


def _command_time(out: Path) -> float:
    exe = Path(sys.executable).with_name("morphowound")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "morphowound"]
    start = time.perf_counter()
    subprocess.run([*cmd, "figures", "--out", str(out)], check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-baseline", action="store_true", help="skip the paper-method run")
    args = ap.parse_args()

    import morphowound as mw
    from morphowound.figures.catalog import FIGURES, figure_data

    with tempfile.TemporaryDirectory() as tmp:
        command = _command_time(Path(tmp) / "figs")
        written = sorted(p.name for p in (Path(tmp) / "figs").iterdir())
    per_figure = {}
    for n, spec in FIGURES.items():
        start = time.perf_counter()
        spec.plot(figure_data(n))
        per_figure[n] = time.perf_counter() - start
    baseline = None
    if not args.no_baseline:
        from morphowound.paper_method import simulate_paper

        start = time.perf_counter()
        simulate_paper(mw.parameters(), times=[25.0])
        baseline = time.perf_counter() - start
    report = {
        "command_s": command, "goal_s": GOAL_S, "fraction_of_goal": command / GOAL_S,
        "files_written": len(written), "per_figure_s": per_figure,
        "sum_of_figures_s": sum(per_figure.values()),
        "paper_method_25_day_run_s": baseline,
        "command_over_one_paper_run": None if baseline is None else command / baseline,
    }
    if args.json:
        print(json.dumps(report))
        return
    print(f"morphowound figures --out DIR: {command:.1f} s for {len(written)} files "
          f"({command / GOAL_S:.0%} of the {GOAL_S:g} s goal)")
    for n, s in per_figure.items():
        print(f"  Fig {n:2d}: {s:6.2f} s")
    print(f"  sum inside one process: {report['sum_of_figures_s']:.1f} s")
    if baseline is not None:
        print(f"baseline: one 25-day run of the paper's method takes {baseline:.1f} s; all 14 "
              f"figures (44 runs in time and the static analyses) take "
              f"{command / baseline:.2f}x that")


if __name__ == "__main__":
    main()
