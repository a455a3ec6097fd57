r"""Wound shapes and the graded mesh of the dermis around them (planar model).

A wound is a convex, centred shape with two mirror axes (x and y), given in the intact
skin S1 [mm]:

* :class:`Circle` ``circle:R`` - radius R;
* :class:`Ellipse` ``ellipse:A,B`` - semi-axes A along x and B along y;
* :class:`Slash` ``slash:L,W`` - a rectangle of length L (along x) and width W with
  semicircular ends (a stadium: the points within W/2 of a segment of length L - W).

The mesh covers the region between the wound and the outer circle of radius B0 in the
stress-free state S0, where every length of S1 is divided by the in-plane stretch
s = B/B0 of the intact skin (paper Eq 16). It is structured: node (i, j) sits at

.. math:: X(\xi_i, t_j) = (1 - g(\xi_i))\,P(t_j) + g(\xi_i)\,B_0(\cos 2\pi t_j, \sin 2\pi t_j),
          \qquad g(\xi) = \rho\,\frac{(B_0/\rho)^\xi - 1}{B_0 - \rho},

with P(t) the wound edge at arc-length fraction t, rho the radius of the circle of the
wound's area, and xi uniform in [0, 1]. On a circle this is the polar grid uniform in
ln R0 (element aspect ratio near 1 everywhere); elsewhere it blends the wound edge into
the outer circle. Quadratic (isoparametric) triangles put their mid-edge nodes on the
same map, so the wound edge and the outer circle are represented to O(h^3). The mesh of
one quadrant is mirrored into the full disc, so the full mesh is symmetric about both
axes; the quadrant alone (with symmetry conditions) is the default domain.
"""

from __future__ import annotations

import math
import re
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

__all__ = ["Circle", "Ellipse", "PlanarMesh", "Slash", "WoundShape", "build_mesh",
           "parse_wound"]

Array = npt.NDArray[np.float64]
_SAMPLES = 4096  # points per quadrant for the arc-length map of a curved edge
_CLUSTER = 0.05  # ring clustering epsilon / equivalent radius (docs/planar.md: the study)
_RING_FACTOR = 0.5  # rings per angular step of the ln(d + eps) coordinate


class WoundShape(ABC):
    """A convex wound, symmetric about the x and y axes, in the intact skin S1 [mm]."""

    @abstractmethod
    def quadrant_angles(self, n: int) -> Array:
        """Parameters of n + 1 edge points from (x, 0) to (0, y), equally spaced in
        arc length."""

    @abstractmethod
    def points(self, theta: Array) -> Array:
        """Edge points (2, ...) at the shape's own parameter ``theta`` [mm]."""

    @abstractmethod
    def nearest(self, X: Array) -> tuple[Array, Array]:
        """Nearest edge point (2, ...) and the outward unit normal of the tissue there
        (pointing away from the wound) for points X (2, ...) outside the wound."""

    @property
    @abstractmethod
    def area(self) -> float:
        """Area [mm^2]."""

    @property
    @abstractmethod
    def half_extents(self) -> tuple[float, float]:
        """Half-extents along x and y [mm]."""

    @abstractmethod
    def scaled(self, factor: float) -> WoundShape:
        """The shape with every length multiplied by ``factor``."""

    @abstractmethod
    def spec(self) -> str:
        """The shape as the CLI writes it (``ellipse:4,2``)."""

    @property
    def equivalent_radius(self) -> float:
        """Radius of the circle of the same area [mm]."""
        return math.sqrt(self.area / math.pi)


def _arc_length_angles(points: Callable[[Array], Array], n: int) -> Array:
    """Parameters in [0, pi/2] of n + 1 points equally spaced in arc length along
    ``points(theta)`` (a dense sample, then linear inversion of the cumulative length)."""
    th = np.linspace(0.0, 0.5 * math.pi, _SAMPLES + 1)
    p = points(th)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=1)))])
    return np.interp(np.linspace(0.0, s[-1], n + 1), s, th)  # type: ignore[no-any-return]


