"""Unit tests of the planar model's graded edge and of the closure rule (the sides of a
wound joining on a mirror axis), docs/planar.md: the ends of elongated wounds."""

from __future__ import annotations

import numpy as np
import pytest
from planar_setup import planar_fe

import morphowound as mw
from morphowound.errors import ParameterError
from morphowound.planar.geometry import TIP_FRACTION, Circle, Ellipse, Slash, build_mesh
from morphowound.planar.solver import PlanarFE


def _edge_vertices(pm):  # type: ignore[no-untyped-def]
    """The wound-edge vertices of a quadrant mesh, ordered from the x axis to the y axis."""
    m = pm.mesh
    v = np.unique(m.facets[:, m.boundaries["wound"]])
    X = m.p[:, v]
    return X[:, np.argsort(np.arctan2(X[1], X[0]))]


@pytest.mark.parametrize("shape", [Ellipse(4.0, 2.0), Ellipse(2.0, 4.0), Slash(8.0, 2.0)])
def test_graded_edge_is_finest_at_the_end_of_the_major_axis(shape) -> None:
    """With tip_size = TIP_FRACTION (0.2) of the mesh size an ellipse's or a slash's edge
    is graded: the first spacing at the end of the major axis is about that and none exceeds
    the mesh size, both within the discreteness of the node count (0.75-1.05 of them),
    and the spacing grows monotonically away from the tip."""
    s, h = 1.03, 0.5
    X = _edge_vertices(build_mesh(shape, 19.0, h, stretch=s, tip_size=TIP_FRACTION * h))
    d = np.hypot(*np.diff(X, axis=1))
    if shape.half_extents[0] < shape.half_extents[1]:
        d = d[::-1]  # from the tip on the y axis
    assert 0.75 * 0.2 * h / s <= d[0] <= 1.05 * 0.2 * h / s
    assert np.max(d) <= 1.05 * h / s
    assert np.all(np.diff(d) > -1e-12 * h)
    # by default (or with mesh_size itself as tip_size) the edge is equally spaced
    for tip in (None, h):
        U = _edge_vertices(build_mesh(shape, 19.0, h, stretch=s, tip_size=tip))
        du = np.hypot(*np.diff(U, axis=1))
        assert np.ptp(du) < 0.05 * h


def test_tip_size_is_refused_where_it_has_no_meaning() -> None:
    for shape, tip in ((Circle(4.0), 0.1), (Ellipse(4.0, 2.0), 0.6), (Ellipse(4.0, 2.0), -1.0)):
        with pytest.raises(ParameterError) as err:
            build_mesh(shape, 19.0, 0.5, tip_size=tip)
        assert err.value.name == "tip_size"
    with pytest.raises(ParameterError) as err:
        mw.simulate_planar(mw.parameters(), "ellipse:4,2", until=1.0, closure="glue")
    assert err.value.name == "closure"


@pytest.fixture(scope="module")
def fe() -> PlanarFE:
    return planar_fe(Ellipse(4.0, 2.0), 1.5)[0]


