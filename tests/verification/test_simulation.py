"""Verification of the healing solver: identities, limits and convergence (docs/model.md §3, §4)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C

import morphowound as mw
from morphowound.simulation import tail_tolerance


@pytest.fixture(scope="module")
def default_run() -> mw.Result:
    return mw.simulate(mw.parameters(), times=[0.5, 2.0, 5.0, 14.0, 25.0])


@pytest.fixture(scope="module")
def fine_run() -> mw.Result:
    """The default run on a 32-node grid with epsilon = 0.003 mm (fields to ~1e-10): the
    independent Chebyshev fit below differentiates r, which amplifies the fields' own
    interpolation error by ~1/epsilon; the default grid is tuned to a(t) (1e-6 mm), not
    to a derivative at 1e-7."""
    return mw.simulate(mw.parameters(), times=[0.5, 2.0, 5.0, 14.0, 25.0], nodes=32,
                       cluster=0.003)


def _derivative(grid, values):
    """dv/dR0 from a Chebyshev fit in the grid's own coordinate xi (independent of Q)."""
    xi = grid.xi_of(grid.R0)
    coef = C.chebfit(xi, values, grid.n - 1)
    dxi = np.gradient(xi, grid.R0, edge_order=2)  # only used as a check on the map below
    x0, x1, eps = grid._x
    dxi_dR = 2.0 / ((x1 - x0) * (grid.R0 - grid.A0 + eps))
    assert np.allclose(dxi[1:-1], dxi_dR[1:-1], rtol=0.2)
    return C.chebval(xi, C.chebder(coef)) * dxi_dR


def test_boundary_conditions_met_at_every_output_time(default_run):
    res = default_run
    ref = res.reference
    # Eq 29h (inner): T_rr(A0) = f a H; (outer): T_rr(B0) = T_res. Imposed through a linear
    # solve, so met to round-off of O(1e-15 * condition number): 1e-12 MPa.
    assert np.allclose(res.T_rr[:, 0], res.contraction_stress, atol=1e-12, rtol=0)
    assert np.allclose(res.T_rr[:, -1], ref.T_res, atol=1e-12, rtol=0)
    # Eq 29j with the spring eta (1 - lambda): the axial load computed from the stress.
    eta = res.params.eta
    assert np.allclose(res.axial_load, eta * (1 - res.axial_stretch), atol=1e-10, rtol=0)


def test_incompressibility_and_volume_identities(fine_run):
    res = fine_run
    L0 = res.reference.L0
    for i in range(res.times.size):
        grid = res.grid(i)
        assert np.array_equal(grid.R0, res.R0[i])
        g = res.gamma_r[i] * res.gamma_theta[i] * res.gamma_z[i]
        lam = res.axial_stretch[i]
        r = res.r[i]
        # Eq 29a (det A = 1): dr/dR0 = g R0 / (lambda r), with dr/dR0 from an independent fit.
        drdR = _derivative(grid, r)
        assert np.allclose(drdR, g * grid.R0 / (lam * r), rtol=1e-7)
        # Volume: the current annulus pi (b^2 - a^2) l holds the grown volume 2 pi L0 int g R0.
        current = np.pi * (r[-1] ** 2 - r[0] ** 2) * lam * L0
        assert current == pytest.approx(res.tissue_volume[i], rel=1e-12)


def test_radial_balance_with_drag_holds_in_the_interior():
    """Eq 29b checked pointwise with dr/dt from a centred difference in time (independent)."""
    p = mw.parameters()
    t, dt = 6.0, 1e-3
    res = mw.simulate(p, times=[t - dt, t, t + dt], rtol=1e-11, atol=1e-13)
    i = 1
    grid = res.grid(i)
    g = res.gamma_r[i] * res.gamma_theta[i] * res.gamma_z[i]
    lam, r = res.axial_stretch[i], res.r[i]
    drdt = (res.r[2] - res.r[0]) / (2 * dt)  # O(dt^2) ~ 1e-6 relative
    lhs = _derivative(grid, res.T_rr[i])
    rhs = g * grid.R0 / (lam * r) * ((res.T_tt[i] - res.T_rr[i]) / r + p.q * drdt)
    drag = g * grid.R0 / (lam * r) * p.q * drdt
    assert np.max(np.abs(drag)) > 1e-4  # the drag term is not negligible here
    assert np.allclose(lhs, rhs, atol=1e-6 * np.max(np.abs(rhs)))


