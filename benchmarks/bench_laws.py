"""Speed of each law against the built-in run, and what a new law costs to compile.

    python benchmarks/bench_laws.py            # ratios in one process, then compile times

Part 1, in one process: the default 25-day run (neo-Hookean, Eq 24) is the baseline; each
shipped law and a law defined here as the docs show are timed on the same protocol (best
of ``--repeat`` interleaved rounds after a warm-up run) and printed as a ratio to the
baseline.

Part 2, in fresh processes: the first run of a law never seen before (a class with a new
source: tracing and the compile of its hooks; the kernel itself is cached), then the same
law's first run in a second process (what a user pays the next time), and with ``--cold``
the first run with an empty cache folder (``MORPHOWOUND_CACHE_DIR``: the kernel's compile,
once per machine for every law).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
import uuid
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

NEW_LAW = """
import time
from dataclasses import dataclass
import morphowound as mw
from morphowound.lawgen import law_parameter
from morphowound.lawmath import exp
from morphowound.materials import InvariantEnergy

mw.simulate(mw.parameters(), times=[3.0], until=3.0)  # the kernel (cached) and its start-up


@dataclass(frozen=True)
class Fresh(InvariantEnergy):
    \"\"\"A law never compiled before: {token}\"\"\"

    mu: float = law_parameter(0.2, unit="MPa", low=0.0, low_open=True)
    b: float = law_parameter(1.0, unit="1", low=0.0, low_open=True)

    def W(self, I1, I2):
        return self.mu / (2 * self.b) * (exp(self.b * (I1 - 3)) - 1)


t = time.perf_counter()
mw.simulate(mw.parameters(), times=[25.0], material=Fresh())
print(time.perf_counter() - t)
"""

COLD = """
import time, morphowound as mw
t = time.perf_counter()
mw.simulate(mw.parameters(), times=[25.0])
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
    ap.add_argument("--cold", action="store_true",
                    help="also the kernel's compile in an empty cache folder (a minute or two)")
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
    with tempfile.TemporaryDirectory() as folder:
        script = os.path.join(folder, "new_law.py")
        with open(script, "w", encoding="utf-8") as fh:  # a file: the law's source is read
            fh.write(NEW_LAW.format(token=uuid.uuid4().hex))
        for label in ("first process (trace + compile of its hooks)",
                      "second process (cache kept)"):
            t = time.perf_counter()
            out = subprocess.run([sys.executable, script], check=True, capture_output=True,
                                 text=True).stdout
            whole = time.perf_counter() - t
            print(f"a new law, {label}: its first run {float(out):.2f} s "
                  f"(whole process {whole:.1f} s)")
        if args.cold:
            env = {**os.environ, "MORPHOWOUND_CACHE_DIR": os.path.join(folder, "cache")}
            t = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", COLD], env=env, check=True,
                                 capture_output=True, text=True).stdout
            print(f"empty cache folder: the kernel's compile and first run {float(out):.1f} s "
                  f"(whole process {time.perf_counter() - t:.1f} s; once per machine)")

if __name__ == "__main__":
    main()
