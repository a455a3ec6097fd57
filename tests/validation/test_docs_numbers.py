"""The numbers the documentation quotes (README.md, docs/validation.md, docs/validity.md,
docs/identifiability.md), computed again.

Each tolerance is half a unit in the last digit the page quotes, unless the test says
otherwise. Where a page quotes the extreme of a sampled curve, the test samples it the way the
page's number was measured (the figure's own data, or the output times stated here).
"""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw
from morphowound.figures import figure_data
from morphowound.figures.catalog import paper_parameters


@pytest.fixture(scope="module")
def fig9():
    return figure_data(9)  # equal rates; outputs every 0.01 day over the first two days


@pytest.fixture(scope="module")
def fig13():
    return figure_data(13)


@pytest.fixture(scope="module")
def equal_rates_run():
    """The run of Figs 9-10 at 401 outputs (every 0.0625 day), as the pages measured it."""
    times = np.round(np.linspace(0.0, 25.0, 401), 6)
    return mw.simulate(paper_parameters(10), until=25.0, times=times).to_xarray()


def test_fig9_recoil_by_day_1_and_2(fig9):
    """README and validation.md: 4.391 mm at day 1, 4.398 mm at day 2 (not "4.40 within a day")."""
    a = fig9.wound_radius
    assert float(a.sel(time=1.0)) == pytest.approx(4.391, abs=5e-4)
    assert float(a.sel(time=2.0)) == pytest.approx(4.398, abs=5e-4)
    assert float(a.sel(time=1.0)) < 4.395  # so "4.40 mm within a day" would be wrong


def test_fig9_plateau_is_reached_at_day_047_and_99_percent_of_the_recoil_by_117(fig9):
    """validation.md: within 1 % of the plateau a(2) from day 0.47 on; 99 % of the recoil done
    by day 1.17 (outputs 0.01 day apart, so each day is exact to the output spacing)."""
    early = fig9.sel(time=slice(0.0, 2.0))
    t, a = early.time.values, early.wound_radius.values
    plateau, a0 = a[-1], a[0]
    within = np.abs(a - plateau) <= 0.01 * plateau
    first = t[np.argmax(within)]
    assert np.all(within[t >= first])
    assert first == pytest.approx(0.47, abs=1e-9)
    done = t[np.argmax(a - a0 >= 0.99 * (plateau - a0))]
    assert done == pytest.approx(1.17, abs=1e-9)


def test_fig5_curves_lie_within_0034_mpa():
    """validation.md: the five axial loads' curves lie within 0.034 MPa; -10 N and +10 N
    differ by 0.0335 MPa."""
    ds = figure_data(5)
    spread = ds.inner_stress.max("N_z") - ds.inner_stress.min("N_z")
    assert float(spread.max()) < 0.034
    assert float(spread.interp(mu=0.2)) == pytest.approx(0.0335, abs=5e-5)


def test_fig10_day_25_is_axially_tensile_across_the_annulus():
    """validation.md: on day 25 T_zz runs from +0.0003 to +0.0054 MPa (the Fig 10 data, at
    the nodes and on the fine grid the figure draws)."""
    from morphowound.figures.style import fine_profile

    ds = figure_data(10).sel(time=25.0)
    assert float(ds.T_zz.min()) == pytest.approx(0.0003, abs=5e-5)
    _, fine = fine_profile(ds.R0, ds.T_zz)
    assert fine.min() > 0.0
    assert fine.max() == pytest.approx(0.0054, abs=5e-5)
    assert float(ds.T_zz.isel(node=0)) == pytest.approx(0.0027, abs=5e-5)  # the edge


def test_fig10_edge_axial_stress_over_time_and_the_spring_load(equal_rates_run):
    """validation.md: the edge is tensile on days 2.03-3.6 (+0.0043 MPa on day 3) and after
    day 21.2, deepest -0.0276 MPa near day 10.3; the spring's load is +0.52 to +0.65 N."""
    ds = equal_rates_run
    t = ds.time.values
    edge = ds.T_zz.isel(node=0).values
    assert edge[t == 3.0][0] == pytest.approx(0.0043, abs=5e-5)
    assert edge.min() == pytest.approx(-0.0366, abs=5e-5)  # at the cut, t = 0 (S1's -T_res)
    later = t >= 3.7
    assert edge[later].min() == pytest.approx(-0.0276, abs=5e-5)
    assert t[later][np.argmin(edge[later])] == pytest.approx(10.3, abs=0.1)
    assert np.all(edge[(t > 2.1) & (t < 3.5)] > 0) and np.all(edge[t > 21.3] > 0)
    assert np.all(edge[(t > 3.7) & (t < 21.1)] < 0)
    load = ds.axial_load.values  # [N], eta (1 - lambda)
    assert load.min() == pytest.approx(0.521, abs=5e-4)
    assert load.max() == pytest.approx(0.648, abs=5e-4)


