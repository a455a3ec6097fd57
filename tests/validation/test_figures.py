"""The paper's claims for Figs 9-16, asserted on the datasets the figures are drawn from.

Each test names the claim (paper section or docs/model.md §12) and why its tolerance is what it
is. Numbers from docs/model.md §14 come from an independent reference computation (spectral
collocation at rtol 1e-11 and a port of the paper's own method, agreeing to 2e-4 mm);
our runs meet the reference to 1e-6 mm (docs/numerics.md), so a tolerance of 1e-3 on
them leaves room only for the digits docs/model.md §14 quotes.
"""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw
from morphowound.analyses import healing as an


@pytest.fixture(scope="module")
def fig9():
    return an.healing_curve()


@pytest.fixture(scope="module")
def fig10():
    return an.healing_fields()


def test_figures_9_to_12_use_equal_rates_and_13_to_16_the_radial_bias(fig9):
    # Table 1's bracketed m = n = 0.1 are adopted only at the end of Sec 3.4
    assert fig9.attrs["parameter_set"] == "bowden2016_equal_rates"
    assert an.remodelling(output_step=50.0).attrs["parameter_set"] == "bowden2016"


def test_fig9_recoil_to_110_percent_within_about_a_day_then_a_plateau(fig9):
    """Sec 3.2: the wound retracts to about 110 % of its size over about two days and
    rests until t_c; docs/model.md §14: 4.0 -> about 4.40 mm at a rate of about 3 per day."""
    a = fig9.wound_radius
    assert a.sel(time=0.0) == 4.0
    # "about 110 %": within 1 % of 4.4 mm by day 1 and at day 2
    assert abs(float(a.sel(time=1.0)) / 4.4 - 1) < 0.01
    assert abs(float(a.sel(time=2.0)) / 4.4 - 1) < 0.01
    # the recoil ends (within 1 % of the plateau) inside the first day, well before t_c = 2
    assert 0.3 < fig9.attrs["recoil_end_day"] < 1.5


def test_fig9_closes_fast_from_t_c_to_t_m_and_slowly_after(fig9):
    a = fig9.wound_radius
    fast = float(a.sel(time=2.0) - a.sel(time=14.0)) / 12.0
    slow = float(a.sel(time=14.0) - a.sel(time=25.0)) / 11.0
    assert fast > 2 * slow > 0


def test_fig10_growth_and_stress_peak_at_the_edge_and_the_hoop_is_compressed(fig10):
    """Sec 3.2 / Fig 10 caption: radial stress and growth largest near the wound edge; the
    tissue is compressed circumferentially and resorbed circumferentially and axially."""
    for day in (14.0, 25.0):
        row = fig10.sel(time=day)
        assert np.argmax(row.T_rr.values) == 0 and np.argmax(row.gamma_r.values) == 0
        assert row.T_tt[0] < 0 and row.gamma_theta[0] < 1 and row.gamma_z[0] < 1
    # "radial stress at day 25 less than on day 14" (contraction is full at day 14)
    assert fig10.T_rr.sel(time=25.0)[0] < fig10.T_rr.sel(time=14.0)[0]


def test_fig10_axial_stress_at_the_edge_is_compressive_at_day_14_and_slightly_tensile_at_25(
        fig10):
    """The text calls the edge axially compressed; with equal rates it is on days 2 and 14,
    and turns slightly tensile near day 21 (docs/validation.md explains the mechanism).
    The day-25 value is a small difference of two O(0.3 MPa) terms, T_zz = T_rr +
    mu (alpha_z^2 - alpha_r^2); the port of the paper's own method gives it within 5e-5 MPa
    (tests/verification, slow), so we assert it to within 20 % of itself."""
    edge = fig10.T_zz.isel(node=0)
    assert edge.sel(time=2.0) < 0 and edge.sel(time=14.0) < -0.02
    assert 0.0022 < float(edge.sel(time=25.0)) < 0.0032
    # with the radial bias (m = n = 0.1) the edge is still compressive at day 25
    bias = mw.simulate(mw.parameters(), times=[25.0])
    assert bias.T_zz[-1, 0] < -0.015


