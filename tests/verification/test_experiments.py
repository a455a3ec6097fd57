"""Remodelling, rewounding and load windows (Secs 3.5-3.6; docs/model.md §9-§11).

Each check is against something independent of the solver: the closed-form steady
state of Eqs 36-37, the volume of the annulus a cut removes, the conservation laws
of the halted tissue, the boundary conditions each segment imposes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial import chebyshev as C

import morphowound as mw
from morphowound import closed_forms as cf
from morphowound.protocols import Protocol


def _derivative(grid, values):
    """dv/dR0 by Chebyshev differentiation in the grid coordinate (independent of Q)."""
    xi = grid.xi_of(grid.R0)
    x0, x1, eps = grid._x
    coef = C.chebfit(xi, values, grid.n - 1)
    return C.chebval(xi, C.chebder(coef)) * 2.0 / ((x1 - x0) * (grid.R0 - grid.A0 + eps))


@pytest.fixture(scope="module", params=["paper", "equilibrium"])
def remodelled(request):
    p = mw.parameters(remodel=request.param)
    times = np.concatenate([[24.0, 25.0], np.arange(26.0, 401.0, 1.0)])
    # 32 nodes: the closed form is checked through Chebyshev differentiation of r, which
    # needs the fields to ~1e-9 (the default grid is tuned to a(t), 1e-6 mm)
    return request.param, mw.simulate(p, Protocol((mw.Halt(25.0),)), until=400.0, times=times,
                                      nodes=32)


def test_remodelling_converges_to_the_closed_form_steady_state(remodelled):
    """Eqs 36-37 with the run's own fixed deformation r(R0), lambda at day 400."""
    _, res = remodelled
    i = -1
    grid = res.grid(i)
    r, lam = res.r[i], res.axial_stretch[i]
    gr, gt, gz = cf.remodelled_growth(grid.R0, r, _derivative(grid, r), lam, res.reference.T_res,
                                      res.params.mu)
    # docs/model.md §14: the reference computation met the closed form to 1e-7 at day 400; the
    # residual rates then are ~1e-7 of those at the halt. Chebyshev differentiation of r
    # adds ~1e-9.
    np.testing.assert_allclose(res.gamma_r[i], gr, rtol=1e-6)
    np.testing.assert_allclose(res.gamma_theta[i], gt, rtol=1e-6)
    np.testing.assert_allclose(res.gamma_z[i], gz, rtol=1e-6)
    # and the stress has relaxed to T* = diag(T_res, T_res, 0)
    T_res = res.reference.T_res
    assert np.max(np.abs(res.T_rr[i] - T_res)) < 1e-6
    assert np.max(np.abs(res.T_tt[i] - T_res)) < 1e-6
    assert np.max(np.abs(res.T_zz[i])) < 1e-6


def test_halted_tissue_keeps_its_edges_and_volume(remodelled):
    mode, res = remodelled
    k = int(np.searchsorted(res.times, 25.0))
    after = slice(k, None)
    for name in ("wound_radius", "outer_radius", "axial_stretch"):
        v = getattr(res, name)[after]
        # Eq 31: held to the round-off of r = sqrt(a^2 + 2 J / lambda) over 375 days
        assert np.max(np.abs(v - v[0])) < 1e-9 * max(1.0, abs(v[0])), name
    # incompressible tissue with both edges and lambda fixed: no net growth (Eq 32f)
    vol = res.tissue_volume[after]
    assert np.max(np.abs(vol - vol[0])) < 1e-8 * vol[0]
    if mode == "paper":  # ... and none at any point: det G conserved pointwise
        g = res.gamma_r * res.gamma_theta * res.gamma_z
        np.testing.assert_allclose(g[after], np.broadcast_to(g[k], g[after].shape), rtol=1e-9)
        np.testing.assert_allclose(res.r[after], np.broadcast_to(res.r[k], res.r[after].shape),
                                   rtol=1e-9)


