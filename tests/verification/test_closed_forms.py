"""Closed forms of the paper (Eqs 16-23, 36-37) against direct numerical integration.

The reference is the balance law integrated by scipy's DOP853 at
rtol = atol = 1e-13 (about 1e-13 relative accuracy on these smooth problems) or
the package's spectral kernel (about 1e-14). The closed forms must agree to
1e-10 [MPa for stresses, mm for radii]: three orders above the integrator's
error, far below anything physical.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

import morphowound as mw
from morphowound import closed_forms as cf
from morphowound.grid import Grid
from morphowound.materials import NeoHookean
from morphowound.mechanics import axial_load, quasi_static_stress

TOL = 1e-10
ODE = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-13}


@pytest.fixture(scope="module")
def ref() -> mw.ReferenceState:
    return mw.solve_reference_state(mw.parameters())


def _ungrown_ivp(A0: float, a: float, lam: float, mu: float, edge: float, r_end: float, r_eval):
    """T_rr(r) from dT_rr/dr = (T_tt - T_rr)/r with G = I (Eq 11), started at r = a."""

    def rhs(r, t):
        R0 = np.sqrt(A0**2 + lam * (r**2 - a**2))
        return [mu * (r**2 / R0**2 - R0**2 / (lam * r) ** 2) / r]

    sol = solve_ivp(rhs, (a, r_end), [edge], t_eval=r_eval, **ODE)
    assert sol.success
    return sol.y[0]


def _growth_ivp(a, gr, gt, A0, B0, mu, R_eval, printed=False):
    """T_rr(R0) from Eq 22b (corrected, or as printed with gamma_r^2) with T_rr(A0) = 0."""

    def rhs(R0, t):
        r2 = a**2 + gr * gt * (R0**2 - A0**2)
        second = (gr if printed else gt) ** 2 * R0**2 / r2
        return [mu * gr * gt * R0 / r2 * (r2 / (gt**2 * R0**2) - second)]

    sol = solve_ivp(rhs, (A0, B0), [0.0], t_eval=R_eval, **ODE)
    assert sol.success
    return sol.y[0]


# ---------------------------------------------------------------- Eq 16 (intact skin)


def test_eq16_intact_state_is_an_equilibrium_of_the_spectral_kernel(ref):
    """S1 = homogeneous stretch s, edge traction T_res: T_rr = T_tt = T_res, T_zz = 0, N_z = 0."""
    t_res = cf.intact_residual_stress(ref.stretch, 0.2)
    grid = Grid(32, ref.A0, ref.B0)
    gamma = np.ones((3, grid.n))
    s = quasi_static_stress(grid, NeoHookean(0.2), gamma, ref.A, ref.lambda_1, t_res / ref.A)
    np.testing.assert_allclose(s.r, ref.stretch * grid.R0, rtol=0, atol=TOL)
    np.testing.assert_allclose(s.T_rr, t_res, rtol=0, atol=TOL)
    np.testing.assert_allclose(s.T_tt, t_res, rtol=0, atol=TOL)
    np.testing.assert_allclose(s.T_zz, 0.0, rtol=0, atol=TOL)
    assert abs(float(axial_load(grid, gamma, s, ref.lambda_1))) < TOL


def test_reference_state_satisfies_eq16_and_eq20(ref):
    assert abs(cf.intact_residual_stress(ref.stretch, 0.2) - ref.T_res) < TOL
    assert abs(cf.intact_residual_stress(ref.B / ref.B0, 0.2) - ref.T_res) < TOL
    assert abs(cf.recoil_residual(ref.stretch, ref.lambda_2, ref.A, ref.B, ref.a_R)) < TOL
    # Eq 17 gives the recoiled outer radius; Eq 19 (closed form) the zero axial load
    assert abs(cf.ungrown_radius(ref.B0, ref.A0, ref.a_R, ref.lambda_2) - ref.b_R) < TOL
    assert abs(cf.ungrown_axial_load(ref.A0, ref.B0, ref.a_R, ref.lambda_2, 0.2)) < TOL


# ---------------------------------------------------------------- Eqs 17-18, 20 (recoil)


def test_eq18_matches_integration_of_the_balance_law(ref):
    b_R = cf.ungrown_radius(ref.B0, ref.A0, ref.a_R, ref.lambda_2)
    r = np.linspace(ref.a_R, b_R, 41)
    numeric = _ungrown_ivp(ref.A0, ref.a_R, ref.lambda_2, 0.2, 0.0, b_R, r)
    closed = cf.ungrown_radial_stress(r, ref.A0, ref.a_R, ref.lambda_2, 0.2)
    np.testing.assert_allclose(closed, numeric, rtol=0, atol=TOL)


def test_eq20_residual_is_the_outer_condition(ref):
    """Eq 20 equals (T_rr(b_R) - T_res)/mu for any trial (s, lambda_2), not just at the solution."""
    A, B, a_R, mu = 4.0, 20.0, 4.4, 0.2
    for s, lam in [(1.02, 0.9), (1.05, 1.0), (1.2, 0.8)]:
        A0, B0 = A / s, B / s
        b = float(cf.ungrown_radius(B0, A0, a_R, lam))
        t_b = _ungrown_ivp(A0, a_R, lam, mu, 0.0, b, [b])[0]
        expected = (t_b - float(cf.intact_residual_stress(s, mu))) / mu
        assert abs(cf.recoil_residual(s, lam, A, B, a_R) - expected) < TOL


@pytest.mark.parametrize(
    ("A0", "a", "lam", "mu", "edge"),
    [(3.876, 4.4, 0.936, 0.2, 0.0), (4.0, 1.8, 1.0, 0.2, 0.55), (2.0, 3.0, 1.3, 0.5, -0.1)],
)
def test_ungrown_profiles_match_the_spectral_kernel(A0, a, lam, mu, edge):
    grid = Grid(64, A0, 5 * A0)
    gamma = np.ones((3, grid.n))
    s = quasi_static_stress(grid, NeoHookean(mu), gamma, a, lam, edge / a)
    r, t_rr, t_tt, t_zz = cf.ungrown_stress_profiles(grid.R0, A0, a, lam, mu, edge)
    for closed, numeric in ((r, s.r), (t_rr, s.T_rr), (t_tt, s.T_tt), (t_zz, s.T_zz)):
        np.testing.assert_allclose(closed, numeric, rtol=0, atol=TOL)
    nz = cf.ungrown_axial_load(A0, 5 * A0, a, lam, mu, edge)
    assert abs(nz - float(axial_load(grid, gamma, s, lam))) < TOL * max(1.0, abs(nz))


def test_ungrown_axial_load_matches_quadrature():
    A0, B0, a, lam, mu, edge = 3.9, 19.4, 1.8, 0.956, 0.2, 0.6
    b = float(cf.ungrown_radius(B0, A0, a, lam))

    def integrand(r):
        _, _, _, t_zz = cf.ungrown_stress_profiles(
            np.sqrt(A0**2 + lam * (r**2 - a**2)), A0, a, lam, mu, edge
        )
        return 2 * np.pi * float(t_zz) * r

    value, _ = quad(integrand, a, b, epsabs=1e-13, epsrel=1e-13, limit=200)
    assert abs(cf.ungrown_axial_load(A0, B0, a, lam, mu, edge) - value) < TOL


# ---------------------------------------------------------------- Eq 21 (contraction alone)


@pytest.mark.parametrize("lam", [0.956, 1.0, 1.1])
def test_corrected_eq21_holds_the_outer_stress_at_t_res(ref, lam):
    a_c = 1.8
    inner = cf.contraction_alone_inner_stress(ref.A0, ref.B0, a_c, lam, 0.2, ref.T_res)
    r_b = float(cf.ungrown_radius(ref.B0, ref.A0, a_c, lam))
    t_b = _ungrown_ivp(ref.A0, a_c, lam, 0.2, float(inner), r_b, [r_b])[0]
    assert abs(t_b - ref.T_res) < TOL


def test_contraction_alone_analysis_agrees_with_eq21():
    """The Fig 5 dataset solves with the spectral kernel and records the Eq 21 difference."""
    from morphowound.analyses import contraction_alone_stress

    ds = contraction_alone_stress(mu=[0.1, 0.4], N_z=[-10.0, 0.0, 10.0])
    assert ds.attrs["eq21_max_abs_difference"] < TOL
    np.testing.assert_allclose(ds.inner_stress, ds.inner_stress_eq21, rtol=0, atol=TOL)


# ---------------------------------------------------------------- Eqs 22-23 (homogeneous growth)


@pytest.mark.parametrize(("gr", "gt"), [(1.6, 0.95), (0.7, 1.3), (1.2, 1.2), (2.0, 0.6)])
def test_eq23_root_gives_stress_free_edges(gr, gt):
    A0, B0, mu = 4.0, 5.0, 0.2
    a = float(cf.homogeneous_growth_inner_radius(gr, gt, A0, B0))
    R0 = np.linspace(A0, B0, 21)
    numeric = _growth_ivp(a, gr, gt, A0, B0, mu, R0)
    assert abs(numeric[-1]) < TOL
    _, t_rr, _, _ = cf.homogeneous_growth_profiles(R0, gr, gt, A0, B0, mu)
    np.testing.assert_allclose(t_rr, numeric, rtol=0, atol=TOL)


@pytest.mark.parametrize("a", [2.0, 3.5, 4.5])
def test_eq23_residual_is_the_integrated_outer_stress(a):
    """Away from its root Eq 23 still equals T_rr(B0)/mu for T_rr(A0) = 0."""
    gr, gt, A0, B0, mu = 1.6, 0.95, 4.0, 5.0, 0.3
    numeric = _growth_ivp(a, gr, gt, A0, B0, mu, [B0])[0]
    assert abs(mu * cf.homogeneous_growth_residual(a, gr, gt, A0, B0) - numeric) < TOL


def test_eq23_outer_form_and_radii_are_consistent():
    gr, gt, A0, B0 = 1.6, 0.95, 4.0, 5.0
    b = float(cf.homogeneous_growth_outer_radius(gr, gt, A0, B0))
    assert abs(cf.homogeneous_growth_outer_residual(b, gr, gt, A0, B0)) < TOL


def test_homogeneous_growth_profiles_match_the_spectral_kernel():
    gr, gt, A0, B0, mu = 1.6, 0.95, 4.0, 5.0, 0.2
    grid = Grid(32, A0, B0)
    gamma = np.vstack([np.full(grid.n, gr), np.full(grid.n, gt), np.ones(grid.n)])
    a = float(cf.homogeneous_growth_inner_radius(gr, gt, A0, B0))
    s = quasi_static_stress(grid, NeoHookean(mu), gamma, a, 1.0)
    r, t_rr, t_tt, t_zz = cf.homogeneous_growth_profiles(grid.R0, gr, gt, A0, B0, mu)
    for closed, numeric in ((r, s.r), (t_rr, s.T_rr), (t_tt, s.T_tt), (t_zz, s.T_zz)):
        np.testing.assert_allclose(closed, numeric, rtol=0, atol=TOL)


# ---------------------------------------------------------------- Eqs 36-37 (remodelling)


@pytest.mark.parametrize("T_res", [-0.3, -0.05, 0.0, 0.0365615, 0.2, 2.0])
def test_eq37_cardano_equals_the_root_of_eq36c(T_res):
    mu, lam = 0.2, 0.95
    gz = cf.remodelled_axial_growth(T_res, mu, lam)
    x = gz / lam
    assert abs(x**3 - T_res / mu * x**2 - 1.0) < 1e-13
    assert abs(cf.remodelled_axial_growth_cardano(T_res, mu, lam) - gz) < 1e-12


def test_steady_growth_restores_the_intact_stress(ref):
    """With Eq 36 growth on a fixed deformation the elastic stress is T* = diag(T_res, T_res, 0)."""
    mu, lam = 0.2, 0.97
    R0 = np.linspace(ref.A0, ref.B0, 30)
    r = cf.ungrown_radius(R0, ref.A0, 1.5, lam)
    dr = R0 / (lam * r)
    gr, gt, gz = cf.remodelled_growth(R0, r, dr, lam, ref.T_res, mu)
    at = r / (gt * R0)
    az = lam / gz
    ar = dr / gr
    np.testing.assert_allclose(ar * at * az, 1.0, rtol=1e-13)  # incompressible elastic part
    d_t, d_z = NeoHookean(mu).stress_differences(ar, at, az)
    np.testing.assert_allclose(d_t, 0.0, atol=1e-14)
    np.testing.assert_allclose(d_z, -ref.T_res, atol=1e-14)


def test_steady_axial_growth_is_the_inverse_intact_stretch(ref):
    """x = s^2 solves Eq 36c when T_res = mu (s^2 - s^-4): steady gamma_z = lambda / lambda_1."""
    x = cf.remodelled_axial_growth(ref.T_res, 0.2)
    assert abs(x - ref.stretch**2) < 1e-13
    assert abs(x - 1.0 / ref.lambda_1) < TOL


def test_eq37_refuses_the_three_root_regime():
    with pytest.raises(mw.ParameterError, match="T_res"):
        cf.remodelled_axial_growth_cardano(-0.4, 0.2)