def test_fig13_eq33_edge_stresses_against_the_paper(fig13):
    """validation.md and model.md §15: 0.2251 / -0.2420 / -0.0985 MPa just after the halt; the
    sum T_rr + T_tt agrees with the paper's (-0.0170), T_tt - T_rr is 8.6 % smaller here."""
    t = fig13.time.values
    after = int(np.argmax(t > 25.0))
    trr, ttt, tzz = (float(fig13[v].isel(time=after, node=0)) for v in ("T_rr", "T_tt", "T_zz"))
    assert (trr, ttt, tzz) == pytest.approx((0.2251, -0.2420, -0.0985), abs=5e-5)
    paper_rr, paper_tt = 0.2451, -0.2621
    assert trr + ttt == pytest.approx(-0.0169, abs=5e-5)
    assert paper_rr + paper_tt == pytest.approx(trr + ttt, abs=2e-4)
    assert (paper_tt - paper_rr) / (ttt - trr) - 1 == pytest.approx(0.086, abs=5e-4)
    assert paper_rr - trr == pytest.approx(0.020, abs=5e-4)  # opposite shifts, not one offset
    assert paper_tt - ttt == pytest.approx(-0.020, abs=5e-4)


def test_fig15_both_runs_leave_the_regime_and_the_recoil_measures():
    """validation.md, validity.md and identifiability.md: case (a) reaches gamma_r = 134 and
    warns of elastic and growth stretches, case (b) of elastic stretches; the recoil one day
    after the cut is 0.699 mm from the new edge and 0.75 mm from a(25) in case (a)."""
    p = paper_parameters(15)
    cut = mw.Protocol((mw.Cut(1.0, 25.0),))
    a_run = mw.simulate(p.with_values(k=0.8, f=0.3), cut, until=30.0)
    b_run = mw.simulate(p.with_values(k=0.1, f=0.5), cut, until=30.0)
    assert float(a_run.to_xarray().gamma_r.max()) == pytest.approx(134, abs=0.5)
    assert any("growth stretches reach 0.496-134" in w for w in a_run.warnings)
    assert any("elastic stretches reach 0.466-1.99" in w for w in a_run.warnings)
    assert any("elastic stretches reach 0.443-2.18" in w for w in b_run.warnings)
    ds = figure_data(15)
    recoil = ds.recoil.sel(after_cut=1.0).values
    assert recoil == pytest.approx([0.699, 1.536], abs=5e-4)
    a26 = ds.wound_radius.sel(time=26.0).values
    assert a26 - ds.radius_before_cut.values == pytest.approx([0.75, 1.54], abs=5e-3)


def test_fig16_radius_during_and_after_the_treatment():
    """validation.md: at most 0.92 % (+10 N) and 0.88 % (-10 N) during days 5-20; 1.02 % and
    1.03 % just after the release (day 20.1); a(25) +0.252 % and -0.250 %."""
    ds = figure_data(16)
    a, t = ds.wound_radius, ds.time
    control = a.sel(N_z=0.0)
    for n_z, during_max, after_max in ((10.0, 0.92, 1.02), (-10.0, 0.88, 1.03)):
        rel = 100 * np.abs(a.sel(N_z=n_z) / control - 1)
        during = rel.where((t >= 5) & (t <= 20), drop=True)
        after = rel.where(t > 20, drop=True)
        assert float(during.max()) == pytest.approx(during_max, abs=5e-3)
        assert float(after.max()) == pytest.approx(after_max, abs=5e-3)
        assert float(after.time[int(after.argmax("time"))]) == pytest.approx(20.1, abs=1e-9)
        assert float(rel[-1]) == pytest.approx(0.252 if n_z > 0 else 0.250, abs=5e-4)


def test_validity_residual_stress_10_thins_the_dermis_about_83_fold():
    """validity.md: --set residual_stress=10 thins the dermis to 0.0121 of L0 (about 83-fold)
    and opens the wound to 379 mm. The warnings look at every accepted step: their extremes
    must match the run's dense output sampled finely (every 0.00125 day: least thickness
    0.01205 L0 at day 2.66, widest wound 378.6 mm) to the spacing of the steps (0.5 %)."""
    import re

    res = mw.simulate(mw.parameters(residual_stress=10.0), until=25.0)
    thin = [w for w in res.warnings if "thins to" in w]
    fraction = float(re.search(r"thins to ([0-9.]+) of its thickness", thin[0]).group(1))
    fine = res.sol(np.linspace(0.0, 25.0, 20001))
    assert fraction == pytest.approx(float(fine.axial_stretch.min()), rel=5e-3)
    assert fraction == pytest.approx(0.0121, abs=5e-5)
    assert 1.0 / fraction == pytest.approx(83, abs=0.5)
    assert float(fine.wound_radius.max()) == pytest.approx(378.6, abs=0.1)
    assert any("the wound opens to 379 mm" in w for w in res.warnings)


def test_readme_error_per_output_against_a_converged_run():
    """README and numerics.md: at the default rtol 1e-6 the error of a(t) at single outputs
    ranges from 0.0002 to 0.27 rtol (the converged run: 64 nodes, rtol 1e-11)."""
    p = mw.parameters()
    run = mw.simulate(p, until=25.0)
    ref = mw.simulate(p, until=25.0, nodes=64, rtol=1e-11, atol=1e-13, resolution="fixed")
    err = np.abs(run.wound_radius - ref.wound_radius)[1:] / 1e-6
    assert err.max() == pytest.approx(0.27, abs=5e-3)
    assert err.min() == pytest.approx(0.0002, abs=5e-5)


def test_custom_laws_example_length():
    """README: examples/custom_laws.py is 73 lines."""
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "examples" / "custom_laws.py"
    assert len(path.read_text().splitlines()) == 73