def test_reactions_relax_to_the_intact_loads(remodelled):
    """Edge tractions and N_z are reactions while held; at steady state T = T* gives
    T_rr = T_res at both edges and N_z = 0."""
    _, res = remodelled
    T_res = res.reference.T_res
    assert res.inner_traction[-1] == pytest.approx(T_res, abs=1e-6)
    assert res.outer_traction[-1] == pytest.approx(T_res, abs=1e-6)
    assert res.axial_load[-1] == pytest.approx(0.0, abs=1e-4)
    assert np.isnan(res.contraction_stress[-1])  # no traction is prescribed at a held edge
    # at the halt (day 25, a left limit) the edge still carries the contraction f a H
    k = int(np.searchsorted(res.times, 25.0))
    assert res.inner_traction[k] == pytest.approx(res.contraction_stress[k], abs=1e-12)


def test_steady_state_time_is_where_the_growth_rates_cross_the_threshold(remodelled):
    """The event time brackets the crossing of max |d gamma/dt| seen in the outputs."""
    mode, res = remodelled
    t_ss = res.steady_state_time
    # docs/model.md §14: about 135 days at the defaults with the 2e-4 per day reading (paper mode)
    if mode == "paper":
        assert 125.0 < t_ss < 145.0
    else:
        assert 25.0 < t_ss < 400.0
    gam = np.stack([res.gamma_r, res.gamma_theta, res.gamma_z])
    rates = np.max(np.abs(np.diff(gam, axis=1)), axis=(0, 2)) / np.diff(res.times)  # 1-day means
    mid = 0.5 * (res.times[1:] + res.times[:-1])
    thr = res.params.steady_state_threshold
    before = mid[(mid < t_ss - 1.0) & (mid > 30.0)]
    after = mid[mid > t_ss + 1.0]
    assert np.all(rates[np.isin(mid, before)] > thr)
    assert np.all(rates[np.isin(mid, after)] < thr)


def test_steady_state_options_act():
    base = mw.parameters()
    kw = dict(until=300.0, times=[300.0])
    t = {}
    for name, p in {"default": base, "equilibrium": base.with_values(remodel="equilibrium"),
                    "loose": base.with_values(steady_state_threshold=1e-3)}.items():
        t[name] = mw.simulate(p, Protocol((mw.Halt(25.0),)), **kw).steady_state_time
    assert t["default"] != pytest.approx(t["equilibrium"], abs=1.0)
    assert t["loose"] < t["default"] - 10.0
    # a step's own mode overrides the option, and is what the result records
    r = mw.simulate(base, Protocol((mw.Halt(25.0, "equilibrium"),)), **kw)
    assert r.steady_state_time == pytest.approx(t["equilibrium"], abs=1e-9)
    assert r.protocol.steps[0].mode == "equilibrium"
    # no halt: the event is not watched
    assert math.isnan(mw.simulate(base, until=30.0, times=[30.0]).steady_state_time)


def test_stop_at_steady_state_ends_the_run_there():
    p = mw.parameters()
    res = mw.simulate(p, Protocol((mw.Halt(25.0, stop_at_steady_state=True),)), until=400.0,
                      times=np.arange(0.0, 401.0, 5.0))
    assert res.success and "steady state" in res.message
    assert res.times[-1] <= res.steady_state_time < res.times[-1] + 5.0


@pytest.mark.parametrize("case", [dict(k=0.8, f=0.3), dict(k=0.1, f=0.5)])
def test_cut_removes_exactly_the_annulus_inside_it(case):
    """V(after) = V(before) - pi (r_cut^2 - a^2) l: the current annulus the cut removes."""
    p = mw.parameters(**case)
    eps = 1e-6  # day: growth changes V by < 1e-6 |dV/dt| ~ 1e-7 mm^3 over it
    res = mw.simulate(p, Protocol((mw.Cut(1.0, 25.0),)), until=26.0,
                      times=[25.0, 25.0 + eps, 26.0])
    a, lam, V = res.wound_radius, res.axial_stretch, res.tissue_volume
    removed = max(0.0, np.pi * (1.0**2 - a[0] ** 2) * lam[0] * res.reference.L0)
    # interpolating the state onto the new grid: ~ its Chebyshev tail (1e-9) of V
    assert V[1] == pytest.approx(V[0] - removed, abs=1e-6)
    if a[0] < 1.0:  # case (a): dermis inside 1 mm is removed; the new edge is at the cut
        assert removed > 1e-3
        assert res.R0[1, 0] > res.R0[0, 0]
        assert a[1] == pytest.approx(1.0, abs=1e-4)
    else:  # case (b): the cut frees the edge only
        assert removed == 0.0 and res.R0[1, 0] == res.R0[0, 0]
    # the new edge is traction free (contraction off) and recoils outwards
    assert res.inner_traction[1:] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert a[2] > a[1] + 0.2
    # the grid clusters at the new edge
    assert res.R0[1, 1] - res.R0[1, 0] < 1e-2


