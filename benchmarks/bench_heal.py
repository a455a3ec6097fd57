"""Benchmark: the default 25-day run against a baseline revision, measured in the same run.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_heal.py            # about 1 min (+35 s the first time)
    .venv/bin/python benchmarks/bench_heal.py --json     # machine-readable
    .venv/bin/python benchmarks/bench_heal.py --cold     # + the cold compile of both

Both the code of this checkout and the baseline revision (``--baseline``, default the
code before issue 8, extracted with ``git archive`` into a temporary directory with its
own numba cache) are measured by the same snippet in child processes, in alternating
rounds, so that the ratios compare like with like on a shared machine: medians of many
repeats with the quartiles, the cost of one right-hand side state, the work counts, and
the largest error in a(t) over the 101 default outputs against a converged reference
(64 nodes, rtol 1e-11) on the default, equal-rates and k = 0.8, f = 0.3 sets. Then, for
this checkout only: remodelling to day 400, the interpreted backend, the paper's method,
and the peak memory of a ``morphowound heal`` process.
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

import numpy as np

import morphowound as mw
from morphowound.paper_method import simulate_paper

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "c0b857e"  # kernels: nogil (the code issue 8 measured: 14 ms a default run)
TIMES = np.linspace(0.0, 25.0, 101)
SETS = {"default": {}, "equal_rates": "bowden2016_equal_rates", "closing": {"k": 0.8, "f": 0.3}}

# The measurement, identical for both codes (only APIs both have: simulate, _setup,
# Segment, Grid and the kernel's allocating right-hand side: kernels._call before laws were
# generated, the generated kernel's _call while they filled a template, and
# kernels.module().call on the model tuple since the kernel was split into radau + annulus).
# Prints one JSON line.
SNIPPET = r"""
import json, statistics, sys, time
import numpy as np
import morphowound as mw
from morphowound import kernels as K
from morphowound.protocols import Segment
from morphowound.simulation import _setup

repeats = int(sys.argv[1])
sets = json.loads(sys.argv[2])
out = {"module": mw.__file__}
p = mw.parameters()
for label, times in (("outputs_101", None), ("outputs_5", [5.0, 10.0, 15.0, 20.0, 25.0])):
    mw.simulate(p, times=times)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        r = mw.simulate(p, times=times)
        ts.append(time.perf_counter() - t)
    out[label] = {"times": ts, "stats": {k: r.stats[k] for k in
                                         ("nsteps", "nfev", "ncalls", "njev", "nrejected")},
                  "nodes": r.solver["nodes"]}
out["a"] = {name: mw.simulate(mw.parameters(**v) if isinstance(v, dict) else mw.parameters(v)
                              ).wound_radius.tolist() for name, v in sets.items()}
# one right-hand side state with growth (contraction on), three in a batch as in a
# Newton iteration, at 20 and 32 nodes; from Python, through the allocating _call
setup = _setup(p, None, None, "compiled", "radau", 1e-6, 1e-8, 25.0, None)
segment = Segment(2.0, 14.0, contraction=(-1 / 6, 1 / 12), growth=True)
seg = segment.vector()
split = hasattr(K, "module")
rng = np.random.default_rng(1)
out["us_per_state"] = {}
for n in (20, 32):
    grid = mw.grid.Grid(n, setup.reference.A0, setup.reference.B0, 0.003)
    Y = np.concatenate([0.05 * rng.standard_normal((3, 3 * n)),
                        np.array([[3.0, 0.94], [2.5, 0.95], [1.8, 0.93]])], axis=1)
    tt = np.array([8.0, 8.5, 9.0])
    c = np.zeros(5, dtype=np.int64)
    if split:
        call, model = K.module().call, setup.model(segment, grid)
        rhs = lambda: call(tt, Y, model, c)  # noqa: E731
    else:  # the kernel template filled per law (lawgen), or the kernel with Eq 24 built in
        KL = (mw.lawgen.kernel_laws(setup.material, setup.law).module()
              if hasattr(mw, "lawgen") and hasattr(mw.lawgen, "kernel_laws") else K)
        rhs = lambda: KL._call(tt, Y, setup.P, seg, grid.Q, grid.weights, grid.R0, c)  # noqa: E731
    rhs()
    per = []
    for _ in range(100):
        t = time.perf_counter()
        for _ in range(100):
            rhs()
        per.append((time.perf_counter() - t) / 300)
    out["us_per_state"][str(n)] = 1e6 * statistics.median(per)
