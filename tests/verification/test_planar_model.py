"""Verification of the planar finite-element model (docs/planar.md).

Independent references: the axisymmetric model (:func:`morphowound.simulate`, a different
discretisation: Chebyshev collocation in R0 with Radau IIA in time) for a circle; the
small-strain solution of an elliptical hole under far-field tension (Inglis); symmetry.

Tolerances come from the convergence study of docs/planar.md (wedge of a circle, tol the
local error tolerance of the time steps): the error in a(t) is dominated by the time
steps at tol = 1e-4 mm (2.7e-4 mm at day 0.5, 4.4e-4 mm at day 0.05, falling as
tol^(2/3): 6.7e-5 mm at day 0.5 at tol = 1e-5), and by the mesh at tol = 1e-6 (at most
1.8e-4 mm at h = 1, 2.2e-5 mm at h = 0.5 over days 0-25, checkerboard wedges).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from planar_shapes import ellipse_disc_and_rotated

import morphowound as mw
from morphowound.planar.geometry import Ellipse, build_mesh
from morphowound.planar.model import simulate_planar


@pytest.fixture(scope="module")
def axisymmetric() -> mw.Result:
    return mw.simulate(mw.parameters(), until=25.0, times=[0.05, 0.5, 2.0, 3.0, 5.0, 8.0, 11.0,
                                                          14.0, 18.0, 25.0])


def _at(res: mw.Result, t: float, name: str = "wound_radius") -> float:
    i = int(np.argmin(np.abs(res.times - t)))
    assert abs(res.times[i] - t) < 1e-9
    return float(getattr(res, name)[i])


def test_wedge_circle_reproduces_recoil_and_early_contraction(axisymmetric) -> None:
    """The coarse wedge (h = 1 mm, 384 elements in the disc, tol 1e-4 mm) follows the
    axisymmetric a(t) through the recoil and the start of contraction within 1e-3 mm
    (observed 2.7e-4 mm at day 0.5, the time-step error of tol = 1e-4)."""
    res = simulate_planar(mw.parameters(), "circle:4", until=3.0, times=[0.05, 0.5, 2.0, 3.0],
                          mesh_size=1.0, wedge=64, throw=True)
    for t, a in zip(res.times, res.equivalent_radius, strict=True):
        assert a == pytest.approx(_at(axisymmetric, t), abs=1e-3)
    # lambda too: the axial condition (Eq 29j) through the area integral of P_zz
    for t, lam in zip(res.times, res.axial_stretch, strict=True):
        assert lam == pytest.approx(_at(axisymmetric, t, "axial_stretch"), abs=1e-4)


def test_weak_equations_and_edge_traction() -> None:
    """At a converged step the residual of every equation is at the solver's tolerance;
    the edge's normal stress (nodal projection) approaches f a H, and det F approaches
    det G, as the mesh is refined (weakly imposed: discretisation error)."""
    errs = []
    for h in (1.0, 0.5):
        res = simulate_planar(mw.parameters(), "circle:4", until=4.0, times=[4.0],
                              mesh_size=h, wedge=64, throw=True)
        fe, st = res.fe, res.states[-1]
        assert fe is not None
        T = fe.cauchy(st)
        nodal = fe.project(np.stack([T["T_rr"], T["T_tt"]]))
        a = res.equivalent_radius[-1]
        fc = mw.parameters().f * a * (4.0 - 2.0) / (14.0 - 2.0)
        errs.append((float(np.max(np.abs(nodal[0, fe.wound_nodes] - fc))),
                     float(np.max(np.abs(T["J"] / T["g"] - 1.0)))))
    assert errs[1][0] < errs[0][0] and errs[1][0] < 2e-3  # MPa, against f a H ~ 0.05 MPa
    assert errs[1][1] < errs[0][1] and errs[1][1] < 1e-3


def test_rotated_ellipse_swaps_its_semi_axes_and_quadrant_equals_disc() -> None:
    """The disc mesh of an ellipse 4 x 2 turned by 90 degrees gives the semi-axes swapped,
    and the quadrant with symmetry conditions gives the disc's answer, both to the
    solver's tolerance (Newton steps < 1e-8 mm)."""
    p = mw.parameters()
    ref = mw.solve_reference_state(p)
    kw = {"until": 2.5, "times": [0.5, 2.5], "mesh_size": 1.5, "throw": True}
    full, rotated = ellipse_disc_and_rotated(ref, 1.5)
    a = simulate_planar(p, "ellipse:4,2", mesh=full, **kw)
    b = simulate_planar(p, "ellipse:4,2", mesh=rotated, **kw)
    q = simulate_planar(p, "ellipse:4,2", quarter=True, **kw)
    np.testing.assert_allclose(b.semi_axes, a.semi_axes[:, ::-1], atol=1e-7)
    np.testing.assert_allclose(b.area, a.area, rtol=1e-8)
    np.testing.assert_allclose(q.semi_axes, a.semi_axes, atol=1e-7)
    # the disc's answer is symmetric itself: its edge is symmetric about both axes
    pts = a.outlines[-1]
    assert np.max(pts[0]) == pytest.approx(-np.min(pts[0]), abs=1e-7)
    assert np.max(pts[1]) == pytest.approx(-np.min(pts[1]), abs=1e-7)