def test_contacts_join_and_the_joined_line(fe) -> None:
    """Edge nodes within the gap of the x axis (or across it) are found, not before; once
    joined they are held on the axis; the joined line runs between the joined nodes at
    both ends of the wound (twice the quadrant's segment), and the open wound ends at the
    joined node nearest the centre."""
    st = fe.intact_state(mw.solve_reference_state(mw.parameters()).stretch)
    fe.zip_contacts([])
    fe.zipped.clear()
    fe.zip_contacts([])
    d = fe.wound_nodes
    assert fe.contacts(st, 1e-3) == []
    near = d[np.argsort(np.where(fe.Xn[1, d] > 1e-9, fe.Xn[1, d], np.inf))[:2]]  # off-axis
    x = fe.Xn[:, near] + np.stack([st.U[2 * near], st.U[2 * near + 1]])
    st.U[2 * near[0] + 1] -= x[1, 0] - 2e-3  # 2e-3 mm above the axis: not yet
    st.U[2 * near[1] + 1] -= x[1, 1] + 1e-4  # 1e-4 mm across it: in contact
    pairs = fe.contacts(st, 1e-3)
    assert pairs == [(int(2 * near[1] + 1), pytest.approx(-fe.Xn[1, near[1]]))]
    st.U[2 * near[0] + 1] -= 1.5e-3  # 5e-4 mm above: in contact too
    pairs = fe.contacts(st, 1e-3)
    assert len(pairs) == 2
    n_free = fe.free.size
    fe.zip_contacts(pairs)
    try:
        assert fe.free.size == n_free - 2
        U = fe.apply_zipped(st.U)
        np.testing.assert_allclose(fe.Xn[1, near] + U[2 * near + 1], 0.0, atol=1e-15)
        assert fe.contacts(st, 1e-3) == []  # joined nodes are not found again
        st.U = U
        st.zipped = tuple(fe.zipped)
        length, frac = fe.closed_line(st)
        xs = fe.Xn[0, near] + U[2 * near]
        tip = d[(np.abs(fe.Xn[1, d]) < 1e-9) & (fe.Xn[0, d] > 0)]
        xt = float(fe.Xn[0, tip[0]] + U[2 * tip[0]])
        assert length == pytest.approx(2.0 * (xt - float(np.min(xs))), rel=1e-12)
        assert 0.0 < frac < 1.0
        hx, hy = fe.open_half_extents(st)
        rest = np.setdiff1d(d, near)
        off = rest[fe.Xn[1, rest] > 1e-9]
        xr = fe.Xn[0, off] + U[2 * off]
        assert hx == pytest.approx(max(float(np.min(xs)), float(np.max(xr))))
        assert hy == pytest.approx(float(np.max(fe.Xn[1, d] + U[2 * d + 1])))
        # every edge node on the x axis: closed, and the line reaches the centre
        allp = [(int(2 * k + 1), float(-fe.Xn[1, k])) for k in d if fe.Xn[1, k] > 1e-9]
        fe.zip_contacts(allp)
        st.U = fe.apply_zipped(st.U)
        st.zipped = tuple(fe.zipped)
        length, frac = fe.closed_line(st)
        assert frac == 1.0
        assert length == pytest.approx(2.0 * float(np.max(fe.Xn[0, d] + st.U[2 * d])))
        assert fe.line_elements(st).any()
    finally:
        fe.zipped.clear()
        fe.zip_contacts([])
    assert fe.free.size == n_free


def test_line_elements_are_the_ends_of_the_joined_line(fe) -> None:
    """The volume check leaves out the elements with a vertex within 10 edge spacings (S0),
    at most 1 mm, of the end of the major axis and, once nodes are joined, within that distance or 2
    local spacings, the larger, of the mouth of the joined line (its joined vertex nearest
    the centre), and the elements having a joined node; nothing on a circle."""
    st = fe.intact_state(mw.solve_reference_state(mw.parameters()).stretch)
    m = fe.pm.mesh
    d = fe.wound_nodes
    verts = d[d < m.p.shape[1]]

    def spacing(v: int) -> float:
        dist = np.hypot(*(fe.Xn[:, verts] - fe.Xn[:, [v]]))
        return float(np.min(dist[dist > 0]))

    def around(v: int, r: float) -> np.ndarray:  # the elements with a vertex within r of v
        return np.any((np.hypot(*(m.p - fe.Xn[:, [v]])) <= r)[m.t], axis=0)

    tip = int(verts[(np.abs(fe.Xn[1, verts]) < 1e-9)][0])
    r_tip = min(10.0 * spacing(tip), 1.0)  # at most 1 mm
    expect = around(tip, r_tip)
    np.testing.assert_array_equal(fe.line_elements(st), expect)
    assert 0 < expect.sum() < expect.size
    # joining the edge vertex on the y axis (the centre of the line) adds its elements
    # and its neighbourhood, as the mouth
    k = int(verts[np.argmax(fe.Xn[1, verts])])
    st.zipped = (2 * k + 1,)
    marked = fe.line_elements(st)
    r_mouth = max(r_tip, 2.0 * spacing(k))
    np.testing.assert_array_equal(marked, expect | around(k, r_mouth) | np.any(fe.ed == k, axis=0))
    assert not marked.all()
    # a departure of det F from det G at the tip is left out of the check, elsewhere not
    st.zipped = ()
    assert fe.volume_error(st)[0] < 1e-12  # the intact skin is incompressible
    st.U = st.U.copy()
    st.U[2 * tip] += 0.05
    assert fe.volume_error(st)[0] > 1e-3
    assert fe.volume_error(st, joined=False)[0] < 1e-12
    st.U[2 * k] += 0.05
    assert fe.volume_error(st, joined=False)[0] > 1e-3


def test_no_line_elements_on_a_circle() -> None:
    fc, ref = planar_fe(Circle(4.0), 2.0)
    assert not fc.line_elements(fc.intact_state(ref.stretch)).any()