print(json.dumps(out))
"""


def _baseline_tree(rev: str) -> Path | None:
    """The baseline's source in a temporary directory (kept: its numba cache is reused)."""
    try:
        full = subprocess.run(["git", "-C", str(ROOT), "rev-parse", rev], check=True,
                              capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    where = Path(tempfile.gettempdir()) / f"morphowound-baseline-{full[:12]}"
    if not (where / "src" / "morphowound" / "kernels.py").exists():
        where.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", full, "src/morphowound"],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(where)], input=archive, check=True)
    return where


def _child(tree: Path | None, repeats: int) -> dict:
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(tree / "src") + os.pathsep + env.get("PYTHONPATH", "")
    res = subprocess.run([sys.executable, "-c", SNIPPET, str(repeats), json.dumps(SETS)],
                         check=True, capture_output=True, text=True, env=env)
    out = json.loads(res.stdout.strip().splitlines()[-1])
    want = str(tree / "src") if tree is not None else str(ROOT / "src")
    if not out["module"].startswith(want):
        raise RuntimeError(f"measured {out['module']}, not the code under {want}")
    return out


def _cold_compile(tree: Path) -> float:
    """Seconds for the first default run from a fresh copy of ``tree`` (no numba cache)."""
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(tree / "src" / "morphowound", Path(tmp) / "morphowound",
                        ignore=shutil.ignore_patterns("__pycache__"))
        code = ("import time, morphowound as mw; p = mw.parameters(); t = time.perf_counter(); "
                "mw.simulate(p); print(time.perf_counter() - t)")
        env = dict(os.environ, PYTHONPATH=tmp)
        res = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                             text=True, env=env)
        return float(res.stdout.strip().splitlines()[-1])


def _summary(times: list[float]) -> dict[str, float]:
    q1, med, q3 = np.percentile(times, [25, 50, 75])
    return {"median_ms": 1e3 * med, "q1_ms": 1e3 * q1, "q3_ms": 1e3 * q3, "n": len(times)}