def test_reheal_restarts_contraction_after_the_cut():
    p = mw.parameters(k=0.1, f=0.5)
    kw = dict(until=45.0, times=[45.0])
    off = mw.simulate(p, Protocol((mw.Cut(1.0, 25.0),)), **kw)
    on = mw.simulate(p, Protocol((mw.Cut(1.0, 25.0, reheal=True),)), **kw)
    opt = mw.simulate(p.with_values(rewound="reheal"), Protocol((mw.Cut(1.0, 25.0),)), **kw)
    assert on.wound_radius[-1] < off.wound_radius[-1] - 0.1
    assert opt.wound_radius[-1] == on.wound_radius[-1]
    # H(t - t_cut): at day 45 = 25 + 20 > 25 + t_m the edge traction is f a again
    assert on.inner_traction[-1] == pytest.approx(p.f * on.wound_radius[-1], abs=1e-12)


def test_load_window_then_the_previous_condition_returns():
    p = mw.parameters()  # spring
    res = mw.simulate(p, Protocol((mw.AxialCondition("load", 10.0, 5.0, 20.0),)),
                      times=[4.0, 10.0, 20.0, 22.0, 25.0])
    lam = res.axial_stretch
    assert res.axial_load[[0, 3, 4]] == pytest.approx(p.eta * (1 - lam[[0, 3, 4]]), abs=1e-9)
    assert res.axial_load[[1, 2]] == pytest.approx([10.0, 10.0], abs=1e-9)
    assert [s["axial"] for s in res.segments].count("load") >= 1


@pytest.mark.parametrize("make, match", [
    (lambda: mw.Cut(radius=0.0), "radius"),
    (lambda: mw.Cut(radius=float("nan")), "radius"),
    (lambda: mw.Cut(radius=float("inf")), "radius"),
    (lambda: mw.Cut(radius=1.0, time=-1.0), "time"),
    (lambda: mw.Halt(time=0.0), "Halt time"),
    (lambda: mw.Halt(25.0, mode="later"), "mode"),
    (lambda: mw.AxialCondition("pull"), "kind"),
    (lambda: mw.AxialCondition("load", 10.0, 20.0, 5.0), "empty"),
    (lambda: mw.AxialCondition("free", 10.0), "only with kind 'load'"),
    (lambda: Protocol((mw.Halt(20.0), mw.Halt(30.0))), "once"),
    (lambda: Protocol.from_dict({"step": [{"type": "twist"}]}), "twist"),
    (lambda: Protocol.from_dict({"step": [{"type": "cut", "size": 1}]}), "size"),
])
def test_bad_steps_are_refused_with_a_message_naming_them(make, match):
    with pytest.raises(mw.ParameterError, match=match):
        make()


@pytest.mark.parametrize("protocol, match", [
    (Protocol((mw.Halt(30.0),)), "would not act"),
    (Protocol((mw.Halt(20.0), mw.Cut(1.0, 22.0))), "after the Halt"),
    (Protocol((mw.Halt(10.0), mw.AxialCondition("load", 10.0, 5.0, 20.0))), "past the Halt"),
    (Protocol((mw.Cut(50.0, 10.0),)), "outside the tissue"),
])
def test_protocols_that_cannot_act_are_refused(protocol, match):
    with pytest.raises(mw.ParameterError, match=match):
        mw.simulate(mw.parameters(), protocol, until=25.0, times=[25.0])


def test_protocol_round_trips_through_toml(tmp_path):
    proto = Protocol((mw.AxialCondition("load", -10.0, 5.0, 20.0), mw.Cut(1.0, 25.0, True),
                      mw.Halt(30.0, "paper", stop_at_steady_state=True)))
    path = proto.save(tmp_path / "p.toml")
    assert Protocol.load(path) == proto
    res = mw.simulate(mw.parameters(), proto, until=31.0, times=[31.0])
    assert Protocol.from_dict(__import__("json").loads(res.to_xarray().attrs["protocol"])) == (
        proto)


# ---------------------------------------------------------------- parameter changes mid-run


