r"""Mixed P2/P1 finite elements, Newton and BDF time stepping of the planar model.

Unknowns: the in-plane displacement u from S0 (quadratic, Taylor-Hood P2), the pressure p
(linear, P1), the axial stretch lambda (one number), and the log growth stretches
ln gamma_i at every quadrature point. With drag q (paper Eq 25: a body force -q v per
unit current volume, v the in-plane velocity) the weak balance laws at time t are, per
unit stress-free thickness L0 (S0 area dA, reference edge length dS),

.. math::

    \int P : \nabla w\,dA + \int g\,q\,v\cdot w\,dA
        - \oint \sigma_b\,\lambda\,\mathrm{cof}(F_p) N\cdot w\,dS = 0,\qquad
    \int (J - g)\,\pi\,dA = 0,\qquad
    \int P_{zz}\,dA = N_z(\lambda, t) / m,

with w, pi the test functions, m the number of copies of the mesh in the disc (4 on a
quadrant). sigma_b is the prescribed normal traction of the edge (Cauchy t = sigma_b n
on the current edge): T_res on the outer circle (Eq 29i) and the contraction
f a H(t) on the wound edge (Eq 27-28), a being the radius of the circle of the current
wound area (on a circle this is the wound radius, so the condition is Eq 29h). The last
equation is the axial condition (Eq 29j and its alternatives, docs/model.md §8):
(2 pi / lambda) int g T_zz R0 dR0 of the axisymmetric model is the integral of P_zz.

Time: BDF2 with variable steps (BDF1 on the first step of each segment), for the
drag velocity and the growth law alike; the step is controlled by the difference of
the solution at the wound edge and its polynomial predictor (a local error estimate).
Each step is solved by Newton on (u, p, lambda) with the consistent tangent at fixed
growth (factorised once and kept while the steps shrink tenfold per iteration, refactorised
otherwise) and a backtracking line search, the growth update at the quadrature points
(ln gamma_{n+1} from the BDF formula with the stresses of the iterate) being applied
between Newton iterations until both have converged (a staggered fixed point, which
converges because dt k T << 1).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..errors import SolverError
from ..growth import GrowthLaw
from .geometry import PlanarMesh
from .mechanics import Constitutive

__all__ = ["PlanarFE", "State", "bordered_factor"]

Array = npt.NDArray[np.float64]
#: The shortest time step [day] (under 1 ms): a step this short that still misses the
#: tolerance ends the run (step size underflow) instead of being accepted unjudged.
MIN_STEP = 1e-8


@dataclass
class State:
    """The solution at one time: t [day], nodal displacement U (2 * nodes) [mm] from S0,
    nodal pressure P [MPa], lambda [-], nodal ln gamma (3, nodes) [-]."""

    t: float
    U: Array
    P: Array
    lam: float
    lng: Array  # (3, P2 nodes): growth is a continuous quadratic field
    #: length of the line along which the wound's sides are joined [mm] (whole disc)
    joined: float = 0.0
    #: the dofs held on a mirror axis (:meth:`PlanarFE.zip_contacts`) in this state
    zipped: tuple[int, ...] = ()


@dataclass
class Loads:
    """The boundary and axial conditions on one segment of the protocol."""

    h0: float = 0.0  # contraction switch H = h0 + h1 t (Eq 28)
    h1: float = 0.0
    growth: bool = False
    axial: str = "spring"
    load: float = 0.0  # N_z [N] for the kind 'load'
    lam_hold: float = math.nan  # lambda for the kind 'stretch'


@dataclass
class StepStats:
    """The work of a march: the Newton iterations of each accepted step, the rejected
    steps, the assemblies and factorisations of the Jacobian, and the joins (the time
    [day] at which edge nodes reached a mirror axis, and how many; the closure rule
    ``join``)."""

    newton: list[int] = field(default_factory=list)
    rejected: int = 0
    located: int = 0  # steps shortened to a node's arrival at an axis (joins)
    assemblies: int = 0
    factorizations: int = 0
    joins: list[tuple[float, int]] = field(default_factory=list)  # (t [day], nodes joined)


class PlanarFE:
    """The discrete planar model on one mesh (see the module docstring).

    Parameters
    ----------
    pmesh : PlanarMesh
    constitutive : Constitutive
    growth : GrowthLaw
    q : float
        Drag [MPa day / mm^2] (> 0: the drag also fixes the rigid motions).
    f, T_res, eta, lambda_1 : float
        Contraction [MPa/mm], residual tension [MPa], axial spring [N], intact axial
        stretch [-].
    """

    def __init__(self, pmesh: PlanarMesh, constitutive: Constitutive, growth: GrowthLaw,
                 *, q: float, f: float, T_res: float, eta: float, lambda_1: float,
                 intorder: int = 4) -> None:
        from skfem import CellBasis, ElementTriP1, ElementTriP2

        self.pm = pmesh
        mesh: Any = pmesh.mesh
        self.law = constitutive
        self.growth = growth
        self.q, self.f, self.T_res, self.eta, self.lambda_1 = q, f, T_res, eta, lambda_1
        self.m = pmesh.multiplicity
        ub = CellBasis(mesh, ElementTriP2(), intorder=intorder)
        pb = CellBasis(mesh, ElementTriP1(), mapping=ub.mapping, quadrature=ub.quadrature)
        self.ub, self.pb = ub, pb
        self.nn = ub.N  # scalar P2 dofs
        self.nu = 2 * self.nn
        self.np_ = pb.N
        self.ndof = self.nu + self.np_ + 1
        self.il = self.ndof - 1  # index of lambda
        self.phi = np.stack([np.asarray(b[0]) for b in ub.basis])  # (6, E, Q)
        self.dphi = np.stack([b[0].grad for b in ub.basis])  # (6, 2, E, Q)
        self.psi = np.stack([np.asarray(b[0]) for b in pb.basis])  # (3, E, Q)
        self.dx = ub.dx  # (E, Q)
        ed = ub.element_dofs  # (6, E)
        self.ed = ed
        mloc = np.einsum("aeq,beq,eq->abe", self.phi, self.phi, ub.dx)
        mass = sps.coo_matrix((mloc.ravel(), (np.broadcast_to(ed[:, None], mloc.shape).ravel(),
                                             np.broadcast_to(ed[None, :], mloc.shape).ravel())),
                              shape=(self.nn, self.nn)).tocsc()
        self._mass_lu = spla.splu(mass)
        self.udofs = np.stack([2 * ed, 2 * ed + 1], axis=1).reshape(12, -1)  # (a, i) -> 2a+i
        self.pdofs = pb.element_dofs + self.nu  # (3, E)
        self.Xn = ub.doflocs  # (2, nn) nodal positions in S0
        Xq = np.asarray(ub.global_coordinates())  # (2, E, Q)
        self.Xq = Xq
        _p, nrm = pmesh.wound_shape.nearest(Xq)
        self.eR = nrm  # (2, E, Q) the local "radial" growth direction
        self.eT = np.stack([-nrm[1], nrm[0]])
        self.facets = {}
        for name in ("wound", "outer"):
            fd = _facet_data(mesh, mesh.boundaries[name], intorder)
            fd["udofs"] = np.stack([2 * fd["edofs"], 2 * fd["edofs"] + 1],
                                   axis=1).reshape(12, -1)
            self.facets[name] = fd
        wd = ub.get_dofs(facets=mesh.boundaries["wound"])
        self.wound_nodes = np.unique(np.concatenate([wd.nodal["u"], wd.facet["u"]]))
        # symmetry conditions: a node on a straight edge of a sector moves along it,
        # u = s d; the reduced unknowns are the free dofs and the s of those nodes
        tmat = sps.identity(self.ndof, format="lil")
        drop: list[int] = []
        sym_nodes: list[int] = []
        sym_dirs: list[Array] = []
        if pmesh.quarter:
            for name, d in (("sym_start", np.array([1.0, 0.0])),
                            ("sym_end", pmesh.end_direction)):
                dd = ub.get_dofs(facets=mesh.boundaries[name])
                for node in np.concatenate([dd.nodal["u"], dd.facet["u"]]):
                    sym_nodes.append(int(node))
                    sym_dirs.append(d)
                    if abs(d[1]) < 1e-15 or abs(d[0]) < 1e-15:
                        drop.append(int(2 * node + (1 if abs(d[1]) < 1e-15 else 0)))
                    else:  # the x dof carries s: u = s d
                        tmat[2 * node, 2 * node] = d[0]
                        tmat[2 * node + 1, 2 * node] = d[1]
                        drop.append(int(2 * node + 1))
        self._tmat = tmat.tocsr()
        self._drop = sorted(set(drop))
        #: the nodes under a symmetry condition and the unit direction of their edge:
        #: :meth:`apply_constraints` puts their displacement on that line
        self._sym_nodes = np.array(sym_nodes, dtype=int)
        dirs = np.array(sym_dirs, dtype=float).reshape(-1, 2).T  # (2, n)
        self._sym_dirs = np.where(np.abs(dirs) < 1e-15, 0.0, dirs)  # the axes exactly
        #: zipped wound-edge dofs (node's y dof for the x axis, x dof for the y axis), held
        #: at the value that puts the node on the axis (:meth:`zip_contacts`)
        self.zipped: dict[int, float] = {}
        self._constrain()
        self.stats = StepStats()
        self._pattern()
        self._area0 = self.wound_area(np.zeros(self.ndof))  # S0 [mm^2]

    def _constrain(self) -> None:
        """The reduced unknowns: every dof but the symmetry conditions' and the zipped
        nodes' (whose value is prescribed, so their increment is zero)."""
        self.fixed = np.unique(np.array([*self._drop, *self.zipped], dtype=int))
        self.free = np.setdiff1d(np.arange(self.ndof), self.fixed)
        self.T = self._tmat[:, self.free]  # full increment = T @ reduced increment

    # ------------------------------------------------------------------ contact
    def contacts(self, state: State, gap: float, slope: float = 0.0) -> list[tuple[int, float]]:
        """Wound-edge nodes that reach a mirror axis in ``state`` and are not joined yet:
        (dof, value) pairs, the dof being the node's coordinate across that axis (y for
        the x axis, x for the y axis) and the value the displacement that puts it on the
        axis. Only on the quadrant and the disc (a wedge is the axisymmetric check).

        A node that starts off the axis reaches it when its current coordinate across
        it, signed as in S0, is <= ``gap`` [mm] (crossing included); and the edge node
        next to the mouth of the line already on the axis (the joined node nearest the
        centre, or the end of the axis before any has joined) when it is nearer the axis
        than ``slope`` times its distance from the mouth along the axis: the edge meets
        the axis there at an angle below atan(slope), a cusp, where the sides have met."""
        if self.pm.sectors > 4:
            return []
        d = self.wound_nodes
        zipped = set(self.zipped)
        out = []
        for k in (1, 0):  # across the x axis (y), across the y axis (x)
            along = 1 - k
            X = self.Xn[k, d]
            off = np.abs(X) > 1e-9
            dofs = 2 * d + k
            x = X + state.U[dofs]
            hit = off & (x * np.sign(X) <= gap)
            z = np.array([int(q) in zipped for q in dofs])
            if slope > 0.0 and np.any(~off):
                line = z | ~off
                pos = np.abs(self.Xn[along, d] + state.U[2 * d + along])
                # the mouth: the node of the line nearest the centre, on each side
                cand = off & ~z
                if np.any(cand):
                    m = np.flatnonzero(line)[np.argmin(pos[line])]
                    dist0 = np.hypot(self.Xn[0, d] - self.Xn[0, d[m]],
                                     self.Xn[1, d] - self.Xn[1, d[m]])
                    c = np.flatnonzero(cand)[np.argmin(dist0[cand])]
                    run = pos[m] - pos[c]
                    if run > 0.0 and abs(x[c]) <= slope * run:
                        hit[c] = True
            out += [(int(q), float(-Xk)) for q, Xk in zip(dofs[hit], X[hit], strict=True)
                    if int(q) not in zipped]
        return out

    def contact_fraction(self, before: State, after: State, pairs: list[tuple[int, float]],
                         gap: float) -> float:
        """The fraction of the step from ``before`` to ``after`` at which the contact nodes
        ``pairs`` (:meth:`contacts`) reach half the ``gap`` [mm] from their axis, by
        linear interpolation of their distance from it, for those that passed it by more
        than the gap in ``after`` (a join would move them by more than the gap); 1 when
        none did.

        A join holds a node on the axis from the end of the step on; a node that passed the
        axis by a distance D in the step is moved back by D in the step's own duration.
        Without this a step of 0.3 day on the slash 11.126 x 5 brought four nodes of its
        flat side from 0.011-0.032 mm above the axis to beyond it, the join pulled them
        back, the step's error estimate then failed at every shorter step (the nodes held
        on the axis) down to 3e-9 day, and the elements beside them folded (det F off det G
        by 44 %, docs/planar.md)."""
        frac = 1.0
        for dof, val in pairs:
            X = -val  # the node's S0 coordinate across the axis
            sgn = 1.0 if X > 0 else -1.0
            d0 = sgn * (X + float(before.U[dof]))
            d1 = sgn * (X + float(after.U[dof]))
            if d1 < -gap and d0 > d1:
                frac = min(frac, max(0.0, (d0 - 0.5 * gap) / (d0 - d1)))
        return frac

    def unzip(self, joins: list[list[int]]) -> list[list[int]]:
        """Undo ``joins`` (the dofs of each :meth:`zip_contacts` call, the last ones made;
        a step that is then shortened: the nodes had not reached the axis at the shorter
        step's end), with their records in ``stats.joins``. Returns []."""
        if joins:
            for dofs in joins:
                for q in dofs:
                    self.zipped.pop(q, None)
            del self.stats.joins[-len(joins):]
            self._constrain()
        return []

    def zip_contacts(self, pairs: list[tuple[int, float]]) -> None:
        """Join the wound's two sides at these nodes: each is held on its axis from now
        on (the dof prescribed, free to slide along the axis), as the symmetry condition
        holds the quadrant's straight edges; the two mirror-image sides are then in
        contact and joined there (docs/planar.md, the closure rule)."""
        for dof, val in pairs:
            self.zipped[dof] = val
        self._constrain()

    def apply_zipped(self, U: Array) -> Array:
        """``U`` with the zipped dofs at their prescribed values."""
        if self.zipped:
            U = U.copy()
            idx = np.fromiter(self.zipped, dtype=int)
            U[idx] = np.fromiter(self.zipped.values(), dtype=float)
        return U

    def apply_constraints(self, U: Array) -> Array:
        """``U`` [mm] with every prescribed dof at its value: the displacement of a node
        under a symmetry condition projected onto the direction of its edge (u = s d;
        on the quadrant u_y = 0 on the x axis and u_x = 0 on the y axis) and the zipped
        dofs at theirs (:meth:`apply_zipped`).

        Newton's increments leave these dofs alone, so without this they would keep the
        value of the time-step predictor, which extrapolates their own history: a
        round-off departure from the condition then grows from step to step (on the
        ellipse 5.657 x 2.828, u_x on the y axis grew from 1e-15 mm at day 6 to 0.07 mm at
        day 18 and the elements along the axis failed; docs/planar.md)."""
        U = self.apply_zipped(U)
        n = self._sym_nodes
        if n.size:
            U = U.copy()
            d = self._sym_dirs
            s = U[2 * n] * d[0] + U[2 * n + 1] * d[1]
            U[2 * n], U[2 * n + 1] = s * d[0], s * d[1]
            if self.zipped:  # a zipped dof on a symmetry edge keeps its zipped value
                U = self.apply_zipped(U)
        return U

    def closed_line(self, state: State) -> tuple[float, float]:
        """(length of the joined line in the whole disc [mm], the largest fraction of the
        wound-edge nodes lying on one axis, from the start or joined: 1 once the wound is
        closed along it) in ``state`` (its ``zipped`` dofs).

        The line along an axis is made of the pieces of the wound edge between two
        neighbouring edge nodes (in their order along the edge) that both lie on that axis,
        joined or on it from the start; its length is the sum of their lengths along the
        axis in the current state, for the whole disc (on the quadrant twice its own: the
        mirror image across the other axis; on the disc half the sum, because both sides of
        the joined line are edge). For a line from the end of the major axis (the root of
        the crease) to the joined node nearest the centre (the mouth) this is the distance
        between the two at both ends of the wound; it also counts a line through the
        centre and, when the middle of a slash's flat sides joins first (it does, on day
        8.4), the lines of the middle and of the ends apart, without the open parts
        between them."""
        d = self.wound_nodes
        zipped = set(state.zipped)
        length, frac = 0.0, 0.0
        order = np.argsort(np.arctan2(self.Xn[1, d], self.Xn[0, d]))  # along the edge
        dd = d[order]
        whole = self.pm.sectors == 1
        for k in (1, 0):
            along = 1 - k
            on = np.abs(self.Xn[k, dd]) <= 1e-9  # on this axis from the start
            z = np.array([int(q) in zipped for q in 2 * dd + k])
            frac = max(frac, float(np.mean(on | z)))
            if not np.any(z):
                continue
            line = on | z
            pos = self.Xn[along, dd] + state.U[2 * dd + along]
            nxt = np.roll(np.arange(dd.size), -1)
            pair = line & line[nxt]
            if not whole:
                pair[-1] = False  # the quadrant's edge does not close on itself
            seg = float(np.sum(np.abs(pos[nxt] - pos)[pair]))
            length += 0.5 * seg if whole else 2.0 * seg
        return length, frac

    def open_half_extents(self, state: State) -> tuple[float, float]:
        """Half-extents [mm] of the open part of the wound along x and y in ``state``:
        the farthest edge point from the centre along each axis, where the edge joined on
        that axis counts only at its nodes next to open edge (the mouths of the joined
        lines; a line itself is not wound): for one line from the end of the major axis,
        the farther of its mouth and the open edge."""
        d = self.wound_nodes
        order = np.argsort(np.arctan2(self.Xn[1, d], self.Xn[0, d]))  # along the edge
        dd = d[order]
        x = self.Xn[:, dd] + np.stack([state.U[2 * dd], state.U[2 * dd + 1]])
        zipped = set(state.zipped)
        whole = self.pm.sectors == 1
        out = []
        for along in (0, 1):
            k = 1 - along  # joined across axis k: the line runs along coordinate `along`
            z = np.array([int(q) in zipped for q in 2 * dd + k])
            on = np.abs(self.Xn[k, dd]) <= 1e-9
            pos = np.abs(x[along])
            if not np.any(z):
                out.append(float(np.max(pos)))
                continue
            shut = z | on
            if np.all(shut):
                out.append(float(np.min(pos[z])))
                continue
            opened = ~shut
            nxt, prv = np.roll(opened, -1), np.roll(opened, 1)
            if not whole:  # the quadrant's edge does not close on itself
                nxt[-1] = prv[0] = False
            mouths = shut & (nxt | prv)
            out.append(float(np.max(pos[opened | mouths])))
        return out[0], out[1]

    def line_elements(self, state: State, root: float = 10.0, mouth: float = 2.0,
                      reach: float = 1.0) -> Array:
        """(E,) bool: the elements at the ends of the major axis of an ellipse or a slash
        and along the joined line in ``state``.

        Marked are every element with a vertex within ``root`` edge spacings (S0, the
        spacing there), but at most ``reach`` [mm], of the wound-edge vertex at an end of
        the major axis (where a crease
        forms and the joined line starts: the strain is singular at its root) or within
        the larger of that distance and ``mouth`` local edge spacings of a mouth of a
        joined line (a joined vertex next to open edge, where the open edge meets the
        line at a corner: for a line from the end, its joined vertex nearest the centre;
        the slash's sides also join first in the middle, and that line has a mouth at
        each end), and the elements
        having a joined wound-edge node (docs/planar.md). None on a circle or a wedge."""
        from .geometry import Circle

        E = self.ed.shape[1]
        shape = self.pm.wound_shape
        if self.pm.sectors > 4 or isinstance(shape, Circle):
            return np.zeros(E, dtype=bool)
        mesh: Any = self.pm.mesh
        d = self.wound_nodes
        nv = mesh.p.shape[1]
        out = np.zeros(E, dtype=bool)
        if state.zipped:
            mark = np.zeros(self.nn, dtype=bool)
            mark[np.fromiter(state.zipped, dtype=int) // 2] = True
            out |= np.any(mark[self.ed], axis=0)
        hx, hy = shape.half_extents
        k = 1 if hx >= hy else 0  # the major axis is the x axis (k = 1) or the y axis
        verts = d[d < nv]  # wound-edge vertices
        Xv = self.Xn[:, verts]
        def spacing(v: int) -> float:  # the edge spacing at wound-edge vertex v (S0)
            dist = np.hypot(Xv[0] - self.Xn[0, v], Xv[1] - self.Xn[1, v])
            return float(np.min(dist[dist > 1e-12]))

        tips = list(verts[np.abs(Xv[k]) <= 1e-9])
        r_tip = min(root * spacing(tips[0]), reach)
        centres = [(v, r_tip) for v in tips]
        zset = {q // 2 for q in state.zipped if q % 2 == k and q // 2 < nv}
        if zset:  # the mouths: the joined vertices next to open edge, along the edge
            vo = verts[np.argsort(np.arctan2(Xv[1], Xv[0]))]
            joined = np.isin(vo, np.fromiter(zset, dtype=int))
            opened = ~(joined | (np.abs(self.Xn[k, vo]) <= 1e-9))
            nxt, prv = np.roll(opened, -1), np.roll(opened, 1)
            if self.pm.sectors != 1:  # the quadrant's edge does not close on itself
                nxt[-1] = prv[0] = False
            centres += [(int(v), max(r_tip, mouth * spacing(int(v))))
                        for v in vo[joined & (nxt | prv)]]
        for c, radius in centres:
            near = np.hypot(mesh.p[0] - self.Xn[0, c], mesh.p[1] - self.Xn[1, c]) <= radius
            out |= np.any(near[mesh.t], axis=0)
        return out

    # ------------------------------------------------------------------ sparse pattern
    def _pattern(self) -> None:
        E = self.dx.shape[0]
        ud, pd = self.udofs, self.pdofs
        il = np.full((1, E), self.il)
        rows, cols = [], []
        for r, c in ((ud, ud), (ud, pd), (pd, ud), (ud, il), (il, ud), (pd, il), (il, pd)):
            rows.append(np.broadcast_to(r[:, None, :], (r.shape[0], c.shape[0], E)).ravel())
            cols.append(np.broadcast_to(c[None, :, :], (r.shape[0], c.shape[0], E)).ravel())
        self._rows = np.concatenate(rows)
        self._cols = np.concatenate(cols)
        frows, fcols = [], []
        for name in ("wound", "outer"):
            fu = self.facets[name]["udofs"]
            nf = fu.shape[1]
            fl = np.full((1, nf), self.il)
            for r, c in ((fu, fu), (fu, fl)):
                frows.append(np.broadcast_to(r[:, None, :], (r.shape[0], c.shape[0], nf)).ravel())
                fcols.append(np.broadcast_to(c[None, :, :], (r.shape[0], c.shape[0], nf)).ravel())
        self._rows = np.concatenate([self._rows, *frows, [self.il]])
        self._cols = np.concatenate([self._cols, *fcols, [self.il]])

    # ------------------------------------------------------------------ fields
    def grad(self, U: Array, dphi: Array, udofs: Any) -> Array:
        """F (2, 2, E, Q) from nodal displacements."""
        ue = U[udofs].reshape(6, 2, -1)  # (a, i, E)
        F = np.einsum("aie,ajeq->ijeq", ue, dphi)
        F[0, 0] += 1.0
        F[1, 1] += 1.0
        return F

    def at_points(self, nodal: Array) -> Array:
        """Interpolate nodal P2 fields (k, nodes) to the quadrature points (k, E, Q)."""
        return np.einsum("kae,aeq->keq", nodal[:, self.ed], self.phi)

    def project(self, vals: Array) -> Array:
        """L2 projection of quadrature-point fields (k, E, Q) onto P2 (k, nodes)."""
        b = np.zeros((vals.shape[0], self.nn))
        loc = np.einsum("keq,aeq,eq->kae", vals, self.phi, self.dx)
        for k in range(vals.shape[0]):
            np.add.at(b[k], self.ed.ravel(), loc[k].ravel())
        return np.stack([self._mass_lu.solve(bk) for bk in b])

    def growth_tensors(self, lng: Array) -> tuple[Array, Array, Array]:
        """(G_p^{-1} (2, 2, E, Q), gamma_z, g = det G) from nodal ln gamma (3, nodes)."""
        lng = self.at_points(lng)
        gr, gt = np.exp(-lng[0]), np.exp(-lng[1])
        eR, eT = self.eR, self.eT
        Gi = gr * eR[:, None] * eR[None, :] + gt * eT[:, None] * eT[None, :]
        return Gi, np.exp(lng[2]), np.exp(lng.sum(axis=0))

    def pressure_q(self, P: Array) -> Array:
        return np.einsum("ce,ceq->eq", P[self.pdofs - self.nu], self.psi)

    def cauchy(self, state: State) -> dict[str, Array]:
        """Cauchy stress at the quadrature points [MPa]: T11, T12, T22, T_zz and its
        components in the growth frame pushed forward (T_rr, T_tt)."""
        return self._cauchy(state.U, state.P, state.lam, state.lng)

    def _cauchy(self, U: Array, P: Array, lam: float, lng: Array) -> dict[str, Array]:
        F = self.grad(U, self.dphi, self.udofs)
        Gi, gz, g = self.growth_tensors(lng)
        A = np.einsum("ikeq,kjeq->ijeq", F, Gi)
        t11, t12, t22, tzz = self.law.kirchhoff(A[0, 0], A[0, 1], A[1, 0], A[1, 1], lam / gz)
        J = (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]) * lam
        c = g / J
        p = self.pressure_q(P) - self.law.kappa * (J / g - 1.0)
        T11, T12, T22, Tzz = c * t11 - p, c * t12, c * t22 - p, c * tzz - p
        er = np.einsum("ijeq,jeq->ieq", F, self.eR)
        er /= np.hypot(er[0], er[1])
        Trr = er[0] * er[0] * T11 + 2 * er[0] * er[1] * T12 + er[1] * er[1] * T22
        Ttt = er[1] * er[1] * T11 - 2 * er[0] * er[1] * T12 + er[0] * er[0] * T22
        return {"T11": T11, "T12": T12, "T22": T22, "T_zz": Tzz, "T_rr": Trr, "T_tt": Ttt,
                "J": J, "g": g}

    def volume_error(self, state: State, *, joined: bool = True) -> tuple[float, Array]:
        """max |det F / det G - 1| over the quadrature points, and where (S0, mm).

        ``joined=False`` leaves out the elements at the ends of the major axis and along
        the joined line (:meth:`line_elements`): a crease forms at the ends, and its root
        is a point where the strain is singular."""
        F = self.grad(state.U, self.dphi, self.udofs)
        _gi, _gz, g = self.growth_tensors(state.lng)
        J = (F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]) * state.lam
        e = np.abs(J / g - 1.0)
        if not joined:
            e = np.where(self.line_elements(state)[:, None], 0.0, e)
        k = np.unravel_index(int(np.argmax(e)), e.shape)
        return float(e[k]), self.Xq[:, k[0], k[1]]

    def wound_area(self, U: Array) -> float:
        """Current area of the wound [mm^2]: -1/2 of the edge integral of x . n."""
        fc = self.facets["wound"]
        F = self.grad(U, fc["dphi"], fc["udofs"])
        ue = U[fc["udofs"]].reshape(6, 2, -1)
        xq = np.einsum("aie,aeq->ieq", ue, fc["phi"])
        # reference coordinates at the facet points: interpolate the nodal positions
        Xe = self.Xn[:, fc["udofs"][0::2] // 2]  # (2, 6, nf)
        xq = xq + np.einsum("iae,aeq->ieq", Xe, fc["phi"])
        N = fc["N"]
        cofN = np.stack([F[1, 1] * N[0] - F[1, 0] * N[1], -F[0, 1] * N[0] + F[0, 0] * N[1]])
        return float(-0.5 * np.sum(fc["dx"] * (xq[0] * cofN[0] + xq[1] * cofN[1]))) * self.m

    def closure(self, state: State) -> str:
        """Why the wound counts as closed in ``state``, or "" while it is open.

        On a quadrant (or the disc) of a wound symmetric about the x axis, the two sides
        meet on the axis: the wound is closed along the x axis when an edge node off the
        axis reaches it (y <= 1e-3 mm in the current state), and along the y axis alike; in
        any case when its area falls below 1e-4 of its area in S0. The model has no
        contact between the closing sides, so a run stops there (status ``closed``)."""
        area = self.wound_area(state.U)
        if area < 1e-4 * self._area0:
            return f"its area is {area:.3g} mm^2"
        if self.pm.sectors > 4:
            return ""
        d = self.wound_nodes
        X, x = self.Xn[:, d], self.Xn[:, d] + np.stack([state.U[2 * d], state.U[2 * d + 1]])
        for k, name in ((1, "x"), (0, "y")):
            off = np.abs(X[k]) > 1e-9  # the nodes that start off this axis
            gap = x[k][off] * np.sign(X[k][off])  # > 0 while that side is off the axis
            if gap.size and float(np.min(gap)) <= 1e-3:
                j = int(np.argmin(gap))
                return f"its sides met on the {name} axis at {name} = {x[1 - k][off][j]:.3g} mm"
        return ""

    def wound_points(self, U: Array) -> Array:
        """Current positions (2, n) of the wound-edge nodes [mm]."""
        d = self.wound_nodes
        return self.Xn[:, d] + np.stack([U[2 * d], U[2 * d + 1]])

    # ------------------------------------------------------------------ assembly
    def axial_target(self, lam: float, loads: Loads) -> tuple[float, float]:
        """(N_z, dN_z/dlambda) [N] of the axial condition."""
        kind = loads.axial
        if kind == "spring":
            return self.eta * (1.0 - lam), -self.eta
        if kind == "spring_intact":
            return self.eta * (1.0 - lam / self.lambda_1), -self.eta / self.lambda_1
        if kind == "free":
            return 0.0, 0.0
        if kind == "load":
            return loads.load, 0.0
        raise SolverError(f"axial condition {kind!r} is not handled here")

    def assemble(self, U: Array, P: Array, lam: float, lng: Array, vel: tuple[float, Array],
                 sig_w: float, loads: Loads, tangent: bool = True,
                 sig_dA: float | None = None) -> tuple[Array, sps.csr_matrix | None]:
        """Residual and (optionally) Jacobian of the step equations.

        ``vel`` = (c0, V): the BDF velocity is v = c0 x + V (nodal, x = X + U);
        ``sig_w`` the wound-edge traction [MPa], ``sig_dA`` its derivative with respect
        to the wound area [MPa/mm^2] (the consistent tangent of f a H, a = sqrt(area/pi)).
        """
        self.stats.assemblies += 1
        F = self.grad(U, self.dphi, self.udofs)
        Gi, gz, g = self.growth_tensors(lng)
        p = self.pressure_q(P)
        dx = self.dx
        if tangent:
            Pp, Pzz, J, dP, dPzz, dJ = self.law.tangent(F, lam, p, Gi, gz, g)
        else:
            Pp, Pzz, J = self.law.piola(F, lam, p, Gi, gz, g)
        c0, V = vel
        xn = np.concatenate([self.Xn[0][:, None], self.Xn[1][:, None]], axis=1).ravel() + U
        vn = c0 * xn + V  # (2 nn) nodal velocity
        ve = vn[self.udofs].reshape(6, 2, -1)
        vq = np.einsum("aie,aeq->ieq", ve, self.phi)
        gq = g * self.q * dx
        R = np.zeros(self.ndof)
        ru = (np.einsum("ijeq,ajeq,eq->aie", Pp, self.dphi, dx)
              + np.einsum("ieq,aeq,eq->aie", vq, self.phi, gq))
        np.add.at(R, self.udofs.ravel(), ru.reshape(12, -1).ravel())
        rp = -np.einsum("eq,ceq,eq->ce", J - g, self.psi, dx)
        np.add.at(R, self.pdofs.ravel(), rp.ravel())
        nz, dnz = (0.0, 0.0) if loads.axial == "stretch" else self.axial_target(lam, loads)
        if loads.axial == "stretch":
            R[self.il] = lam - loads.lam_hold
        else:
            R[self.il] = float(np.sum(Pzz * dx)) - nz / self.m
        blocks: list[Array] = []
        if tangent:
            E = dx.shape[0]
            # C[i, l, j, m] = dP_il / dF_jm
            C = dP[:, :, :4].reshape(2, 2, 2, 2, *dx.shape)
            kuu = np.einsum("aleq,iljmeq,bmeq,eq->aibje", self.dphi, C, self.dphi, dx,
                            optimize=True)
            m_ab = np.einsum("aeq,beq,eq->abe", self.phi, self.phi, gq * c0)
            kuu[:, 0, :, 0] += m_ab
            kuu[:, 1, :, 1] += m_ab
            kup = np.einsum("aleq,ileq,ceq,eq->aice", self.dphi, dP[:, :, 5], self.psi, dx,
                            optimize=True)
            kpu = -np.einsum("ceq,jmeq,bmeq,eq->cbje", self.psi, dJ[:4].reshape(2, 2, *dx.shape),
                             self.dphi, dx, optimize=True)
            kul = np.einsum("aleq,ileq,eq->aie", self.dphi, dP[:, :, 4], dx)
            klu = np.einsum("jmeq,bmeq,eq->bje", dPzz[:4].reshape(2, 2, *dx.shape), self.dphi, dx)
            kpl = -np.einsum("ceq,eq,eq->ce", self.psi, dJ[4], dx)
            klp = np.einsum("ceq,eq,eq->ce", self.psi, dPzz[5], dx)
            if loads.axial == "stretch":
                klu = 0 * klu
                klp = 0 * klp
            blocks = [kuu.reshape(12, 12, E), kup.reshape(12, 3, E), kpu.reshape(3, 12, E),
                      kul.reshape(12, 1, E), klu.reshape(1, 12, E), kpl.reshape(3, 1, E),
                      klp.reshape(1, 3, E)]
            kll = 1.0 if loads.axial == "stretch" else float(np.sum(dPzz[4] * dx)) - dnz / self.m
        fblocks: list[Array] = []
        extra: sps.coo_matrix | None = None
        for name, sig in (("wound", sig_w), ("outer", self.T_res)):
            fc = self.facets[name]
            Ff = self.grad(U, fc["dphi"], fc["udofs"])
            N = fc["N"]
            cofN = np.stack([Ff[1, 1] * N[0] - Ff[1, 0] * N[1],
                             -Ff[0, 1] * N[0] + Ff[0, 0] * N[1]])
            w = sig * fc["dx"]
            rf = -np.einsum("ieq,aeq,eq->aie", cofN, fc["phi"], w * lam)
            np.add.at(R, fc["udofs"].ravel(), rf.reshape(12, -1).ravel())
            if tangent:
                nf = w.shape[0]
                D = np.zeros((2, 2, 2, *N.shape[1:]))
                D[0, 1, 1], D[0, 1, 0], D[1, 0, 1], D[1, 0, 0] = N[0], -N[1], -N[0], N[1]
                kf = -np.einsum("aeq,ijmeq,bmeq,eq->aibje", fc["phi"], D, fc["dphi"], w * lam,
                                optimize=True)
                kfl = -np.einsum("ieq,aeq,eq->aie", cofN, fc["phi"], w)
                fblocks += [kf.reshape(12, 12, nf), kfl.reshape(12, 1, nf)]
                if name == "wound" and sig_dA is not None and sig_dA != 0.0:
                    # the traction f a H depends on the wound's area through a: the
                    # rank-one term d(residual)/d(sigma) x d(sigma)/dU on the edge dofs
                    cw = -np.einsum("ieq,aeq,eq->aie", cofN, fc["phi"], fc["dx"] * lam)
                    ga = self._area_gradient(U)
                    rows_w = fc["udofs"].ravel()
                    vals = np.zeros(self.ndof)
                    np.add.at(vals, rows_w, cw.reshape(12, -1).ravel())
                    nzr = np.flatnonzero(vals)
                    nzc = np.flatnonzero(ga)
                    extra = sps.coo_matrix(
                        (np.outer(vals[nzr], sig_dA * ga[nzc]).ravel(),
                         (np.repeat(nzr, nzc.size), np.tile(nzc, nzr.size))),
                        shape=(self.ndof, self.ndof))
        if not tangent:
            return R, None
        data = np.concatenate([b.ravel() for b in blocks] + [b.ravel() for b in fblocks]
                              + [np.array([kll])])
        K = sps.coo_matrix((data, (self._rows, self._cols)), shape=(self.ndof, self.ndof)).tocsr()
        if extra is not None:
            K = K + extra.tocsr()
        return R, K

    def _area_gradient(self, U: Array) -> Array:
        """d(wound area)/dU (ndof) [mm]: the derivative of :meth:`wound_area`."""
        fc = self.facets["wound"]
        F = self.grad(U, fc["dphi"], fc["udofs"])
        ue = U[fc["udofs"]].reshape(6, 2, -1)
        Xe = self.Xn[:, fc["udofs"][0::2] // 2]
        xq = np.einsum("aie,aeq->ieq", ue, fc["phi"]) + np.einsum("iae,aeq->ieq", Xe, fc["phi"])
        N = fc["N"]
        cofN = np.stack([F[1, 1] * N[0] - F[1, 0] * N[1], -F[0, 1] * N[0] + F[0, 0] * N[1]])
        D = np.zeros((2, 2, 2, *N.shape[1:]))
        D[0, 1, 1], D[0, 1, 0], D[1, 0, 1], D[1, 0, 0] = N[0], -N[1], -N[0], N[1]
        w = -0.5 * self.m * fc["dx"]
        g1 = np.einsum("jeq,aeq,eq->aje", cofN, fc["phi"], w)
        g2 = np.einsum("ieq,ijmeq,ameq,eq->aje", xq, D, fc["dphi"], w)
        out = np.zeros(self.ndof)
        np.add.at(out, fc["udofs"].ravel(), (g1 + g2).reshape(12, -1).ravel())
        return out

    # ------------------------------------------------------------------ growth
    def growth_update(self, U: Array, P: Array, lam: float, lng_hist: Array, c0: float,
                      active: bool) -> Array:
        """ln gamma_{n+1} = (rate(T) - hist) / c0 from the BDF formula c0 y + hist = rate."""
        if not active:
            return -lng_hist / c0
        T = self._cauchy(U, P, lam, self._lng_now)
        Tn = self.project(np.stack([T["T_rr"], T["T_tt"], T["T_zz"]]))
        gam = np.exp(self._lng_now)
        rates = np.asarray(self.growth.log_rates(Tn[0], Tn[1], Tn[2], gam), dtype=float)
        return (rates - lng_hist) / c0

    # ------------------------------------------------------------------ one step
    def solve_step(self, guess: State, t: float, vel_hist: Array, lng_hist: Array, c0: float,
                   loads: Loads, *, tol: float = 1e-8, maxit: int = 25) -> tuple[State, int]:
        """Newton (with line search) and the growth fixed point for one time step.

        The BDF formulas: v = c0 x + vel_hist (nodal), d ln gamma/dt = c0 ln gamma + lng_hist.
        """
        U, P, lam, lng = self.apply_constraints(guess.U.copy()), guess.P.copy(), guess.lam, \
            guess.lng.copy()
        H = loads.h0 + loads.h1 * t
        Tm = self.T
        solve: Any = None  # the factorised Jacobian, kept while Newton converges fast
        du_prev = math.inf
        for it in range(1, maxit + 1):
            self._lng_now = lng
            lng_new = self.growth_update(U, P, lam, lng_hist, c0, loads.growth)
            dg = float(np.max(np.abs(lng_new - lng))) if lng.size else 0.0
            lng = lng_new
            area = self.wound_area(U)
            if not area > 0.0:
                # an iterate (or the predictor) without area: a failed step, retried with
                # a smaller one by march; a wound that closes is judged on accepted states
                raise SolverError(f"a Newton iterate lost the wound's area at t = {t:g} day")
            a = math.sqrt(area / math.pi)
            fresh = solve is None
            R, K = self.assemble(U, P, lam, lng, (c0, vel_hist), self.f * a * H, loads,
                                 tangent=fresh, sig_dA=self.f * H / (2.0 * math.pi * a))
            if fresh:
                assert K is not None
                solve = bordered_factor((Tm.T @ K @ Tm).tocsr())
                self.stats.factorizations += 1
            r0 = float(np.linalg.norm(Tm.T @ R))
            dz = Tm @ solve(-(Tm.T @ R))
            if not np.all(np.isfinite(dz)):
                raise SolverError(f"the linear solve failed at t = {t:g} day")
            step = 1.0
            for _ in range(6):
                Ut, Pt, lt = U + step * dz[:self.nu], P + step * dz[self.nu:self.il], \
                    lam + step * dz[self.il]
                at = math.sqrt(max(self.wound_area(Ut), 0.0) / math.pi)
                Rt, _k = self.assemble(Ut, Pt, lt, lng, (c0, vel_hist), self.f * at * H, loads,
                                       tangent=False)
                rt = float(np.linalg.norm(Tm.T @ Rt))
                if np.isfinite(rt) and (rt <= r0 or step < 0.05 or r0 < 1e-12):
                    break
                step *= 0.5
            U, P, lam = Ut, Pt, lt
            du = float(np.max(np.abs(dz[:self.nu]))) * step
            if du < tol and abs(dz[self.il]) * step < tol and dg < tol:
                self.stats.newton.append(it)
                lng = self.growth_update(U, P, lam, lng_hist, c0, loads.growth) \
                    if loads.growth else lng
                return State(t, U, P, lam, lng), it
            if du > 0.1 * du_prev or step < 1.0:
                solve = None  # slow (linear) convergence: a new Jacobian next time
            du_prev = du
        raise SolverError(f"Newton did not converge at t = {t:g} day in {maxit} iterations "
                          f"(last displacement step {du:.3g} mm)")

    # ------------------------------------------------------------------ initial state
    def intact_state(self, s: float) -> State:
        """S1: x = s X, lambda = lambda_1, G = I, Cauchy T = T_res in the plane, T_zz = 0."""
        U = np.stack([(s - 1.0) * self.Xn[0], (s - 1.0) * self.Xn[1]], axis=1).ravel()
        lam = self.lambda_1
        _t11, _t12, _t22, tzz = self.law.kirchhoff(np.array(s), np.array(0.0), np.array(0.0),
                                                   np.array(s), np.array(lam))
        P = np.full(self.np_, float(tzz))  # T_zz = tau_zz - p = 0
        lng = np.zeros((3, self.nn))
        return State(0.0, U, P, lam, lng)


def _facet_data(mesh: Any, facets: Array, intorder: int) -> dict[str, Any]:
    """P2 basis on boundary facets, evaluated on the adjacent elements' reference edges
    directly (Gauss points on the known local edge: no inverse isoparametric map).

    Returns ``phi`` (6, F, Q), ``dphi`` (6, 2, F, Q), ``dx`` (F, Q) the reference edge
    length element times the weights [mm], ``N`` (2, F, Q) the outward unit normal in S0,
    ``edofs`` (6, F) the element dofs, in the order of ``facets``."""
    from skfem import CellBasis, ElementTriP2

    gp, gw = np.polynomial.legendre.leggauss(max(2, (intorder + 2) // 2))
    tq, wq = 0.5 * (gp + 1.0), 0.5 * gw
    refv = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    tind = mesh.f2t[0, facets]
    fv = mesh.facets[:, facets]
    nf = facets.size
    out = {"phi": np.zeros((6, nf, tq.size)), "dphi": np.zeros((6, 2, nf, tq.size)),
           "dx": np.zeros((nf, tq.size)), "N": np.zeros((2, nf, tq.size)),
           "edofs": np.zeros((6, nf), dtype=np.int64)}
    # the local vertices (i, j) of each facet in its element
    loc = np.array([[int(np.flatnonzero(mesh.t[:, e] == v)[0]) for v in fv[:, k]]
                    for k, e in enumerate(tind)])
    for i, j in {(int(a), int(b)) for a, b in loc}:
        sel = np.flatnonzero((loc[:, 0] == i) & (loc[:, 1] == j))
        Y = refv[i][:, None] + np.outer(refv[j] - refv[i], tq)
        basis = CellBasis(mesh, ElementTriP2(), elements=tind[sel], quadrature=(Y, wq))
        out["phi"][:, sel] = np.stack([np.asarray(b[0]) for b in basis.basis])
        out["dphi"][:, :, sel] = np.stack([b[0].grad for b in basis.basis])
        DF = basis.mapping.DF(Y, tind=tind[sel])  # (2, 2, F_sel, Q)
        tang = np.einsum("ijeq,j->ieq", DF, refv[j] - refv[i])
        length = np.hypot(tang[0], tang[1])
        # the outward normal is a covector: the reference edge's outward normal through
        # DF^{-T} (right for either orientation of the element)
        n_ref = {(0, 1): (0.0, -1.0), (1, 2): (1.0, 1.0), (0, 2): (-1.0, 0.0)}[
            (min(i, j), max(i, j))]
        invDF = basis.mapping.invDF(Y, tind=tind[sel])
        nrm = np.einsum("jieq,j->ieq", invDF, np.array(n_ref))
        out["N"][:, sel] = nrm / np.hypot(nrm[0], nrm[1])
        out["dx"][sel] = length * wq
        out["edofs"][:, sel] = basis.element_dofs
    return out


def bordered_factor(K: sps.csr_matrix) -> Any:
    """A solver of K x = rhs where the last unknown (lambda) couples to all others: LU of
    the sparse block without it (the dense row and column would ruin its ordering), then
    the scalar Schur complement."""
    K0 = K[:-1, :-1].tocsc()
    b = K[:-1, -1].toarray().ravel()
    c = K[-1, :-1].toarray().ravel()
    d = float(K[-1, -1])
    try:
        lu = spla.splu(K0, permc_spec="COLAMD")
    except RuntimeError as exc:  # an exactly singular Jacobian: a failed step, retried smaller
        raise SolverError(f"the Jacobian is singular ({exc})") from exc
    z = lu.solve(b)
    schur = d - c @ z

    def solve(rhs: Array) -> Array:
        y = lu.solve(rhs[:-1])
        dl = (rhs[-1] - c @ y) / schur
        return np.concatenate([y - z * dl, [dl]])

    return solve


def bdf_coefficients(dt: float, dt_prev: float | None) -> tuple[float, float, float]:
    """(c0, c1, c2) with y'(t_{n+1}) ~ c0 y_{n+1} + c1 y_n + c2 y_{n-1} [1/day]: BDF1 when
    ``dt_prev`` is None, else variable-step BDF2 (omega = dt / dt_prev)."""
    if dt_prev is None:
        return 1.0 / dt, -1.0 / dt, 0.0
    w = dt / dt_prev
    return (1 + 2 * w) / ((1 + w) * dt), -(1 + w) / dt, w * w / ((1 + w) * dt)


def march(fe: PlanarFE, start: State, segments: list[tuple[float, float, Loads]],
          outputs: Array, *, tol: float = 2e-5, dt0: float = 1e-4, dt_max: float = 0.5,
          on_output: Any = None, volume_limit: float = 0.05, zip_gap: float | None = None,
          zip_slope: float = 0.0) -> tuple[list[State], dict[str, Any]]:
    """Integrate from ``start`` through ``segments`` [(t0, t1, loads)], returning the
    states at the ``outputs`` times [day].

    The step is accepted when the local error estimate at the wound edge, 1/5 (BDF2;
    1/2 after a restart) of the largest difference between the solution and its
    polynomial predictor [mm], is below ``tol`` [mm]. The run stops (SolverError, with the
    outputs reached in ``exc.states``) when det F departs from det G by more than
    ``volume_limit`` at a quadrature point (not counting the elements at a joined line,
    :meth:`PlanarFE.line_elements`: the line's root is a crease, where the strain is
    singular; the largest departure anywhere is ``info["volume_error_at_line"]``):
    incompressibility is imposed weakly, and such a
    departure means the elements there can no longer represent the deformation (a folding
    edge, an edge wave shorter than the mesh).

    With ``zip_gap`` [mm] the sides of the wound join where they meet: an accepted step
    in which wound-edge nodes come within ``zip_gap`` of a mirror axis (or cross it), or
    the edge next to the line already joined meets the axis at a slope below
    ``zip_slope`` (:meth:`PlanarFE.contacts`), is
    solved again with those nodes held on the axis (:meth:`PlanarFE.zip_contacts`), and
    the run ends (status closed) when every wound-edge node lies on one axis, or the
    area falls below 1e-4 of its S0 value. Without it the run ends when a node first
    comes within 1e-3 mm of an axis (:meth:`PlanarFE.closure`). Either way a step at
    whose end a node has passed an axis by more than the gap is first shortened to the
    node's arrival (:meth:`PlanarFE.contact_fraction`), and a step solved again with new
    joins is accepted once Newton converges (it passed the error estimate without them);
    if it must be shortened, its joins are undone first (:meth:`PlanarFE.unzip`).
    Every step starts from the predictor with the prescribed dofs at their values
    (:meth:`PlanarFE.apply_constraints`).
    """
    t_start = time.perf_counter()
    worst = 0.0
    worst_line = 0.0  # at the elements of the joined line (left out of the check)
    xs = []
    out_states: list[State] = []
    outs = sorted(float(t) for t in outputs)
    oi = 0
    while oi < len(outs) and outs[oi] <= start.t + 1e-12:
        out_states.append(start)
        oi += 1
    hist: list[State] = [start]
    dt = dt0
    pending: list[list[int]] = []  # the joins made at the end of the step solved again
    steps = 0
    for t0, t1, loads in segments:
        restart = True
        if loads.axial == "stretch":
            loads.lam_hold = hist[-1].lam
        t = t0
        while t < t1 - 1e-12:
            targets = [t1] + [o for o in outs[oi:] if o > t + 1e-12]
            t_next = min(targets)
            h = min(dt, t_next - t)
            if t_next - (t + h) < 1e-3 * h:
                h = t_next - t
            order2 = not restart and len(hist) >= 3
            dt_prev = hist[-1].t - hist[-2].t if order2 else None
            c0, c1, c2 = bdf_coefficients(h, dt_prev)
            y1 = hist[-1]
            X = np.stack([fe.Xn[0], fe.Xn[1]], axis=1).ravel()
            x1 = X + y1.U
            vel_hist = c1 * x1
            lng_hist = c1 * y1.lng
            if order2:
                y2 = hist[-2]
                vel_hist = vel_hist + c2 * (X + y2.U)
                lng_hist = lng_hist + c2 * y2.lng
            guess = _predict(hist, t + h, order2)
            # the prescribed dofs (symmetry conditions, joined nodes) at their values: they
            # are set, not integrated, so they carry no error into the estimate below
            guess.U = fe.apply_constraints(guess.U)
            try:
                new, _it = fe.solve_step(guess, t + h, vel_hist, lng_hist, c0, loads)
            except SolverError as exc:
                if h < 1e-6 or "closed" in str(exc):
                    exc.states = out_states  # type: ignore[attr-defined]
                    raise
                dt = 0.25 * h
                fe.stats.rejected += 1
                pending = fe.unzip(pending)
                continue
            if len(hist) < 2:
                err = 0.0  # the first step from the start: no history to estimate with
            elif restart or len(hist) < 3:
                err = 0.5 * _edge_diff(fe, new, guess)
            else:
                err = 0.2 * _edge_diff(fe, new, guess)
            order = 1 if restart else 2
            if err > tol and not pending:
                # (a step solved again with new joins is not judged here: it passed as
                # solved without them, and the joins, at the end of the step, moved the
                # joined nodes by <= the gap; shortening it while holding them on the axis
                # would pull them there ever faster)
                if h <= MIN_STEP:
                    stop = SolverError(
                        f"step size underflow at t = {t:.6g} day: a step of {h:.3g} day still "
                        f"moves the wound edge {err:.3g} mm off its prediction (the tolerance "
                        f"is {tol:g} mm)")
                    stop.states = out_states  # type: ignore[attr-defined]
                    raise stop
                fe.stats.rejected += 1
                dt = h * max(0.2, 0.9 * (tol / err) ** (1.0 / (order + 1)))
                continue
            # edge nodes that reach a mirror axis in this step (the rule 'stop' looks at
            # the same gap as :meth:`PlanarFE.closure`)
            gap = zip_gap if zip_gap is not None else 1e-3
            pairs = fe.contacts(new, gap, zip_slope)
            frac = fe.contact_fraction(y1, new, pairs, gap) if pairs else 1.0
            if frac < 1.0 and frac * h > 1e-6:
                # a node passed the axis by more than the gap in this step: shorten the
                # step to about when it arrives, so that the join moves it by <= the gap
                # (the joins made for the longer step undone)
                fe.stats.located += 1
                dt = frac * h
                pending = fe.unzip(pending)
                continue
            if zip_gap is not None and pairs:
                # the sides meet at these nodes: join them and solve the step again
                fe.zip_contacts(pairs)
                fe.stats.joins.append((t + h, len(pairs)))
                pending = [*pending, [q for q, _v in pairs]]
                dt = h
                continue
            pending = []
            steps += 1
            t = t + h
            new.t = t
            if zip_gap is not None:
                new.zipped = tuple(fe.zipped)
                length, frac = fe.closed_line(new)
                new.joined = length
                area = fe.wound_area(new.U)
                closed = (f"its sides are joined along a line of {length:.4g} mm"
                          if frac >= 1.0 or area < 1e-4 * fe._area0 else "")
            else:
                closed = fe.closure(new)
            if closed:
                stop = SolverError(f"the wound closed at t = {t:.4g} day: {closed}")
                stop.states = [*out_states, new]  # type: ignore[attr-defined]
                raise stop
            verr, where = fe.volume_error(new, joined=False)
            worst_line = max(worst_line, fe.volume_error(new)[0])
            worst = max(worst, verr)
            if verr > volume_limit:
                stop = SolverError(
                    f"the mesh cannot follow the deformation at t = {t:.4g} day: det F differs "
                    f"from det G by {100 * verr:.3g} % near ({where[0]:.3g}, {where[1]:.3g}) mm "
                    f"in S0 (the limit is {100 * volume_limit:g} %; the wound edge folds there "
                    "or an edge wave outgrew the mesh, docs/planar.md)")
                stop.states = out_states  # type: ignore[attr-defined]
                raise stop
            hist = [*hist[-2:], new]
            fac = 2.0 if err == 0.0 else min(2.0, max(0.2, 0.9 * (tol / err) ** (1 / (order + 1))))
            dt = min(dt_max, h * fac)
            restart = False
            while oi < len(outs) and abs(outs[oi] - t) < 1e-9:
                out_states.append(new)
                if on_output is not None:
                    on_output(new)
                oi += 1
            xs.append((t, h))
    info = {"steps": steps, "rejected": fe.stats.rejected, "located": fe.stats.located,
            "volume_error": worst,
            "volume_error_at_line": worst_line,
            "newton_iterations": int(np.sum(fe.stats.newton)),
            "assemblies": fe.stats.assemblies, "factorizations": fe.stats.factorizations,
            "seconds": time.perf_counter() - t_start, "step_sizes": xs,
            "joins": list(fe.stats.joins)}
    return out_states, info


def _edge_diff(fe: PlanarFE, a: State, b: State) -> float:
    d = fe.wound_nodes
    du = np.concatenate([a.U[2 * d] - b.U[2 * d], a.U[2 * d + 1] - b.U[2 * d + 1]])
    return float(np.max(np.abs(du)))


def _predict(hist: list[State], t: float, order2: bool) -> State:
    """Lagrange extrapolation of the last states to t: quadratic through three states
    for BDF2 (its error is O(h^3), as BDF2's local error), linear through two after a
    restart, the last state when there is only one."""
    pts = hist[-3:] if order2 else hist[-2:]
    ts = [y.t for y in pts]
    wts = []
    for i, ti in enumerate(ts):
        w = 1.0
        for j, tj in enumerate(ts):
            if j != i:
                w *= (t - tj) / (ti - tj)
        wts.append(w)

    def comb(get: Any) -> Any:
        return sum(w * get(y) for w, y in zip(wts, pts, strict=True))

    return State(t, comb(lambda y: y.U), comb(lambda y: y.P), float(comb(lambda y: y.lam)),
                 comb(lambda y: y.lng))
