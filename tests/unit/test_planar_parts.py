"""Unit tests of the planar model's pieces: shapes, meshes, the constitutive evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planar_setup import planar_fe

import morphowound as mw
from morphowound.errors import ParameterError
from morphowound.materials import Gent, MooneyRivlin, NeoHookean
from morphowound.planar.geometry import Circle, Ellipse, Slash, build_mesh, parse_wound
from morphowound.planar.mechanics import Constitutive


def test_parse_wound_forms_and_errors() -> None:
    assert parse_wound("circle:4") == Circle(4.0)
    assert parse_wound("ellipse:4,2") == Ellipse(4.0, 2.0)
    assert parse_wound(" Slash:10,1 ") == Slash(10.0, 1.0)
    for bad in ("square:3", "circle:-1", "ellipse:4", "slash:1,2", "circle:0", "circle:nan"):
        with pytest.raises(ParameterError) as err:
            parse_wound(bad)
        assert err.value.name == "wound"
        assert "circle:R" in (err.value.valid or "")
    with pytest.raises(ParameterError, match="half the domain radius"):
        parse_wound("ellipse:12,2", outer_radius=20.0)


def test_shape_areas_and_nearest_points() -> None:
    s = Slash(10.0, 2.0)
    assert s.area == pytest.approx(math.pi + 2.0 * 8.0)
    # the arc-length parameter walks the boundary: every point is at distance W/2 from
    # the segment [-4, 4] x {0}
    th = np.linspace(0.0, 4.0 * (0.5 * math.pi + 4.0), 400)
    p = s.points(th)
    d = np.hypot(p[0] - np.clip(p[0], -4, 4), p[1])
    np.testing.assert_allclose(d, 1.0, atol=1e-12)
    e = Ellipse(4.0, 2.0)
    X = np.array([[6.0, 0.5, -3.0], [1.0, 5.0, -2.5]])
    q, n = e.nearest(X)
    np.testing.assert_allclose((q[0] / 4) ** 2 + (q[1] / 2) ** 2, 1.0, atol=1e-12)
    # the segment from the nearest point to X is along the normal
    d = X - q
    np.testing.assert_allclose(d[0] * n[1] - d[1] * n[0], 0.0, atol=1e-10)
    _c, nc = Circle(2.0).nearest(X)
    np.testing.assert_allclose(nc, X / np.hypot(*X))


@pytest.mark.parametrize("shape", [Circle(4.0), Ellipse(4.0, 2.0), Slash(8.0, 2.0)])
def test_mesh_area_and_boundaries(shape) -> None:
    """The isoparametric mesh's area converges to the annulus area at order about 3 (quadratic
    arcs) and its edge nodes lie on the outer circle."""
    from skfem import CellBasis, ElementTriP2

    s = 1.03
    exact = math.pi * 19.0**2 - shape.area / s**2
    errors = []
    for h in (1.0, 0.5):
        pm = build_mesh(shape, 19.0, h, stretch=s)
        m = pm.mesh
        basis = CellBasis(m, ElementTriP2(), intorder=4)
        errors.append(abs(4.0 * float(basis.dx.sum()) - exact) / exact)
    assert errors[1] < 2e-6
    # observed order about 3.2 on the circle (9.4x per halving; the ring count is rounded
    # up, so h halves only roughly): at least order 2.6 is asserted
    assert errors[0] / errors[1] > 6.0
    dofs = basis.get_dofs(facets=m.boundaries["outer"])
    pts = basis.doflocs[:, np.concatenate([dofs.nodal["u"], dofs.facet["u"]])]
    np.testing.assert_allclose(np.hypot(*pts), 19.0, rtol=1e-12)
    assert pm.elements == 4 * m.t.shape[1]


def test_circle_mesh_has_the_symmetry_of_the_square() -> None:
    """Reflection in the diagonal maps the circle's quadrant mesh onto itself."""
    pm = build_mesh(Circle(4.0), 19.0, 1.0)
    p = pm.mesh.p
    key = {tuple(np.round(v, 9)) for v in p.T}
    assert {tuple(np.round(v, 9)) for v in p[::-1].T} == key
    tri = {tuple(sorted(tuple(np.round(p[:, k], 9)) for k in t)) for t in pm.mesh.t.T}
    mirrored = {tuple(sorted(tuple(np.round(p[::-1, k], 9)) for k in t)) for t in pm.mesh.t.T}
    assert tri == mirrored


