r"""Radau IIA (order 5) for systems whose stiffness sits in a few variables.

The healing model is stiff only through the wound radius a and the axial
stretch lambda: the drag relaxes them to the quasi-static balance at rates up
to tens per day, while growth evolves at a few hundredths per day. This
integrator is the three-stage Radau IIA collocation method (order 5,
L-stable) with the step-size control and simplified Newton iteration of
Hairer & Wanner's RADAU5, as in SciPy's ``Radau``, specialised in two ways:

* the Newton matrix uses only the Jacobian columns of the few stiff
  variables (by finite differences, in one batched evaluation), so each
  linear solve is a small dense solve plus an update. The Newton iteration is
  still iterated to convergence, so the result is the Radau solution itself,
  not a W-method approximation: leaving out the slow columns only costs
  iterations (their contraction factor is of order h times the growth rates);
* the three stage evaluations of a Newton iteration are one batched call of
  the right-hand side (a leading axis of three states), which is what makes
  the method cheap in NumPy.

References
----------
E. Hairer, G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed.,
Springer 1996, Sec. IV.8. SciPy's ``scipy/integrate/_ivp/radau.py`` (BSD) for
the constants and the control logic followed here.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

__all__ = ["IntegrationResult", "radau_fast_columns"]

Array = npt.NDArray[np.float64]
BatchFunction = Callable[[Array, Array], Array]  # (times (B,), states (B, n)) -> (B, n)

S6 = 6**0.5
C = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
E = np.array([-13 - 7 * S6, -13 + 7 * S6, -1.0]) / 3
MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
MU_COMPLEX = 3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)) - 0.5j * (3 ** (5 / 6) + 3 ** (7 / 6))
T = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0],
])
TI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
])
TI_REAL = TI[0]
TI_COMPLEX = TI[1] + 1j * TI[2]
P = np.array([
    [13 / 3 + 7 * S6 / 3, -23 / 3 - 22 * S6 / 3, 10 / 3 + 5 * S6],
    [13 / 3 - 7 * S6 / 3, -23 / 3 + 22 * S6 / 3, 10 / 3 - 5 * S6],
    [1 / 3, -8 / 3, 10 / 3],
])
NEWTON_MAXITER = 6
MIN_FACTOR, MAX_FACTOR = 0.2, 10.0


@dataclass
class IntegrationResult:
    """Outputs at the requested times, the end state and statistics."""

    t: list[float] = field(default_factory=list)
    y: list[Array] = field(default_factory=list)
    t_end: float = 0.0
    y_end: Array | None = None
    status: int = 0  # 0 reached the end, 1 stopped by the event, -1 failed
    message: str = ""
    nfev: int = 0
    ncalls: int = 0
    njev: int = 0
    nsteps: int = 0
    nrejected: int = 0


class _FastColumnSolver:
    """Solves (c I - J) x = b where J is zero except the columns ``fast``."""

    def __init__(self, J_fast: Array, fast: list[int], c: complex) -> None:
        self.J = J_fast  # (n, m)
        self.fast = fast
        self.c = c
        A = c * np.eye(len(fast)) - J_fast[fast, :]
        if A.shape == (2, 2):  # the usual case (a, lambda): explicit inverse
            det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
            self.inv = np.array([[A[1, 1], -A[0, 1]], [-A[1, 0], A[0, 0]]]) / det
        else:
            self.inv = np.linalg.inv(A)

    def __call__(self, b: Array) -> Array:
        xf = self.inv @ b[self.fast]
        x = (b + self.J @ xf) / self.c
        x[self.fast] = xf
        return x


def _norm(x: Array) -> float:
    return float(np.linalg.norm(x) / x.size**0.5)


def radau_fast_columns(
    fun: BatchFunction,
    t0: float,
    t1: float,
    y0: Array,
    *,
    fast: Sequence[int],
    rtol: float,
    atol: float | Array,
    t_eval: Array,
    h0: float,
    event: Callable[[Array], float] | None = None,
    max_steps: int = 50000,
    on_step: Callable[[float], None] | None = None,
) -> IntegrationResult:
    """Integrate dy/dt = f(t, y) on [t0, t1]; return y at the times ``t_eval``.

    Parameters
    ----------
    fun : callable
        Batched right-hand side: (times (B,), states (B, n)) -> (B, n). A row
        that is not finite marks a state outside the domain; the step is retried
        smaller.
    fast : sequence of int
        Indices of the stiff variables: the Newton matrix holds their columns.
    rtol, atol : float or array
        Local error tolerances (mixed test, RMS norm).
    t_eval : array
        Output times; those in (t0, t1] are returned, from the collocation
        polynomial of the step that covers them.
    h0 : float
        First step size.
    event : callable(y) -> float, optional
        The run stops where it changes sign from positive to negative (located
        on the collocation polynomial), with status 1.
    """
    fast = list(fast)
    n = y0.size
    atol_v = np.broadcast_to(np.asarray(atol, dtype=float), (n,))
    newton_tol = max(10 * np.finfo(float).eps / rtol, min(0.03, rtol**0.5))
    out = IntegrationResult()
    wanted = np.sort(t_eval[(t_eval > t0) & (t_eval <= t1)])
    iw = 0

    def call(ts: Array, ys: Array) -> Array:
        out.nfev += len(ys)
        out.ncalls += 1
        return fun(ts, ys)

    def jacobian(t: float, y: Array) -> tuple[Array, Array]:
        """f(t, y) and the fast Jacobian columns (n, m), in one batched call."""
        dz = 1e-7 * np.maximum(1.0, np.abs(y[fast]))
        probe = np.repeat(y[None], 1 + len(fast), axis=0)
        probe[np.arange(1, len(fast) + 1), fast] += dz
        fp = call(np.full(len(probe), t), probe)
        out.njev += 1
        return fp[0], ((fp[1:] - fp[0]) / dz[:, None]).T

    t, y = float(t0), y0.astype(float).copy()
    f, J = jacobian(t, y)
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(J))):
        out.status, out.message = -1, f"the right-hand side is not finite at t = {t:.6g}"
        out.t_end, out.y_end = t, y
        return out
    current_jac = True
    h_abs = min(h0, t1 - t0)
    h_abs_old = err_old = None
    lu_r = lu_c = None
    Z_prev: Array | None = None  # collocation polynomial of the last step, for guesses
    h_prev = 0.0
    while t < t1:
        if out.nsteps + out.nrejected >= max_steps:
            out.status, out.message = -1, f"more than {max_steps} steps at t = {t:.6g}"
            break
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        accepted = False
        rejected = False
        while not accepted:
            if h_abs < min_step:
                out.status, out.message = -1, f"step size underflow at t = {t:.6g}"
                break
            h = min(h_abs, t1 - t)
            if t1 - t - h < 1e-12 * max(1.0, abs(t1)):
                h = t1 - t
            if Z_prev is None:
                Z0 = np.zeros((3, n))
            else:  # extrapolate the last collocation polynomial to the new stages
                x = (t + h * C - (t - h_prev)) / h_prev
                Q = Z_prev.T @ P
                Z0 = (Q @ np.cumprod(np.tile(x, (3, 1)), axis=0)).T + (y - Z_prev[-1]) - y
            scale = atol_v + np.abs(y) * rtol
            converged = False
            while not converged:
                if lu_r is None or lu_c is None:
                    lu_r = _FastColumnSolver(J, fast, MU_REAL / h)
                    lu_c = _FastColumnSolver(J, fast, MU_COMPLEX / h)
                converged, n_iter, Z, rate = _collocation(
                    call, t, y, h, Z0, scale, newton_tol, lu_r, lu_c
                )
                if not converged:
                    if current_jac:
                        break
                    f, J = jacobian(t, y)
                    current_jac = True
                    lu_r = lu_c = None
            if not converged:
                h_abs = 0.5 * h
                lu_r = lu_c = None
                out.nrejected += 1
                continue
            assert lu_r is not None  # set by the Newton loop above
            y_new = y + Z[-1]
            ZE = Z.T @ E / h
            error = lu_r(f + ZE)
            scale = atol_v + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            err = _norm(error / scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and err > 1:
                fe = call(np.array([t]), (y + error)[None])[0]
                err = _norm(lu_r(fe + ZE) / scale) if np.all(np.isfinite(fe)) else np.inf
            if not np.isfinite(err) or err > 1:
                fac = _factor(h, h_abs_old, err, err_old) if np.isfinite(err) else 0.0
                h_abs = h * max(MIN_FACTOR, safety * fac)
                lu_r = lu_c = None
                rejected = True
                out.nrejected += 1
            else:
                accepted = True
        if not accepted:
            break
        recompute = n_iter > 2 and rate is not None and rate > 1e-3
        fac = min(MAX_FACTOR, safety * _factor(h, h_abs_old, err, err_old))
        if not recompute and fac < 1.2:
            fac = 1.0
        else:
            lu_r = lu_c = None
        t_old, y_old = t, y
        t, y = t + h, y_new
        if t1 - t < 1e-12 * max(1.0, abs(t1)):
            t = t1
        out.nsteps += 1
        # dense output on this step: y(s) = y_old + Q [x, x^2, x^3], x = (s - t_old) / h
        Q = Z.T @ P

        def dense(s: float | Array, _q: Array = Q, _t: float = t_old, _h: float = h,
                  _y: Array = y_old) -> Array:
            x = (np.atleast_1d(s) - _t) / _h
            return (_q @ np.cumprod(np.tile(x, (3, 1)), axis=0)).T + _y

        if event is not None and event(y) < 0 <= event(y_old):
            s_ev = brentq(lambda s: event(dense(s)[0]), t_old, t, xtol=1e-12)
            while iw < wanted.size and wanted[iw] <= s_ev:
                out.t.append(float(wanted[iw]))
                out.y.append(dense(wanted[iw])[0])
                iw += 1
            out.status, out.message = 1, f"event at t = {s_ev:.6g}"
            t, y = s_ev, dense(s_ev)[0]
            break
        while iw < wanted.size and wanted[iw] <= t + 1e-12 * max(1.0, abs(t)):
            out.t.append(float(wanted[iw]))
            out.y.append(y.copy() if wanted[iw] >= t else dense(wanted[iw])[0])
            iw += 1
        if on_step is not None:
            on_step(t)
        h_abs_old, err_old = h, err
        h_abs = h * fac
        Z_prev, h_prev = Z, h
        if recompute:
            f, J = jacobian(t, y)
            current_jac = True
        else:
            f = call(np.array([t]), y[None])[0]
            current_jac = False
        if not np.all(np.isfinite(f)):
            out.status, out.message = -1, f"the right-hand side is not finite at t = {t:.6g}"
            break
    out.t_end, out.y_end = t, y
    return out


def _factor(h: float, h_old: float | None, err: float, err_old: float | None) -> float:
    """Step-size factor of Gustafsson's predictive controller (Hairer & Wanner IV.8)."""
    if err_old is None or h_old is None or err == 0:
        mult = 1.0
    else:
        mult = h / h_old * (err_old / err) ** 0.25
    with np.errstate(divide="ignore"):
        return float(min(1.0, mult) * err**-0.25)