@dataclass(frozen=True)
class Circle(WoundShape):
    """A circular wound of radius ``R`` [mm]."""

    R: float

    def quadrant_angles(self, n: int) -> Array:
        return np.linspace(0.0, 0.5 * math.pi, n + 1)

    def points(self, theta: Array) -> Array:
        return self.R * np.stack([np.cos(theta), np.sin(theta)])

    def nearest(self, X: Array) -> tuple[Array, Array]:
        nrm = X / np.hypot(X[0], X[1])
        return self.R * nrm, nrm

    @property
    def area(self) -> float:
        return math.pi * self.R**2

    @property
    def half_extents(self) -> tuple[float, float]:
        return self.R, self.R

    def scaled(self, factor: float) -> Circle:
        return Circle(self.R * factor)

    def spec(self) -> str:
        return f"circle:{self.R:g}"


@dataclass(frozen=True)
class Ellipse(WoundShape):
    """An elliptical wound with semi-axes ``A`` along x and ``B`` along y [mm]."""

    A: float
    B: float

    def quadrant_angles(self, n: int) -> Array:
        return _arc_length_angles(self.points, n)

    def points(self, theta: Array) -> Array:
        return np.stack([self.A * np.cos(theta), self.B * np.sin(theta)])

    def nearest(self, X: Array) -> tuple[Array, Array]:
        # Newton on the stationarity of |P(th) - X|^2, started from a dense sample.
        shape = X.shape[1:]
        x, y = X[0].ravel(), X[1].ravel()
        th_s = np.linspace(-math.pi, math.pi, 721)
        ps = self.points(th_s)
        d2 = (x[:, None] - ps[0]) ** 2 + (y[:, None] - ps[1]) ** 2
        th = th_s[np.argmin(d2, axis=1)]
        a, b = self.A, self.B
        for _ in range(30):
            c, s = np.cos(th), np.sin(th)
            f = (a * c - x) * (-a * s) + (b * s - y) * (b * c)
            df = (a * a * s * s + (a * c - x) * (-a * c)) + (b * b * c * c + (b * s - y) * (-b * s))
            step = f / np.where(np.abs(df) > 1e-300, df, 1e-300)
            th = th - step
            if np.max(np.abs(step)) < 1e-15:
                break
        c, s = np.cos(th), np.sin(th)
        p = np.stack([a * c, b * s])
        nrm = np.stack([b * c, a * s])  # outward normal of the ellipse
        nrm = nrm / np.hypot(nrm[0], nrm[1])
        return p.reshape(2, *shape), nrm.reshape(2, *shape)

    @property
    def area(self) -> float:
        return math.pi * self.A * self.B

    @property
    def half_extents(self) -> tuple[float, float]:
        return self.A, self.B

    def scaled(self, factor: float) -> Ellipse:
        return Ellipse(self.A * factor, self.B * factor)

    def spec(self) -> str:
        return f"ellipse:{self.A:g},{self.B:g}"


@dataclass(frozen=True)
class Slash(WoundShape):
    """A slash: length ``L`` along x, width ``W`` along y, semicircular ends [mm]."""

    L: float
    W: float

    @property
    def _c(self) -> float:
        return 0.5 * (self.L - self.W)  # half-length of the straight part

    def quadrant_angles(self, n: int) -> Array:
        # parameter = arc length from (L/2, 0): first the quarter circle, then the flat part
        r, c = 0.5 * self.W, self._c
        total = 0.5 * math.pi * r + c
        return np.linspace(0.0, total, n + 1)

    def points(self, theta: Array) -> Array:
        r, c = 0.5 * self.W, self._c
        total = 0.5 * math.pi * r + c
        s = np.mod(np.asarray(theta, dtype=float), 4.0 * total)
        # unfold the quadrant parameter by mirror symmetry
        q = np.floor_divide(s, total).astype(int)
        u = s - q * total
        u = np.where(q % 2 == 1, total - u, u)
        on_arc = u <= 0.5 * math.pi * r
        phi = np.where(on_arc, u / r, 0.5 * math.pi)
        x = np.where(on_arc, c + r * np.cos(phi), c - (u - 0.5 * math.pi * r))
        y = np.where(on_arc, r * np.sin(phi), r)
        sx = np.where((q == 1) | (q == 2), -1.0, 1.0)
        sy = np.where(q >= 2, -1.0, 1.0)
        return np.stack([sx * x, sy * y])

    def nearest(self, X: Array) -> tuple[Array, Array]:
        c = self._c
        qx = np.clip(X[0], -c, c)
        d = np.stack([X[0] - qx, X[1]])
        nrm = d / np.hypot(d[0], d[1])
        return np.stack([qx, np.zeros_like(qx)]) + 0.5 * self.W * nrm, nrm

    @property
    def area(self) -> float:
        r = 0.5 * self.W
        return math.pi * r * r + 2.0 * r * (self.L - self.W)

    @property
    def half_extents(self) -> tuple[float, float]:
        return 0.5 * self.L, 0.5 * self.W

    def scaled(self, factor: float) -> Slash:
        return Slash(self.L * factor, self.W * factor)

    def spec(self) -> str:
        return f"slash:{self.L:g},{self.W:g}"