def test_circle_disc_mesh_seeds_only_mesh_scale_modes() -> None:
    """The diagonals alternate cell by cell (a checkerboard), so the disc mesh of a circle
    is mapped onto itself by the rotation through two angular cells: its discretisation
    error has no Fourier component cos(n theta) below n = 2 nq per quadrant (docs/planar.md,
    the edge wave the former pattern seeded in mode 4)."""
    pm = build_mesh(Circle(4.0), 19.0, 1.0, quarter=False)
    p = pm.mesh.p
    n_ang = pm.n_angular
    phi = 2 * (2 * np.pi / n_ang)
    rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]]) @ p

    def tris(q):  # type: ignore[no-untyped-def]
        return {tuple(sorted(tuple(np.round(q[:, k], 7) + 0.0) for k in t)) for t in pm.mesh.t.T}

    assert tris(rot) == tris(p)
    phi1 = 2 * np.pi / n_ang  # one cell: not a symmetry (the diagonals alternate)
    rot1 = np.array([[np.cos(phi1), -np.sin(phi1)], [np.sin(phi1), np.cos(phi1)]]) @ p
    assert tris(rot1) != tris(p)


@pytest.mark.parametrize("pattern", ["checker", "mirror"])
def test_disc_mesh_mid_edge_nodes(pattern) -> None:
    """Every mid-edge node of the disc mesh lies near the middle of its straight edge (the
    quadratic map is close to affine: within 5 % of the edge length at h = 1) and the
    nodes are symmetric about both axes, whichever end of an edge across theta = 0 comes
    first (the unwrapping of the angle there once shifted some to the far side)."""
    pm = build_mesh(Circle(4.0), 19.0, 1.0, quarter=False, pattern=pattern)
    m = pm.mesh
    X = m.doflocs
    nv = int(m.t.max()) + 1
    f = m.facets
    straight = 0.5 * (X[:, f[0]] + X[:, f[1]])
    length = np.hypot(*(X[:, f[0]] - X[:, f[1]]))
    assert np.max(np.hypot(*(X[:, nv:] - straight)) / length) < 0.05
    key = {tuple(np.round(v, 7) + 0.0) for v in X.T}
    for flip in (np.array([1.0, -1.0]), np.array([-1.0, 1.0])):
        assert {tuple(np.round(v * flip, 7) + 0.0) for v in X.T} == key


def test_mesh_size_errors() -> None:
    with pytest.raises(ParameterError) as err:
        build_mesh(Circle(4.0), 19.0, -1.0)
    assert err.value.name == "mesh_size"
    with pytest.raises(ParameterError, match="more than"):
        build_mesh(Circle(4.0), 19.0, 1e-3)


@pytest.mark.parametrize("law", [NeoHookean(mu=0.2), MooneyRivlin(mu=0.2, c2=0.05),
                                 Gent(mu=0.2, J_m=5.0)])
def test_principal_stresses_match_the_law(law, rng) -> None:
    """tau's principal values are the law's alpha_i W_{alpha_i} (Eq 9) for a diagonal A."""
    c = Constitutive(law)
    a = 0.8 + 0.4 * rng.random((3, 7))
    a[2] = 1.0 / (a[0] * a[1])
    t11, t12, t22, tzz = c.kirchhoff(a[0], 0 * a[0], 0 * a[0], a[1], a[2])
    wr, wt, wz = law.principal_terms(a[0], a[1], a[2])
    np.testing.assert_allclose([t11, t22, tzz], [wr, wt, wz], rtol=1e-12)
    np.testing.assert_allclose(t12, 0.0, atol=1e-15)