def test_a_cusp_next_to_the_line_joins(fe) -> None:
    """The edge node next to the end of the axis joins when the edge meets the axis there
    at a slope below ``slope`` (a cusp), however far it still is from the axis; a rounded
    end does not."""
    st = fe.intact_state(mw.solve_reference_state(mw.parameters()).stretch)
    d = fe.wound_nodes
    tip = d[(np.abs(fe.Xn[1, d]) < 1e-9) & (fe.Xn[0, d] > 0)][0]
    off = d[fe.Xn[1, d] > 1e-9]
    c = off[np.argmin(np.hypot(*(fe.Xn[:, off] - fe.Xn[:, [tip]])))]
    assert fe.contacts(st, 1e-9, 0.2) == []  # the intact ellipse's end is round
    xt = fe.Xn[0, tip] + st.U[2 * tip]
    xc = fe.Xn[0, c] + st.U[2 * c]
    yc = fe.Xn[1, c] + st.U[2 * c + 1]
    st.U[2 * c + 1] += 0.25 * (xt - xc) - yc  # slope 0.25: not yet
    assert fe.contacts(st, 1e-9, 0.2) == []
    st.U[2 * c + 1] -= 0.1 * (xt - xc)  # slope 0.15 < 0.2: a cusp
    assert fe.contacts(st, 1e-9, 0.2) == [(int(2 * c + 1), pytest.approx(-fe.Xn[1, c]))]
    ynow = 0.15 * (xt - xc)
    assert fe.contacts(st, 0.5 * ynow) == []  # without the slope rule, only the gap counts
    assert len(fe.contacts(st, 2.0 * ynow)) == 1


def test_constraints_put_the_symmetry_nodes_on_their_axes(fe) -> None:
    """apply_constraints sets every node under a symmetry condition of the quadrant on its
    axis (u_y = 0 on the x axis, u_x = 0 on the y axis, exactly) and the zipped dofs at
    their values, and leaves every other dof as it was (docs/planar.md: the band near the
    y axis, which a departure from the condition grew into)."""
    st = fe.intact_state(mw.solve_reference_state(mw.parameters()).stretch)
    rng = np.random.default_rng(3)
    U = st.U + 1e-3 * rng.standard_normal(st.U.size)
    m = fe.pm.mesh
    on_x = fe.ub.get_dofs(facets=m.boundaries["sym_start"])
    on_y = fe.ub.get_dofs(facets=m.boundaries["sym_end"])
    nx = np.concatenate([on_x.nodal["u"], on_x.facet["u"]])
    ny = np.concatenate([on_y.nodal["u"], on_y.facet["u"]])
    assert np.abs(fe.Xn[1, nx]).max() < 1e-12 and np.abs(fe.Xn[0, ny]).max() < 1e-12
    d = fe.wound_nodes
    k = int(d[np.argmax(fe.Xn[1, d])])  # the wound-edge node on the y axis
    fe.zip_contacts([(2 * k + 1, float(-fe.Xn[1, k]))])
    try:
        V = fe.apply_constraints(U)
        assert np.all(V[2 * nx + 1] == 0.0) and np.all(V[2 * ny] == 0.0)
        assert V[2 * k + 1] == -fe.Xn[1, k]
        rest = np.setdiff1d(np.arange(U.size), np.concatenate([2 * nx + 1, 2 * ny, [2 * k + 1]]))
        np.testing.assert_array_equal(V[rest], U[rest])
        np.testing.assert_array_equal(fe.apply_constraints(V), V)
    finally:
        fe.zipped.clear()
        fe.zip_contacts([])


def test_a_node_past_the_axis_shortens_the_step(fe) -> None:
    """contact_fraction: a node that went from 0.03 mm above the x axis to 0.01 mm below it
    in a step reaches half the gap (5e-4 mm) at (0.03 - 5e-4) / 0.04 of the step, by
    linear interpolation; one that stays within the gap of the axis (or above it, joined by
    the slope rule) needs no shorter step (1)."""
    st = fe.intact_state(mw.solve_reference_state(mw.parameters()).stretch)
    d = fe.wound_nodes
    c = int(d[np.argsort(np.where(fe.Xn[1, d] > 1e-9, fe.Xn[1, d], np.inf))[0]])
    q = 2 * c + 1
    y0 = fe.Xn[1, c]

    def at(y: float):  # type: ignore[no-untyped-def]
        s = type(st)(st.t, st.U.copy(), st.P, st.lam, st.lng)
        s.U[q] = y - y0
        return s

    pair = [(q, float(-y0))]
    assert fe.contact_fraction(at(0.03), at(-0.01), pair, 1e-3) == pytest.approx(
        (0.03 - 5e-4) / 0.04, rel=1e-12)
    assert fe.contact_fraction(at(0.03), at(-0.9e-3), pair, 1e-3) == 1.0
    assert fe.contact_fraction(at(0.03), at(0.02), pair, 1e-3) == 1.0


