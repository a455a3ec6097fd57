"""A prescribed axial-load window is a protocol step (Sec 3.6.2, Fig 16; docs/model.md §14)."""

from __future__ import annotations

import pytest

import morphowound as mw
from morphowound.protocols import AxialCondition


@pytest.fixture(scope="module")
def runs():
    p = mw.parameters(axial="free")  # the paper heals load free outside the treatment
    times = [5.0, 20.0, 25.0]
    out = {0.0: mw.simulate(p, times=times)}
    for load in (10.0, -10.0):
        proto = mw.Protocol((AxialCondition("load", value=load, start=5.0, end=20.0),))
        out[load] = mw.simulate(p, proto, times=times)
    return out


def test_load_is_applied_only_inside_the_window(runs):
    r = runs[10.0]
    # left limits: the load in force just before day 5 (none) and just before day 20 (10 N)
    assert r.axial_load == pytest.approx([0.0, 10.0, 0.0], abs=1e-9)


def test_positive_load_adds_tissue_negative_load_removes_it(runs):
    def added(r):
        return r.net_volume_change[1] - r.net_volume_change[0]

    ratio = added(runs[10.0]) / added(runs[0.0])
    # docs/model.md §14: +10 N adds about 2.6x the control's volume during treatment (paper: "3x")
    assert 2.4 < ratio < 2.9
    assert added(runs[-10.0]) < 0


def test_wound_radius_barely_moves(runs):
    a0 = runs[0.0].wound_radius[-1]
    for load in (10.0, -10.0):
        # docs/model.md §14: under 0.3 %
        assert abs(runs[load].wound_radius[-1] / a0 - 1) < 3e-3
