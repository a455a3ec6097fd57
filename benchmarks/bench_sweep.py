"""Benchmark: a 1,000-sample Latin-hypercube sweep of the 25-day run, in-process and on Dask.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_sweep.py              # about a minute
    .venv/bin/python benchmarks/bench_sweep.py --samples 200 --json

The design varies k, m, n, f and mu by +-50 % around the bowden2016 set, with outputs at
days 5, 10, 15, 20, 25 (issue 8). Measured in this run: the sweep in this process on all
cores, streamed to a Zarr store; the same on a 2-worker local Dask cluster; the same
samples one after another with mw.simulate (the baseline); peak resident memory of a
whole `morphowound sweep` process. Goals: <= 5 s in-process, peak RSS <= 2 GB.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TIMES = [5.0, 10.0, 15.0, 20.0, 25.0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()

    import morphowound as mw
    from morphowound.designs import Design

    base = mw.parameters()
    ranges = {k: (0.5 * base[k], 1.5 * base[k]) for k in ("k", "m", "n", "f", "mu")}
    design = Design.latin_hypercube(args.samples, ranges, seed=2026)
    mw.simulate(base, times=TIMES)  # warm the kernels
    report: dict[str, float | int | None] = {"samples": args.samples}
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        ds = mw.sweep(design, times=TIMES, store=Path(tmp) / "s.zarr")
        report["in_process_s"] = time.perf_counter() - start
        report["failed"] = int((ds.status.values != "success").sum())
        csv = design.to_csv(Path(tmp) / "d.csv")
        exe = Path(sys.executable).with_name("morphowound")
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        start = time.perf_counter()
        subprocess.run([str(exe), "sweep", str(csv), "--out", str(Path(tmp) / "c.zarr"),
                        "--times", ",".join(map(str, TIMES)), "--json"], check=True,
                       capture_output=True)
        report["cli_process_s"] = time.perf_counter() - start
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        report["cli_peak_rss_mb"] = max(peak, before) / 1024.0
        if not args.no_dask:
            from distributed import Client, LocalCluster

            with LocalCluster(n_workers=2, threads_per_worker=1,
                              dashboard_address=None) as cluster, Client(cluster) as client:
                client.run(lambda: __import__("morphowound").simulate(
                    __import__("morphowound").parameters(), times=[25.0]))  # warm workers
                start = time.perf_counter()
                mw.sweep(design, times=TIMES, executor=client.get_executor(),
                         store=Path(tmp) / "d.zarr")
                report["dask_2_workers_s"] = time.perf_counter() - start
    n_base = min(args.samples, 200)
    start = time.perf_counter()
    for i in range(n_base):
        with contextlib.suppress(mw.ParameterError):
            mw.simulate(base.with_values(**design.sample(i)), times=TIMES, throw=False)
    per_run = (time.perf_counter() - start) / n_base
    report["serial_ms_per_run"] = 1e3 * per_run
    report["serial_estimate_s"] = per_run * args.samples
    report["speedup_in_process"] = report["serial_estimate_s"] / report["in_process_s"]
    if args.json:
        print(json.dumps(report))
        return
    print(f"{args.samples}-sample LHS sweep of the 25-day run (k, m, n, f, mu +-50 %):")
    print(f"  in process, all cores, to Zarr: {report['in_process_s']:.2f} s "
          f"(goal 5 s; {report['failed']} samples did not succeed)")
    print(f"  baseline, one after another:    {report['serial_estimate_s']:.2f} s "
          f"({report['serial_ms_per_run']:.1f} ms per run; speed-up "
          f"{report['speedup_in_process']:.2f}x)")
    print(f"  `morphowound sweep` process:    {report['cli_process_s']:.2f} s, peak RSS "
          f"{report['cli_peak_rss_mb']:.0f} MB (goal 2 GB)")
    if "dask_2_workers_s" in report:
        print(f"  2-worker local Dask cluster:    {report['dask_2_workers_s']:.2f} s")


if __name__ == "__main__":
    main()