def _collocation(call, t, y, h, Z0, scale, tol, lu_r, lu_c):  # type: ignore[no-untyped-def]
    """Simplified Newton iteration for the Radau collocation system, stages batched."""
    m_real = MU_REAL / h
    m_complex = MU_COMPLEX / h
    W = TI @ Z0
    Z = Z0
    ts = t + h * C
    dW = np.empty_like(W)
    dW_norm_old = None
    rate = None
    converged = False
    k = 0
    for k in range(NEWTON_MAXITER):
        F = call(ts, y[None] + Z)
        if not np.all(np.isfinite(F)):
            break
        f_real = F.T @ TI_REAL - m_real * W[0]
        f_complex = F.T @ TI_COMPLEX - m_complex * (W[1] + 1j * W[2])
        dW[0] = lu_r(f_real)
        dwc = lu_c(f_complex)
        dW[1], dW[2] = dwc.real, dwc.imag
        dW_norm = _norm(dW / scale)
        if dW_norm_old is not None:
            rate = dW_norm / dW_norm_old
        if rate is not None and (rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate) * dW_norm
                                 > tol):
            break
        W = W + dW
        Z = T @ W
        if dW_norm == 0 or (rate is not None and rate / (1 - rate) * dW_norm < tol):
            converged = True
            break
        dW_norm_old = dW_norm
    return converged, k + 1, Z, rate
