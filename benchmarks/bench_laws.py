"""Speed of each law against the built-in run, and what a new law costs to compile.

    python benchmarks/bench_laws.py            # ratios in one process, then compile times

Part 1, in one process: the default 25-day run (neo-Hookean, Eq 24) is the baseline; each
shipped law and a law defined here as the docs show are timed on the same protocol (best
of ``--repeat`` interleaved rounds after a warm-up run) and printed as a ratio to the
baseline.

Part 2, in fresh processes with an empty kernel cache (``MORPHOWOUND_CACHE_DIR``): the
first run of a law (tracing and the kernel's compile), then the first run of a second
process with the cache kept (what a user pays the next time).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import morphowound as mw
from morphowound.lawgen import law_parameter
from morphowound.lawmath import exp
from morphowound.materials import InvariantEnergy


@dataclass(frozen=True)
class Exponential(InvariantEnergy):
    """A user's law as the docs write it (the Fung energy under another name)."""

    mu: float = law_parameter(0.2, unit="MPa", low=0.0, low_open=True)
    b: float = law_parameter(1.0, unit="1", low=0.0, low_open=True)

    def W(self, I1, I2):  # type: ignore[no-untyped-def]
        return self.mu / (2 * self.b) * (exp(self.b * (I1 - 3)) - 1)


CASES = {
    "neo-Hookean + Eq 24 (baseline)": ({}, None),
    "Mooney-Rivlin c2 = 0.03": ({"material": "mooney_rivlin", "c2": 0.03}, None),
    "Gent J_m = 5": ({"material": "gent", "gent_Jm": 5.0}, None),
    "Fung b = 1": ({"material": "fung", "fung_b": 1.0}, None),
    "Eq 24 + basal radial 0.004/day": ({"growth": "basal", "basal_r": 0.004}, None),
    "saturating growth T_s = 0.05 MPa": ({"growth": "saturating", "T_sat": 0.05}, None),
    "user law (Exponential, b = 1)": ({}, Exponential(0.2, 1.0)),
}

FIRST_RUN = """
import time, morphowound as mw
t = time.perf_counter()
mw.simulate(mw.parameters(material="fung", fung_b=1.0), times=[25.0])
print(time.perf_counter() - t)
"""


def timed(kw: dict, material: object) -> float:
    p = mw.parameters(**kw)
    t = time.perf_counter()
    mw.simulate(p, times=[25.0], material=material)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--skip-compile", action="store_true", help="part 1 only")
    args = ap.parse_args()
    radius = {name: float(mw.simulate(mw.parameters(**kw), times=[25.0], material=m)
                          .wound_radius[-1]) for name, (kw, m) in CASES.items()}  # + compile
    best = dict.fromkeys(CASES, float("inf"))
    for _ in range(args.repeat):  # interleaved, so that a busy machine slows every case alike
        for name, (kw, material) in CASES.items():
            best[name] = min(best[name], timed(kw, material))
    base = best[next(iter(CASES))]
    print(f"{'law':38s} {'run [ms]':>9s} {'x baseline':>11s} {'a(25) [mm]':>11s}")
    for name, t in best.items():
        print(f"{name:38s} {1e3 * t:9.2f} {t / base:11.2f} {radius[name]:11.6f}")
    if args.skip_compile:
        return
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "MORPHOWOUND_CACHE_DIR": cache}
        for label in ("first process (trace + compile)", "second process (cache kept)"):
            t = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", FIRST_RUN], env=env, check=True,
                                 capture_output=True, text=True).stdout
            whole = time.perf_counter() - t
            print(f"Fung law, {label}: first run {float(out):.1f} s "
                  f"(whole process {whole:.1f} s)")


if __name__ == "__main__":
    main()
