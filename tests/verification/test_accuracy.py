"""The accuracy promise of the defaults: a(t) within 1e-6 mm at every output time.

Checked against a converged reference (64 nodes, epsilon = 1e-3 mm, rtol 1e-11) on the
default set, the equal-rates set and the strongly closing case of docs/model.md §14
(k = 0.8, f = 0.3), at the default outputs (every 0.25 day), the recoil included: the
error of the dense output there was what broke the promise before the error norm was
taken over the components that evolve (docs/numerics.md, "Error control").
"""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw

SETS = {
    "default": lambda: mw.parameters(),
    "equal_rates": lambda: mw.parameters("bowden2016_equal_rates"),
    "closing": lambda: mw.parameters(k=0.8, f=0.3),
}
TIMES = np.linspace(0.0, 25.0, 101)  # the default outputs
REFERENCE = dict(nodes=64, cluster=1e-3, rtol=1e-11, atol=1e-13, resolution="fixed")


@pytest.fixture(scope="module")
def references() -> dict[str, np.ndarray]:
    return {name: mw.simulate(make(), times=TIMES, **REFERENCE).wound_radius
            for name, make in SETS.items()}


@pytest.mark.parametrize("name", list(SETS))
def test_wound_radius_within_1e_6_mm_at_every_output_time(name, references):
    res = mw.simulate(SETS[name]())  # the defaults, outputs every 0.25 day
    np.testing.assert_array_equal(res.times, TIMES)
    err = np.abs(res.wound_radius - references[name])
    # The promise itself. Measured (2 cores, this code): 2.7e-7, 2.7e-7 and 2.8e-7 mm,
    # the largest in the recoil (days 0.25-0.5) or just after growth starts (day 2.5):
    # a margin of 3.5x for the parameter ranges (the property test runs random sets).
    # The reference's own error is ~1e-11 mm (test_the_reference_is_converged).
    assert err.max() < 1e-6
    # and not by luck of the sampling: the error stays below a third of the promise
    assert err.max() < 4e-7


def test_the_error_follows_the_tolerance(references):
    """Every output's error scales with rtol (time and space: the grid follows rtol)."""
    p = SETS["default"]()
    errs = [np.max(np.abs(mw.simulate(p, times=TIMES, rtol=rtol, atol=1e-2 * rtol)
                          .wound_radius - references["default"])) for rtol in (1e-6, 1e-8)]
    # measured 2.7e-7 and 6.5e-9 mm: slope 0.8 (error ~ rtol^0.8), below rtol at both
    slope = np.log10(errs[0] / errs[1]) / 2.0
    assert 0.6 < slope < 1.4
    assert errs[0] < 1e-6 and errs[1] < 1e-8


@pytest.mark.parametrize("name", list(SETS))
def test_the_reference_is_converged(name, references):
    """A finer grid (96 nodes, epsilon 3e-4 mm) at rtol 1e-12 agrees to 1e-9 mm."""
    finer = mw.simulate(SETS[name](), times=TIMES, nodes=96, cluster=3e-4, rtol=1e-12,
                        atol=1e-14, resolution="fixed").wound_radius
    # measured 7e-12 mm: the reference carries no error the test above could see
    assert np.max(np.abs(finer - references[name])) < 1e-9