def test_elliptical_hole_opening_matches_inglis() -> None:
    """A traction-free elliptical hole (semi-axes 1 and 0.5 mm) in a neo-Hookean disc of
    radius 19.4 mm under a small normal tension S at the rim, plane strain (lambda held
    at 1), no growth: the semi-axes grow by S b / (2 mu) and S a / (2 mu) (Inglis 1913
    in plane strain, incompressible: 2 S b / E' with E' = 4 mu), times the finite-disc
    factor B^2 / (B^2 - a b) of the circle's Lame solution. Relative agreement within
    2e-2 (the finite disc beyond that factor ~(a/B)^2 and the S/mu = 1e-3 nonlinearity)."""
    from morphowound.growth import MechanosensitiveGrowth
    from morphowound.materials import NeoHookean
    from morphowound.planar.mechanics import Constitutive
    from morphowound.planar.solver import Loads, PlanarFE, State

    mu, S, B0, ea, eb = 0.2, 2e-4, 19.4, 1.0, 0.5
    pm = build_mesh(Ellipse(ea, eb), B0, 0.1)
    fe = PlanarFE(pm, Constitutive(NeoHookean(mu=mu)),
                  MechanosensitiveGrowth(k=0.0, m=0.0, n=0.0, T_res=0.0),
                  q=1e-6, f=0.0, T_res=S, eta=0.0, lambda_1=1.0)
    start = State(0.0, np.zeros(fe.nu), np.full(fe.np_, mu), 1.0, np.zeros((3, fe.nn)))
    X = np.stack([fe.Xn[0], fe.Xn[1]], axis=1).ravel()
    dt = 1e6  # quasi-static: the drag q/dt is negligible
    st, _it = fe.solve_step(start, dt, -(X + start.U) / dt, np.zeros((3, fe.nn)), 1.0 / dt,
                            Loads(axial="stretch", lam_hold=1.0), tol=1e-12)
    pts = fe.wound_points(st.U)
    da, db = float(np.max(pts[0])) - ea, float(np.max(pts[1])) - eb
    factor = B0**2 / (B0**2 - ea * eb)
    assert da == pytest.approx(S * eb / (2 * mu) * factor, rel=2e-2)
    assert db == pytest.approx(S * ea / (2 * mu) * factor, rel=2e-2)
    assert math.isclose(st.lam, 1.0)