_NUM = r"([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)"


def parse_wound(text: str | WoundShape, outer_radius: float | None = None) -> WoundShape:
    """A wound from ``circle:R``, ``ellipse:A,B`` or ``slash:L,W`` [mm] (or a shape).

    Raises :class:`~morphowound.errors.ParameterError` naming ``wound``, the value and the
    valid forms and ranges: every length > 0, a slash with L >= W, and the wound inside
    half the outer radius ``outer_radius`` [mm] of the intact skin when it is given.
    """
    valid = "circle:R, ellipse:A,B or slash:L,W with lengths > 0 mm (slash: L >= W)"
    if isinstance(text, WoundShape):
        shape = text
    else:
        s = str(text).strip().lower()
        m = (re.fullmatch(rf"circle:{_NUM}", s) or re.fullmatch(rf"ellipse:{_NUM},{_NUM}", s)
             or re.fullmatch(rf"slash:{_NUM},{_NUM}", s))
        if m is None:
            raise ParameterError(f"wound = {text!r} is not a wound shape; write {valid}",
                                 name="wound", value=text, valid=valid)
        vals = [float(v) for v in m.groups()]
        if any(not (math.isfinite(v) and v > 0.0) for v in vals):
            raise ParameterError(f"wound = {text!r}: every length must be > 0 mm",
                                 name="wound", value=text, valid=valid)
        kind = s.split(":")[0]
        if kind == "circle":
            shape = Circle(vals[0])
        elif kind == "ellipse":
            shape = Ellipse(vals[0], vals[1])
        else:
            if vals[0] < vals[1]:
                raise ParameterError(
                    f"wound = {text!r}: a slash's length L = {vals[0]:g} mm must be at least "
                    f"its width W = {vals[1]:g} mm", name="wound", value=text, valid=valid)
            shape = Slash(vals[0], vals[1])
    if outer_radius is not None and max(shape.half_extents) > 0.5 * outer_radius:
        raise ParameterError(
            f"wound = {shape.spec()!r} reaches {max(shape.half_extents):g} mm from the centre; "
            f"it must lie within half the domain radius B = {outer_radius:g} mm",
            name="wound", value=shape.spec(), valid=f"half-extents <= {0.5 * outer_radius:g} mm")
    return shape


@dataclass(frozen=True)
class PlanarMesh:
    """A quadratic triangular mesh of the dermis in S0 with its boundaries.

    ``mesh`` is a ``skfem.MeshTri2``; ``boundaries`` name facet index arrays
    ``wound``, ``outer`` and, on a sector, ``sym_start`` (on y = 0) and ``sym_end`` (on
    the ray at angle 2 pi / sectors). ``sectors`` is 1 for the whole disc, 4 for the
    quadrant x, y >= 0, more for a thin wedge of a circle (an axisymmetric check).
    ``wound_shape`` is the wound in S0 [mm], ``B0`` the outer radius [mm].
    """

    mesh: object
    sectors: int
    wound_shape: WoundShape
    B0: float
    n_angular: int
    n_radial: int

    @property
    def quarter(self) -> bool:
        """Whether the mesh is a sector with symmetry conditions (not the whole disc)."""
        return self.sectors > 1

    @property
    def end_direction(self) -> Array:
        """Unit vector along the second straight edge of a sector."""
        phi = 2.0 * math.pi / self.sectors
        return np.array([math.cos(phi), math.sin(phi)])

    @property
    def multiplicity(self) -> int:
        """How many copies of the mesh make the full disc."""
        return self.sectors

    @property
    def elements(self) -> int:
        """Triangles of the whole disc (the quadrant's times 4)."""
        return int(self.mesh.t.shape[1]) * self.multiplicity  # type: ignore[attr-defined]


