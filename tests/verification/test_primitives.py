"""The kernels' array primitives: compiled loops against their NumPy counterparts.

The interpreted backend binds ``radau.INTERPRETED`` and ``annulus.INTERPRETED`` (and the
NumPy forms generated with the compiled law hooks) in place of the compiled loops; both must compute
the same thing, to round-off, for any input. test_backends.py then checks whole runs step
by step. The hooks here are generated for the Gent energy (a law with a domain) and Eq 24.
"""

from __future__ import annotations

import numpy as np
import pytest

from morphowound import annulus, kernels, radau
from morphowound.growth import MechanosensitiveGrowth
from morphowound.lawgen import kernel_laws
from morphowound.materials import Gent

LAWS = kernel_laws(Gent(0.2, 3.0), MechanosensitiveGrowth(0.2, 0.1, 0.1, 0.04))
K = kernels.module()
H = kernels.hook_vector(LAWS)

N = 23  # odd, not a multiple of the vector width


def _args(name: str, rng: np.random.Generator) -> tuple:
    n = 3 * N + 2
    r = rng.standard_normal
    P = np.abs(r(K.P_LAW + len(LAWS.fields))) + 0.1
    Jf = r((n, 2))
    lu = r(16)
    return {
        "mat_rows": lambda: (r((N, N)), r((3, N)), np.zeros((3, N))),
        "coupling_matrix": lambda: (r((N, N)), r(N), r(N), 0.3, np.zeros((N, N)),
                                    np.zeros((N, N))),
        "solve_rows": lambda: (np.eye(N) + 0.1 * r((N, N)), r((3, N))),
        "dot": lambda: (r(N), r(N)),
        "vexp": lambda: (5.0 * r(n),),
        "_newton_update": lambda: (r((3, n)), r((3, n)), np.zeros((3, n))),
        "_poly": lambda: (r((3, n)), np.zeros((3, n))),
        "_newton_residual": lambda: (r((3, n)), r((3, n)), 2.0, 1.5, -0.7, 1.0, 0.0,
                                     np.zeros(n), np.zeros(n), np.zeros(n)),
        "_solve_real": lambda: (Jf, 3.0, lu, r(n), np.zeros(n)),
        "_solve_complex": lambda: (Jf, 2.0, -1.5, lu, r(n), r(n), np.zeros(n), np.zeros(n)),
        "_scaled_sq": lambda: (r(n), np.abs(r(n)) + 0.5, np.abs(r(n))),
        "_dense": lambda: (r((3, n)), 1.0, 0.5, r(n), 1.3, np.zeros(n)),
        "_finite": lambda: (np.where(rng.random(n) < 0.05, np.nan, r(n)),),
        "growth_speed": lambda: (r(n), r(n)),
        "_predict": lambda: (r((3, n)), r((3, n)), 0.8, np.zeros((3, n))),
        "_scale": lambda: (r(n), r(n), np.abs(r((3, n))), np.zeros(n)),
        "_newton_start": lambda: (r((3, n)), np.zeros((3, n)), np.zeros((3, n))),
        "_stages": lambda: (r(n), r((3, n)), np.zeros((3, n))),
        "_error_rhs": lambda: (r(n), r((3, n)), r(n), 0.4, 1.0, 0.0, np.zeros(n),
                               np.zeros(n), np.zeros(n)),
        "stress_differences": lambda: (np.abs(r(N)) + 0.5, np.abs(r(N)) + 0.5,
                                       np.abs(r(N)) + 0.5, P, np.zeros(N), np.zeros(N), H),
        "growth_linearisation": lambda: (r(N), r(N), r(N), r(n), P, np.zeros(N), np.zeros(N),
                                         H),
        "growth_log_rates": lambda: (r(N), r(N), r(N), r(n), P, np.zeros(n), H),
        "law_domain": lambda: (np.abs(r(N)) + 0.5, np.abs(r(N)) + 0.5, np.abs(r(N)) + 0.5, P,
                               np.zeros(N), H),
    }[name]()


SCRATCH = {("coupling_matrix", 5), ("solve_rows", 0)}  # work arrays (solve_rows: A's LU)
NAMES = [*radau.INTERPRETED, *annulus.INTERPRETED, "stress_differences",
         "growth_linearisation", "growth_log_rates", "law_domain"]


@pytest.mark.parametrize("name", NAMES)
def test_numpy_counterpart_computes_what_the_compiled_loop_computes(name):
    interpreted = kernels.namespace(True, laws=LAWS)
    assert interpreted[name] is not getattr(K, name)
    for seed in range(3):
        a = _args(name, np.random.default_rng(seed))
        b = tuple(x.copy() if isinstance(x, np.ndarray) else x for x in a)
        ra = getattr(K, name)(*a)
        rb = interpreted[name](*b)
        if ra is not None:
            assert np.allclose(ra, rb, rtol=1e-13, atol=1e-13, equal_nan=True), (ra, rb)
        for i, (x, y) in enumerate(zip(a, b, strict=True)):  # every output argument alike
            if isinstance(x, np.ndarray) and (name, i) not in SCRATCH:
                np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-12)
