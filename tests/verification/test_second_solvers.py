"""The fast solver against two independent ones: SciPy's BDF and the paper's own method."""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw
from morphowound.paper_method import simulate_paper


def test_radau_and_bdf_agree():
    p = mw.parameters()
    kw = dict(times=[1.0, 2.0, 8.0, 14.0, 25.0], rtol=1e-9, atol=1e-11)
    a = mw.simulate(p, method="radau", **kw)
    b = mw.simulate(p, method="bdf", **kw)
    # at rtol 1e-9 Radau is within 1e-9 mm of a 1e-11 run; BDF within 4e-8 mm (its error is
    # largest in the recoil transient, docs/numerics.md): agreement to 1e-7 mm
    assert np.allclose(a.wound_radius, b.wound_radius, atol=1e-7, rtol=0)
    assert np.allclose(a.net_volume_change, b.net_volume_change, atol=1e-7, rtol=0)


@pytest.fixture(scope="module")
def short_runs():
    """Days 0-6 (recoil, plateau, contraction and growth) at dt and dt/2."""
    p = mw.parameters()
    fast = mw.simulate(p, until=6.0, times=[6.0], rtol=1e-10, atol=1e-12).wound_radius[-1]
    coarse = simulate_paper(p, until=6.0, dx=0.2, dt=0.1, times=[6.0]).wound_radius[-1]
    fine = simulate_paper(p, until=6.0, dx=0.1, dt=0.05, times=[6.0]).wound_radius[-1]
    return fast, coarse, fine


def test_paper_method_approaches_the_fast_solver_under_refinement(short_runs):
    fast, coarse, fine = short_runs
    gap_coarse, gap_fine = abs(coarse - fast), abs(fine - fast)
    # first order in dt and second-ish in dx: halving both must at least halve the gap
    assert gap_fine < 0.6 * gap_coarse
    # and the gap is of the size of the paper method's own discretisation error
    assert gap_fine < 2.0 * abs(coarse - fine)


@pytest.mark.slow
def test_paper_method_default_run_agrees_within_its_error():
    p = mw.parameters()
    fast = mw.simulate(p, times=[25.0], rtol=1e-10, atol=1e-12).wound_radius[-1]
    paper = simulate_paper(p, times=[25.0]).wound_radius[-1]
    # docs/model.md §14: the two methods agree to ~2e-4 mm at dx = 0.1, dt = 0.05
    assert abs(paper - fast) < 5e-4