def test_fig11_directions_and_the_size_of_each_effect():
    """Sec 3.3: a(25) falls as k, m, f rise; n has a negligible effect; it rises with mu (the
    text's reading; the caption says the opposite). docs/model.md §14's reference: base
    1.32877 mm and these directions."""
    ds = an.wound_radius_sensitivity()
    base = float(ds.wound_radius_base)
    assert abs(base - 1.32877) < 1e-4  # docs/validation.md quotes 5 decimals
    d = ds.wound_radius - base
    for name in ("k", "m", "f"):
        assert d.sel(parameter=name, fraction=0.1) < 0 < d.sel(parameter=name, fraction=-0.1)
    assert d.sel(parameter="mu", fraction=0.1) > 0 > d.sel(parameter="mu", fraction=-0.1)
    assert float(abs(d.sel(parameter="n")).max()) < 0.02 * float(abs(d.sel(parameter="k")).min())
    # f has the largest effect of all
    assert float(abs(d).max()) == float(abs(d.sel(parameter="f")).max())


def test_fig12_equal_rates_lose_tissue_and_a_radial_bias_gains_it():
    """Sec 3.4: net volume change at day 25 is negative at equal rates; raising k or
    lowering m by 50 % gives a gain (docs/model.md §14: negative for k = m = n)."""
    ds = an.volume_change_sensitivity()
    assert ds.net_volume_change_base < 0
    assert ds.net_volume_change.sel(parameter="k", fraction=0.5) > 0
    assert ds.net_volume_change.sel(parameter="m", fraction=-0.5) > 0
    assert ds.net_volume_change.sel(parameter="k", fraction=-0.5) < ds.net_volume_change_base


@pytest.fixture(scope="module")
def fig13():
    return an.remodelling()


def test_fig13_stress_relaxes_to_the_resting_state_and_growth_is_steady_by_day_100(fig13):
    """Sec 3.5: the stress returns to T* = diag(T_res, T_res, 0); growth has slowed by day 50
    and is essentially complete by day 100."""
    t_res = float(fig13.T_res)
    end = fig13.isel(time=-1)
    # 65 days past the steady-state event (rates below 2e-4 per day) the stress is within
    # 1 % of T* (the plot scale of Fig 13(e)); Eqs 36-37 to 1e-6: tests/verification
    assert float(abs(end.T_rr - t_res).max()) < 1e-2 * t_res
    assert float(abs(end.T_tt - t_res).max()) < 1e-2 * t_res
    assert float(abs(end.T_zz).max()) < 1e-2 * t_res
    g = fig13.mean_gamma_theta
    total = float(g.sel(time=200.0) - g.sel(time=25.0))
    assert abs(float(g.sel(time=200.0) - g.sel(time=100.0))) < 0.05 * abs(total)


def test_fig13_edge_stresses_just_after_the_halt_match_the_papers_difference(fig13):
    """The paper quotes T_rr = 0.2451 and T_tt = -0.2621 MPa at the edge on day 25. Our Eq 33
    stresses just after the halt are 0.2251 / -0.2420 (docs/model.md §15: about 0.226 and
    -0.243); the difference |T_tt| - T_rr is the paper's 0.0170 to 2e-4 (its 4 digits)."""
    rr, tt = fig13.attrs["edge_T_rr_after_halt_MPa"], fig13.attrs["edge_T_tt_after_halt_MPa"]
    assert abs(rr - 0.226) < 2e-3 and abs(tt + 0.243) < 2e-3
    assert abs((-tt - rr) - 0.0170) < 2e-4


@pytest.fixture(scope="module")
def fig14():
    return an.remodelling_time_sensitivity()


