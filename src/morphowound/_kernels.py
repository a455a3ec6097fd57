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

from . import integrators as _radau

__all__ = ["AVAILABLE", "drag_rates"]

Array = npt.NDArray[np.float64]

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit

    AVAILABLE = True
except ImportError:  # pragma: no cover
    AVAILABLE = False

    def njit(*args, **kwargs):  # type: ignore[no-untyped-def,no-redef]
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


# ---------------------------------------------------------------------------------------------
# The whole time integration of one protocol piece, compiled. It is the algorithm of
# morphowound.integrators.radau_fast_columns (Radau IIA, fast-column Newton matrix, batched
# stages) written for numba, with the compiled right-hand side above called directly, so a
# piece runs without returning to Python. The fast variables are the last two (a, lambda).
# tests/verification/test_kernels.py checks that both integrators give the same solution.
# ---------------------------------------------------------------------------------------------

# Radau IIA constants, shared with the Python integrator (numba freezes them at compile time).
_C, _E, _P, _T, _TI = _radau.C, _radau.E, _radau.P, _radau.T, _radau.TI
_MU_REAL, _MU_COMPLEX, _TI_COMPLEX = _radau.MU_REAL, _radau.MU_COMPLEX, _radau.TI_COMPLEX


@njit(cache=True)
def _piece_rhs(ts, Y, mdl, cond, growth, out):  # type: ignore[no-untyped-def]
    """dY/dt for a batch; mdl = (Q, weights, R0, consts), cond = (cA, cB, n0, n1)."""
    Q, weights, R0, consts = mdl
    q, T_res, c1, c2, k, m, n_ax = consts[0], consts[1], consts[2], consts[3], consts[4], \
        consts[5], consts[6]
    nb = Y.shape[0]
    nn = R0.size
    gamma = np.exp(Y[:, : 3 * nn]).reshape(nb, 3, nn)
    a = Y[:, 3 * nn].copy()
    lam = Y[:, 3 * nn + 1].copy()
    contraction = cond[0] + cond[1] * ts
    return drag_rates(Q, weights, R0, gamma, a, lam, contraction, q, T_res, cond[2], cond[3],
                      c1, c2, growth, k, m, n_ax, out)


@njit(cache=True)
def _fast_jacobian(t, y, mdl, cond, growth, probe, J, counters):  # type: ignore[no-untyped-def]
    """f(t, y), and the columns of the fast variables (the last two) into J (n, 2),
    by forward differences, in one batch of three evaluations."""
    n = y.size
    dz0 = 1e-7 * max(1.0, abs(y[n - 2]))
    dz1 = 1e-7 * max(1.0, abs(y[n - 1]))
    for i in range(3):
        probe[i] = y
    probe[1, n - 2] += dz0
    probe[2, n - 1] += dz1
    fp = _piece_rhs(np.full(3, t), probe, mdl, cond, growth, np.empty((3, n)))
    counters[0] += 3
    counters[1] += 1
    counters[2] += 1
    J[:, 0] = (fp[1] - fp[0]) / dz0
    J[:, 1] = (fp[2] - fp[0]) / dz1
    return fp[0].copy()


@njit(cache=True)
def _inv2(A):  # type: ignore[no-untyped-def]
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    inv = np.empty_like(A)
    inv[0, 0], inv[0, 1] = A[1, 1] / det, -A[0, 1] / det
    inv[1, 0], inv[1, 1] = -A[1, 0] / det, A[0, 0] / det
    return inv


@njit(cache=True)
def _solve_fast(Jf, c, inv, b):  # type: ignore[no-untyped-def]
    """Solve (c I - J) x = b where J is zero but its last two columns Jf (n, 2)."""
    n = b.size
    xf0 = inv[0, 0] * b[n - 2] + inv[0, 1] * b[n - 1]
    xf1 = inv[1, 0] * b[n - 2] + inv[1, 1] * b[n - 1]
    x = (b + Jf[:, 0] * xf0 + Jf[:, 1] * xf1) / c
    x[n - 2] = xf0
    x[n - 1] = xf1
    return x


@njit(cache=True)
def _rms(x):  # type: ignore[no-untyped-def]
    return np.sqrt(np.sum(x * x) / x.size)


@njit(cache=True)
def _poly(Z):  # type: ignore[no-untyped-def]
    """Q = Z^T P: the coefficients of the collocation polynomial of a step (n, 3)."""
    n = Z.shape[1]
    Qd = np.empty((n, 3))
    for j in range(3):
        Qd[:, j] = Z[0] * _P[0, j] + Z[1] * _P[1, j] + Z[2] * _P[2, j]
    return Qd