@pytest.mark.slow
def test_wedge_mesh_convergence_against_axisymmetric(axisymmetric) -> None:
    """The convergence study of docs/planar.md: on the wedge, tol = 1e-6 mm, the error in
    a(t) at days 0.5, 2, 14, 25 is at most 2.5e-4 mm at h = 1 and 5e-5 mm at h = 0.5
    (observed 1.8e-4 and 2.2e-5: order 3.0 at day 25, 2.6 at day 0.5)."""
    for h, bound in ((1.0, 2.5e-4), (0.5, 5e-5)):
        res = simulate_planar(mw.parameters(), "circle:4", times=[0.5, 2.0, 14.0, 25.0],
                              mesh_size=h, wedge=64, tol=1e-6, throw=True)
        err = [abs(a - _at(axisymmetric, t)) for t, a in
               zip(res.times, res.equivalent_radius, strict=True)]
        assert max(err) < bound, (h, err)


@pytest.mark.slow
def test_default_wedge_run_meets_the_target(axisymmetric) -> None:
    """The defaults (h = 0.5 mm, tol 1e-4 mm): a(t) within 2e-3 mm at every output of
    the 25 days (observed 4.4e-4 mm at most, at day 0.05)."""
    res = simulate_planar(mw.parameters(), "circle:4", times=list(axisymmetric.times),
                          wedge=64, throw=True)
    for t, a in zip(res.times, res.equivalent_radius, strict=True):
        assert a == pytest.approx(_at(axisymmetric, t), abs=2e-3)


@pytest.mark.slow
def test_wedge_edge_stresses_match_axisymmetric() -> None:
    """The stresses at the wound edge (nodal L2 projection) of the default wedge against
    the axisymmetric model's at the edge, days 5, 14 and 25: T_tt within 1e-3 MPa and
    T_rr within 3e-3 MPa (observed 5.3e-4 and 1.4e-3 at h = 0.5; 5.8e-3 and 2.2e-2 at
    h = 1: the traction is imposed weakly and the projection converges with the mesh)."""
    times = [5.0, 14.0, 25.0]
    ax = mw.simulate(mw.parameters(), until=25.0, times=times)
    res = simulate_planar(mw.parameters(), "circle:4", times=times, wedge=64, throw=True)
    fe = res.fe
    assert fe is not None
    for i, _t in enumerate(res.times):
        T = fe.cauchy(res.states[i])
        nodal = fe.project(np.stack([T["T_rr"], T["T_tt"]]))[:, fe.wound_nodes].mean(axis=1)
        assert nodal[1] == pytest.approx(ax.T_tt[i, 0], abs=1e-3)
        assert nodal[0] == pytest.approx(ax.T_rr[i, 0], abs=3e-3)


def test_load_window_matches_axisymmetric() -> None:
    """A load window (N_z = 10 N on days [1, 2), Sec 3.6.2) on the coarse wedge: lambda
    within 1e-4 and a within 1e-3 mm of the axisymmetric run with the same protocol
    (observed 2e-5 and 4e-4 mm at h = 1)."""
    pr = mw.Protocol((mw.AxialCondition("load", value=10.0, start=1.0, end=2.0),))
    times = [1.0, 1.5, 2.0, 2.5]
    ax = mw.simulate(mw.parameters(), pr, until=2.5, times=times)
    res = simulate_planar(mw.parameters(), "circle:4", pr, until=2.5, times=times, wedge=64,
                          mesh_size=1.0, throw=True)
    np.testing.assert_allclose(res.axial_stretch, ax.axial_stretch, atol=1e-4)
    np.testing.assert_allclose(res.equivalent_radius, ax.wound_radius, atol=1e-3)
    np.testing.assert_allclose(res.thickness, ax.thickness, atol=1e-5)


