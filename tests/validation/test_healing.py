"""The paper's healing results (docs/model.md §14: what the equations reproduce)."""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw


@pytest.fixture(scope="module")
def fig9() -> mw.Result:
    return mw.simulate(mw.parameters(), times=np.arange(0.0, 25.01, 0.5))


def test_fig9_three_phases(fig9):
    t, a = fig9.times, fig9.wound_radius
    at = dict(zip(np.round(t, 2), a, strict=True))
    assert at[0.0] == 4.0
    # recoil to about 4.4 mm within about a day (docs/model.md §14, relaxation ~3 per day)
    assert 4.35 < at[1.0] < 4.45 and 4.37 < at[2.0] < 4.45
    # plateau until contraction starts at day 2
    assert abs(at[2.0] - at[1.5]) < 0.02
    # fast closure 2-14, slower after: mean closure speed drops by more than half
    fast = (at[2.0] - at[14.0]) / 12.0
    slow = (at[14.0] - at[25.0]) / 11.0
    assert fast > 2 * slow > 0


def test_day25_wound_radius_in_the_validated_band(fig9):
    # docs/model.md §16: every reading of the model gives a(25) in 1.508-1.520 mm (k=0.2, m=n=0.1)
    assert 1.508 <= fig9.wound_radius[-1] <= 1.520


def test_fig12_net_volume_sign():
    equal = mw.simulate(mw.parameters("bowden2016_equal_rates"), times=[25.0])
    radial_bias = mw.simulate(mw.parameters(), times=[25.0])
    assert equal.net_volume_change[-1] < 0 < radial_bias.net_volume_change[-1]


def test_fig11_directions():
    """+10 % on one parameter at a time (Fig 11; the mu direction as in the text, Sec 3.3)."""
    base_p = mw.parameters("bowden2016_equal_rates")
    base = mw.simulate(base_p, times=[25.0]).wound_radius[-1]
    delta = {}
    for name in ("k", "m", "n", "f", "mu"):
        p = base_p.with_values(**{name: 1.1 * base_p[name]})
        delta[name] = mw.simulate(p, times=[25.0]).wound_radius[-1] - base
    assert delta["k"] < 0 and delta["m"] < 0 and delta["f"] < 0
    assert delta["mu"] > 0
    assert abs(delta["n"]) < 0.1 * min(abs(delta["k"]), abs(delta["m"]), abs(delta["f"]))