def build_mesh(shape: WoundShape, B0: float, mesh_size: float, *, quarter: bool = True,
               stretch: float = 1.0, wedge: int | None = None,
               cluster: float | None = None, rings: int | None = None,
               pattern: str | None = None, tip_size: float | None = None) -> PlanarMesh:
    """The graded quadratic mesh around ``shape`` (S1 [mm]) in S0.

    Parameters
    ----------
    shape : WoundShape
        The wound in the intact skin S1 [mm].
    B0 : float
        Outer radius in S0 [mm].
    mesh_size : float
        Element edge length along the wound edge in S1 [mm] (> 0); the rings follow at
        an aspect ratio near 1, growing geometrically towards the outer circle.
    quarter : bool
        The quadrant x, y >= 0 (default) or the full disc (the quadrant mirrored).
    stretch : float
        In-plane stretch s of S1 relative to S0: the wound in S0 is ``shape`` / s.
    wedge : int, optional
        For a circle only: the wedge of angle 2 pi / ``wedge`` (>= 8) with symmetry
        conditions on both straight edges, which admits no edge wrinkle of mode below
        ``wedge`` / 2: the axisymmetric problem on a planar mesh.
    pattern : str, optional
        How each cell of the structured grid is split into two triangles. ``"checker"``
        (the default for a circle): the diagonals alternate from cell to cell, so the
        mesh of a circle is mirror-symmetric about every radial grid line and its
        discretisation error has no Fourier mode longer than two angular cells.
        ``"mirror"`` (the default for the other shapes, whose skewed cells near the ends
        the checkerboard can fold): one direction in the first half of the quadrant, the
        other in the second; on a circle this mesh is symmetric about 45 degrees only, its
        error carries cos 4 theta, and that seeded an edge wave from day 8
        (docs/planar.md).
    tip_size : float, optional
        Not for a circle: the element edge along the wound edge [mm, S1] at the ends of
        the major axis (x for an ellipse with A >= B and a slash, y otherwise), the
        spacing recovering to ``mesh_size`` over about 0.3 of the quadrant's edge
        (:func:`_graded_angles`); the rings stay those of the uniform mesh. Default
        None (and ``mesh_size`` itself): the edge equally spaced. docs/planar.md (the ends
        of elongated wounds) compares ``TIP_FRACTION`` (0.2) times ``mesh_size``.
    """
    from skfem import MeshTri1, MeshTri2

    if pattern is None:
        pattern = "checker" if isinstance(shape, Circle) else "mirror"
    if pattern not in ("checker", "mirror"):
        raise ParameterError(f"pattern = {pattern!r} is not a mesh pattern", name="pattern",
                             value=pattern, valid="'checker' or 'mirror'")

    if tip_size is not None and (isinstance(shape, Circle) or not (
            math.isfinite(tip_size) and 0.0 < tip_size <= mesh_size)):
        raise ParameterError(
            f"tip_size = {tip_size!r} mm is not valid: it grades the edge of an ellipse or a "
            f"slash towards its ends and must be in (0, mesh_size = {mesh_size:g}] mm",
            name="tip_size", value=tip_size, valid=f"(0, {mesh_size:g}] mm, not a circle")
    if not (math.isfinite(mesh_size) and mesh_size > 0.0):
        raise ParameterError(f"mesh_size = {mesh_size!r} mm is not valid: it must be in "
                             "(0, inf) mm",
                             name="mesh_size", value=mesh_size, valid="(0, inf) mm")
    w0 = shape.scaled(1.0 / stretch)
    quarter_perimeter = float(np.sum(np.hypot(*np.diff(w0.points(
        w0.quadrant_angles(2048)), axis=1)))) * stretch
    nq = 2 * max(1, math.ceil(0.5 * quarter_perimeter / mesh_size))  # even
    sectors = 4 if quarter else 1
    if wedge is not None:
        if not isinstance(shape, Circle) or int(wedge) != wedge or wedge < 8:
            raise ParameterError(f"wedge = {wedge!r}: a wedge is for a circle, with an "
                                 "integer number of sectors >= 8", name="wedge", value=wedge,
                                 valid="an integer >= 8 (circle only)")
        sectors = int(wedge)
        nq = 2 * max(1, math.ceil(0.5 * 4 * quarter_perimeter / sectors / mesh_size))
    rho = w0.equivalent_radius
    if 2.0 * max(w0.half_extents) >= B0:
        raise ParameterError(f"the wound {shape.spec()} does not fit inside half the domain",
                             name="wound", value=shape.spec(), valid=f"< {0.5 * B0 * stretch:g} mm")
    # rings: element edge near the wound edge ~ mesh_size radially as along the edge
    # (the radius grows geometrically, so the aspect ratio stays near 1 on a circle)
    n_turn = max(4 * quarter_perimeter / mesh_size, 4.0 * nq if sectors <= 4 else 0.0)
    # the clustering epsilon [mm, S0]: a twentieth of the radius, but not below 0.4 of
    # the spacing along the edge (thinner curved elements defeat the inverse
    # isoparametric map of the edge integrals)
    h_edge = 2.0 * math.pi * rho / n_turn
    eps_ = max(_CLUSTER * rho, 0.4 * h_edge) if cluster is None else cluster
    # rings uniform in ln(d + eps) with steps of half the angular step 2 pi / n_turn:
    # far from the edge elements of aspect ratio <= 2, near it eps-fine rings
    nr = max(2, math.ceil(_RING_FACTOR * n_turn * math.log((B0 - rho + eps_) / eps_)
                          / (2.0 * math.pi))) if rings is None else int(rings)
    if nq * nr * 8 > 400_000:
        raise ParameterError(f"mesh_size = {mesh_size:g} mm gives {8 * nq * nr} triangles "
                             "(more than 400000)", name="mesh_size", value=mesh_size,
                             valid=f">= {mesh_size * math.sqrt(nq * nr * 8 / 400_000):.3g} mm")
    ts = w0.quadrant_angles(nq)  # the shape's parameter of each angular node
    sfrac = np.linspace(0.0, 1.0, nq + 1)  # arc-length fraction of each angular node
    graded = sectors <= 4 and tip_size is not None and tip_size < mesh_size
    if sectors > 4:
        ts = np.linspace(0.0, 2.0 * math.pi / sectors, nq + 1)
    elif graded:
        assert tip_size is not None
        ts, sfrac = _graded_angles(w0, mesh_size / stretch, tip_size / stretch)
        nq = ts.size - 1
    turn = 1.0 / max(sectors, 4)  # the fraction of a turn of the mesh's sector

    eps = eps_
    s0, s1 = math.log(eps), math.log(B0 - rho + eps)

    def xmap(xi: Array, th: Array, fr: Array) -> Array:
        # rings uniform in ln(d + eps), d the distance from the edge on a circle: the
        # boundary layer of the stress and growth at the wound edge is resolved
        g = (np.exp(s0 + (s1 - s0) * xi) - eps) / (B0 - rho)
        inner = w0.points(th)
        outer = B0 * np.stack([np.cos(2 * math.pi * fr), np.sin(2 * math.pi * fr)])
        return (1.0 - g) * inner + g * outer  # type: ignore[no-any-return]

    xi = np.linspace(0.0, 1.0, nr + 1)
    Ii, J = np.meshgrid(np.arange(nr + 1), np.arange(nq + 1), indexing="ij")
    idx = Ii * (nq + 1) + J
    # two triangles per cell (see ``pattern``): with the checkerboard the circle's mesh is
    # symmetric about every radial grid line, so it seeds no edge mode longer than two
    # cells (the mirror pattern's flip at 45 degrees seeded cos 4 theta, docs/planar.md)
    tri = []
    for i in range(nr):
        for j in range(nq):
            a, b, c, d = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            flip = (i + j) % 2 == 1 if pattern == "checker" else 2 * j >= nq
            tri += [(a, b, d), (b, c, d)] if flip else [(a, b, c), (a, c, d)]
    t = np.array(tri, dtype=np.int64).T
    # parameter coordinates of each node: (xi, quadrant parameter index j)
    pxi = xi[Ii.ravel()]
    pj = J.ravel().astype(float)

    def param_to_x(px: Array, pjj: Array) -> Array:
        th = np.interp(pjj, np.arange(nq + 1), ts)  # exact on a circle and a slash
        # the outer circle's node at the arc-length fraction of the edge node (j / nq
        # unless the edge is graded)
        fr = np.interp(pjj, np.arange(nq + 1), sfrac) if graded else pjj / nq
        return xmap(px, th, turn * fr)

    if sectors > 1:
        P = param_to_x(pxi, pj)
        tt, pxi_t, pj_t = t, pxi, pj
    else:
        # mirror the quadrant into the four quadrants; node (i, j) -> angular index
        n_ang = 4 * nq
        maps = [lambda j: j, lambda j: 2 * nq - j, lambda j: 2 * nq + j, lambda j: n_ang - j]
        gid = np.full((nr + 1, n_ang), -1, dtype=np.int64)
        gid[:, :] = (np.arange(nr + 1)[:, None] * n_ang + np.arange(n_ang)[None, :])
        tris = []
        for k, mp in enumerate(maps):
            jj = np.mod(mp(J), n_ang)
            g = gid[Ii, jj].ravel()
            tk = g[t]
            if k in (1, 3):
                tk = tk[[0, 2, 1]]
            tris.append(tk)
        tt = np.concatenate(tris, axis=1)
        full_i, full_j = np.meshgrid(np.arange(nr + 1), np.arange(n_ang), indexing="ij")
        pxi_t = xi[full_i.ravel()]
        pj_t = full_j.ravel().astype(float)
        P = _full_points(param_to_x, pxi_t, pj_t, nq)
    m1 = MeshTri1(np.ascontiguousarray(P), np.ascontiguousarray(tt))
    m2 = MeshTri2.from_mesh(m1)
    # mid-edge nodes on the map: the midpoint in parameter space of each facet
    f = m2.facets
    a_xi, b_xi = pxi_t[f[0]], pxi_t[f[1]]
    a_j, b_j = pj_t[f[0]], pj_t[f[1]]
    if sectors == 1:
        n_ang = 4 * nq
        wrap = np.abs(a_j - b_j) > n_ang / 2
        # unwrap the end with the smaller index (both masks taken before either changes)
        a_low, b_low = wrap & (a_j < b_j), wrap & (b_j < a_j)
        a_j = np.where(a_low, a_j + n_ang, a_j)
        b_j = np.where(b_low, b_j + n_ang, b_j)
        mid = _full_points(param_to_x, 0.5 * (a_xi + b_xi), np.mod(0.5 * (a_j + b_j), n_ang), nq)
    else:
        mid = param_to_x(0.5 * (a_xi + b_xi), 0.5 * (a_j + b_j))
    doflocs = m2.doflocs.copy()
    doflocs[:, m1.p.shape[1]:] = mid
    from dataclasses import replace

    m2 = replace(m2, doflocs=np.ascontiguousarray(doflocs))
    # boundaries from the parameter coordinates of the facet ends
    bf = m2.boundary_facets()
    fx0, fx1 = pxi_t[f[0, bf]], pxi_t[f[1, bf]]
    fj0, fj1 = pj_t[f[0, bf]], pj_t[f[1, bf]]
    bnd = {"wound": bf[(fx0 == 0.0) & (fx1 == 0.0)], "outer": bf[(fx0 == 1.0) & (fx1 == 1.0)]}
    if sectors > 1:
        bnd["sym_start"] = bf[(fj0 == 0) & (fj1 == 0)]
        bnd["sym_end"] = bf[(fj0 == nq) & (fj1 == nq)]
    m2 = replace(m2, _boundaries=bnd)
    detj = _min_jacobian(m2)
    if not detj > 0.0:
        raise ParameterError(f"the mesh of {shape.spec()} at mesh_size = {mesh_size:g} mm "
                             "folds over; choose a smaller mesh size", name="mesh_size",
                             value=mesh_size, valid="smaller")
    return PlanarMesh(m2, sectors, w0, B0, max(sectors, 4) * nq, nr)


