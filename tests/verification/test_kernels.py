"""The compiled right-hand side equals the NumPy reference implementation."""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw
from morphowound import _kernels
from morphowound.simulation import build_model

pytestmark = pytest.mark.skipif(not _kernels.AVAILABLE, reason="numba not installed")


@pytest.mark.parametrize("overrides", [{}, {"material": "mooney_rivlin", "c2": 0.03},
                                       {"axial": "free"}, {"axial": "spring_intact"}])
@pytest.mark.parametrize("t_piece", [1.0, 8.0, 20.0])  # no growth; growth + ramp; full
def test_compiled_rates_equal_numpy_rates(overrides, t_piece):
    p = mw.parameters(**overrides)
    fast = build_model(p, backend="numba")
    ref = build_model(p, backend="numpy")
    n = fast.grid.n
    rng = np.random.default_rng(7)
    ys = np.concatenate([0.05 * rng.standard_normal((4, 3 * n)),
                         np.array([[3.0, 0.94], [2.5, 0.95], [1.8, 0.93], [4.4, 0.936]])],
                        axis=1)
    ts = t_piece + np.array([0.0, 0.1, 0.2, 0.3])
    a, b = fast.evaluate_batch(ts, ys, t_piece), ref.evaluate_batch(ts, ys, t_piece)
    # same arithmetic in another order: agreement to round-off of the O(100) largest rate
    assert np.allclose(a, b, rtol=1e-11, atol=1e-11 * np.max(np.abs(b)))


def test_a_folded_state_gives_nan_rows_in_both():
    p = mw.parameters()
    n = build_model(p).grid.n
    y = np.concatenate([np.zeros(3 * n), [1.0, -0.5]])[None]  # lambda < 0 folds r^2
    for backend in ("numba", "numpy"):
        out = build_model(p, backend=backend).evaluate_batch(np.array([5.0]), y, 5.0)
        assert np.all(np.isnan(out))


def test_compiled_and_python_integrators_take_the_same_steps():
    """backend='numba' runs the compiled Radau, 'numpy' the Python one: same algorithm."""
    p = mw.parameters()
    kw = dict(times=[0.5, 2.0, 14.0, 25.0])
    a = mw.simulate(p, backend="numba", **kw)
    b = mw.simulate(p, backend="numpy", **kw)
    assert np.allclose(a.wound_radius, b.wound_radius, rtol=0, atol=1e-10)
    assert np.allclose(a.T_rr, b.T_rr, rtol=0, atol=1e-9)
    for key in ("nsteps", "nrejected", "ncalls", "njev"):
        assert a.stats[key] == b.stats[key]


def test_compiled_integrator_reports_failure_like_the_python_one():
    p = mw.parameters(f=1.3, k=2.0, m=0.5)
    kw = dict(nodes=16, resolution="fixed", throw=False, times=np.arange(0.0, 25.1, 1.0))
    a = mw.simulate(p, backend="numba", **kw)
    b = mw.simulate(p, backend="numpy", **kw)
    assert a.status is b.status is mw.Status.FAILED
    assert a.times.size == b.times.size
    assert np.allclose(a.wound_radius, b.wound_radius, rtol=0, atol=1e-8)