@pytest.mark.slow
def test_quadrant_circle_stays_a_circle_to_day_13(axisymmetric) -> None:
    """On the quadrant (modes 2, 4, 6, ... free) at the defaults the circle follows the
    axisymmetric a(t) to day 13 within 1e-3 mm (observed 2.7e-4 mm at day 0.5, the
    time-step error of tol = 1e-4 as on the wedge), and its edge keeps no Fourier mode
    n = 2 ... 12 above 1e-8 mm: the checkerboard mesh seeds none of them (the former
    pattern seeded cos 4 theta, 2e-4 mm by day 8; docs/planar.md)."""
    times = [0.5, 2.0, 5.0, 8.0, 11.0]
    res = simulate_planar(mw.parameters(), "circle:4", until=13.0, times=[*times, 13.0],
                          throw=True)
    for t, a in zip(res.times[:-1], res.equivalent_radius[:-1], strict=True):
        assert a == pytest.approx(_at(axisymmetric, t), abs=1e-3)
    fe = res.fe
    assert fe is not None
    d = fe.wound_nodes
    th = np.arctan2(fe.Xn[1, d], fe.Xn[0, d])
    st = res.states[-1]
    r = np.hypot(fe.Xn[0, d] + st.U[2 * d], fe.Xn[1, d] + st.U[2 * d + 1])
    modes = np.arange(2, 4 * (fe.pm.n_angular // 4) + 1, 2)
    basis = np.column_stack([np.ones_like(th)] + [np.cos(n * th) for n in modes])
    c = np.linalg.lstsq(basis, r, rcond=None)[0][1:]
    assert np.max(np.abs(c[modes <= 12])) < 1e-8


def test_linear_rates_after_the_recoil_and_without_growth() -> None:
    """The linearisations of morphowound.planar.linear on a coarse quadrant at day 1 (after
    the recoil, hoop tension at the edge, no growth yet): every frozen-growth relaxation
    rate is negative (the recoiled state is stable, as mw.stability finds at every mode);
    with a growth law of zero rates the growth dynamics are exactly zero; a bad output
    index names the parameter."""
    from morphowound.errors import ParameterError
    from morphowound.growth import MechanosensitiveGrowth
    from morphowound.planar.linear import growth_rates, relaxation_rates

    res = simulate_planar(mw.parameters(), "circle:4", until=1.0, times=[1.0], mesh_size=1.5,
                          wedge=8, throw=True)
    rates = relaxation_rates(res, k=4)
    assert len(rates) == 4 and all(r.rate < 0 for r in rates)
    assert {r.mode % 4 for r in rates} == {0}  # the 1/8 wedge admits n = 0, 4, 8, ...
    none = MechanosensitiveGrowth(k=0.0, m=0.0, n=0.0, T_res=0.0)
    quiet = simulate_planar(mw.parameters(), "circle:4", until=1.0, times=[1.0], mesh_size=1.5,
                            wedge=8, growth=none, throw=True)
    assert max(abs(r.rate) for r in growth_rates(quiet, k=3)) < 1e-12
    with pytest.raises(ParameterError) as err:
        relaxation_rates(res, 5)
    assert err.value.name == "i"


@pytest.mark.slow
def test_quadrant_circle_ovalises_where_the_stability_analysis_says() -> None:
    """The frozen-growth relaxation rate of the planar n = 2 mode changes sign between days
    13 and 14 (observed -0.09/day at day 13, -0.005 at 13.5, +0.09 at 14 at the default
    mesh), where the independent stability analysis of the axisymmetric state (spectral in
    r, modes exact) puts the onset of n = 2 (13.53 days); the modes 4-12 stay stable."""
    from morphowound.planar.linear import relaxation_rates

    res = simulate_planar(mw.parameters(), "circle:4", until=14.0, times=[13.0, 14.0],
                          throw=True)
    before, after = relaxation_rates(res, 0, k=4), relaxation_rates(res, 1, k=4)
    assert before[0].mode == 2 and before[0].rate < 0
    assert after[0].mode == 2 and after[0].rate > 0
    assert all(r.rate < -1.0 for r in after[1:] if r.mode >= 4)
    run = mw.simulate(mw.parameters(), until=16.0, times=list(np.linspace(12.0, 16.0, 41)))
    onset = float(mw.stability(run, modes="2:12")["onset_time"])
    assert 13.0 < onset < 14.0
