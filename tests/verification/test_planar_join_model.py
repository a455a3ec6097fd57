"""Verification of the planar model past the meeting of an elongated wound's sides
(docs/planar.md: the ends of elongated wounds; the closure rule 'join')."""

from __future__ import annotations

import numpy as np
import pytest
from planar_shapes import ellipse_disc_and_rotated

import morphowound as mw
from morphowound.planar.model import simulate_planar
from morphowound.result import Status


def test_ellipse_sides_join_where_the_stop_rule_ends() -> None:
    """A coarse ellipse 4 x 2 (h = 1 mm, equally spaced edge): with the rule 'stop' the run
    ends (closed) at the step where an edge node first comes within 1e-3 mm of the x axis,
    the step shortened to its arrival (measured day 8.65; 8.73, the end of a step that
    carried the node past the axis, before steps were shortened to the arrival); with
    'join' (the default) the same steps lead to the same time, where that node joins, and
    the run goes on past it, the joined line growing while the open wound's area and short
    half-extent fall."""
    p = mw.parameters()
    kw = {"until": 10.0, "times": [2.0, 5.0, 8.0, 9.0, 10.0], "mesh_size": 1.0}
    a = simulate_planar(p, "ellipse:4,2", **kw)
    b = simulate_planar(p, "ellipse:4,2", closure="stop", **kw)
    assert b.status is Status.CLOSED and "x axis" in b.message
    assert a.status is Status.SUCCESS, a.message
    t_first = a.stats["joins"][0][0]
    assert b.times[-1] == pytest.approx(t_first, abs=1e-12)
    assert 8.0 < t_first < 9.0
    # up to the first contact both runs are the same run
    n = int(np.sum(a.times < t_first))
    np.testing.assert_array_equal(a.equivalent_radius[:n], b.equivalent_radius[:n])
    assert np.all(a.joined_length[a.times < t_first] == 0.0)
    assert 0.0 < a.joined_length[-2] < a.joined_length[-1]
    assert np.all(np.diff(a.semi_axes[1:, 1]) < 0.0)
    # the area is the open wound's: on the axis the joined edge adds none
    assert np.all(np.diff(a.area[1:]) < 0.0)
    assert a.as_json()["joined_length"] == [float(v) for v in a.joined_length]


@pytest.mark.slow
def test_ellipse_equivalent_radius_agrees_between_edge_meshes() -> None:
    """The ellipse 4 x 2 past the crease on the equally spaced edge and on the edge graded
    to a fifth of the mesh size at its end (h = 0.5 mm): from day 8, when the sides have
    joined on both, a_eq agrees within 2e-3 mm (measured 8e-4 and 4e-4 mm at days 8 and
    10; 1.2e-2 mm at day 7, while only the graded mesh's sides have joined, docs/planar.md)
    and the short half-extent within 3e-3 mm (1e-3 measured)."""
    p = mw.parameters()
    kw = {"until": 10.0, "times": [8.0, 10.0], "throw": True}
    a = simulate_planar(p, "ellipse:4,2", **kw)
    b = simulate_planar(p, "ellipse:4,2", tip_size=0.1, **kw)
    np.testing.assert_allclose(a.equivalent_radius, b.equivalent_radius, atol=2e-3)
    np.testing.assert_allclose(a.semi_axes[:, 1], b.semi_axes[:, 1], atol=3e-3)
    assert a.joined_length[-1] > 0.0 and b.joined_length[-1] > 0.0


def test_rotated_ellipse_swaps_its_semi_axes_after_its_sides_join() -> None:
    """The disc mesh of a coarse ellipse 4 x 2 (h = 1 mm) turned by 90 degrees, past the
    day its sides join (on the y axis then, not the x axis): the semi-axes come out
    swapped, and the area and the joined length equal, to the solver's tolerance (Newton
    steps < 1e-8 mm); the disc's answer equals the quadrant's."""
    p = mw.parameters()
    ref = mw.solve_reference_state(p)
    kw = {"until": 10.0, "times": [5.0, 9.0, 10.0], "mesh_size": 1.0, "throw": True}
    full, rotated = ellipse_disc_and_rotated(ref, 1.0)
    a = simulate_planar(p, "ellipse:4,2", mesh=full, **kw)
    b = simulate_planar(p, "ellipse:4,2", mesh=rotated, **kw)
    q = simulate_planar(p, "ellipse:4,2", **kw)
    assert a.joined_length[-1] > 0.0
    np.testing.assert_allclose(b.semi_axes, a.semi_axes[:, ::-1], atol=1e-7)
    np.testing.assert_allclose(b.area, a.area, rtol=1e-8)
    np.testing.assert_allclose(b.joined_length, a.joined_length, atol=1e-7)
    np.testing.assert_allclose(q.semi_axes, a.semi_axes, atol=1e-7)
    np.testing.assert_allclose(q.joined_length, a.joined_length, atol=1e-7)


#: a_eq [mm] at days 8, 12, 18 and 25 of the study's shapes on the finer mesh h = 0.35 mm
#: (docs/planar.md, the study); the default mesh (h = 0.5) differs from them by at most
#: 6e-4 (ellipses) and 1.2e-3 mm (slash, day 25), so 3e-3 mm bounds its mesh error
FINE_A_EQ = {
    "ellipse:5.657,2.828": (1.40723, 0.68794, 0.41446, 0.31477),
    "ellipse:8,2": (0.84816, 0.42452, 0.28575, 0.24408),
    "slash:11.126,5": (1.45513, 0.79775, 0.50491, 0.37691),
}


@pytest.mark.slow
@pytest.mark.parametrize("wound", sorted(FINE_A_EQ))
def test_study_shapes_heal_to_day_25(wound) -> None:
    """The ellipses of aspect 2 and 4 and the slash of the study (equal area) heal to day
    25 on the default quadrant (they stopped at days 18.2, 19.84 and 8.32 before the
    symmetry condition was held at every step and joins were made at the end of their
    steps, docs/planar.md), their a_eq within 3e-3 mm of the finer mesh's, with u_x = 0 on
    the y axis and u_y = 0 on the x axis at every output."""
    times = [8.0, 12.0, 18.0, 25.0]
    res = simulate_planar(mw.parameters(), wound, times=times, throw=True)
    assert res.status is Status.SUCCESS
    np.testing.assert_allclose(res.equivalent_radius, FINE_A_EQ[wound], atol=3e-3)
    fe = res.fe
    assert fe is not None
    on_y = np.flatnonzero(np.abs(fe.Xn[0]) < 1e-12)
    on_x = np.flatnonzero(np.abs(fe.Xn[1]) < 1e-12)
    for s in res.states:
        assert np.all(s.U[2 * on_y] == 0.0) and np.all(s.U[2 * on_x + 1] == 0.0)
    assert res.stats["volume_error"] < 0.02
    assert np.all(np.diff(res.joined_length) >= -0.01)  # the line grows (to a node's slide)
