"""Benchmark: the issue-19 sweep, a 1,000-sample Latin hypercube over eleven parameters.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_sweep.py                    # a few minutes
    .venv/bin/python benchmarks/bench_sweep.py --dask-samples 10000 --json

The design varies k, m, n, f, mu, t_c, t_m, q, A, a_R and B by +-50 % around the
bowden2016 set (seed 2026), outputs on days 5, 10, 15, 20, 25; samples whose parameters
are invalid (a_R <= A, ...) are recorded as such, as a sweep does. Everything is measured
in this run, interleaved, medians of ``--rounds`` with the load average:

* **the baseline**: one run of the paper's method made as fast as it fairly can be
  (:func:`morphowound.paper_method.simulate_paper`, bvp4c's default tolerance 1e-3,
  warm-started; its error in a(25) is printed beside it);
* **the in-process batch** (``mw.sweep``, no store): on one core (``workers=1``, the
  single-run path one sample after another) and on every core with each engine of
  :mod:`morphowound.batch` (lanes, prange, and the thread pool before the compiled batch);
  goal: >= 1.8x one core. The CPU time of each is printed beside it, and the cores it kept
  busy on average (CPU / wall): on a machine shared with other jobs even the one-core run
  may get half a core, and then no engine can show its speed-up in wall time;
* **the machine's ceiling**: a compiled loop that holds no GIL and touches no memory
  beyond its cache, on two threads against one: the most that any batch on this machine's
  cores can gain (a virtual machine's two vCPUs need not be two whole cores);
* **a process pool** (``mw.sweep(executor=...)`` on :func:`morphowound.batch.process_pool`
  with 2 workers, started and warmed beforehand): the same sweep without the GIL;
* **the ``morphowound sweep`` process** to a Zarr store, start-up included; goal <= 2 s,
  about 1.3 paper-method runs;
* **Dask** (``--dask-samples``, default 10,000): the same design, larger, on a
  LocalCluster of 2 single-threaded worker processes against this process on one core
  and on every core; goal >= 1.6x one process; peak RSS of the workers and of this
  process.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

TIMES = [5.0, 10.0, 15.0, 20.0, 25.0]
NAMES = ("k", "m", "n", "f", "mu", "t_c", "t_m", "q", "A", "a_R", "B")


def _design(n: int) -> Any:
    import morphowound as mw
    from morphowound.designs import Design

    base = mw.parameters()
    return Design.latin_hypercube(n, {k: (0.5 * base[k], 1.5 * base[k]) for k in NAMES},
                                  seed=2026)


def _timed(fn: Any, cpu: list[float] | None = None) -> float:
    """Wall time [s] of fn(); its CPU time [s] (this process and its children) appended to
    ``cpu``."""
    c0, start = os.times(), time.perf_counter()
    fn()
    wall = time.perf_counter() - start
    c1 = os.times()
    if cpu is not None:
        cpu.append(sum(b - a for a, b in zip(c0[:4], c1[:4], strict=True)))
    return wall


def _spin(n: int) -> float:  # (compiled in _ceiling)
    s, x = 0.0, 1.0
    for i in range(n):
        x = x * 0.999999 + 1e-7 * (i & 63)
        s += x
    return s


def _ceiling(n: int = 20_000_000) -> float:
    """Wall-time speed-up of a GIL-free compiled loop on 2 threads against 1 (the same work
    in all: two calls one after the other, then the two at once)."""
    from concurrent.futures import ThreadPoolExecutor

    from numba import njit

    spin = njit(nogil=True)(_spin)
    spin(10)
    one = _timed(lambda: (spin(n), spin(n)))
    with ThreadPoolExecutor(2) as ex:
        two = _timed(lambda: list(ex.map(spin, [n, n])))
    return one / two


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--dask-samples", type=int, default=10000)
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    import warnings

    warnings.simplefilter("ignore")  # plausibility warnings of the +-50 % samples
    import morphowound as mw
    from morphowound.paper_method import simulate_paper

    design = _design(args.samples)
    mw.simulate(mw.parameters(), times=TIMES)
    mw.sweep(_design(40), times=TIMES, engine="lanes")  # the batch's compiled calls loaded
    mw.sweep(_design(40), times=TIMES, engine="prange")
    p = mw.parameters()
    ref = mw.simulate(p, times=[25.0], rtol=1e-9, nodes=40).wound_radius[-1]
    configs: dict[str, dict[str, Any]] = {
        "one core": dict(workers=1), "lanes": dict(workers=2, engine="lanes"),
        "prange": dict(workers=2, engine="prange"),
        "threads": dict(workers=2, engine="threads")}
    times: dict[str, list[float]] = {k: [] for k in (*configs, "paper method",
                                                     "sweep process", "process pool")}
    ceiling: list[float] = []
    cpu: dict[str, list[float]] = {k: [] for k in times}
    loads = [os.getloadavg()[0]]
    paper_err = float("nan")
    from morphowound.batch import process_pool

    with tempfile.TemporaryDirectory() as tmp, process_pool(2) as pool:
        mw.sweep(_design(40), times=TIMES, executor=pool, chunk_size=1)  # workers warmed
        csv = design.to_csv(Path(tmp) / "d.csv")
        exe = Path(sys.executable).with_name("morphowound")
        for r in range(args.rounds):
            start = time.perf_counter()
            fair = simulate_paper(p, times=[25.0], bvp_tol=1e-3)
            times["paper method"].append(time.perf_counter() - start)
            paper_err = abs(float(fair.wound_radius[-1]) - float(ref))
            for name, kw in configs.items():
                times[name].append(_timed(lambda kw=kw: mw.sweep(design, times=TIMES, **kw),
                                          cpu[name]))
            times["process pool"].append(_timed(lambda: mw.sweep(
                design, times=TIMES, executor=pool, chunk_size=16)))
            ceiling.append(_ceiling())
            out = Path(tmp) / f"c{r}.zarr"
            times["sweep process"].append(_timed(lambda out=out: subprocess.run(
                [str(exe), "sweep", str(csv), "--store", str(out), "--times",
                 ",".join(map(str, TIMES)), "--json"], check=True, capture_output=True),
                cpu["sweep process"]))
            loads.append(os.getloadavg()[0])
        ds = mw.sweep(design, times=TIMES)
    med = {k: statistics.median(v) for k, v in times.items()}
    statuses = {s: int((ds.status.values == s).sum()) for s in set(ds.status.values)}
    report: dict[str, Any] = {
        "samples": args.samples, "statuses": statuses, "rounds": args.rounds,
        "median_s": med, "load_average": [min(loads), max(loads)],
        "median_cpu_s": {k: statistics.median(v) for k, v in cpu.items() if v},
        "paper_method_error_a25_mm": paper_err,
        "speedup_vs_one_core": {k: med["one core"] / med[k] for k in (*configs,
                                                                         "process pool")},
        "machine_ceiling_2_threads": statistics.median(ceiling),
        "sweep_process_in_paper_runs": med["sweep process"] / med["paper method"]}
    if not args.no_dask:
        report["dask"] = _dask(args.dask_samples)
    if args.json:
        print(json.dumps(report))
        return
    print(f"{args.samples}-sample LHS over {len(NAMES)} parameters (+-50 %), outputs on days "
          f"5-25; {statuses}; median of {args.rounds} interleaved rounds, load average "
          f"{min(loads):.1f}-{max(loads):.1f}:")
    print(f"  baseline, one paper-method run (bvp4c default tolerance 1e-3, warm-started): "
          f"{med['paper method']:.2f} s, error in a(25) {paper_err:.1e} mm")
    cpu_med = report["median_cpu_s"]
    for name in configs:
        print(f"  in-process sweep, {name:<9} {med[name]:6.2f} s  "
              f"{med['one core'] / med[name]:4.2f}x one core  "
              f"{med[name] / med['paper method']:4.2f} paper-method runs  "
              f"(CPU {cpu_med[name]:.2f} s, {cpu_med[name] / med[name]:.2f} cores busy)")
    print(f"  process pool, 2 workers {med['process pool']:6.2f} s  "
          f"{med['one core'] / med['process pool']:4.2f}x one core")
    print(f"  the machine's ceiling (a GIL-free compiled loop, 2 threads against 1): "
          f"{report['machine_ceiling_2_threads']:.2f}x")
    print(f"  `morphowound sweep` process to Zarr: {med['sweep process']:.2f} s = "
          f"{report['sweep_process_in_paper_runs']:.2f} paper-method runs (goal 2 s)")
    if "dask" in report:
        d = report["dask"]
        print(f"  Dask, {d['samples']} samples: one process one core {d['one_core_s']:.1f} s, "
              f"one process all cores {d['one_process_s']:.1f} s, 2-process LocalCluster "
              f"{d['cluster_s']:.1f} s = {d['speedup_vs_one_core']:.2f}x one core, "
              f"{d['speedup_vs_one_process']:.2f}x one process (goal 1.6x); peak RSS "
              f"workers {d['worker_peak_mb']} MB, this process {d['client_peak_mb']:.0f} MB")


def _dask(n: int) -> dict[str, Any]:
    from distributed import Client, LocalCluster

    import morphowound as mw

    design = _design(n)
    with tempfile.TemporaryDirectory() as tmp:
        one_core = _timed(lambda: mw.sweep(design, times=TIMES, workers=1,
                                           store=Path(tmp) / "a.zarr"))
        one_process = _timed(lambda: mw.sweep(design, times=TIMES, store=Path(tmp) / "b.zarr"))
        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None,
                          processes=True) as cluster, Client(cluster) as client:
            client.run(lambda: __import__("morphowound").simulate(
                __import__("morphowound").parameters(), times=[25.0]))  # warm the workers
            cluster_s = _timed(lambda: mw.sweep(design, times=TIMES,
                                                executor=client.get_executor(pure=False),
                                                store=Path(tmp) / "c.zarr"))
            peaks = client.run(lambda: __import__("resource").getrusage(
                __import__("resource").RUSAGE_SELF).ru_maxrss / 1024.0)
    return {"samples": n, "one_core_s": one_core, "one_process_s": one_process,
            "cluster_s": cluster_s, "speedup_vs_one_core": one_core / cluster_s,
            "speedup_vs_one_process": one_process / cluster_s,
            "worker_peak_mb": [round(v) for v in peaks.values()],
            "client_peak_mb": _peak_mb()}


if __name__ == "__main__":
    main()
