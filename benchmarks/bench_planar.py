"""Benchmark: the planar finite-element model (docs/planar.md).

Run from the repository root after ``make venv``:

    .venv/bin/python benchmarks/bench_planar.py           # about 1-3 min
    .venv/bin/python benchmarks/bench_planar.py --json    # machine-readable

Measures, at the default mesh (h = 0.5 mm) and time tolerance (1e-4 mm):

* the 25-day circle on the wedge of 1/64 of the disc (the axisymmetric problem on the
  planar mesh, the verified case): wall time, elements (of the whole disc), steps, Newton
  iterations, factorisations, time per step, and the largest error in a(t) at the
  outputs against the axisymmetric model;
* the circle on the quadrant (the default domain, checkerboard mesh) to day 13, before the
  departure from axisymmetry that the model predicts (docs/planar.md), with the same
  numbers.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import morphowound as mw
from morphowound.planar.model import simulate_planar

TIMES = [0.05, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 11.0, 13.0, 14.0, 18.0, 25.0]


def _case(name: str, until: float, **kw: object) -> dict[str, object]:
    ref = mw.simulate(mw.parameters(), until=25.0, times=TIMES)
    times = [t for t in TIMES if t <= until]
    t0 = time.perf_counter()
    res = simulate_planar(mw.parameters(), "circle:4", until=until, times=times, throw=True,
                          **kw)  # type: ignore[arg-type]
    wall = time.perf_counter() - t0
    err = {f"{t:g}": float(a - ref.wound_radius[TIMES.index(t)])
           for t, a in zip(res.times, res.equivalent_radius, strict=True)}
    steps = int(res.stats["steps"])
    return {"case": name, "until": until, "seconds": round(wall, 2), "elements": res.elements,
            "dofs": res.fe.ndof if res.fe is not None else 0, "steps": steps,
            "newton_iterations": int(res.stats["newton_iterations"]),
            "factorizations": int(res.stats["factorizations"]),
            "ms_per_step": round(1e3 * float(res.stats["seconds"]) / max(steps, 1), 1),
            "max_abs_error_mm": max(abs(v) for v in err.values()), "error_mm": err}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    mw.simulate(mw.parameters(), until=1.0)  # the axisymmetric kernels compiled first
    rows = [_case("circle, wedge 1/64, 25 days", 25.0, wedge=64),
            _case("circle, quadrant, 13 days", 13.0)]
    if args.json:
        print(json.dumps(rows))
        return
    for r in rows:
        print(f"{r['case']}: {r['seconds']} s, {r['elements']} elements ({r['dofs']} dofs), "
              f"{r['steps']} steps, {r['newton_iterations']} Newton iterations, "
              f"{r['factorizations']} factorisations, {r['ms_per_step']} ms/step, "
              f"max |a - a_axisymmetric| = {r['max_abs_error_mm']:.2e} mm")
        print("   ", {k: f"{v:+.1e}" for k, v in r["error_mm"].items()})  # type: ignore[union-attr]
    assert np.isfinite(rows[0]["max_abs_error_mm"])  # type: ignore[call-overload]


if __name__ == "__main__":
    main()