@pytest.mark.parametrize("name, value", [("k", 0.3), ("f", 0.25), ("m", 0.05)])
def test_a_change_before_the_parameter_acts_equals_a_run_with_it_throughout(name, value):
    """Growth and contraction start at t_c = 2 days, so k, m and f do nothing before it:
    changing one at t_c must give the same run as setting it from the start (a defect in
    the per-segment constants would break this; the integrators take the same steps)."""
    p = mw.parameters()
    changed = mw.simulate(p, Protocol((mw.ParameterChange(p.t_c, {name: value}),)),
                          times=[10.0, 25.0])
    whole = mw.simulate(p.with_values(**{name: value}), times=[10.0, 25.0])
    np.testing.assert_allclose(changed.wound_radius, whole.wound_radius, rtol=1e-12)
    np.testing.assert_allclose(changed.gamma_r, whole.gamma_r, rtol=1e-12)
    # and the change acts: the run differs from the unchanged one by far more than rtol
    base = mw.simulate(p, times=[10.0, 25.0])
    assert abs(changed.wound_radius[-1] - base.wound_radius[-1]) > 1e-3


def test_a_stiffness_change_while_remodelling_reaches_the_closed_form_with_the_new_mu():
    """Fig 14's protocol: mu changes at the halt; the steady state is Eqs 36-37 with the new
    mu and the start's T_res (the resting stress is not re-derived)."""
    p = mw.parameters(remodel="equilibrium")
    proto = Protocol((mw.Halt(25.0), mw.ParameterChange(25.0, {"mu": 0.22})))
    res = mw.simulate(p, proto, until=600.0, times=[25.0, 600.0], nodes=32)  # as above
    grid = res.grid(-1)
    r, lam = res.r[-1], res.axial_stretch[-1]
    gr, _, gz = cf.remodelled_growth(grid.R0, r, _derivative(grid, r), lam,
                                     res.reference.T_res, 0.22)
    # as in the closed-form test above: residual rates ~1e-7 by then
    np.testing.assert_allclose(res.gamma_r[-1], gr, rtol=1e-6)
    np.testing.assert_allclose(res.gamma_z[-1], gz, rtol=1e-6)
    assert np.max(np.abs(res.T_rr[-1] - res.reference.T_res)) < 1e-6
    # the stress right after day 25 is that of mu = 0.22: not the closed form with 0.2
    gr_old, _, _ = cf.remodelled_growth(grid.R0, r, _derivative(grid, r), lam,
                                        res.reference.T_res, 0.2)
    assert np.max(np.abs(gr_old - gr)) > 1e-3


@pytest.mark.parametrize("make, match", [
    (lambda: mw.ParameterChange(25.0, {"A": 3.0}), "cannot act"),
    (lambda: mw.ParameterChange(25.0, {"q": 0.001}), "cannot act"),
    (lambda: mw.ParameterChange(25.0, {}), "non-empty"),
    (lambda: mw.ParameterChange(25.0, {"mu": -1.0}), "valid range"),
    (lambda: mw.ParameterChange(25.0, {"mu": 0.2, "shear_modulus": 0.3}), "twice"),
    (lambda: mw.ParameterChange(0.0, {"k": 0.3}), "time"),
])
def test_bad_parameter_changes_are_refused(make, match):
    with pytest.raises(mw.ParameterError, match=match):
        make()


@pytest.mark.parametrize("protocol, match", [
    (Protocol((mw.Halt(20.0), mw.ParameterChange(21.0, {"f": 0.3}))), "f .* would not act"),
    (Protocol((mw.ParameterChange(5.0, {"eta": 5.0}),)), "no axial spring"),
    (Protocol((mw.ParameterChange(30.0, {"k": 0.3}),)), "would not act"),
])
def test_parameter_changes_that_cannot_act_are_refused(protocol, match):
    p = mw.parameters(axial="free")
    with pytest.raises(mw.ParameterError, match=match):
        mw.simulate(p, protocol, until=25.0, times=[25.0])


def test_a_change_round_trips_through_toml(tmp_path):
    proto = Protocol((mw.Halt(25.0, "paper"), mw.ParameterChange(25.0, {"shear_modulus": 0.22})))
    assert proto.steps[1].values == {"mu": 0.22}
    assert Protocol.load(proto.save(tmp_path / "p.toml")) == proto