#: The graded edge of docs/planar.md (the ends of elongated wounds): the spacing at the
#: ends of an ellipse's or a slash's major axis as a fraction of the mesh size.
TIP_FRACTION = 0.2
_TIP_WIDTH = 0.3  # fraction of the quadrant's edge over which the graded spacing recovers


def _graded_angles(shape: WoundShape, h: float, h_tip: float) -> tuple[Array, Array]:
    """Parameters and arc-length fractions of the quadrant's edge nodes, graded towards
    the end of the major axis [lengths in the shape's own units, mm].

    The spacing of the k-th element from the tip is proportional to
    1 - (1 - r) exp(-k / (n w)), r = h_tip / h and w = 0.3 (in arc length): r times the
    largest spacing at the tip, recovering to the largest over the first fraction w or so
    of the edge. n is the even count that makes the largest spacing ``h`` as n grows
    (within the discreteness of n, a few per cent), so meshes of different h are scaled
    copies of one another up to rounding n. Returns
    (parameters (n + 1), fractions (n + 1)) from (x, 0) to (0, y)."""
    th = np.linspace(0.0, 0.5 * math.pi, _SAMPLES + 1)
    if isinstance(shape, Slash):
        th = np.linspace(0.0, float(shape.quadrant_angles(1)[-1]), _SAMPLES + 1)
    p = shape.points(th)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=1)))])
    total = float(s[-1])
    r, w = h_tip / h, _TIP_WIDTH
    # the mean of the relative spacings below as n -> infinity: n proportional to 1 / h
    norm = 1.0 - (1.0 - r) * w * (1.0 - math.exp(-1.0 / w))
    n = 2 * max(1, math.ceil(0.5 * total / (h * norm)))
    # spacings proportional to 1 - (1 - r) exp(-k / (n w)), k = 0 .. n - 1
    ds = 1.0 - (1.0 - r) * np.exp(-np.arange(n) / (n * w))
    u = np.concatenate([[0.0], np.cumsum(ds)]) / float(np.sum(ds))
    u[-1] = 1.0
    hx, hy = shape.half_extents
    if hx < hy:  # the tip at the end of the quadrant's edge, on the y axis
        u = 1.0 - u[::-1]
    return np.interp(u * total, s, th), u  # type: ignore[return-value]


def _full_points(param_to_x, pxi: Array, pj: Array, nq: int) -> Array:  # type: ignore[no-untyped-def]
    """Points of the full disc from angular index pj in [0, 4 nq) by mirroring the
    quadrant map (so the full mesh is exactly symmetric)."""
    q = np.floor_divide(pj, nq).astype(int) % 4
    u = pj - q * nq
    u = np.where(q % 2 == 1, nq - u, u)
    P = param_to_x(pxi, u)
    sx = np.where((q == 1) | (q == 2), -1.0, 1.0)
    sy = np.where(q >= 2, -1.0, 1.0)
    return np.stack([sx * P[0], sy * P[1]])


def _min_jacobian(m2: object) -> float:
    from skfem import CellBasis, ElementTriP1

    basis = CellBasis(m2, ElementTriP1(), intorder=4)
    det = basis.mapping.detDF(basis.X)  # (elements, points); skfem may reorder vertices
    sign = np.sign(det[:, :1])
    return float(np.min(det * sign))
