"""The static numbers of docs/model.md §14 and of the paper's Sec 2 (Figs 3-8).

Every tolerance is half a unit in the last digit that docs/model.md §14 (or the
paper) quotes, unless a comment says otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest

from morphowound.analyses import (
    contraction_alone_profiles,
    contraction_alone_stress,
    homogeneous_growth_map,
    homogeneous_growth_profiles,
    residual_stress_vs_domain,
    residual_stress_vs_modulus,
)

# ---------------------------------------------------------------- Fig 3


@pytest.fixture(scope="module")
def fig3():
    return residual_stress_vs_domain(B=[10.0, 20.0, 30.0, 40.0, 60.0, 100.0], mu=(0.1, 0.2, 0.3))


def test_fig3_reference_value_at_B_20(fig3):
    # docs/model.md §14: T_res = 0.0365615 MPa (7 digits quoted -> 5e-8)
    assert float(fig3.T_res.sel(mu=0.2, B=20.0)) == pytest.approx(0.0365615, abs=5e-8)
    # docs/model.md §14: B0 = 19.38189 mm, lambda_2 = 0.936367
    assert float(fig3.B0.sel(mu=0.2, B=20.0)) == pytest.approx(19.38189, abs=5e-6)
    assert float(fig3.lambda_2.sel(mu=0.2, B=20.0)) == pytest.approx(0.936367, abs=5e-7)


def test_fig3_residual_stress_saturates_with_domain_size(fig3):
    t = fig3.T_res.sel(mu=0.2).values
    B = fig3.B.values
    slope = np.diff(t) / np.diff(B)
    assert np.all(slope > 0)  # rises with B ...
    assert np.all(np.diff(slope) < 0)  # ... ever more slowly
    # "saturates": from 60 to 100 mm it moves by under 0.5 %; B = 20 is within 6 % of B = 100
    assert (t[-1] - t[-2]) / t[-1] < 5e-3
    assert (t[-1] - t[1]) / t[-1] < 0.06
    # the paper's 0.0376 MPa is not reached at B = 20 (docs/model.md §15, not reproduced)
    assert t[1] < 0.0370


def test_fig3_curves_order_with_modulus(fig3):
    t = fig3.T_res.values
    assert np.all(np.diff(t, axis=0) > 0)


# ---------------------------------------------------------------- Fig 4


def test_fig4_residual_stress_is_linear_in_modulus():
    ds = residual_stress_vs_modulus(mu=[0.01, 0.1, 0.3, 0.6])
    ratio = ds.T_res_per_mu.values
    # exact for neo-Hookean (Eqs 19-20 homogeneous in mu); 1e-12 covers the 1e-15 root solves
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
    assert ratio[0] == pytest.approx(0.0365615 / 0.2, rel=2e-6)  # from docs/model.md §14's 7 digits
    # the band 0.005-0.1 MPa implies mu in [0.0274, 0.547] MPa (the paper reads 0.02-0.52)
    assert float(ds.mu_lower) == pytest.approx(0.005 / ratio[0], rel=1e-10)
    assert float(ds.mu_upper) == pytest.approx(0.1 / ratio[0], rel=1e-10)
    assert float(ds.mu_lower) == pytest.approx(0.02735, abs=5e-6)
    assert float(ds.mu_upper) == pytest.approx(0.54702, abs=5e-6)


# ---------------------------------------------------------------- Figs 5-6


@pytest.fixture(scope="module")
def fig5():
    return contraction_alone_stress(mu=np.linspace(0.1, 0.3, 21), N_z=(-10.0, 0.0, 10.0))


def test_fig5_contraction_alone_edge_stress(fig5):
    # docs/model.md §14: "about 0.598 MPa at mu = 0.2, N_z = 0"
    assert float(fig5.inner_stress.sel(mu=0.2, N_z=0.0, method="nearest")) == pytest.approx(
        0.598, abs=5e-4
    )


def test_fig5_edge_stress_exceeds_half_an_mpa_above_mu_017(fig5):
    """docs/model.md §14: above 0.5 MPa for mu > 0.17 (N_z = 0; 2 digits quoted)."""
    tear = float(fig5.mu_at_tear_stress.sel(N_z=0.0))
    assert 0.165 < tear <= 0.17
    inner = fig5.inner_stress.sel(N_z=0.0)
    assert np.all(inner.where(fig5.mu > 0.17, drop=True) > 0.5)
    # the axial load barely matters: the threshold spans 0.162-0.173 MPa over N_z = -10..10 N
    assert np.ptp(fig5.mu_at_tear_stress.values) < 0.012


def test_fig5_edge_stress_is_proportional_to_mu_without_axial_load(fig5):
    inner = fig5.inner_stress.sel(N_z=0.0).values
    np.testing.assert_allclose(inner / fig5.mu.values, inner[0] / float(fig5.mu[0]), rtol=1e-11)
    # lambda does not depend on mu when N_z = 0 (every term of Eq 19 scales with mu)
    lam = fig5.lam.sel(N_z=0.0).values
    np.testing.assert_allclose(lam, lam[0], rtol=1e-12)


def test_fig6_hoop_stress_is_compressive_at_the_edge():
    ds = contraction_alone_profiles()
    assert float(ds.T_tt[0]) < -0.3  # "highly compressive" (Sec 2.6): -0.33 MPa at lambda = 1
    assert float(ds.T_rr[0]) > 0.5
    assert float(ds.T_rr[-1]) == pytest.approx(float(ds.T_res), abs=1e-12)
    assert np.all(np.diff(ds.T_rr.values) < 0)  # radial tension decays away from the wound


# ---------------------------------------------------------------- Figs 7-8


@pytest.fixture(scope="module")
def fig7():
    grid = np.round(np.arange(0.5, 2.0001, 0.05), 10)
    return homogeneous_growth_map(gamma_r=grid, gamma_theta=grid)


def test_fig7_curves_cross_at_one_one(fig7):
    # exact: no growth leaves a = A0 and b = B0 (the root solvers reach 1e-12)
    at1 = fig7.sel(gamma_r=1.0)
    assert float(at1.gamma_theta_inner) == pytest.approx(1.0, abs=1e-10)
    assert float(at1.gamma_theta_outer) == pytest.approx(1.0, abs=1e-10)
    assert float(at1.gamma_theta_no_growth) == pytest.approx(1.0, abs=1e-15)


def test_fig7_values_at_gamma_r_1p6(fig7):
    # docs/model.md §14: gamma_theta ~ 0.929 on b = B0 and ~ 1.062 on a = A0 (3 decimals)
    at = fig7.sel(gamma_r=1.6)
    assert float(at.gamma_theta_outer) == pytest.approx(0.929, abs=5e-4)
    assert float(at.gamma_theta_inner) == pytest.approx(1.062, abs=5e-4)


def test_fig7_anisotropy_is_needed_to_close_without_moving_the_skin(fig7):
    """Sec 2.7: near b = B0, gamma_theta falls as gamma_r rises; isotropic growth is region 4."""
    outer = fig7.gamma_theta_outer.values
    assert np.all(np.diff(outer) < 0)
    region = fig7.region_number
    for g in (1.2, 1.5, 2.0):
        assert int(region.sel(gamma_r=g, gamma_theta=g)) == 4
    assert set(np.unique(region.values)) <= {0, 1, 2, 3, 4, 5, 6}
    assert set(np.unique(region.values)) >= {1, 2, 3, 4, 5, 6}


def test_fig8_growth_compresses_radially_and_circumferentially_at_the_edge():
    ds = homogeneous_growth_profiles()
    assert float(ds.a) == pytest.approx(3.5036, abs=5e-5)  # wound closes ...
    assert float(ds.b) / 5.0 - 1 < 0.02  # ... with the skin moving out by under 2 %
    assert int(ds.region_number) == 5
    assert np.all(ds.T_rr.values[1:-1] < 0)  # "growth creates a compressive radial stress"
    assert float(ds.T_tt[0]) < 0  # compressive hoop stress at the wound edge
    assert abs(float(ds.T_rr[0])) < 1e-12 and abs(float(ds.T_rr[-1])) < 1e-12
