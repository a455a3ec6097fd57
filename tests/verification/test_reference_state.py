r"""The reference state (docs/model.md §4, paper Eqs 16-20) checked against its defining conditions.

Everything here is recomputed independently of ``morphowound``'s solver: the closed form of
Eq 18 typed in from docs/model.md §4, the axial load (Eq 19) by adaptive quadrature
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
from morphowound import closed_forms as cf
from morphowound import reference_state
from morphowound.grid import Grid
from morphowound.materials import MooneyRivlin, NeoHookean, StrainEnergy, material_from_parameters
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


# -- imposed residual stress (docs/model.md §11 option residual_stress) ----------------------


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
    # Measured a_R = 4.411722 mm. docs/model.md §15 says "a_R ~ 4.4115 would give 0.0376";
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


# -- the Newton path and its bracketing fallback (reference_state "Numerics") ------------


class Yeoh(StrainEnergy):
    """W = c1 (I1 - 3) + c2 (I1 - 3)^2: a user law with only principal_terms (generic path)."""

    def __init__(self, c1: float, c2: float) -> None:
        self.c1, self.c2 = c1, c2

    def energy(self, ar, at, az):  # type: ignore[no-untyped-def]
        i1 = ar**2 + at**2 + az**2 - 3.0
        return self.c1 * i1 + self.c2 * i1**2

    def principal_terms(self, ar, at, az):  # type: ignore[no-untyped-def]
        factor = 2.0 * (self.c1 + 2.0 * self.c2 * (ar**2 + at**2 + az**2 - 3.0))
        return factor * ar**2, factor * at**2, factor * az**2


class Gent(StrainEnergy):
    """W = -(mu J_m / 2) ln(1 - (I1 - 3)/J_m), as in examples/custom_laws.py: it locks."""

    def __init__(self, mu: float, J_m: float) -> None:
        self.mu, self.J_m = mu, J_m

    def energy(self, ar, at, az):  # type: ignore[no-untyped-def]
        i1 = ar**2 + at**2 + az**2
        return -0.5 * self.mu * self.J_m * np.log(1.0 - (i1 - 3.0) / self.J_m)

    def principal_terms(self, ar, at, az):  # type: ignore[no-untyped-def]
        factor = self.mu / (1.0 - (ar**2 + at**2 + az**2 - 3.0) / self.J_m)
        return factor * ar**2, factor * at**2, factor * az**2


class NaNLaw(StrainEnergy):
    """A broken user law: every stress is NaN."""

    def energy(self, ar, at, az):  # type: ignore[no-untyped-def]
        return ar * np.nan

    def principal_terms(self, ar, at, az):  # type: ignore[no-untyped-def]
        return ar * np.nan, at * np.nan, az * np.nan


STATE_KEYS = ("A0", "B0", "L0", "lambda_1", "lambda_2", "b_R", "a_R", "T_res", "stretch")
CASES = {
    "neo-Hookean": (mw.parameters(), None),
    "Mooney-Rivlin": (mw.parameters(material="mooney_rivlin", c2=0.05), None),
    "Yeoh (user law)": (mw.parameters(), Yeoh(0.1, 0.5)),
    "imposed T_res": (mw.parameters(residual_stress=0.0376), None),
    "imposed, Mooney-Rivlin": (
        mw.parameters(residual_stress=0.0376, material="mooney_rivlin", c2=0.05), None),
    "imposed, Yeoh": (mw.parameters(residual_stress=0.0376), Yeoh(0.1, 0.5)),
}


def assert_same_state(got: mw.ReferenceState, want: mw.ReferenceState, mu: float) -> None:
    # Both paths converge to the same root of the same discrete equations: 1e-12 relative.
    # T_res gets an absolute floor of 1e-14 mu, what a few ulps of s change it by where
    # T_res is tiny (T_res ~ 6 mu (s - 1), so one ulp of s is 1e-12 relative at s - 1 ~ 1e-4).
    for key in STATE_KEYS:
        floor = 1e-14 * mu if key == "T_res" else 0.0
        assert getattr(got, key) == pytest.approx(getattr(want, key), rel=1e-12, abs=floor), key


@pytest.fixture
def bracketing_calls(monkeypatch) -> list[int]:
    """Count the calls of the bracketing fallback."""
    calls: list[int] = []
    original = reference_state._bracketed_state

    def spy(params, material):  # type: ignore[no-untyped-def]
        calls.append(1)
        return original(params, material)

    monkeypatch.setattr(reference_state, "_bracketed_state", spy)
    return calls


@pytest.mark.parametrize("case", list(CASES))
def test_newton_path_is_taken_and_matches_bracketing(case: str, bracketing_calls) -> None:
    p, material = CASES[case]
    m = material or material_from_parameters(p)
    fast = reference_state._solve_reference_state(p, m)
    assert bracketing_calls == []  # converged without the fallback
    slow = reference_state._solve_reference_state(p, m, newton=False)
    assert bracketing_calls == [1]
    assert_same_state(fast, slow, p.mu)


def test_newton_cost(monkeypatch) -> None:
    # The point of the Newton path: the neo-Hookean closed-form start is the discrete root to
    # ~1e-14, so one vectorised evaluation (3 trial states: the point and its 2 difference
    # steps) finishes it; other laws take a few (measured 4 for Mooney-Rivlin c2 = 0.05).
    # The bracketing solve takes ~180 (reference_state "Numerics").
    rows: list[int] = []
    original = reference_state._RecoilBatch.__call__

    def counting(self, s, a, lam):  # type: ignore[no-untyped-def]
        rows.append(len(s))
        return original(self, s, a, lam)

    monkeypatch.setattr(reference_state._RecoilBatch, "__call__", counting)
    reference_state._solve_reference_state(mw.parameters())
    assert rows == [3]
    rows.clear()
    reference_state._solve_reference_state(mw.parameters(material="mooney_rivlin", c2=0.05))
    assert 1 <= len(rows) <= 6


@pytest.mark.parametrize("case", ["neo-Hookean", "Yeoh (user law)", "imposed T_res"])
@pytest.mark.parametrize(
    "start, maxiter",
    [((1.5, 3.0), 1), ((1.03, -1.0), reference_state._MAXITER), ((40.0, 0.01), 1)],
    ids=["far-one-iteration", "non-finite-start", "very-far-one-iteration"],
)
def test_fallback_engages_from_a_bad_start(case: str, start, maxiter: int, bracketing_calls):
    # A start from which Newton cannot converge (one iteration from far away, or a start where
    # the deformation folds over, lambda_2 < 0): Newton gives up, the bracketing solve runs and
    # the result is the Newton root of a good start.
    p, material = CASES[case]
    m = material or material_from_parameters(p)
    assert reference_state._newton_state(p, m, start=start, maxiter=maxiter) is None
    got = reference_state._solve_reference_state(p, m, start=start, maxiter=maxiter)
    assert bracketing_calls == [1]
    assert_same_state(got, reference_state._solve_reference_state(p, m), p.mu)


def test_newton_recovers_from_a_moderately_bad_start() -> None:
    # The damped iteration is not only local: from s = 1.3, lambda_2 = 0.7 (s - 1 ten times
    # too large) it still reaches the root within the default iteration budget.
    p = mw.parameters()
    m = material_from_parameters(p)
    got = reference_state._newton_state(p, m, start=(1.3, 0.7))
    assert got is not None
    assert_same_state(got, reference_state._solve_reference_state(p, m, newton=False), p.mu)


def test_no_equilibrium_message_is_unchanged() -> None:
    # Newton fails (there is no root), the bracketing solve owns the message.
    with pytest.raises(mw.ParameterError, match=(
        r"^no recoiled equilibrium exists for A = 4.0 mm, a_R = 12.0 mm, B = 20.0 mm; tested "
        r"range: 1.001 <= a_R/A <= 1.5 and 2 <= B/a_R <= 100$"
    )):
        mw.solve_reference_state(mw.parameters(A=4.0, a_R=12.0, B=20.0))


@pytest.mark.parametrize("residual_stress", ["computed", 0.0376])
def test_non_finite_strain_energy_is_a_clear_solver_error(residual_stress) -> None:
    # Before: scipy's "ValueError: The function value at x=... is NaN". Now a SolverError that
    # names the quantity, the trial point and the law; never a NaN result.
    p = mw.parameters(residual_stress=residual_stress)
    with pytest.raises(mw.SolverError, match=r"is NaN \(the strain energy NaNLaw gives no finite"):
        mw.solve_reference_state(p, material=NaNLaw())


@pytest.mark.parametrize("residual_stress", ["computed", 0.0376])
@pytest.mark.parametrize("J_m", [0.5, 5.0, 50.0])
def test_locking_gent_law_solves(J_m: float, residual_stress) -> None:
    # The Gent law is undefined beyond I1 - 3 = J_m. The bracketing search probes s = 2, 4, ...
    # where it is, and failed (scipy ValueError, or "no sign change", or a sign change across
    # the singularity reported as a root); Newton from the neo-Hookean start stays near the
    # root. Check Eqs 16, 19, 20 on the bracketing path's own residual (independent grid).
    p = mw.parameters(residual_stress=residual_stress)
    law = Gent(p.mu, J_m)
    got = mw.solve_reference_state(p, material=law)
    t_out, n_z, b_R = reference_state._s2_residuals(
        law, Grid(48, got.A0, got.B0), got.a_R, got.lambda_2)
    assert abs(t_out - got.T_res) <= 1e-12 * p.mu
    assert abs(n_z) <= 1e-12 * p.mu * b_R**2
    assert got.b_R == pytest.approx(b_R, rel=1e-13)
    assert got.T_res == pytest.approx(reference_state.intact_tension(law, got.stretch), rel=1e-15)
    if residual_stress == "computed":
        assert got.a_R == p.a_R
    else:
        assert got.T_res == pytest.approx(0.0376, rel=1e-12)


@pytest.mark.parametrize("s, a, lam", [(1.03, 4.4, 0.94), (1.3, 5.0, 0.6), (1.001, 4.01, 0.999)])
def test_neo_hookean_start_is_the_closed_form(s: float, a: float, lam: float) -> None:
    # The scalar residuals that give the Newton start are Eq 20 (closed_forms.recoil_residual)
    # and Eq 19 (closed_forms.ungrown_axial_load) divided by 2 pi mu b^2.
    A, B, mu = 4.0, 20.0, 0.2
    g20, g19 = reference_state._neo_hookean_recoil(A, B, s, a, lam)
    b2 = a**2 + ((B / s) ** 2 - (A / s) ** 2) / lam
    assert g20 == pytest.approx(float(cf.recoil_residual(s, lam, A, B, a)), rel=1e-12, abs=1e-15)
    n_z = float(cf.ungrown_axial_load(A / s, B / s, a, lam, mu))
    assert g19 == pytest.approx(n_z / (2 * math.pi * mu * b2), rel=1e-12, abs=1e-15)


def test_batched_residuals_equal_the_bracketing_residuals() -> None:
    # The vectorised S2 evaluation on the scaled grid of s = 1 against _s2_residuals on the
    # grid built for each s (the bracketing path): the same discrete equations, to round-off.
    law = MooneyRivlin(0.2, 0.05)
    batch = reference_state._RecoilBatch(law, 4.0, 20.0)
    s = np.array([1.0001, 1.03, 1.4])
    a = np.array([4.01, 4.4, 6.0])
    lam = np.array([0.999, 0.94, 0.5])
    t_out, n_z = batch(s, a, lam)
    for k in range(3):
        t_ref, n_ref, b_ref = reference_state._s2_residuals(
            law, reference_state._trial_grid(4.0, 20.0, s[k]), a[k], lam[k])
        assert t_out[k] == pytest.approx(t_ref, rel=1e-13, abs=1e-16)
        # N_z is a difference of terms of size 2 pi mu b^2: compare on that scale.
        assert abs(n_z[k] - n_ref) <= 1e-14 * 2 * math.pi * 0.2 * b_ref**2
        assert batch.outer_radius(s[k], a[k], lam[k]) == pytest.approx(b_ref, rel=1e-14)


def _scalar_verdict(monkeypatch, p: mw.Parameters, m: StrainEnergy) -> bool:
    """True when the scalar bracketing search (without the vectorised pre-scan) refuses
    the geometry as having no recoiled equilibrium; False when it solves it or fails
    otherwise (a strain energy with no finite stress on its way: a SolverError)."""
    with monkeypatch.context() as patch, np.errstate(all="ignore"):
        patch.setattr(reference_state, "_no_recoiled_equilibrium", lambda *a: False)
        try:
            reference_state._bracketed_state(p, m)
        except mw.errors.ParameterError:
            return True
        except mw.errors.SolverError:
            return False
    return False


@pytest.mark.parametrize("material", ["neo_hookean", "mooney_rivlin", "fung"])
def test_prescan_refuses_exactly_what_the_scalar_search_refuses(monkeypatch, material) -> None:
    # The pre-scan (reference_state._no_recoiled_equilibrium) replaces the scalar search's
    # ~10 ms refusal of a geometry with no recoiled equilibrium by one vectorised solve.
    # It must never refuse what the scalar search solves, and on these geometries (a_R/A
    # from inside the tested range to far above it, as a +-50 % Latin hypercube draws
    # them) it must reach the scalar verdict on every refusal: on the 1,000-sample design
    # of benchmarks/bench_sweep.py it did on 99 of 99, and on the 4 it solved it deferred.
    rng = np.random.default_rng(19)
    refused = caught = 0
    for ratio, outer in zip(rng.uniform(1.02, 3.2, 14), rng.uniform(1.6, 6.0, 14), strict=True):
        A = 3.0
        p = mw.parameters(A=A, a_R=ratio * A, B=outer * ratio * A, material=material)
        m = material_from_parameters(p)
        quick = reference_state._no_recoiled_equilibrium(m, p.A, p.B, p.a_R)
        scalar = _scalar_verdict(monkeypatch, p, m)
        assert not (quick and not scalar), (ratio, outer)
        refused += scalar
        caught += quick
    assert caught == refused
    if material != "fung":  # (Fung's stress overflows on the way: SolverErrors, not refusals)
        assert refused >= 5  # the set does test refusals
