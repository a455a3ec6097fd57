r"""Compiled right-hand side for the default laws (optional, needs numba).

The NumPy implementation in :func:`morphowound.mechanics.rates_with_drag` is the
reference; it accepts any strain energy and growth law. For the laws of the
paper (neo-Hookean or Mooney-Rivlin, mechanosensitive growth, Eq 24) this
module evaluates the same equations in one compiled loop over the batch,
which removes NumPy's per-call overhead (the arrays are small: tens of nodes).
``tests/verification/test_kernels.py`` checks that both agree to round-off.

Without numba, :data:`AVAILABLE` is False and the NumPy path is used.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["AVAILABLE", "drag_rates"]

Array = npt.NDArray[np.float64]

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit

    AVAILABLE = True
except ImportError:  # pragma: no cover
    AVAILABLE = False

    def njit(*args, **kwargs):  # type: ignore[no-untyped-def]
        def wrap(fn):  # type: ignore[no-untyped-def]
            return fn

        return wrap


@njit(cache=True)
def drag_rates(  # type: ignore[no-untyped-def]
    Q, weights, R0, gamma, a, lam, contraction, q, T_res, n0, n1, c1, c2,
    growth, k, m, n_ax, out,
):
    """Rates dy/dt = (dln gamma, da/dt, dlambda/dt) for a batch of states (Eqs 24-29j).

    Q (N, N) cumulative quadrature, weights (N,), R0 (N,) [mm]; gamma (B, 3, N);
    a, lam, contraction (B,) [mm, -, MPa mm-1]; q [MPa day mm-2]; T_res [MPa];
    axial load n0 + n1 lambda [N]; strain energy c1 (I1 - 3) + c2 (I2 - 3) [MPa];
    growth rates k, m, n_ax [MPa-1 day-1] if ``growth``. Writes ``out`` (B, 3N + 2);
    a state that folds over (r^2 <= 0) gets a row of NaN.
    """
    nb, _, nn = gamma.shape
    two_pi = 2.0 * np.pi
    for b in range(nb):
        lam_b = lam[b]
        a_b = a[b]
        gR = gamma[b, 0] * gamma[b, 1] * gamma[b, 2] * R0
        J = Q @ gR
        r2 = a_b * a_b + 2.0 * J / lam_b
        if np.min(r2) <= 0.0:
            out[b, :] = np.nan
            continue
        r = np.sqrt(r2)
        at = r / (gamma[b, 1] * R0)
        az = lam_b / gamma[b, 2]
        ar = 1.0 / (at * az)
        ar2 = ar * ar
        d_t = (at * at - ar2) * (2.0 * c1 + 2.0 * c2 * az * az)
        d_z = (az * az - ar2) * (2.0 * c1 + 2.0 * c2 * at * at)
        w2 = gR / (lam_b * r2)
        Mq = Q * (q * w2)
        rhs = np.empty((nn, 3))
        rhs[:, 0] = contraction[b] * a_b + Q @ (w2 * d_t)
        rhs[:, 1] = a_b * Mq.sum(axis=1)
        rhs[:, 2] = -(Mq @ J) / (lam_b * lam_b)
        if growth:
            kappa = k + m + n_ax
            s0 = m * d_t + n_ax * d_z - (k + m) * T_res
            V = (Mq @ (Q * (gR * kappa))) / lam_b
            rhs[:, 0] += Mq @ (Q @ (gR * s0)) / lam_b
            A = -V
            for i in range(nn):
                A[i, i] += 1.0
            X = np.linalg.solve(A, rhs)
        else:
            X = rhs
        w_ax = two_pi / lam_b * weights * gR
        r1 = T_res - X[nn - 1, 0]
        r_ax = n0 + n1 * lam_b - np.sum(w_ax * (X[:, 0] + d_z))
        a11, a12 = X[nn - 1, 1], X[nn - 1, 2]
        a21, a22 = np.sum(w_ax * X[:, 1]), np.sum(w_ax * X[:, 2])
        det = a11 * a22 - a12 * a21
        ad = (r1 * a22 - a12 * r_ax) / det
        ld = (a11 * r_ax - a21 * r1) / det
        t_rr = X[:, 0] + ad * X[:, 1] + ld * X[:, 2]
        if growth:
            out[b, 0:nn] = k * (t_rr - T_res)
            out[b, nn:2 * nn] = m * (t_rr + d_t - T_res)
            out[b, 2 * nn:3 * nn] = n_ax * (t_rr + d_z)
        else:
            out[b, 0:3 * nn] = 0.0
        out[b, 3 * nn] = ad
        out[b, 3 * nn + 1] = ld
    return out