def test_complex_step_tangent_matches_differences(rng) -> None:
    c = Constitutive(MooneyRivlin(mu=0.2, c2=0.05))
    F = np.eye(2)[:, :, None] + 0.2 * rng.standard_normal((2, 2, 5))
    lam, p = 0.95, 0.1 + 0.05 * rng.random(5)
    Gi = np.eye(2)[:, :, None] * (1 + 0.1 * rng.random((1, 1, 5)))
    gz, g = 1.05, 1.0 / np.linalg.det(Gi.transpose(2, 0, 1)) * 1.05
    _P, _Pzz, _J, dP, dPzz, dJ = c.tangent(F, lam, p, Gi, gz, g)
    h = 1e-5  # central differences: truncation ~ h^2 (1e-10), round-off ~ 1e-16 / h

    def shifted(k: int, e: float) -> tuple:
        Fk, lk, pk = F.copy(), lam, p.copy()
        if k < 4:
            Fk[k // 2, k % 2] += e
        elif k == 4:
            lk += e
        else:
            pk = pk + e
        return c.piola(Fk, lk, pk, Gi, gz, g)

    for k in range(6):
        (Pa, Pza, Ja), (Pb, Pzb, Jb) = shifted(k, h), shifted(k, -h)
        np.testing.assert_allclose((Pa - Pb) / (2 * h), dP[:, :, k], atol=1e-8)
        np.testing.assert_allclose((Pza - Pzb) / (2 * h), dPzz[k], atol=1e-8)
        np.testing.assert_allclose((Ja - Jb) / (2 * h), dJ[k], atol=1e-8)


def test_intact_state_is_the_residual_tension() -> None:
    """The start state S1 carries T = T_res in the plane and T_zz = 0 everywhere (Eq 16)."""
    p = mw.parameters()
    fe, ref = planar_fe(Circle(p.A), 2.0)
    st = fe.intact_state(ref.stretch)
    T = fe.cauchy(st)
    np.testing.assert_allclose(T["T11"], ref.T_res, rtol=1e-12)
    np.testing.assert_allclose(T["T22"], ref.T_res, rtol=1e-12)
    np.testing.assert_allclose(T["T_zz"], 0.0, atol=1e-14)
    # the quadratic edge at h = 2 mm: a within 1e-4 relative (3e-6 at h = 1, 1e-7 at 0.5)
    assert math.sqrt(fe.wound_area(st.U) / math.pi) == pytest.approx(p.A, rel=1e-4)


def test_refused_inputs() -> None:
    p = mw.parameters()
    with pytest.raises(ParameterError) as err:
        mw.simulate_planar(p.with_values(q=0.0), "circle:4", until=1)
    assert err.value.name == "q"
    with pytest.raises(ParameterError) as err:
        mw.simulate_planar(p, "circle:4", mw.Protocol((mw.Halt(10.0),)), until=12)
    assert err.value.name == "protocol"
    with pytest.raises(ParameterError) as err:
        mw.simulate_planar(p, "circle:4", until=-1)
    assert err.value.name == "until"
    with pytest.raises(ParameterError) as err:
        mw.simulate_planar(p, "circle:4", until=2, times=[3.0])
    assert err.value.name == "times"


def test_closure_when_the_sides_meet_on_the_axis() -> None:
    """The wound counts as closed when an edge node that starts off the x axis reaches it
    (within 1e-3 mm: the two mirror-image sides touch), not before; the message says
    where. On the intact state of an ellipse it is open."""
    fe, ref = planar_fe(Ellipse(4.0, 2.0), 1.5)
    st = fe.intact_state(ref.stretch)
    assert fe.closure(st) == ""
    d = fe.wound_nodes
    k = d[np.argmin(np.abs(fe.Xn[1, d] - 1.0))]  # an edge node near y = 1 mm in S0
    y = fe.Xn[1, k] + st.U[2 * k + 1]
    st.U[2 * k + 1] -= y - 2e-3  # 2e-3 mm above the axis: still open
    assert fe.closure(st) == ""
    st.U[2 * k + 1] -= 1.5e-3  # 5e-4 mm: the sides touch
    msg = fe.closure(st)
    assert "x axis" in msg and "x = " in msg


def test_a_step_that_cannot_meet_the_tolerance_ends_the_run_as_an_underflow():
    # no step meets tol = 1e-30 mm: the step shrinks to planar.solver.MIN_STEP and the run
    # fails there, saying so, instead of accepting 1e-8-day steps unjudged (for ever)
    res = mw.simulate_planar(mw.parameters(), "circle:4", until=0.5, mesh_size=1.0,
                             wedge=64, tol=1e-30)
    assert res.status.value == "failed"
    assert "step size underflow" in res.message and "tolerance is 1e-30 mm" in res.message
