r"""Linear growth rates of perturbations of a planar state (docs/planar.md, the circle's shape).

Two linearisations about an output state of a :class:`~morphowound.planar.PlanarResult`:

* :func:`relaxation_rates` - growth frozen (the setting of :func:`morphowound.stability`):
  the drag makes the discrete equations M dz/dt = -R(z), so a perturbation z of the
  displacement, pressure and axial stretch evolves as exp(s t) with K z = -s M z, K the
  static stiffness (the Jacobian without drag) and M the drag matrix
  \int g q \phi_a \phi_b dA on the displacements. s > 0: the state is elastically unstable.
* :func:`growth_rates` - growth active: the elastic state is slaved to the growth
  (elastic relaxation is fast), so a perturbation of the nodal ln gamma evolves as
  d(delta ln gamma)/dt = J delta ln gamma; J is applied by finite differences through the
  factorised stiffness, and its leading eigenvalues are returned.

Each rate comes with the Fourier mode n of cos(n theta) that dominates its eigenvector
along the wound edge (radial displacement, or the hoop growth perturbation) and, for the
growth rates, the mean depth [mm in S0] of the eigenvector below the edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import scipy.sparse as sps
import scipy.sparse.linalg as spla

from ..errors import ParameterError
from .solver import Loads, State, bordered_factor

if TYPE_CHECKING:
    from .model import PlanarResult
    from .solver import PlanarFE

__all__ = ["Rate", "growth_rates", "relaxation_rates"]

Array = npt.NDArray[Any]


@dataclass(frozen=True)
class Rate:
    """One eigenvalue: ``rate`` [1/day] (real part; > 0 grows), ``imag`` [1/day], the
    dominant edge ``mode`` n and the eigenvector's mean ``depth`` below the edge [mm, S0]."""

    rate: float
    imag: float
    mode: int
    depth: float


def _loads_at(res: PlanarResult, t: float) -> Loads:
    segs = res.segments
    if not segs:
        raise ParameterError("the result holds no protocol segments", name="res",
                             value=repr(res.status), valid="a run of simulate_planar")
    for t0, t1, loads in segs:
        if t0 <= t < t1:
            return loads
    return segs[-1][2]  # the end time itself


def _state(res: PlanarResult, i: int) -> tuple[PlanarFE, State, Loads, float]:
    if res.fe is None or not res.states:
        raise ParameterError("the result holds no finite-element states", name="res",
                             value=repr(res.status), valid="a run of simulate_planar")
    n = len(res.states)
    if not -n <= i < n:
        raise ParameterError(f"output index {i} is not in [-{n}, {n})", name="i", value=i,
                             valid=f"[-{n}, {n})")
    st = res.states[i]
    loads = _loads_at(res, st.t)
    return res.fe, st, loads, loads.h0 + loads.h1 * st.t