@njit(cache=True)
def _dense(Qd, t_old, h, y_old, s):  # type: ignore[no-untyped-def]
    x = (s - t_old) / h
    return y_old + Qd[:, 0] * x + Qd[:, 1] * x * x + Qd[:, 2] * x * x * x


@njit(cache=True)
def radau_piece(y0, t0, t1, h0, rtol, atol, t_eval, a_closed, mdl, cond, growth,  # type: ignore[no-untyped-def]
                max_steps):
    """Integrate one protocol piece.

    Returns (states at the output times in (t0, t1] reached, t_end, y_end, status
    (0 end reached, 1 wound closed, -1 failed, -2 step-size underflow), counters
    [nfev, ncalls, njev, nsteps, nrejected]).
    """
    n = y0.size
    newton_tol = max(10 * 2.220446049250313e-16 / rtol, min(0.03, rtol**0.5))
    counters = np.zeros(5, dtype=np.int64)
    outs = np.empty((t_eval.size, n))
    iw = 0
    while iw < t_eval.size and t_eval[iw] <= t0:
        iw += 1
    filled0 = iw
    work1 = np.empty((1, n))
    work3 = np.empty((3, n))

    t = t0
    y = y0.copy()
    probe = np.empty((3, n))
    J = np.empty((n, 2))
    f = _fast_jacobian(t, y, mdl, cond, growth, probe, J, counters)
    status = 0
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(J))):
        return outs[filled0:iw].copy(), t, y, -1, counters
    current_jac = True
    h_abs = min(h0, t1 - t0)
    h_abs_old = -1.0
    err_old = -1.0
    have_lu = False
    inv_r = np.empty((2, 2))
    inv_c = np.empty((2, 2), dtype=np.complex128)
    Jc = J.astype(np.complex128)
    Z_prev = np.zeros((3, n))
    have_prev = False
    h_prev = 0.0
    Z = np.zeros((3, n))
    n_iter = 0
    rate = -1.0
    err = 0.0
    safety = 0.9
    h = h_abs
    while t < t1:
        if counters[3] + counters[4] >= max_steps:
            status = -1
            break
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        accepted = False
        rejected = False
        while not accepted:
            if h_abs < min_step:
                status = -2
                break
            h = min(h_abs, t1 - t)
            if t1 - t - h < 1e-12 * max(1.0, abs(t1)):
                h = t1 - t
            Z0 = np.zeros((3, n))
            if have_prev:
                Qp = _poly(Z_prev)
                for i in range(3):
                    Z0[i] = _dense(Qp, t - h_prev, h_prev, y - Z_prev[2], t + h * _C[i]) - y
            scale = atol + np.abs(y) * rtol
            converged = False
            while not converged:
                if not have_lu:
                    mr = _MU_REAL / h
                    mc = _MU_COMPLEX / h
                    Ar = -J[n - 2:, :].copy()
                    Ac = -J[n - 2:, :].astype(np.complex128)
                    for i in range(2):
                        Ar[i, i] += mr
                        Ac[i, i] += mc
                    inv_r = _inv2(Ar)
                    inv_c = _inv2(Ac)
                    Jc = J.astype(np.complex128)
                    have_lu = True
                # simplified Newton iteration, three stages in one batch
                W = _TI @ Z0
                Zc = Z0.copy()
                ts = t + h * _C
                dW_norm_old = -1.0
                rate = -1.0
                converged = False
                for k in range(6):
                    n_iter = k + 1
                    F = _piece_rhs(ts, y + Zc, mdl, cond, growth, work3)
                    counters[0] += 3
                    counters[1] += 1
                    if not np.all(np.isfinite(F)):
                        break
                    f_real = (_TI[0, 0] * F[0] + _TI[0, 1] * F[1] + _TI[0, 2] * F[2]
                              - (_MU_REAL / h) * W[0])
                    f_cplx = (_TI_COMPLEX[0] * F[0] + _TI_COMPLEX[1] * F[1]
                              + _TI_COMPLEX[2] * F[2] - (_MU_COMPLEX / h) * (W[1] + 1j * W[2]))
                    dW0 = _solve_fast(J, _MU_REAL / h, inv_r, f_real)
                    dWc = _solve_fast(Jc, _MU_COMPLEX / h, inv_c, f_cplx)
                    dW = np.empty((3, n))
                    dW[0] = dW0
                    dW[1] = dWc.real
                    dW[2] = dWc.imag
                    dW_norm = _rms((dW / scale).ravel())
                    if dW_norm_old >= 0:
                        rate = dW_norm / dW_norm_old
                    if rate >= 0 and (rate >= 1 or rate ** (6 - k) / (1 - rate) * dW_norm
                                      > newton_tol):
                        break
                    W = W + dW
                    Zc = _T @ W
                    if dW_norm == 0 or (rate >= 0 and rate / (1 - rate) * dW_norm < newton_tol):
                        converged = True
                        break
                    dW_norm_old = dW_norm
                Z = Zc
                if not converged:
                    if current_jac:
                        break
                    f = _fast_jacobian(t, y, mdl, cond, growth, probe, J, counters)
                    current_jac = True
                    have_lu = False
            if not converged:
                h_abs = 0.5 * h
                have_lu = False
                counters[4] += 1
                continue
            y_new = y + Z[2]
            ZE = (_E[0] * Z[0] + _E[1] * Z[1] + _E[2] * Z[2]) / h
            error = _solve_fast(J, _MU_REAL / h, inv_r, f + ZE)
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            err = _rms(error / scale)
            safety = 0.9 * (2 * 6 + 1) / (2 * 6 + n_iter)
            if rejected and err > 1:
                work1[0] = y + error
                fe = _piece_rhs(np.full(1, t), work1, mdl, cond, growth, np.empty((1, n)))[0]
                counters[0] += 1
                counters[1] += 1
                if np.all(np.isfinite(fe)):
                    err = _rms(_solve_fast(J, _MU_REAL / h, inv_r, fe + ZE) / scale)
                else:
                    err = np.inf
            if not np.isfinite(err) or err > 1:
                fac = 0.0
                if np.isfinite(err):
                    fac = _factor(h, h_abs_old, err, err_old)
                h_abs = h * max(0.2, safety * fac)
                have_lu = False
                rejected = True
                counters[4] += 1
            else:
                accepted = True
        if not accepted:
            if status == 0:
                status = -1
            break
        recompute = n_iter > 2 and rate > 1e-3
        fac = min(10.0, safety * _factor(h, h_abs_old, err, err_old))
        if not recompute and fac < 1.2:
            fac = 1.0
        else:
            have_lu = False
        t_old = t
        y_old = y
        t = t + h
        y = y_new
        if t1 - t < 1e-12 * max(1.0, abs(t1)):
            t = t1
        counters[3] += 1
        Qd = _poly(Z)
        if y[n - 2] < a_closed <= y_old[n - 2]:
            lo, hi = t_old, t
            for _ in range(80):  # bisection on the collocation polynomial
                mid = 0.5 * (lo + hi)
                if _dense(Qd, t_old, h, y_old, mid)[n - 2] < a_closed:
                    hi = mid
                else:
                    lo = mid
            while iw < t_eval.size and t_eval[iw] <= hi:
                outs[iw] = _dense(Qd, t_old, h, y_old, t_eval[iw])
                iw += 1
            t = hi
            y = _dense(Qd, t_old, h, y_old, hi)
            status = 1
            break
        while iw < t_eval.size and t_eval[iw] <= t + 1e-12 * max(1.0, abs(t)):
            if t_eval[iw] >= t:
                outs[iw] = y
            else:
                outs[iw] = _dense(Qd, t_old, h, y_old, t_eval[iw])
            iw += 1
        h_abs_old = h
        err_old = err
        h_abs = h * fac
        Z_prev = Z.copy()
        have_prev = True
        h_prev = h
        if recompute:
            f = _fast_jacobian(t, y, mdl, cond, growth, probe, J, counters)
            current_jac = True
        else:
            work1[0] = y
            f = _piece_rhs(np.full(1, t), work1, mdl, cond, growth, np.empty((1, n)))[0].copy()
            counters[0] += 1
            counters[1] += 1
            current_jac = False
        if not np.all(np.isfinite(f)):
            status = -1
            break
    return outs[filled0:iw].copy(), t, y, status, counters


@njit(cache=True)
def _factor(h, h_old, err, err_old):  # type: ignore[no-untyped-def]
    """Gustafsson's predictive step-size factor (Hairer & Wanner IV.8)."""
    mult = 1.0
    if err_old >= 0 and h_old >= 0 and err != 0:
        mult = h / h_old * (err_old / err) ** 0.25
    if err == 0:
        return np.inf
    return min(1.0, mult) * err**-0.25
