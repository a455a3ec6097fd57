"""a(t) pinned: the wound radius of the default and equal-rates runs at fixed output times.

The pinned values come from converged runs (96 Chebyshev nodes, epsilon = 5e-4 mm, rtol
1e-12, fixed grid). Refining from 64 nodes, epsilon = 1e-3 mm, rtol 1e-11 changed them by at
most 3.0e-12 mm at these times (measured 2026-12-20), so they are exact to about 1e-11 mm.
They agree with the paper's own method (dx = 0.1 mm, dt = 0.05 day) to 4e-5 mm in a(25)
(docs/numerics.md) and with the paper's a(25) band of its readings (docs/model.md §16).

The default settings promise 1e-6 mm at every output (docs/numerics.md); the measured error
at these times is 1.9e-7 mm on both sets. The tolerance is the promise: a regression of the
solver, the laws or the reference state by more than a micrometre fails here.
"""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw

TIMES = [0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 14.0, 20.0, 25.0]  # day
PINNED = {  # wound radius a(t) [mm] at TIMES
    "bowden2016": [4.3590258099, 4.3909149781, 4.3981068321, 3.8261027167, 3.0804604814,
                   2.2246200232, 1.8343779575, 1.6430855997, 1.5102375858],
    "bowden2016_equal_rates": [4.3590258099, 4.3909149781, 4.3981068321, 3.8305701013,
                               3.0699967471, 2.1497368002, 1.7223836813, 1.4855552822,
                               1.3287701990],
}
PROMISE = 1e-6  # mm


@pytest.mark.parametrize("name", list(PINNED))
def test_wound_radius_at_the_pinned_times(name):
    res = mw.simulate(mw.parameters(name), times=TIMES)
    np.testing.assert_allclose(res.wound_radius, PINNED[name], rtol=0, atol=PROMISE)


def test_the_default_outputs_contain_the_pinned_values():
    """The default output times (every 0.25 day) include the pinned ones: the run a user
    gets from `morphowound heal` meets them too."""
    res = mw.simulate(mw.parameters())
    idx = [int(np.argmin(abs(res.times - t))) for t in TIMES]
    np.testing.assert_array_equal(res.times[idx], TIMES)
    np.testing.assert_allclose(res.wound_radius[idx], PINNED["bowden2016"], rtol=0,
                               atol=PROMISE)