def test_a_departure_from_the_symmetry_condition_does_not_survive_a_step() -> None:
    """A start state whose nodes on the y axis are 1e-6 mm off it (the seed that, kept by
    the time-step predictor and extrapolated from step to step, grew to 0.07 mm by day 18
    on the ellipse 5.657 x 2.828 and broke the elements along the axis) is put back on the
    axis by the first step, and every output has u_x = 0 there and u_y = 0 on the x axis."""
    from morphowound.planar.model import _segments
    from morphowound.planar.solver import march

    p = mw.parameters()
    f, ref = planar_fe(Ellipse(4.0, 2.0), 1.5)
    st = f.intact_state(ref.stretch)
    on_y = np.flatnonzero(np.abs(f.Xn[0]) < 1e-12)
    on_x = np.flatnonzero(np.abs(f.Xn[1]) < 1e-12)
    st.U[2 * on_y] = 1e-6
    states, _info = march(f, st, _segments(p, None, 0.2), np.array([0.1, 0.2]), tol=1e-4)
    assert len(states) == 2
    for s in states:
        assert np.all(s.U[2 * on_y] == 0.0) and np.all(s.U[2 * on_x + 1] == 0.0)


def test_a_line_in_the_middle_and_one_from_the_end(fe) -> None:
    """Two joined lines on the x axis, as on the slash from day 8.4: one from the end of
    the major axis (the tip and its two nearest edge nodes) and one in the middle (the edge
    node on the y axis and its two nearest). The joined length is twice the sum of the two
    lines' lengths along the axis (not the whole axis between them); the open half-extent
    along x is the farther of the open edge and the end line's mouth; and the volume check
    leaves out the surroundings of the tip and of both mouths (the joined vertices next to
    open edge), not of the vertex on the y axis, which is inside the middle line."""
    st = fe.intact_state(mw.solve_reference_state(mw.parameters()).stretch)
    d = fe.wound_nodes
    dd = d[np.argsort(np.arctan2(fe.Xn[1, d], fe.Xn[0, d]))]  # along the edge, x axis first
    m = fe.pm.mesh
    nv = m.p.shape[1]
    assert dd[0] < nv and dd[2] < nv and dd[-3] < nv and dd[-1] < nv  # vertices
    pairs = [(int(2 * k + 1), float(-fe.Xn[1, k])) for k in (*dd[1:3], *dd[-3:])]
    fe.zip_contacts(pairs)
    try:
        st.U = fe.apply_constraints(st.U)
        st.zipped = tuple(fe.zipped)
        x = fe.Xn[0, dd] + st.U[2 * dd]
        length, frac = fe.closed_line(st)
        assert length == pytest.approx(2.0 * ((x[0] - x[2]) + (x[-3] - x[-1])), rel=1e-12)
        assert length < 2.0 * (x[0] - x[-1]) - 1.0
        assert 0.0 < frac < 1.0
        hx, _hy = fe.open_half_extents(st)
        assert hx == pytest.approx(max(float(np.max(x[3:-3])), float(x[2])))
        verts = d[d < nv]

        def spacing(v: int) -> float:
            dist = np.hypot(*(fe.Xn[:, verts] - fe.Xn[:, [v]]))
            return float(np.min(dist[dist > 0]))

        def around(v: int, r: float) -> np.ndarray:
            return np.any((np.hypot(*(m.p - fe.Xn[:, [v]])) <= r)[m.t], axis=0)

        r_tip = min(10.0 * spacing(int(dd[0])), 1.0)
        expect = around(int(dd[0]), r_tip) | np.any(np.isin(fe.ed, [*dd[1:3], *dd[-3:]]), axis=0)
        for v in (int(dd[2]), int(dd[-3])):
            expect |= around(v, max(r_tip, 2.0 * spacing(v)))
        np.testing.assert_array_equal(fe.line_elements(st), expect)
    finally:
        fe.zipped.clear()
        fe.zip_contacts([])
