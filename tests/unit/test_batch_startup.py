"""Start-up: machine code loaded from numba's cache without numba's compile registries.

:func:`morphowound.kernels._lean_cache_loads` (issue 19): a process that only loads its
kernels never sets up numba's lowering registries (numba.np.arraymath and the rest), and
runs the very same machine code: the default a(25) bit for bit that of numba's own loading
(``MORPHOWOUND_NUMBA_FULL_REFRESH=1``). A compile still works after a lean load.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

SCRIPT = """
import json, sys
import morphowound as mw
r = mw.simulate(mw.parameters(), times=[25.0])
print(json.dumps({"a25": float(r.series["wound_radius"][-1]).hex(),
                  "registries": "numba.np.arraymath" in sys.modules}))
"""


def _run(full: bool) -> dict[str, object]:
    env = dict(os.environ, MORPHOWOUND_NUMBA_FULL_REFRESH="1" if full else "0")
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", SCRIPT], env=env,
                         check=True, capture_output=True, text=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_a_lean_load_skips_numbas_registries_and_runs_the_same_machine_code():
    lean, full = _run(False), _run(True)
    assert lean["registries"] is False
    assert full["registries"] is True
    assert lean["a25"] == full["a25"]


def test_a_compile_after_a_lean_load_sets_the_registries_up_itself():
    script = """
import numba, numpy as np
import morphowound as mw
mw.simulate(mw.parameters(), times=[1.0])  # lean loads
@numba.njit
def f(x):
    return np.sum(np.sort(x))  # NumPy lowering: needs the registries
print(f(np.array([3.0, 1.0, 2.0])))
"""
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", script], check=True,
                         capture_output=True, text=True, timeout=600,
                         env=dict(os.environ, MORPHOWOUND_NUMBA_FULL_REFRESH="0"))
    assert out.stdout.strip().splitlines()[-1] == "6.0"


BLAS_SCRIPT = """
import json, sys
import morphowound as mw
r = mw.simulate(mw.parameters(), times=[25.0])
linalg = "scipy.linalg" in sys.modules
from scipy.linalg import cython_blas  # still importable, the same module
import scipy.linalg.cython_blas as again
import scipy.linalg
solve = float(scipy.linalg.solve([[2.0]], [1.0])[0])
print(json.dumps({"a25": float(r.series["wound_radius"][-1]).hex(), "linalg": linalg,
                  "same": cython_blas is again, "solve": solve}))
"""


def _run_blas(preload: str) -> dict[str, object]:
    env = dict(os.environ, MORPHOWOUND_PRELOAD_BLAS=preload)
    out = subprocess.run([sys.executable, "-W", "ignore", "-c", BLAS_SCRIPT], env=env,
                         check=True, capture_output=True, text=True, timeout=600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_the_blas_preload_skips_scipy_linalg_and_runs_the_same_numbers():
    # kernels._preload_blas: numba's BLAS addresses from cython_blas loaded on its own; the
    # run never imports scipy.linalg, and its a(25) is bit for bit that of a plain process
    lean, plain = _run_blas("1"), _run_blas("0")
    assert lean["linalg"] is False
    assert plain["linalg"] is True
    assert lean["a25"] == plain["a25"]
    assert lean["same"] is True and lean["solve"] == 0.5


def test_the_program_sets_the_preload_for_its_own_process_only():
    # the console script and python -m morphowound (cli.app.run) set it; the click group
    # called in a process (CliRunner, a user's script) does not
    env = {k: v for k, v in os.environ.items() if k != "MORPHOWOUND_PRELOAD_BLAS"}
    script = ("import os, sys, runpy; sys.argv = ['morphowound', 'cite', '--help']\n"
              "try:\n    runpy.run_module('morphowound', run_name='__main__')\n"
              "except SystemExit:\n    pass\n"
              "print(os.environ.get('MORPHOWOUND_PRELOAD_BLAS'))")
    out = subprocess.run([sys.executable, "-c", script], env=env, check=True,
                         capture_output=True, text=True, timeout=600)
    assert out.stdout.strip().splitlines()[-1] == "1"
    from click.testing import CliRunner

    from morphowound.cli import main
    assert CliRunner().invoke(main, ["cite", "--help"]).exit_code == 0
    assert os.environ.get("MORPHOWOUND_PRELOAD_BLAS") == env.get("MORPHOWOUND_PRELOAD_BLAS")