def test_recoil_relaxes_exactly_to_the_recoiled_state():
    """No contraction, no growth, no axial load: the cut relaxes to S2 (docs/model.md §4)."""
    p = mw.parameters(f=0.0, k=0.0, m=0.0, n=0.0, axial="free")
    res = mw.simulate(p, until=20.0, times=[20.0], rtol=1e-10, atol=1e-12)
    ref = res.reference
    # relaxation rate ~3 per day: e^{-60} is far below the 1e-9 tolerance
    assert res.wound_radius[-1] == pytest.approx(p.a_R, abs=1e-9)
    assert res.axial_stretch[-1] == pytest.approx(ref.lambda_2, abs=1e-9)
    assert res.outer_radius[-1] == pytest.approx(ref.b_R, abs=1e-8)


def test_recoiled_start_is_an_equilibrium():
    p = mw.parameters(f=0.0, k=0.0, m=0.0, n=0.0, axial="free", start="recoiled")
    # 32 nodes: the discrete equilibrium meets the closed-form a_R to ~1e-12 (the default
    # 20-node grid, tuned to 1e-6 mm, to 8e-9)
    res = mw.simulate(p, until=3.0, times=[0.0, 3.0], nodes=32)
    assert res.wound_radius == pytest.approx([p.a_R, p.a_R], abs=1e-10)


def test_spring_intact_keeps_the_intact_skin_in_equilibrium():
    """With the spring about S1 the uncut state is exact: no drift before the cut matters."""
    p = mw.parameters(axial="spring_intact")
    res = mw.simulate(p, until=0.5, times=[0.0])
    lam1 = res.reference.lambda_1
    assert res.axial_load[0] == pytest.approx(0.0, abs=1e-9)
    assert res.axial_stretch[0] == pytest.approx(lam1, rel=1e-15)


def test_spatial_convergence_is_exponential():
    """Fixed grids of 12, 16, 20 nodes: the error falls geometrically (docs/numerics.md)."""
    p = mw.parameters()
    kw = dict(times=[25.0], rtol=1e-11, atol=1e-13, resolution="fixed")
    ref = mw.simulate(p, nodes=64, **kw).wound_radius[-1]
    errs = [abs(mw.simulate(p, nodes=n, **kw).wound_radius[-1] - ref) for n in (12, 16, 20)]
    # measured 3.4e-5, 1.5e-7, 8.2e-10: a factor > 100 per 4 nodes, i.e. rate > 3 per node
    assert errs[0] > 30 * errs[1] > 900 * errs[2]
    rate = (np.log(errs[0]) - np.log(errs[2])) / 8.0
    assert rate > np.log(3.0)
    # the default (adaptive) resolution is converged to round-off of the time integration
    assert abs(mw.simulate(p, times=[25.0], rtol=1e-11, atol=1e-13).wound_radius[-1] - ref) < 1e-10


def test_time_error_is_proportional_to_tolerance_and_default_is_within_1e_6_mm():
    p = mw.parameters()
    ref = mw.simulate(p, times=[25.0], rtol=1e-11, atol=1e-13).wound_radius[-1]
    # the time error alone: every run on one fixed grid (the adaptive one follows rtol)
    grid = dict(times=[25.0], nodes=32, resolution="fixed")
    same_grid = mw.simulate(p, rtol=1e-11, atol=1e-13, **grid).wound_radius[-1]
    e5 = abs(mw.simulate(p, rtol=1e-5, atol=1e-7, **grid).wound_radius[-1] - same_grid)
    e7 = abs(mw.simulate(p, rtol=1e-7, atol=1e-9, **grid).wound_radius[-1] - same_grid)
    order = np.log10(e5 / e7) / 2.0  # error ~ rtol^order
    assert 0.6 < order < 1.4
    assert mw.simulate(p, times=[25.0]).wound_radius[-1] == pytest.approx(ref, abs=1e-6)


@pytest.mark.parametrize("case", [dict(k=0.8, f=0.3), dict(k=0.1, f=0.5)])
def test_default_resolution_holds_for_strongly_closing_wounds(case):
    """Growth concentrates in a micrometre layer (docs/model.md §17); the default grid copes."""
    p = mw.parameters(**case)
    fine = mw.simulate(p, times=[25.0], nodes=96, cluster=1e-3, rtol=1e-10, atol=1e-12)
    default = mw.simulate(p, times=[25.0])
    assert default.wound_radius[-1] == pytest.approx(fine.wound_radius[-1], abs=1e-6)


def test_quasi_static_limit_of_vanishing_drag():
    p = mw.parameters()
    kw = dict(times=[25.0], rtol=1e-10, atol=1e-12)
    a0 = mw.simulate(p.with_values(q=0.0), **kw).wound_radius[-1]
    d1 = mw.simulate(p.with_values(q=2e-4), **kw).wound_radius[-1] - a0
    d2 = mw.simulate(p.with_values(q=1e-4), **kw).wound_radius[-1] - a0
    # the drag correction is O(q): halving q halves the gap (to 10 %)
    assert d1 / d2 == pytest.approx(2.0, rel=0.1)


