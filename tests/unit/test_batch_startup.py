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
