"""Verification of the paper's own method (Sec 3.1): solve_bvp + forward Euler.

Default run of this file: about 20 s (one 25-day run at the defaults is about 10 s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import simpson

import morphowound as mw
from morphowound.errors import ParameterError
from morphowound.paper_method import PaperSolution, simulate_paper

BVP_TOL = 1e-8
DRAG_RATE = 3.0  # recoil relaxation rate [day^-1] (docs/model.md §14; fitted ~3.05 below)


@pytest.fixture(scope="module")
def default_run() -> PaperSolution:
    return simulate_paper(mw.parameters(), until=6.0, times=[0.0, 0.05, 1.0, 2.0, 3.0, 6.0])


def test_intact_start_is_the_intact_skin(default_run: PaperSolution) -> None:
    ref = mw.solve_reference_state(mw.parameters())
    assert default_run.t[0] == 0.0
    assert default_run.wound_radius[0] == pytest.approx(ref.A, rel=1e-14)
    assert default_run.axial_stretch[0] == pytest.approx(ref.lambda_1, rel=1e-14)
    np.testing.assert_allclose(default_run.r[0], ref.stretch * default_run.R0, rtol=1e-14)
    np.testing.assert_allclose(default_run.T_tt[0], ref.T_res, rtol=1e-12)
    np.testing.assert_allclose(default_run.T_zz[0], 0.0, atol=1e-14)
    np.testing.assert_array_equal(default_run.gamma[0], 1.0)
    assert np.diff(default_run.R0).max() <= 0.1 + 1e-12
    assert default_run.R0[[0, -1]] == pytest.approx([ref.A0, ref.B0], rel=1e-14)


def test_recoil_relaxes_to_the_reference_state() -> None:
    """f = 0, no growth, N_z = 0: the recoil ends at S2 (a_R, lambda_2, b_R) of docs/model.md §4.

    The drag relaxes the state at rate ~3/day; backward Euler damps by (1 + 3 dt)
    per step, slightly slower than exp(-3 dt). From the initial offset
    |A - a_R| = 0.4 mm the expected residual at t = 5 is 0.4 (1.15)^-100 ~ 3e-7 mm;
    the BVP and reference-state errors are ~1e-8. We allow 5x that envelope.
    """
    p = mw.parameters(f=0.0, k=0.0, m=0.0, n=0.0, axial="free")
    ref = mw.solve_reference_state(p)
    dt, until = 0.05, 5.0
    sol = simulate_paper(p, until=until, dt=dt, times=[3.0, 4.0, until])
    decay = (1.0 + DRAG_RATE * dt) ** (-until / dt)
    err_a = sol.wound_radius - ref.a_R
    err_lam = sol.axial_stretch - ref.lambda_2
    assert abs(err_a[-1]) < 5 * abs(ref.A - ref.a_R) * decay + 1e-7
    assert abs(err_lam[-1]) < 5 * abs(ref.lambda_1 - ref.lambda_2) * decay + 1e-8
    assert abs(sol.outer_radius[-1] - ref.b_R) < 5 * abs(ref.B - ref.b_R) * decay + 1e-7
    rate = math.log(err_a[0] / err_a[1])  # over one day
    assert 2.5 < rate < 3.5


def test_recoiled_start_is_the_recoiled_equilibrium() -> None:
    p = mw.parameters(start="recoiled", axial="free")
    ref = mw.solve_reference_state(p)
    sol = simulate_paper(p, until=1.0, times=[0.0, 1.0])
    np.testing.assert_allclose(sol.wound_radius, ref.a_R, atol=1e-8)
    np.testing.assert_allclose(sol.axial_stretch, ref.lambda_2, atol=1e-8)
    np.testing.assert_allclose(sol.outer_radius, ref.b_R, atol=1e-8)


@pytest.mark.parametrize("eq30b", [False, True])
def test_boundary_conditions_at_output_times(default_run: PaperSolution, eq30b: bool) -> None:
    p = mw.parameters()
    ref = mw.solve_reference_state(p)
    sol = default_run if not eq30b else simulate_paper(
        p, until=3.0, times=[0.05, 1.0, 3.0], paper_eq30b=True
    )
    steps = sol.t > 0  # t = 0 is the intact skin, before the cut
    a, lam = sol.wound_radius[steps], sol.axial_stretch[steps]
    # Eq 28 written out: H = 0 before t_c, (t - t_c)/(t_m - t_c) between, 1 after t_m
    pull = p.f * np.clip((sol.t[steps] - p.t_c) / (p.t_m - p.t_c), 0.0, 1.0)
    np.testing.assert_allclose(sol.r[steps, 0], a, atol=BVP_TOL)
    np.testing.assert_allclose(sol.T_rr[steps, 0], pull * a, atol=BVP_TOL)
    np.testing.assert_allclose(sol.T_rr[steps, -1], ref.T_res, atol=BVP_TOL)
    np.testing.assert_allclose(sol.axial_integral[steps, 0], 0.0, atol=BVP_TOL)
    target = p.eta * (1.0 - lam) / (2 * np.pi) * (1.0 if eq30b else lam)
    np.testing.assert_allclose(sol.axial_integral[steps, -1], target, atol=BVP_TOL)


def test_fields_satisfy_eq29a_and_eq30a(default_run: PaperSolution) -> None:
    """r^2 = a^2 + (2/lambda) int g R dR and I(B0) = int g T_zz R dR, by Simpson on the mesh."""
    sol, R0 = default_run, default_run.R0
    g = sol.gamma.prod(axis=1)
    for i in range(1, sol.t.size):
        r2 = sol.wound_radius[i] ** 2 + 2 / sol.axial_stretch[i] * simpson(g[i] * R0, x=R0)
        assert r2 == pytest.approx(sol.r[i, -1] ** 2, rel=1e-6)
        integral = simpson(g[i] * sol.T_zz[i] * R0, x=R0)
        assert integral == pytest.approx(sol.axial_integral[i, -1], abs=1e-5)


def test_first_order_in_dt() -> None:
    """a(6) with contraction from t_c = 2 and growth on: error ratio ~2 per halving of dt."""
    p = mw.parameters()
    a = {
        dt: simulate_paper(p, until=6.0, dt=dt, times=[6.0]).wound_radius[-1]
        for dt in (0.1, 0.05, 0.025)
    }
    extrapolated = 2 * a[0.025] - a[0.05]  # Richardson, first order
    order = math.log2((a[0.1] - extrapolated) / (a[0.05] - extrapolated))
    assert 0.8 <= order <= 1.2


def test_default_wound_radius_at_day_25() -> None:
    """k = 0.2, m = n = 0.1: a(25) in 1.508-1.520 mm (docs/model.md §16)."""
    sol = simulate_paper(mw.parameters(), times=[25.0])
    assert sol.t.tolist() == [25.0]
    assert 1.508 <= sol.wound_radius[-1] <= 1.520
    assert sol.nsteps == 500


@pytest.mark.slow
def test_printed_eq30b_changes_a25_slightly() -> None:
    """docs/model.md §13: the printed Eq 30b moves a(25) by about 2.5e-5 mm."""
    p = mw.parameters()
    a = [simulate_paper(p, times=[25.0], paper_eq30b=b).wound_radius[-1] for b in (False, True)]
    assert 1e-5 < abs(a[1] - a[0]) < 5e-5


@pytest.mark.parametrize(
    "kwargs",
    [dict(until=1.01), dict(times=[0.03]), dict(times=[30.0]), dict(dt=0.0), dict(dx=-1.0)],
)
def test_rejects_bad_steps(kwargs: dict[str, float]) -> None:
    options = dict(kwargs)
    until = options.pop("until", 1.0)
    with pytest.raises(ParameterError):
        simulate_paper(mw.parameters(), until=until, **options)
