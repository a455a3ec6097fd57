"""Benchmark: the start-up of `morphowound heal --json`, stage by stage, in fresh processes.

Run from the repository root after ``make venv`` (the kernel compiled once before):

    .venv/bin/python benchmarks/bench_startup.py            # about a minute
    .venv/bin/python benchmarks/bench_startup.py --rounds 9 --json

Every stage is a fresh Python process, the stages interleaved round by round (a loaded
machine slows them alike), medians reported with the load average. The baseline, measured
in the same run, is ``python -c "import numpy, scipy"``: what any scientific CLI pays.

Stages (each includes the ones before it where it says so):

* ``python``: the interpreter alone;
* ``numpy+scipy``: the baseline;
* ``import morphowound``: the package (numba is imported on first use only);
* ``import numba``: numba's own import;
* ``numba targets``: numba's import and its CPU target's registries, which the first load
  of any compiled function from numba's cache sets up (they import numba's NumPy lowering,
  whose BLAS check imports scipy.linalg);
* ``first simulate``: the package, numba, its targets, the laws' hooks and the kernel
  loaded from numba's cache, and the default 25-day run;
* ``heal --json``: the command as a user types it. Goal (issue 19): 0.5 s;
* ``heal, numba's loading``: the same with ``MORPHOWOUND_NUMBA_FULL_REFRESH=1``, numba
  setting up its CPU target before loading from its cache, as before the lean loading
  (:func:`morphowound.kernels._lean_cache_loads`);
* ``heal, scipy.linalg``: the same with ``MORPHOWOUND_PRELOAD_BLAS=0``, numba's first BLAS
  call importing scipy.linalg for the addresses, as before the preload
  (:func:`morphowound.kernels._preload_blas`).

Python compiles the package's sources in every process when ``$PYTHONDONTWRITEBYTECODE``
is set (as on the project's machine); a user's install keeps their bytecode, so the
benchmark runs with it unset unless ``--no-bytecode`` is given.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

PY = sys.executable
STAGES: dict[str, list[str]] = {
    "python": [PY, "-c", "pass"],
    "numpy+scipy": [PY, "-c", "import numpy, scipy"],
    "import morphowound": [PY, "-c", "import morphowound"],
    "import numba": [PY, "-c", "import numba"],
    "numba targets": [PY, "-c", "import numba\nfrom numba.core.registry import cpu_target\n"
                      "cpu_target.target_context.refresh()"],
    "first simulate": [PY, "-c", "import morphowound as mw\nmw.simulate(mw.parameters())"],
    "heal --json": [str(Path(PY).with_name("morphowound")), "heal", "--json"],
    "heal, numba's loading": [str(Path(PY).with_name("morphowound")), "heal", "--json"],
    "heal, scipy.linalg": [str(Path(PY).with_name("morphowound")), "heal", "--json"],
}
#: Stages run with numba's own loading of its cache (kernels.FULL_REFRESH_ENV): the same
#: command before the lean loading, measured beside it
FULL = "heal, numba's loading"
FULL_REFRESH = {FULL}
LINALG = "heal, scipy.linalg"
BASELINE = "numpy+scipy"
GOAL_S = 0.5


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--no-bytecode", action="store_true",
                    help="keep $PYTHONDONTWRITEBYTECODE (every process compiles the sources)")
    args = ap.parse_args()
    base_env = dict(os.environ)
    if not args.no_bytecode:
        base_env.pop("PYTHONDONTWRITEBYTECODE", None)
    subprocess.run(STAGES["heal --json"], check=True, capture_output=True,
                   env=base_env)  # warm the caches (numba's, and the bytecode)
    times: dict[str, list[float]] = {k: [] for k in STAGES}
    loads = [os.getloadavg()[0]]
    for _ in range(args.rounds):
        for name, cmd in STAGES.items():
            env = dict(base_env)
            env["MORPHOWOUND_NUMBA_FULL_REFRESH"] = "1" if name in FULL_REFRESH else "0"
            if name == LINALG:
                env["MORPHOWOUND_PRELOAD_BLAS"] = "0"
            start = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, env=env)
            times[name].append(time.perf_counter() - start)
        loads.append(os.getloadavg()[0])
    med = {k: statistics.median(v) for k, v in times.items()}
    report = {"rounds": args.rounds, "median_s": med, "bytecode": not args.no_bytecode,
              "ratio_to_baseline": {k: v / med[BASELINE] for k, v in med.items()},
              "load_average": [min(loads), max(loads)], "goal_s": GOAL_S}
    if args.json:
        print(json.dumps(report))
        return
    print(f"start-up, fresh processes, median of {args.rounds} interleaved rounds "
          f"(load average {min(loads):.1f}-{max(loads):.1f}; bytecode "
          f"{'kept' if not args.no_bytecode else 'not written'}):")
    for name, value in med.items():
        print(f"  {name:<20} {value:6.3f} s   {value / med[BASELINE]:5.2f}x {BASELINE}")
    chain = ["import numba", "numba targets", "first simulate"]
    print("  increments: " + ", ".join(f"{b} +{med[b] - med[a]:.3f} s"
                                       for a, b in itertools.pairwise(chain)))
    print(f"  lean loading: heal --json {med['heal --json']:.3f} s against "
          f"{med[FULL]:.3f} s with numba's own "
          f"({med['heal --json'] / med[FULL]:.2f}x)")
    print(f"  BLAS preload: heal --json {med['heal --json']:.3f} s against "
          f"{med[LINALG]:.3f} s importing scipy.linalg "
          f"({med['heal --json'] / med[LINALG]:.2f}x)")
    verdict = "meets" if med["heal --json"] <= GOAL_S else "misses"
    print(f"  heal --json {med['heal --json']:.2f} s {verdict} the goal of {GOAL_S} s")


if __name__ == "__main__":
    main()
