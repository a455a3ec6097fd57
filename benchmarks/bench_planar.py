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
  numbers;
* the ellipse 4 x 2 to day 25 with the closure rule 'join' (its sides join from day 8):
  wall time, steps, Newton iterations, a_eq, the open wound's half-extents and the joined
  length at day 25, and the load average.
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


def _ellipse() -> dict[str, object]:
    import os

    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    res = simulate_planar(mw.parameters(), "ellipse:4,2", until=25.0)
    wall = time.perf_counter() - t0
    steps = int(res.stats["steps"])
    return {"case": "ellipse 4 x 2, quadrant, 25 days", "status": res.status.value,
            "seconds": round(wall, 2), "elements": res.elements, "steps": steps,
            "newton_iterations": int(res.stats["newton_iterations"]),
            "ms_per_step": round(1e3 * wall / max(steps, 1), 1),
            "last_day": float(res.times[-1]),
            "a_eq_mm": float(res.equivalent_radius[-1]),
            "semi_axes_mm": [float(v) for v in res.semi_axes[-1]],
            "joined_length_mm": float(res.joined_length[-1]),
            "load_average": [round(load, 2), round(os.getloadavg()[0], 2)]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    mw.simulate(mw.parameters(), until=1.0)  # the axisymmetric kernels compiled first
    rows = [_case("circle, wedge 1/64, 25 days", 25.0, wedge=64),
            _case("circle, quadrant, 13 days", 13.0)]
    ell = _ellipse()
    if args.json:
        print(json.dumps([*rows, ell]))
        return
    for r in rows:
        print(f"{r['case']}: {r['seconds']} s, {r['elements']} elements ({r['dofs']} dofs), "
              f"{r['steps']} steps, {r['newton_iterations']} Newton iterations, "
              f"{r['factorizations']} factorisations, {r['ms_per_step']} ms/step, "
              f"max |a - a_axisymmetric| = {r['max_abs_error_mm']:.2e} mm")
        print("   ", {k: f"{v:+.1e}" for k, v in r["error_mm"].items()})  # type: ignore[union-attr]
    print(f"{ell['case']}: {ell['status']} to day {ell['last_day']:g}, {ell['seconds']} s, "
          f"{ell['elements']} elements, {ell['steps']} steps, {ell['newton_iterations']} "
          f"Newton iterations, {ell['ms_per_step']} ms/step; a_eq {ell['a_eq_mm']:.4f} mm, "
          f"half-extents {ell['semi_axes_mm']} mm, joined {ell['joined_length_mm']:.3f} mm; "
          f"load average {ell['load_average']}")
    assert np.isfinite(rows[0]["max_abs_error_mm"])  # type: ignore[call-overload]


if __name__ == "__main__":
    main()
