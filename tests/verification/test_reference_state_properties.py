r"""Property tests of the reference state over the physical parameter range.

Ranges (docs/model.md §4 and the solver's documented domain): mu in [0.006, 20] MPa (the literature
range quoted in Table 1), a_R/A in [1.001, 1.5], B/a_R in [2, 100], A in [0.5, 10] mm.
The boundary conditions are checked with the closed form of Eq 18 and an adaptive
quadrature of Eq 19, both independent of the package's grid. The last tests check the
solver's two paths against each other: Newton from the closed-form start and the nested
bracketing fallback (reference_state "Numerics") give the same state to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import morphowound as mw
from morphowound import reference_state
from morphowound.materials import material_from_parameters

# Each example costs ~0.3 ms (solve, Newton path) + ~5 ms (quadrature), or ~8 ms where the
# bracketing path is compared; 150 examples per property keep the file near 5 s on one core.
EXAMPLES = 150

mu_st = st.floats(0.006, 20.0)
recoil_st = st.floats(1.001, 1.5)  # a_R / A
domain_st = st.floats(2.0, 100.0)  # B / a_R
A_st = st.floats(0.5, 10.0)


def trr_closed_form(r: float, mu: float, lam: float, A0: float, a_R: float) -> float:
    """Eq 18 [MPa]."""
    R02 = lam * (r * r - a_R * a_R) + A0 * A0
    return (mu / (2 * lam)) * (
        math.log(R02 / A0**2) - math.log(r * r / a_R**2)
        + (A0**2 / lam - a_R**2) * (1 / r**2 - 1 / a_R**2)
    )


def axial_load(mu: float, lam: float, A0: float, a_R: float, b_R: float) -> float:
    """Eq 19 by quadrature in the current configuration [N]."""

    def integrand(r: float) -> float:
        R02 = A0**2 + lam * (r * r - a_R * a_R)
        t_zz = trr_closed_form(r, mu, lam, A0, a_R) + mu * (lam**2 - R02 / (lam**2 * r * r))
        return 2 * math.pi * t_zz * r

    return quad(integrand, a_R, b_R, epsabs=1e-14 * mu * b_R**2, epsrel=1e-12, limit=200)[0]


def _params(mu: float, recoil: float, domain: float, A: float) -> mw.Parameters:
    a_R = A * recoil
    return mw.parameters(mu=mu, A=A, a_R=a_R, B=a_R * domain)


@settings(max_examples=EXAMPLES, deadline=None)
@given(mu=mu_st, recoil=recoil_st, domain=domain_st, A=A_st)
def test_boundary_conditions_hold(mu: float, recoil: float, domain: float, A: float) -> None:
    p = _params(mu, recoil, domain, A)
    ref = mw.solve_reference_state(p)
    s = p.B / ref.B0
    # Eq 16, pure algebra: a few ulps.
    assert math.isclose(ref.T_res, mu * (s * s - s**-4), rel_tol=1e-12)
    # Eq 17 at the outer edge.
    b_R = math.sqrt(p.a_R**2 + (ref.B0**2 - ref.A0**2) / ref.lambda_2)
    assert math.isclose(ref.b_R, b_R, rel_tol=1e-11)
    # Eq 20 through the closed form Eq 18: relative 1e-9 of T_res, plus an absolute floor of
    # 1e-11 mu. The floor is needed: T_rr(b_R) is built from stress differences
    # mu (alpha_th^2 - alpha_r^2) of nearly equal stretches, whose round-off floor is
    # ~1e-12 mu (measured at most 2.2e-12 mu over the corners of the range). Where
    # T_res ~ 2e-3 mu (a_R/A = 1.001, B/a_R = 100) that is 8e-10 relative, too close to 1e-9
    # for a test that hypothesis drives straight into that corner. A real error (a wrong
    # coefficient, an unconverged root) is orders of magnitude above both bounds.
    t_outer = trr_closed_form(ref.b_R, mu, ref.lambda_2, ref.A0, p.a_R)
    assert math.isclose(t_outer, ref.T_res, rel_tol=1e-9, abs_tol=1e-11 * mu)
    # Eq 19: |N_z| against the natural force scale mu * b_R^2 (the integrand's size).
    # 1e-10 relative: the solver reaches ~1e-11 (measured at most 6e-12 over the range).
    assert abs(axial_load(mu, ref.lambda_2, ref.A0, p.a_R, ref.b_R)) <= 1e-10 * mu * ref.b_R**2
    # The reported stretches are the ones of this geometry.
    assert math.isclose(ref.lambda_1, s**-2, rel_tol=1e-12)
    assert math.isclose(ref.A0, p.A / s, rel_tol=1e-12)


@settings(max_examples=EXAMPLES, deadline=None)
@given(mu=mu_st, recoil=recoil_st, domain=domain_st, A=A_st)
def test_residual_tension_positive(mu: float, recoil: float, domain: float, A: float) -> None:
    ref = mw.solve_reference_state(_params(mu, recoil, domain, A))
    # The cut opens (a_R > A), so the intact skin was in tension: T_res > 0, i.e. s > 1 by
    # Eq 16 (the stress-free skin is smaller than the intact skin).
    assert ref.T_res > 0.0
    assert ref.stretch > 1.0


@settings(max_examples=EXAMPLES, deadline=None)
@given(mu=mu_st, recoil=recoil_st, domain=domain_st, A=A_st)
def test_residual_tension_increases_with_recoil(
    mu: float, recoil: float, domain: float, A: float
) -> None:
    # A larger recoil for the same cut reveals a larger tension. a_R * (1 + 1e-3) changes
    # T_res by ~1e-3 .. 1 relative (measured), far above the solver's ~1e-12.
    p = _params(mu, recoil, domain, A)
    t0 = mw.solve_reference_state(p).T_res
    t1 = mw.solve_reference_state(p.with_values(a_R=p.a_R * (1 + 1e-3))).T_res
    assert t1 > t0


@settings(max_examples=20, deadline=None)
@given(recoil=recoil_st, domain=domain_st, A=A_st, factor=st.floats(0.1, 10.0))
def test_scale_invariance(recoil: float, domain: float, A: float, factor: float) -> None:
    # Scaling every length by the same factor leaves every stress and stretch unchanged and
    # scales every radius (the neo-Hookean problem has no length scale). 1e-10 relative:
    # two solves, each converged to ~1e-12 in the stretches; T_res also gets the round-off
    # floor 1e-11 mu explained in test_boundary_conditions_hold.
    a = mw.solve_reference_state(_params(0.2, recoil, domain, A))
    b = mw.solve_reference_state(_params(0.2, recoil, domain, A * factor))
    assert math.isclose(b.T_res, a.T_res, rel_tol=1e-10, abs_tol=1e-11 * 0.2)
    np.testing.assert_allclose(
        [b.lambda_2, b.B0 / factor, b.b_R / factor], [a.lambda_2, a.B0, a.b_R], rtol=1e-10
    )


# -- the Newton path against the bracketing fallback (reference_state "Numerics") ------------

STATE_KEYS = ("A0", "B0", "L0", "lambda_1", "lambda_2", "b_R", "a_R", "T_res", "stretch")
c2_fraction_st = st.floats(0.0, 0.5)  # c2 / mu for Mooney-Rivlin (c1 = mu/2 - c2 >= 0)
material_st = st.sampled_from(["neo_hookean", "mooney_rivlin"])


def _assert_same_state(got: mw.ReferenceState, want: mw.ReferenceState, mu: float) -> None:
    # Same root of the same discrete equations: 1e-12 relative (measured at most 2e-13 over
    # the range). T_res has an absolute floor of 1e-14 mu: T_res ~ 6 mu (s - 1), so where s - 1
    # is ~1e-4 one ulp of s (all that separates the two roots) is ~1e-12 of T_res.
    for key in STATE_KEYS:
        floor = 1e-14 * mu if key == "T_res" else 0.0
        assert math.isclose(getattr(got, key), getattr(want, key), rel_tol=1e-12, abs_tol=floor), (
            key, getattr(got, key), getattr(want, key))


# Each example costs ~8 ms (the bracketing solve) + ~0.3 ms (Newton).
@settings(max_examples=EXAMPLES, deadline=None)
@given(mu=mu_st, recoil=recoil_st, domain=domain_st, A=A_st, L=st.floats(0.01, 2.0),
       material=material_st, c2=c2_fraction_st)
def test_newton_agrees_with_bracketing(
    mu: float, recoil: float, domain: float, A: float, L: float, material: str, c2: float
) -> None:
    p = _params(mu, recoil, domain, A).with_values(L=L, material=material, c2=c2 * mu)
    law = material_from_parameters(p)
    fast = reference_state._newton_state(p, law)
    assert fast is not None  # Newton converged on its own: no fallback
    _assert_same_state(fast, reference_state._solve_reference_state(p, law, newton=False), mu)


@settings(max_examples=EXAMPLES, deadline=None)
@given(mu=mu_st, recoil=recoil_st, domain=st.floats(2.0, 10.0), A=A_st,
       material=material_st, c2=c2_fraction_st, tension=st.floats(0.005, 0.5))
def test_newton_agrees_with_bracketing_for_imposed_tension(
    mu: float, recoil: float, domain: float, A: float, material: str, c2: float, tension: float
) -> None:
    # Option residual_stress = T_res (tension * mu) [MPa]. B/A is kept <= ~15 here: beyond,
    # the fallback (mechanics.solve_equilibrium, unscaled axial tolerance 1e-13 N) itself often
    # fails to converge where the Newton path does not. Some corners have no recoiled
    # equilibrium at all (e.g. c2 = mu/2, T_res = mu/2, B/a_R = 2: the two conditions do not
    # meet); there both paths fail and the example is discarded.
    p = _params(mu, recoil, domain, A).with_values(
        material=material, c2=c2 * mu, residual_stress=tension * mu)
    law = material_from_parameters(p)
    try:
        slow = reference_state._solve_reference_state(p, law, newton=False)
    except mw.SolverError:
        assume(False)
    fast = reference_state._newton_state(p, law)
    assert fast is not None
    _assert_same_state(fast, slow, mu)


@settings(max_examples=30, deadline=None)
@given(mu=mu_st, recoil=recoil_st, domain=domain_st, A=A_st,
       s_factor=st.floats(0.2, 5.0), lam_factor=st.floats(0.8, 1.25))
def test_fallback_from_a_bad_start_gives_the_newton_root(
    mu: float, recoil: float, domain: float, A: float, s_factor: float, lam_factor: float
) -> None:
    # Start Newton at (1 + s_factor (s - 1), lam_factor lambda_2) with one iteration only: it
    # cannot converge, the bracketing fallback takes over and lands on the same root.
    p = _params(mu, recoil, domain, A)
    law = material_from_parameters(p)
    good = reference_state._solve_reference_state(p, law)
    start = (1.0 + s_factor * (good.stretch - 1.0), lam_factor * good.lambda_2)
    assert reference_state._newton_state(p, law, start=start, maxiter=1) is None
    got = reference_state._solve_reference_state(p, law, start=start, maxiter=1)
    _assert_same_state(got, good, mu)
