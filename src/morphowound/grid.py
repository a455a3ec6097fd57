r"""The material grid in R0 and its spectral quadrature.

Nodes are Chebyshev-Gauss-Lobatto points in a mapped coordinate

.. math:: x = \ln(R_0 - A_0 + \varepsilon), \qquad R_0 \in [A_0, B_0],

mapped linearly onto :math:`\xi\in[-1, 1]`. With :math:`\varepsilon = A_0` this
is a grid uniform-Chebyshev in :math:`\ln R_0`; a small :math:`\varepsilon`
clusters nodes at the wound edge, where growth concentrates as the wound
closes (docs/model.md §16). Every integral the model needs is a cumulative
integral from the wound edge, done by the exact integral of the interpolating
polynomial (spectral accuracy for the analytic fields of the model).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
import numpy.typing as npt
from numpy.polynomial import chebyshev as C

from .errors import ParameterError

__all__ = ["Grid"]

Array = npt.NDArray[np.float64]


@lru_cache(maxsize=32)
def _cumulative_matrix(n: int) -> tuple[Array, Array]:
    """CGL nodes on [-1, 1] (ascending) and the matrix of int_{-1}^{xi_i} p(xi) dxi."""
    xi = -np.cos(np.pi * np.arange(n) / (n - 1))
    vander = C.chebvander(xi, n - 1)  # vander[j, k] = T_k(xi_j)
    integ = np.empty((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        integ[:, k] = C.chebval(xi, C.chebint(e, lbnd=-1.0))
    q = integ @ np.linalg.inv(vander)
    xi.setflags(write=False)
    q.setflags(write=False)
    return xi, q


@lru_cache(maxsize=32)
def _tail_matrix(n: int) -> Array:
    """Rows of the nodal-to-Chebyshev map for the last three coefficients (3, n)."""
    xi = -np.cos(np.pi * np.arange(n) / (n - 1))
    rows: Array = np.linalg.inv(C.chebvander(xi, n - 1))[-3:].astype(np.float64)
    rows.setflags(write=False)
    return rows


@dataclass(frozen=True)
class Grid:
    """Chebyshev grid on [A0, B0] clustered at A0.

    Parameters
    ----------
    n : int
        Number of nodes (>= 4).
    A0, B0 : float
        Inner and outer reference radii [mm].
    cluster : float or None
        The offset epsilon of the map x = ln(R0 - A0 + epsilon) [mm]; ``None``
        means epsilon = A0 (a grid in ln R0).
    """

    n: int
    A0: float
    B0: float
    cluster: float | None = None
    R0: Array = field(init=False, repr=False, compare=False)
    Q: Array = field(init=False, repr=False, compare=False)
    weights: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.n, bool) or not isinstance(self.n, (int, np.integer)) or self.n < 4:
            raise ParameterError(f"grid size n = {self.n!r} must be an integer >= 4")
        finite = np.isfinite([self.A0, self.B0, self.A0 if self.cluster is None else self.cluster])
        if not np.all(finite):
            raise ParameterError(
                f"grid needs finite A0, B0 and cluster; got A0 = {self.A0}, B0 = {self.B0} mm, "
                f"cluster = {self.cluster}"
            )
        if not (0 < self.A0 < self.B0):
            raise ParameterError(f"grid needs 0 < A0 < B0, got A0 = {self.A0}, B0 = {self.B0} mm")
        eps = self.A0 if self.cluster is None else float(self.cluster)
        if not eps > 0:
            raise ParameterError(f"grid cluster = {self.cluster!r} mm must be > 0")
        xi, q = _cumulative_matrix(self.n)
        x0, x1 = np.log(eps), np.log(self.B0 - self.A0 + eps)
        x = x0 + 0.5 * (xi + 1.0) * (x1 - x0)
        r0 = self.A0 - eps + np.exp(x)
        r0[0], r0[-1] = self.A0, self.B0  # exact end points
        dr_dxi = np.exp(x) * 0.5 * (x1 - x0)
        qr = q * dr_dxi[None, :]
        object.__setattr__(self, "R0", r0)
        object.__setattr__(self, "Q", qr)
        object.__setattr__(self, "weights", qr[-1].copy())
        object.__setattr__(self, "_xi", xi)
        object.__setattr__(self, "_x", (x0, x1, eps))

    def cumulative(self, values: Array) -> Array:
        """int_{A0}^{R0_i} values dR0 at every node (last axis = nodes) [unit of values * mm]."""
        return values @ self.Q.T

    def integral(self, values: Array) -> Array:
        """int_{A0}^{B0} values dR0 [unit of values * mm]."""
        return values @ self.weights

    def coefficient_tail(self, values: Array) -> float:
        """Size of the last three Chebyshev coefficients of nodal ``values`` (last axis).

        Relative to max(1, max |values|): a resolution indicator (small when the
        interpolant has converged).
        """
        v = np.atleast_2d(values).reshape(-1, self.n)
        tail = _tail_matrix(self.n) @ v.T  # (3, rows): a precomputed interpolation map
        size = np.maximum(1.0, np.max(np.abs(v), axis=1))
        return float(np.max(np.abs(tail) / size[None, :]))

    def xi_of(self, R0: Array) -> Array:
        """The computational coordinate xi in [-1, 1] of reference radii R0 [mm]."""
        x0, x1, eps = self._x  # type: ignore[attr-defined]
        return -1.0 + 2.0 * (np.log(np.asarray(R0) - self.A0 + eps) - x0) / (x1 - x0)

    @cached_property
    def _bary(self) -> Array:
        w = np.ones(self.n)
        w[1::2] = -1.0
        w[0] *= 0.5
        w[-1] *= 0.5
        return w

    def interpolate(self, values: Array, R0: Array) -> Array:
        """Evaluate the interpolant of nodal ``values`` (last axis) at reference radii R0 [mm]."""
        xi_nodes: Array = self._xi  # type: ignore[attr-defined]
        t = np.atleast_1d(self.xi_of(R0))
        diff = t[:, None] - xi_nodes[None, :]
        exact = np.isclose(diff, 0.0, atol=1e-15, rtol=0.0)
        diff[exact] = 1.0
        k = self._bary[None, :] / diff
        out = (values @ k.T) / k.sum(axis=1)
        rows, cols = np.nonzero(exact)
        if rows.size:
            out[..., rows] = values[..., cols]
        return out