def test_batch_rates_equal_single_rates():
    """A leading sample axis (states and parameter rows) gives the rates of one at a time."""
    from morphowound import kernels
    from morphowound.lawgen import kernel_laws
    from morphowound.protocols import Segment
    from morphowound.simulation import _setup

    setup = _setup(mw.parameters(), None, None, "compiled", "radau", 1e-6, 1e-8, 25.0, None)
    laws = kernel_laws(setup.material, setup.law)
    K = kernels.module()
    grid = mw.grid.Grid(32, setup.reference.A0, setup.reference.B0, 0.003)
    n = grid.n
    rng = np.random.default_rng(1)
    ys = np.concatenate([0.05 * rng.standard_normal((3, 3 * n)),
                         np.array([[3.0, 0.94], [2.5, 0.95], [1.8, 0.93]])], axis=1)
    ts = np.array([8.0, 8.5, 9.0])
    seg = Segment(2.0, 14.0, contraction=(-1 / 6, 1 / 12), growth=True)
    P3 = np.repeat(setup.P, 3, axis=0)
    P3[1, K.P_LAW + laws.fields.index(("growth", "k"))] = 0.3  # another growth rate in one

    def rates(P, Y, T):
        out = np.empty_like(Y)
        K.evaluate(T, Y, setup.model(seg, grid, P), out, np.empty((len(Y), 4, n)))
        return out

    batch = rates(P3, ys, ts)
    single = np.array([rates(P3[i:i + 1], ys[i:i + 1], ts[i:i + 1])[0] for i in range(3)])
    assert np.allclose(batch, single, rtol=1e-12, atol=1e-14)
    shared = rates(setup.P, ys, ts)
    assert np.array_equal(shared[[0, 2]], batch[[0, 2]])
    assert not np.allclose(shared[1], batch[1])  # the per-sample row is used


def test_failure_is_reported_with_time_and_state():
    """An extreme case outrunning a fixed coarse grid ends with a message naming time and state."""
    p = mw.parameters(f=1.3, k=2.0, m=0.5)
    kw = dict(until=25.0, nodes=16, resolution="fixed")
    res = mw.simulate(p, throw=False, **kw)
    assert res.status is mw.Status.FAILED
    assert "t = " in res.message and "a = " in res.message
    assert res.times.size > 0 and np.all(np.isfinite(res.wound_radius))
    with pytest.raises(mw.SolverError) as info:
        mw.simulate(p, **kw)
    assert info.value.result is not None and str(info.value) == res.message


def test_adaptive_resolution_refines_until_the_tail_is_small():
    """The same extreme case: the adaptive grid clusters below the edge layer and succeeds
    (to day 11: on day 11.47 gamma_r at the edge reaches 1000, the physical domain's bound,
    tests/verification/test_physical_domain.py)."""
    p = mw.parameters(f=1.3, k=2.0, m=0.5)
    res = mw.simulate(p, times=[11.0], until=11.0, nodes=16)
    history = res.solver["resolution"]
    assert len(history) > 1 and history[-1]["tail"] <= tail_tolerance(1e-6)
    assert history[-1]["cluster_mm"] < history[0]["cluster_mm"]
    assert res.success
    # an independent, much finer fixed grid agrees to the tolerance of the time integration
    fine = mw.simulate(p, times=[11.0], until=11.0, nodes=160,
                       cluster=history[-1]["cluster_mm"] / 3,
                       resolution="fixed", rtol=1e-8, atol=1e-10)
    assert res.wound_radius[-1] == pytest.approx(fine.wound_radius[-1], abs=1e-6)


def test_protocol_without_steps_stays_in_the_recoiled_state():
    p = mw.parameters(axial="free")
    res = mw.simulate(p.with_values(start="recoiled"), until=2.0, times=[2.0], nodes=32)
    assert res.wound_radius[-1] == pytest.approx(p.a_R, abs=1e-10)


def test_a_run_out_of_time_before_its_grid_is_resolved_fails_by_the_limit():
    """q = 1000 needs the finest grid; with a time limit already passed when its first,
    coarse attempt ends, the run fails by the limit instead of accepting the unresolved
    grid (which made the outcome depend on the machine's speed: a CI run under load
    reported success)."""
    res = mw.simulate(mw.parameters(q=1000.0), until=5.0, times=[5.0], throw=False,
                      time_limit=1e-6)
    assert res.status is mw.Status.FAILED and "time limit" in res.message
