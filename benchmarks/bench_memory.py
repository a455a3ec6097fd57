"""Benchmark: peak memory and time of a `morphowound heal` process against its end time.

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_memory.py          # about a minute
    .venv/bin/python benchmarks/bench_memory.py --json
    .venv/bin/python benchmarks/bench_memory.py --sweep 100000   # a streamed sweep (issue 19)

Issue 10 measured 0.25 GB at 25 days, 1.67 GB at 5,000 and 3.15 GB at 10,000 days with
outputs every 0.25 day. Output spacing now defaults to 0.25 day or until/400, whichever
is wider, so the output (and the memory) stays bounded. Each row is one fresh process,
measured by its own ``getrusage``: remodelling after a halt on day 25 (it stops at steady
state), and healing that goes on to the end time; the ratios are against the 25-day run
measured in the same invocation.

``--sweep N`` measures instead a `morphowound sweep` of an N-sample Latin hypercube over
eleven parameters (+-50 %) streamed to a Zarr store (2-day runs, outputs on days 1 and 2,
to keep N = 100,000 within minutes): the process is killed (SIGKILL) once half the samples
are stored, then the same command resumes it; reported are the peak RSS of both processes
against a sweep of N/10 samples in the same invocation (bounded memory: the ratio stays
near 1), the samples the resumed process reused and computed, and that every sample is
done.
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


def _sweep_cmd(csv: str, store: str) -> list[str]:
    return [sys.executable, "-c", SNIPPET, json.dumps(
        ["sweep", csv, "--store", store, "--until", "2", "--times", "1,2", "--json"])]


def _done(store: str) -> int:
    import xarray as xr

    try:
        with xr.open_zarr(store, consolidated=False) as ds:
            return int(ds.done.values.sum())
    except Exception:  # not made yet
        return 0


def measure_sweep(n: int) -> dict[str, object]:
    """The streamed sweep of ``--sweep N`` (module docstring)."""
    import signal
    import tempfile
    from pathlib import Path

    import morphowound as mw
    from morphowound.designs import Design

    base = mw.parameters()
    names = ("k", "m", "n", "f", "mu", "t_c", "t_m", "q", "A", "a_R", "B")
    ranges = {k: (0.5 * base[k], 1.5 * base[k]) for k in names}
    out: dict[str, object] = {"samples": n}
    with tempfile.TemporaryDirectory() as tmp:
        small = Design.latin_hypercube(max(1, n // 10), ranges, seed=19).to_csv(
            Path(tmp) / "small.csv")
        done = subprocess.run(_sweep_cmd(str(small), f"{tmp}/small.zarr"),
                              capture_output=True, text=True, timeout=7200)
        out["small_samples"] = max(1, n // 10)
        out["small"] = json.loads(done.stderr.strip().splitlines()[-1])
        csv = Design.latin_hypercube(n, ranges, seed=19).to_csv(Path(tmp) / "big.csv")
        store = f"{tmp}/big.zarr"
        start = time.perf_counter()
        proc = subprocess.Popen(_sweep_cmd(str(csv), store), stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
        while proc.poll() is None and _done(store) < n // 2:
            time.sleep(1.0)
        killed_at = _done(store)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        out["killed_after_s"] = time.perf_counter() - start
        out["stored_when_killed"] = _done(store)
        done = subprocess.run(_sweep_cmd(str(csv), store), capture_output=True, text=True,
                              timeout=7200)
        out["resumed"] = json.loads(done.stderr.strip().splitlines()[-1])
        out["resumed_summary"] = {k: v for k, v in json.loads(done.stdout).items()
                                  if k in ("samples", "computed", "reused", "failed")}
        out["all_done"] = _done(store) == n
        out["seen_done_before_kill"] = killed_at
    out["peak_ratio"] = out["resumed"]["peak_mb"] / out["small"]["peak_mb"]  # type: ignore[index]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--sweep", type=int, default=0, metavar="N")
    opts = parser.parse_args()
    if opts.sweep:
        row = measure_sweep(opts.sweep)
        if opts.json:
            print(json.dumps(row, indent=1))
            return
        small, big = row["small"], row["resumed"]
        print(f"sweep of {row['small_samples']:,} samples: peak {small['peak_mb']:.0f} MB, "  # type: ignore[index]
              f"{small['wall_s']:.1f} s")  # type: ignore[index]
        print(f"sweep of {row['samples']:,} samples: killed after {row['killed_after_s']:.0f} s "
              f"with {row['stored_when_killed']:,} stored; resumed {row['resumed_summary']}, "
              f"peak {big['peak_mb']:.0f} MB ({row['peak_ratio']:.2f}x the small sweep), "  # type: ignore[index]
              f"{big['wall_s']:.1f} s; every sample done: {row['all_done']}")  # type: ignore[index]
        return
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