def _median_time(fn, repeats: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def _heal_process_peak_mb() -> float:
    """Peak RSS [MB] of one `morphowound heal` process (console script of this venv),
    measured by a fresh parent whose only child it is (RUSAGE_CHILDREN keeps the
    largest child so far: in this process, the baseline's compile)."""
    exe = Path(sys.executable).with_name("morphowound")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "morphowound"]
    code = ("import resource, subprocess, sys; subprocess.run(sys.argv[1:], check=True, "
            "capture_output=True); print(resource.getrusage(resource.RUSAGE_CHILDREN)"
            ".ru_maxrss)")
    res = subprocess.run([sys.executable, "-c", code, *cmd, "heal", "--json"], check=True,
                         capture_output=True, text=True)
    return float(res.stdout.strip().splitlines()[-1]) / 1024.0  # ru_maxrss: KiB on Linux


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=25, help="runs per round and code")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds")
    ap.add_argument("--baseline", default=BASELINE, help="git revision to compare with")
    ap.add_argument("--cold", action="store_true", help="also time the cold compiles")
    ap.add_argument("--paper-repeats", type=int, default=1, help="runs of the paper method")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    tree = _baseline_tree(args.baseline)
    codes = {"this": None, "baseline": tree} if tree is not None else {"this": None}
    runs: dict[str, list[dict]] = {k: [] for k in codes}
    for _ in range(args.rounds):
        for name, where in codes.items():
            runs[name].append(_child(where, args.repeats))

    references = {name: mw.simulate(mw.parameters(**v) if isinstance(v, dict)
                                    else mw.parameters(v), times=TIMES, nodes=64, cluster=1e-3,
                                    rtol=1e-11, atol=1e-13, resolution="fixed").wound_radius
                  for name, v in SETS.items()}
    report: dict = {"baseline_revision": args.baseline if tree is not None else None}
    for name, rs in runs.items():
        entry: dict = {}
        for label in ("outputs_101", "outputs_5"):
            entry[label] = _summary([t for r in rs for t in r[label]["times"]])
            entry[label]["stats"] = rs[-1][label]["stats"]
            entry[label]["nodes"] = rs[-1][label]["nodes"]
        entry["us_per_state"] = {n: statistics.median(r["us_per_state"][n] for r in rs)
                                 for n in rs[0]["us_per_state"]}
        entry["max_error_mm"] = {s: float(np.max(np.abs(np.array(rs[-1]["a"][s]) - references[s])))
                                 for s in SETS}
        report[name] = entry
    if args.cold:
        report["this"]["cold_compile_s"] = _cold_compile(ROOT)
        if tree is not None:
            report["baseline"]["cold_compile_s"] = _cold_compile(tree)

    p = mw.parameters()
    mw.simulate(p)
    halt = mw.Protocol((mw.Halt(25.0),))
    remodel = {}
    for mode in ("paper", "equilibrium"):
        q = p.with_values(remodel=mode)
        remodel[mode] = _median_time(
            lambda q=q: mw.simulate(q, halt, until=400.0, times=[400.0]), args.repeats)
    numpy_t, _ = _median_time(lambda: mw.simulate(p, times=[25.0], backend="interpreted"), 5)
    paper_t, paper = _median_time(lambda: simulate_paper(p, times=[25.0]), args.paper_repeats)
    # the paper's method as fast as it fairly runs: the BVP at the relative tolerance of
    # MATLAB's bvp4c by default (1e-3), warm-started from the previous step (as always)
    fair_t, fair = _median_time(lambda: simulate_paper(p, times=[25.0], bvp_tol=1e-3),
                                args.paper_repeats)
    with_ds_t, _ = _median_time(lambda: mw.simulate(p).to_xarray(), args.repeats)
    run = mw.simulate(p)
    to_xarray_t, _ = _median_time(run.to_xarray, args.repeats)
    fast_t = report["this"]["outputs_5"]["median_ms"] / 1e3
    report["this"].update({
        **{f"remodel_{m}_400d_median_ms": 1e3 * t for m, (t, _) in remodel.items()},
        **{f"remodel_{m}_steady_state_day": r.steady_state_time  # type: ignore[attr-defined]
           for m, (_, r) in remodel.items()},
        "interpreted_median_ms": 1e3 * numpy_t,
        "paper_method_median_s": paper_t,
        "paper_method_error_a25_mm": abs(paper.wound_radius[-1]  # type: ignore[attr-defined]
                                         - references["default"][-1]),
        "speed_ratio_paper_over_this": paper_t / fast_t,
        "paper_method_fair_median_s": fair_t,
        "paper_method_fair_error_a25_mm": abs(fair.wound_radius[-1]  # type: ignore[attr-defined]
                                              - references["default"][-1]),
        "default_run_with_dataset_median_ms": 1e3 * with_ds_t,
        "to_xarray_median_ms": 1e3 * to_xarray_t,
        "speed_ratio_fair_paper_over_run_with_dataset": fair_t / with_ds_t,
        "heal_process_peak_rss_mb": _heal_process_peak_mb(),
    })
    if args.json:
        print(json.dumps(report, indent=2))
        return

    this, base = report["this"], report.get("baseline")

    def ratio(key: str) -> str:
        if base is None:
            return ""
        return f"   {base[key]['median_ms'] / this[key]['median_ms']:5.2f}x faster"

    print(f"medians of {args.rounds} x {args.repeats} runs (quartiles), this checkout vs "
          f"{args.baseline if base else '(no baseline)'}, measured alternately in this run")
    for key, what in (("outputs_101", "default run, 101 outputs"),
                      ("outputs_5", "default run, outputs at 5, 10, ... 25 d")):
        line = (f"{what:40s} {this[key]['median_ms']:6.2f} ms "
                f"({this[key]['q1_ms']:.2f}-{this[key]['q3_ms']:.2f})")
        if base:
            line += (f"   baseline {base[key]['median_ms']:6.2f} ms "
                     f"({base[key]['q1_ms']:.2f}-{base[key]['q3_ms']:.2f})")
        print(line + ratio(key))
    for n in this["us_per_state"]:
        line = f"one RHS state with growth, {n} nodes       {this['us_per_state'][n]:6.2f} us"
        if base:
            line += (f"   baseline {base['us_per_state'][n]:6.2f} us   "
                     f"{base['us_per_state'][n] / this['us_per_state'][n]:5.2f}x")
        print(line)
    for who, e in (("this", this), ("baseline", base)):
        if e is None:
            continue
        st = e["outputs_5"]["stats"]
        print(f"work ({who:8s}): {e['outputs_5']['nodes']} nodes, {st['nsteps']} steps, "
              f"{st['nfev']} states in {st['ncalls']} calls, {st['njev']} Jacobians")
        errs = ", ".join(f"{s} {v:.1e}" for s, v in e["max_error_mm"].items())
        print(f"max |a - a_ref| over the 101 outputs ({who}): {errs} mm")
        if "cold_compile_s" in e:
            print(f"cold compile ({who}): {e['cold_compile_s']:.1f} s")
    for m in ("paper", "equilibrium"):
        t_ms = this[f"remodel_{m}_400d_median_ms"]
        print(f"halt at 25, {m:11s} to day 400       {t_ms:6.1f} ms; "
              f"steady state at {this[f'remodel_{m}_steady_state_day']:.2f} day")
    print(f"interpreted backend (user laws), 25 d      {this['interpreted_median_ms']:6.1f} ms")
    paper_ms = 1e3 * this["paper_method_median_s"]
    print(f"paper method (dx 0.1, dt 0.05), 25 d       {paper_ms:6.0f} ms"
          f"   error in a(25) {this['paper_method_error_a25_mm']:.1e} mm   "
          f"{this['speed_ratio_paper_over_this']:.0f}x this")
    fair_ms = 1e3 * this["paper_method_fair_median_s"]
    print(f"paper method at bvp tol 1e-3 (bvp4c's default), 25 d {fair_ms:6.0f} ms"
          f"   error in a(25) {this['paper_method_fair_error_a25_mm']:.1e} mm (the baseline)")
    print(f"default run with its Dataset (simulate().to_xarray()) "
          f"{this['default_run_with_dataset_median_ms']:6.2f} ms   "
          f"{this['speed_ratio_fair_paper_over_run_with_dataset']:.0f}x the baseline; "
          f"to_xarray alone {this['to_xarray_median_ms']:.2f} ms")
    print(f"peak RSS of `morphowound heal`             {this['heal_process_peak_rss_mb']:6.0f} MB")


if __name__ == "__main__":
    main()
