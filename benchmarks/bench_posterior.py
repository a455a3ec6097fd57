"""Benchmark: a 2-parameter posterior with 20,000 likelihood evaluations (issue 22, item 5).

Run from the repository root:

    .venv/bin/python benchmarks/bench_posterior.py             # about a minute
    .venv/bin/python benchmarks/bench_posterior.py --json
    .venv/bin/python benchmarks/bench_posterior.py --evaluations 5000 --workers 1
    .venv/bin/python benchmarks/bench_posterior.py --processes 2  # 2 worker processes

The posterior of (k, f) given the daily radii of
examples/data/identifiability/daily_radii_healing.csv (days 1-25, sd 0.01 mm): 16 walkers
of emcee's ensemble, ``evaluations / 16`` steps of which the first 150 are discarded, every
step's proposals one batch of runs through morphowound.batch: threads over the compiled
kernels, or with --processes N a pool of N worker processes (morphowound.batch.process_pool,
as `morphowound fit --posterior --workers N`). It reports the wall time of the sampling
alone (the least-squares fit the walkers start from is timed apart), the runs made, the
time per run, the CPU time of this process (on a machine shared with other work the wall
time says more about the others) and the diagnostics. The target is under 60 s for 20,000
evaluations on a 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings

DATA = "examples/data/identifiability/daily_radii_healing.csv"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--evaluations", type=int, default=20_000,
                    help="likelihood evaluations (walkers x steps, tuning included)")
    ap.add_argument("--walkers", type=int, default=16)
    ap.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    ap.add_argument("--processes", type=int, default=None,
                    help="worker processes instead of threads (their start is timed too)")
    ap.add_argument("--rtol", type=float, default=None,
                    help="the integrator's rtol (default 1e-6; 1e-5 costs a third less and "
                         "moves a(t) by ~1e-6 mm, 1e-4 of the data's sd)")
    ap.add_argument("--noise", choices=("known", "estimate"), default="known",
                    help="known: the sd column (the target's case); estimate: the noise sd "
                         "sampled as sigma beside k and f (one walker coordinate more, no "
                         "model run more)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    import contextlib

    from morphowound.batch import process_pool
    from morphowound.errors import ConvergenceWarning
    from morphowound.inference.bayes import posterior
    from morphowound.options import SolverOptions

    options = ({} if args.rtol is None else
               {"options": SolverOptions(rtol=args.rtol, atol=args.rtol * 1e-2)})
    steps = args.evaluations // args.walkers
    tune = min(150, steps // 4)
    pool = (contextlib.nullcontext(None) if args.processes is None
            else process_pool(args.processes))
    t0, c0 = time.perf_counter(), time.process_time()
    with warnings.catch_warnings(), pool as executor:
        warnings.simplefilter("ignore", ConvergenceWarning)
        r = posterior(DATA, ["k", "f"], walkers=args.walkers, draws=(steps - tune) * args.walkers,
                      tune=tune, profile=False, workers=args.workers, noise=args.noise,
                      executor=executor, **options)
    total, cpu = time.perf_counter() - t0, time.process_time() - c0
    s = r.summary()
    out = {
        "evaluations": r.evaluations,
        "sampling_seconds": round(r.seconds, 2),
        "total_seconds": round(total, 2),
        "fit_seconds": round(r.fit.seconds, 2),
        "ms_per_evaluation": round(1e3 * r.seconds / max(r.evaluations, 1), 3),
        "walkers": r.walkers, "steps": r.steps, "tune": r.tune, "rtol": args.rtol or 1e-6,
        "noise": r.noise,
        "processes": args.processes,
        # with worker processes, the CPU time of this process only
        "cpu_seconds": round(cpu, 2),
        "rhat": {k: round(v, 4) for k, v in r.rhat.items()},
        "ess_bulk": {k: round(v) for k, v in r.ess_bulk.items()},
        "acceptance": round(r.acceptance, 3),
        "posterior": {k: {"mean": v["mean"], "sd": v["sd"], "interval": v["interval"]}
                      for k, v in s.items()},
        "target_seconds": 60.0,
        # the target is for 20,000 evaluations: a shorter run says nothing of it
        "met": (r.seconds < 60.0) if r.evaluations >= 20_000 else None,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{r.evaluations} evaluations in {r.seconds:.1f} s of sampling "
              f"({out['ms_per_evaluation']} ms each; fit {r.fit.seconds:.1f} s, total "
              f"{total:.1f} s); target < 60 s for 20,000: "
              f"{'not measured' if out['met'] is None else 'met' if out['met'] else 'NOT met'}")
        print(f"R-hat {out['rhat']}, ESS {out['ess_bulk']}, acceptance {out['acceptance']}")


if __name__ == "__main__":
    main()
