r"""The reference state (SPEC §4, paper Eqs 16-20) checked against its defining conditions.

Everything here is recomputed independently of ``morphowound``'s solver: the closed form of
Eq 18 typed in from SPEC §4, the axial load (Eq 19) by adaptive quadrature
(``scipy.integrate.quad``) in the current configuration, and a brute-force solution of
Eqs 16, 19 and 20 by ``scipy.optimize.fsolve`` in which even the radial stress comes from
quadrature of the balance law rather than from Eq 18.

S2 (recoiled, no growth, neo-Hookean):
    R0^2 = A0^2 + lambda_2 (r^2 - a_R^2),   alpha = (R0/(lambda_2 r), r/R0, lambda_2),
    dT_rr/dr = mu (r^2/R0^2 - R0^2/(lambda_2^2 r^2)) / r,   T_rr(a_R) = 0,
    T_zz = T_rr + mu (lambda_2^2 - R0^2/(lambda_2^2 r^2)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq, fsolve

import morphowound as mw
from morphowound.grid import Grid
from morphowound.materials import NeoHookean
from morphowound.mechanics import quasi_static_stress

# -- independent implementation of Eqs 16-20 -------------------------------------------


def trr_closed_form(r, mu: float, lam: float, A0: float, a_R: float):
    """Eq 18: radial stress of S2 at current radius r [MPa]."""
    r = np.asarray(r, dtype=float)
    R02 = lam * (r**2 - a_R**2) + A0**2
    return (mu / (2 * lam)) * (
        np.log(R02 / A0**2)
        - np.log(r**2 / a_R**2)
        + (A0**2 / lam - a_R**2) * (1 / r**2 - 1 / a_R**2)
    )


def trr_by_quadrature(r_end: float, mu: float, lam: float, A0: float, a_R: float) -> float:
    """T_rr(r_end) by quadrature of the radial balance from the traction-free edge [MPa]."""

    def dtrr(r: float) -> float:
        R02 = A0**2 + lam * (r * r - a_R * a_R)
        return mu * (r * r / R02 - R02 / (lam * lam * r * r)) / r

    return quad(dtrr, a_R, r_end, epsabs=1e-15 * mu, epsrel=1e-13, limit=200)[0]


def axial_load_quad(mu: float, lam: float, A0: float, a_R: float, b_R: float) -> float:
    """Eq 19: N_z = 2 pi int_{a_R}^{b_R} T_zz r dr [N], with T_rr from Eq 18."""

    def integrand(r: float) -> float:
        R02 = A0**2 + lam * (r * r - a_R * a_R)
        t_zz = trr_closed_form(r, mu, lam, A0, a_R) + mu * (lam**2 - R02 / (lam**2 * r * r))
        return 2 * math.pi * float(t_zz) * r

    # Absolute floor: the integral vanishes at the solution, so a relative tolerance alone
    # cannot be met; 1e-14 * mu * b_R^2 is ~1e-4 of the 1e-10 N asserted below.
    return quad(integrand, a_R, b_R, epsabs=1e-14 * mu * b_R**2, epsrel=1e-13, limit=200)[0]


def brute_force_reference(A: float, a_R: float, B: float, mu: float) -> dict[str, float]:
    """Solve Eq 16 + Eq 19 + Eq 20 for (s, lambda_2) with fsolve and quad only."""

    def residuals(x):
        s, lam = x
        A0, B0 = A / s, B / s
        b_R = math.sqrt(a_R**2 + (B0**2 - A0**2) / lam)
        t_res = mu * (s * s - s**-4)
        return [
            (trr_by_quadrature(b_R, mu, lam, A0, a_R) - t_res) / mu,
            axial_load_quad(mu, lam, A0, a_R, b_R) / (mu * b_R**2),
        ]

    (s, lam), _, ier, msg = fsolve(residuals, [1.03, 0.94], xtol=1e-13, full_output=True)
    # Judge convergence by the residuals (fsolve may stop with "xtol too small" at the root).
    assert ier in (1, 3) and max(map(abs, residuals([s, lam]))) < 1e-13, msg
    A0, B0 = A / s, B / s
    return {
        "stretch": s,
        "A0": A0,
        "B0": B0,
        "lambda_2": lam,
        "lambda_1": s**-2,
        "b_R": math.sqrt(a_R**2 + (B0**2 - A0**2) / lam),
        "T_res": mu * (s * s - s**-4),
    }


@pytest.fixture(scope="module")
def ref() -> mw.ReferenceState:
    return mw.solve_reference_state(mw.parameters())


# -- the defining conditions --------------------------------------------------------


def test_intact_state_eq16(ref) -> None:
    p = mw.parameters()
    s = p.B / ref.B0  # recomputed, not read from ref.stretch
    # Eq 16 is algebra on s: agreement to a few ulps (1e-13 relative).
    assert ref.T_res == pytest.approx(p.mu * (s**2 - s**-4), rel=1e-13)
    assert ref.stretch == pytest.approx(s, rel=1e-14)
    assert pytest.approx(p.A / s, rel=1e-14) == ref.A0
    assert ref.lambda_1 == pytest.approx(s**-2, rel=1e-14)
    assert pytest.approx(p.L * s**2, rel=1e-14) == ref.L0  # L0 = L / lambda_1
    assert (ref.A, ref.B, ref.a_R) == (p.A, p.B, p.a_R)


def test_recoiled_geometry_eq17(ref) -> None:
    # b_R from the incompressible deformation r^2 = a_R^2 + (R0^2 - A0^2)/lambda_2 at R0 = B0;
    # the solver gets it from its spectral cumulative quadrature: 1e-12 relative.
    b_R = math.sqrt(ref.a_R**2 + (ref.B0**2 - ref.A0**2) / ref.lambda_2)
    assert ref.b_R == pytest.approx(b_R, rel=1e-12)


def test_outer_condition_eq18_eq20(ref) -> None:
    p = mw.parameters()
    t_outer = float(trr_closed_form(ref.b_R, p.mu, ref.lambda_2, ref.A0, ref.a_R))
    # The solver iterates to ~1e-15 MPa; 1e-10 MPa (3e-9 relative) is the brief's bound and
    # still 1e4 x finer than any physically relevant stress.
    assert abs(t_outer - ref.T_res) <= 1e-10
    # Eq 18 is traction-free at the wound edge by construction (guards the typed-in formula).
    assert float(trr_closed_form(ref.a_R, p.mu, ref.lambda_2, ref.A0, ref.a_R)) == 0.0


def test_zero_axial_load_eq19(ref) -> None:
    p = mw.parameters()
    n_z = axial_load_quad(p.mu, ref.lambda_2, ref.A0, ref.a_R, ref.b_R)
    # 1e-10 N against an integrand of size 2 pi mu b_R^2 ~ 500 N: relative 2e-13.
    assert abs(n_z) <= 1e-10
    # Sanity: the condition is not trivially met; a 1e-6 change of lambda_2 breaks it by
    # ~1e-4 N, i.e. the 1e-10 N bound pins lambda_2 to ~1e-12.
    assert abs(axial_load_quad(p.mu, ref.lambda_2 * (1 + 1e-6), ref.A0, ref.a_R, ref.b_R)) > 1e-6


def test_closed_form_eq18_matches_quadrature_of_balance(ref) -> None:
    # The typed-in Eq 18 against direct quadrature of dT_rr/dr: guards both helpers.
    mu = 0.2
    for r in np.linspace(ref.a_R, ref.b_R, 7)[1:]:
        t_q = trr_by_quadrature(r, mu, ref.lambda_2, ref.A0, ref.a_R)
        t_c = float(trr_closed_form(r, mu, ref.lambda_2, ref.A0, ref.a_R))
        assert t_c == pytest.approx(t_q, rel=1e-11, abs=1e-15)


def test_solver_stress_field_equals_eq18_everywhere(ref) -> None:
    # The package's S2 stress on its own grid (48 nodes in ln R0, as reference_state uses)
    # against Eq 18 at every node: spectral accuracy, 1e-12 MPa.
    grid = Grid(48, ref.A0, ref.B0)
    st = quasi_static_stress(grid, NeoHookean(0.2), np.ones((3, grid.n)), ref.a_R, ref.lambda_2)
    expected = trr_closed_form(st.r, 0.2, ref.lambda_2, ref.A0, ref.a_R)
    np.testing.assert_allclose(st.T_rr, expected, rtol=0, atol=1e-12)


def test_matches_brute_force_solution(ref) -> None:
    bf = brute_force_reference(4.0, 4.4, 20.0, 0.2)
    # fsolve + quad converge to ~1e-15 (measured 2e-16 on s and lambda_2); 1e-9 relative is
    # the brief's bound for "the solver's resolution suffices".
    for key, value in bf.items():
        assert getattr(ref, key) == pytest.approx(value, rel=1e-9), key


@pytest.mark.parametrize(
    "A, a_R, B", [(4.0, 4.004, 8.1), (1.0, 1.5, 100.0), (10.0, 11.0, 500.0)],
    ids=["near-closed", "large-recoil", "wide"],
)
def test_matches_brute_force_off_defaults(A: float, a_R: float, B: float) -> None:
    mu = 0.5
    got = mw.solve_reference_state(mw.parameters(A=A, a_R=a_R, B=B, mu=mu))
    bf = brute_force_reference(A, a_R, B, mu)
    # As above; also shows the fixed 48-node grid is enough across the tested geometry.
    for key in ("B0", "lambda_2", "T_res", "b_R"):
        assert getattr(got, key) == pytest.approx(bf[key], rel=1e-9), key


# -- dependence on mu and on the material law ---------------------------------------


def test_residual_stress_linear_in_mu(ref) -> None:
    # With neo-Hookean W every stress is mu times a function of the geometry, so s and
    # lambda_2 cannot depend on mu, and T_res / mu is constant (Fig 4). Root finding to
    # ~1e-15: 1e-11 relative leaves room for the conditioning of the two nested solves.
    for mu in (0.006, 0.02, 2.0, 20.0):
        other = mw.solve_reference_state(mw.parameters(mu=mu))
        assert other.T_res / mu == pytest.approx(ref.T_res / 0.2, rel=1e-11), mu
        assert other.lambda_2 == pytest.approx(ref.lambda_2, rel=1e-11), mu
        assert pytest.approx(ref.B0, rel=1e-11) == other.B0, mu


def test_mooney_rivlin_with_c2_zero_gives_same_state(ref) -> None:
    mr = mw.solve_reference_state(mw.parameters(material="mooney_rivlin", c2=0.0))
    # Identical equations, different arithmetic in the stress: round-off only.
    for key, value in ref.as_dict().items():
        assert getattr(mr, key) == pytest.approx(value, rel=1e-12), key


def test_mooney_rivlin_with_c2_changes_state(ref) -> None:
    # Guards against the material option being ignored by the reference-state solver.
    mr = mw.solve_reference_state(mw.parameters(material="mooney_rivlin", c2=0.05))
    assert abs(mr.T_res - ref.T_res) > 1e-4 * ref.T_res


# -- imposed residual stress (SPEC §11 option residual_stress) ----------------------


def brute_force_recoil_for_tension(A: float, B: float, mu: float, t_res: float):
    """Given T_res, s follows from Eq 16; solve Eqs 19-20 for (a_R, lambda_2) by fsolve/quad."""
    s = brentq(lambda x: mu * (x**2 - x**-4) - t_res, 1.0, 2.0, xtol=1e-15, rtol=1e-15)
    A0, B0 = A / s, B / s

    def residuals(x):
        a_R, lam = x
        b_R = math.sqrt(a_R**2 + (B0**2 - A0**2) / lam)
        return [
            (trr_by_quadrature(b_R, mu, lam, A0, a_R) - t_res) / mu,
            axial_load_quad(mu, lam, A0, a_R, b_R) / (mu * b_R**2),
        ]

    (a_R, lam), _, ier, msg = fsolve(residuals, [1.1 * A, 0.94], xtol=1e-13, full_output=True)
    assert ier in (1, 3) and max(map(abs, residuals([a_R, lam]))) < 1e-13, msg
    return s, a_R, lam


def test_imposed_residual_stress() -> None:
    p = mw.parameters(residual_stress=0.0376)
    got = mw.solve_reference_state(p)
    # The imposed value comes back (Eq 16 inverted by a root finder to 1e-15).
    assert got.T_res == pytest.approx(0.0376, rel=1e-12)
    assert got.stretch**2 - got.stretch**-4 == pytest.approx(0.0376 / p.mu, rel=1e-12)

    s, a_R, lam = brute_force_recoil_for_tension(p.A, p.B, p.mu, 0.0376)
    # Independent solve to ~1e-14: 1e-9 relative as for the computed-T_res case.
    assert got.a_R == pytest.approx(a_R, rel=1e-9)
    assert got.lambda_2 == pytest.approx(lam, rel=1e-9)
    assert got.stretch == pytest.approx(s, rel=1e-12)
    # Measured a_R = 4.411722 mm. VALIDATION.md says "a_R ~ 4.4115 would give 0.0376";
    # that is true to the 3 digits the paper quotes: every a_R in about [4.4111, 4.4122]
    # gives a T_res that rounds to 0.0376. Assert that window and the precise value.
    assert got.a_R == pytest.approx(4.411722, abs=5e-7)  # half a unit in the 7th digit
    assert 4.4111 < got.a_R < 4.4122
    assert round(mw.solve_reference_state(mw.parameters(a_R=4.4115)).T_res, 4) == 0.0376


def test_imposed_residual_stress_round_trips(ref) -> None:
    # Imposing the computed T_res must give back the input a_R = 4.4 and the same state.
    got = mw.solve_reference_state(mw.parameters(residual_stress=ref.T_res))
    # Newton on the two conditions to 1e-13: 1e-10 relative.
    assert got.a_R == pytest.approx(4.4, rel=1e-10)
    assert got.lambda_2 == pytest.approx(ref.lambda_2, rel=1e-10)
    assert pytest.approx(ref.B0, rel=1e-10) == got.B0