def _modes(fe: PlanarFE, edge_values: Array) -> int:
    """The n of the largest cos(n theta) coefficient of values at the wound-edge nodes
    (n from 0 to 60; on a sector only the modes it admits)."""
    d = fe.wound_nodes
    th = np.arctan2(fe.Xn[1, d], fe.Xn[0, d])
    step = max(1, fe.pm.sectors // 2) if fe.pm.sectors > 1 else 1
    ns = np.arange(0, 61, step)
    A = np.cos(np.outer(th, ns))
    c = np.linalg.lstsq(A, edge_values, rcond=None)[0]
    return int(ns[int(np.argmax(np.abs(c)))])


def _static(fe: PlanarFE, st: State, loads: Loads, H: float, lng: Array | None = None,
            tangent: bool = True) -> tuple[Array, Any]:
    a = math.sqrt(fe.wound_area(st.U) / math.pi)
    return fe.assemble(st.U, st.P, st.lam, st.lng if lng is None else lng,
                       (0.0, np.zeros_like(st.U)), fe.f * a * H, loads, tangent=tangent,
                       sig_dA=fe.f * H / (2.0 * math.pi * a))


def _drag_matrix(fe: PlanarFE, st: State) -> sps.csr_matrix:
    _gi, _gz, g = fe.growth_tensors(st.lng)
    mloc = np.einsum("aeq,beq,eq->abe", fe.phi, fe.phi, g * fe.q * fe.dx)
    rows, cols = [], []
    for comp in range(2):
        r = 2 * fe.ed + comp
        rows.append(np.broadcast_to(r[:, None], mloc.shape).ravel())
        cols.append(np.broadcast_to(r[None, :], mloc.shape).ravel())
    return sps.coo_matrix((np.concatenate([mloc.ravel()] * 2),
                           (np.concatenate(rows), np.concatenate(cols))),
                          shape=(fe.ndof, fe.ndof)).tocsr()


def relaxation_rates(res: PlanarResult, i: int = -1, *, k: int = 6,
                     near: float = 20.0) -> list[Rate]:
    """The ``k`` rates s [1/day] of K z = -s M z nearest ``near`` [1/day] at output ``i``
    (growth frozen, the static stiffness against the drag), largest first.

    With ``near`` above every rate the answer is the least stable modes. Each rate carries
    the mode n of the radial edge displacement of its eigenvector.
    """
    fe, st, loads, H = _state(res, i)
    if not (isinstance(k, int) and k >= 1):
        raise ParameterError(f"k = {k!r} must be an integer >= 1", name="k", value=k,
                             valid="an integer >= 1")
    _r, K = _static(fe, st, loads, H)
    Tm = fe.T
    Kr = (Tm.T @ K @ Tm).tocsc()
    Mr = (Tm.T @ _drag_matrix(fe, st) @ Tm).tocsc()
    lu = spla.splu((Kr + near * Mr).tocsc())  # K z = mu M z with mu = -s, shift mu = -near
    op = spla.LinearOperator(Kr.shape, matvec=lambda x: lu.solve(Mr @ x), dtype=float)
    vals, vecs = spla.eigs(op, k=min(k, Kr.shape[0] - 2), which="LM")
    s = near - 1.0 / vals  # mu = -near + 1/val, s = -mu
    d = fe.wound_nodes
    th = np.arctan2(fe.Xn[1, d], fe.Xn[0, d])
    out = []
    for j in np.argsort(-s.real):
        z = (Tm @ vecs[:, j]).real
        ur = z[2 * d] * np.cos(th) + z[2 * d + 1] * np.sin(th)
        out.append(Rate(float(s[j].real), float(-s[j].imag), _modes(fe, ur), math.nan))
    return out


def growth_rates(res: PlanarResult, i: int = -1, *, k: int = 6,
                 eps: float = 1e-6) -> list[Rate]:
    """The ``k`` eigenvalues [1/day] of largest real part of the linearised growth dynamics
    at output ``i``, the elastic state slaved to the growth (docs/planar.md).

    ``eps`` is the finite-difference step in ln gamma [-]. Each rate carries the mode n of
    the hoop (or, if larger, radial) growth perturbation along the edge and the mean depth
    of the perturbation below the edge [mm, S0].
    """
    fe, st, loads, H = _state(res, i)
    if not (isinstance(k, int) and k >= 1):
        raise ParameterError(f"k = {k!r} must be an integer >= 1", name="k", value=k,
                             valid="an integer >= 1")
    R0, K = _static(fe, st, loads, H)
    Tm = fe.T
    solve = bordered_factor((Tm.T @ K @ Tm).tocsr())

    def rates(U: Array, P: Array, lam: float, lng: Array) -> Array:
        T = fe.cauchy(State(st.t, U, P, lam, lng))
        Tn = fe.project(np.stack([T["T_rr"], T["T_tt"], T["T_zz"]]))
        return np.asarray(fe.growth.log_rates(Tn[0], Tn[1], Tn[2], np.exp(lng)), dtype=float)

    r0 = rates(st.U, st.P, st.lam, st.lng)
    shape = st.lng.shape

    def apply(v: Array) -> Array:
        nrm = float(np.linalg.norm(v))
        if nrm == 0.0:
            return np.zeros_like(v)
        e = eps / nrm
        lng = st.lng + e * v.reshape(shape)
        R1, _k = _static(fe, st, loads, H, lng=lng, tangent=False)
        dz = Tm @ solve(-(Tm.T @ (R1 - R0)))
        U, P, lam = st.U + dz[:fe.nu], st.P + dz[fe.nu:fe.il], st.lam + dz[fe.il]
        return ((rates(U, P, lam, lng) - r0) / e).ravel()

    n = st.lng.size
    if n <= 2000:  # small: the whole matrix
        J = np.column_stack([apply(col) for col in np.eye(n)])
        vals, vecs = np.linalg.eig(J)
        sel = np.argsort(-vals.real)[:k]
        vals, vecs = vals[sel], vecs[:, sel]
    else:
        op = spla.LinearOperator((n, n), matvec=apply, dtype=float)
        vals, vecs = spla.eigs(op, k=min(k, n - 2), which="LR", tol=1e-6, maxiter=2000)
    d = fe.wound_nodes
    dist = np.hypot(*(fe.Xn - fe.pm.wound_shape.nearest(fe.Xn)[0]))
    out = []
    for j in np.argsort(-vals.real):
        v = vecs[:, j].real.reshape(shape)
        comp = 1 if np.abs(v[1, d]).max() >= np.abs(v[0, d]).max() else 0
        amp = np.abs(v).sum(axis=0)
        depth = float(np.sum(amp * dist) / max(float(np.sum(amp)), 1e-300))
        out.append(Rate(float(vals[j].real), float(vals[j].imag), _modes(fe, v[comp, d]),
                        depth))
    return out