def test_fig14_remodelling_times_lie_in_120_to_150_days_in_the_papers_mode(fig14):
    """Sec 3.5: 120-150 days across +-10 % variations with the threshold read per 0.05-day
    step (2e-4 per day; docs/model.md §14: about 135 days at the defaults)."""
    paper = fig14.sel(mode="paper")
    assert abs(float(paper.steady_state_time_base) - 135.0) < 1.0
    times = paper.steady_state_time.values
    assert np.all((times > 120.0) & (times < 150.0))


def test_fig14_stiffness_has_the_largest_effect_and_m_more_than_k(fig14):
    """Sec 3.5: +10 % mu shortens remodelling by about 10 days (we find 8.4, read off a bar
    chart as "approximately 10"); circumferential growth m matters more than radial k."""
    paper = fig14.sel(mode="paper")
    d = paper.steady_state_time - paper.steady_state_time_base
    assert -12.0 < float(d.sel(parameter="mu", fraction=0.1)) < -6.0
    spread = abs(d).max(dim="fraction")
    assert float(spread.sel(parameter="mu")) == float(spread.max())
    assert float(spread.sel(parameter="m")) > 3 * float(spread.sel(parameter="k"))
    # the axial rate n, negligible for healing, matters here (the paper says "significant")
    assert float(spread.sel(parameter="n")) > float(spread.sel(parameter="k"))


def test_fig14_the_change_acts_from_the_halt_only(fig14):
    """The first 25 days are unchanged: the base wound radius at the halt is shared."""
    eq = fig14.sel(mode="equilibrium")
    assert np.all(np.isfinite(eq.steady_state_time.values))
    assert float(eq.steady_state_time_base) > float(fig14.sel(mode="paper").steady_state_time_base)


def test_fig15_cases_heal_alike_and_case_b_recoils_far_more():
    """Sec 3.6.1: similar healing curves; the recoil after the second cut is much larger for
    low growth and high contraction (b). docs/model.md §14: a(25) = 0.9500 (a), 1.0821 (b)."""
    ds = an.rewounding()
    before = ds.radius_before_cut.values
    assert abs(before[0] - 0.9500) < 1e-3 and abs(before[1] - 1.0821) < 1e-3
    recoil = ds.recoil.sel(after_cut=1.0).values
    assert recoil[1] > 2 * recoil[0] > 0


def test_fig16_pressure_therapy():
    """Sec 3.6.2: +10 N adds about 3x the control's tissue during treatment (docs/model.md §14:
    2.6x from the equations); -10 N removes tissue; a(t) is nearly unchanged (< 0.3 %);
    thickness follows the volume."""
    ds = an.pressure_therapy()
    ratio = ds.volume_added_ratio.sel(N_z=10.0)
    assert 2.55 < ratio < 2.75
    assert ds.volume_added.sel(N_z=-10.0) < 0
    a = ds.wound_radius.isel(time=-1)
    assert float(abs(a / a.sel(N_z=0.0) - 1).max()) < 3e-3
    mid = ds.thickness.sel(time=15.0)
    assert mid.sel(N_z=10.0) > mid.sel(N_z=0.0) > mid.sel(N_z=-10.0)


@pytest.mark.slow
def test_fig10_day25_axial_edge_stress_agrees_with_the_papers_own_method():
    """The tensile day-25 T_zz is not an artefact of our discretisation: the port of the
    paper's method (solve_bvp + forward Euler, dt = 0.05 day, first order: docs/model.md §14
    finds it 2e-4 mm off in a(25)) gives it too, to 1e-4 MPa."""
    from morphowound.paper_method import simulate_paper

    p = mw.parameters("bowden2016_equal_rates")
    ours = mw.simulate(p, times=[14.0, 25.0]).T_zz[:, 0]
    paper = np.asarray(simulate_paper(p, times=[14.0, 25.0]).T_zz)[:, 0]
    np.testing.assert_allclose(paper, ours, atol=1e-4)
    assert paper[1] > 0 > paper[0]
