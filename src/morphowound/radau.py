r"""Radau IIA (order 5, L-stable) for stiff systems with a few fast variables: one source,
compiled and interpreted.

The method of RADAU5 (Hairer & Wanner, *Solving Ordinary Differential Equations II*,
Sec IV.8; as in SciPy's ``Radau``) for ``M y' = f(t, y)`` with a diagonal mass matrix
that is the identity on the slow components and ``mass`` (1, or 0 for an algebraic
condition) on the last :data:`N_FAST` = 2 components (the fast variables). The Newton
matrix keeps only the Jacobian's columns of the fast variables (by forward differences),
the three stages are evaluated as one batch, and Newton is iterated to convergence, so the
solution is the Radau solution itself. The step size is controlled by the embedded error
estimate with Gustafsson's predictive controller; events are located on the collocation
polynomial (the dense output).

**The model contract.** The integrator knows nothing of the physics. It is bound to a
model by :mod:`morphowound.kernels`, which places the model's source after this one; the
model defines (as compiled functions):

``rates(ts, Y, model, out, ws, counters)``
    dy/dt of the rows of ``Y`` at times ``ts`` into the rows of ``out`` (counted).
``observe(t, y, model, out, rate, ws)``
    what an output row reports besides the state (``out``: one row of ``fields``).
``workspace(model)``
    the scratch array ``ws`` the model's functions share (allocated once per call).
``event_count(n)``, ``events(y, model, g, ws)``, ``event_status(k, n)``
    terminal events of a state of n components: ``g[k] >= 0`` while the state may go
    on; the first accepted step at whose end some ``g[k] < 0`` (or NaN) ends the run at
    the earliest crossing, located by bisection on the dense output, with status
    ``event_status(k, n)``.
``monitor(y, f, model)``, ``monitor_stops(model)``
    a quantity whose first downward crossing of zero after the start is located and
    its time kept in ``mem[M_MONITOR_T]`` (NaN: no crossing yet; ``monitor`` NaN: not
    watched); terminal (status :data:`ST_MONITOR`) if ``monitor_stops``.

``model`` is any tuple of arrays the model's functions take: the integrator passes it on.

The entry point, :func:`radau`, takes the model, the start state and four small tuples
(span, control, memory, output) and is resumable: the step-size state lives in
``memory``, so a run split into chunks (``t_stop``) takes exactly the steps of one call.

The step's pieces (Newton, error estimate, step acceptance, events, outputs) are functions of
their own, inlined into :func:`radau` by numba (``inline="always"``): one compiled function,
as fast as a monolith and compiled in about two thirds of the time (40 s against 62 s
measured side by side), because numba re-optimises a callee's machine code within every
caller that links it.

Everything here is in the subset of Python that numba compiles, with NumPy's error model
(a division by zero gives inf or NaN, which fails the step). The interpreted backend runs
the same code objects with the array helpers replaced by the NumPy expressions in
:data:`INTERPRETED` (what their loops compute).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

N_FAST = 2  # the fast variables: the last two components of the state
# -- integrator memory (resumable between chunks) -------------------------------------------------
(M_H, M_H_OLD, M_ERR_OLD, M_H_PREV, M_HAVE_PREV, M_CURRENT_JAC, M_STARTED, M_MONITOR_T,
 M_MONITOR_OLD, M_FACCON, M_HAVE_LU, M_MR, M_MCR, M_MCI) = range(14)
N_MEM = 14
# -- status of a call (events add the model's own, via event_status) -----------------------------
ST_END, ST_CHUNK, ST_MONITOR = 0, 2, 3
ST_NONFINITE, ST_UNDERFLOW, ST_MAXSTEPS = -1, -2, -3
# -- counters -----------------------------------------------------------------------------------
C_NFEV, C_NCALLS, C_NJEV, C_NSTEPS, C_NREJECTED = range(5)
N_COUNTERS = 5
# -- rows of the integrator's workspace (vectors of the state size) --------------------------
(R_Y, R_YNEW, R_YOLD, R_Z, R_Z1, R_Z2, R_ZC, R_ZC1, R_ZC2, R_Z0, R_Z01, R_Z02, R_W, R_W1, R_W2,
 R_DW, R_DW1, R_DW2, R_F, R_F1, R_F2, R_Y3, R_Y31, R_Y32, R_QD, R_QD1, R_QD2, R_QP, R_QP1, R_QP2,
 R_SCALE, R_ERR, R_ZE, R_FRE, R_FIM, R_FE, R_PROBE, R_PROBE1, R_PROBE2, R_FP, R_FP1,
 R_FP2, R_TS, R_RATE, R_G, R_GM) = range(46)
N_R = 46
EPS = 2.220446049250313e-16

# -- the model's contract (see the module docstring): bound by morphowound.kernels, whose
# generated kernel places the model's definitions after these
rates: Any = None
observe: Any = None
workspace: Any = None
events: Any = None
event_status: Any = None
monitor: Any = None
monitor_stops: Any = None
event_count: Any = None

# Radau IIA constants (Hairer & Wanner IV.8; as in SciPy's radau.py)
S6 = 6.0**0.5
RC = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
RE = np.array([-13 - 7 * S6, -13 + 7 * S6, -1.0]) / 3
MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
MU_COMPLEX = 3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)) - 0.5j * (3 ** (5 / 6) + 3 ** (7 / 6))
MU_CR = MU_COMPLEX.real
MU_CI = MU_COMPLEX.imag
RT = np.array([
    [0.09443876248897524, -0.14125529502095421, 0.03002919410514742],
    [0.25021312296533332, 0.20412935229379994, -0.38294211275726192],
    [1.0, 1.0, 0.0],
])
RTI = np.array([
    [4.17871859155190428, 0.32768282076106237, 0.52337644549944951],
    [-4.17871859155190428, -0.32768282076106237, 0.47662355450055044],
    [0.50287263494578682, -2.57192694985560522, 0.59603920482822492],
])
RP = np.array([
    [13 / 3 + 7 * S6 / 3, -23 / 3 - 22 * S6 / 3, 10 / 3 + 5 * S6],
    [13 / 3 - 7 * S6 / 3, -23 / 3 + 22 * S6 / 3, 10 / 3 - 5 * S6],
    [1 / 3, -8 / 3, 10 / 3],
])
NEWTON_MAXITER = 6


# ======================================================================= the method's array helpers
@njit(cache=True, nogil=True, error_model="numpy")
def _fast_lu(Jf, cr, ci, mass, lu, k):  # type: ignore[no-untyped-def]
    """The inverse of the fast 2x2 block (c M_f - J_ff), c = cr + i ci, into lu[k:k + 8]
    as (re, im) of its entries 00, 01, 10, 11 (real arithmetic throughout)."""
    n = Jf.shape[0]
    p, q = cr * mass[0] - Jf[n - 2, 0], ci * mass[0]  # a00
    r, s = cr * mass[1] - Jf[n - 1, 1], ci * mass[1]  # a11
    u, v = -Jf[n - 2, 1], -Jf[n - 1, 0]  # a01, a10 (real)
    dr = p * r - q * s - u * v
    di = p * s + q * r
    m = dr * dr + di * di
    er, ei = dr / m, -di / m  # 1 / det
    lu[k] = r * er - s * ei  # a11 / det
    lu[k + 1] = r * ei + s * er
    lu[k + 2] = -u * er  # -a01 / det
    lu[k + 3] = -u * ei
    lu[k + 4] = -v * er  # -a10 / det
    lu[k + 5] = -v * ei
    lu[k + 6] = p * er - q * ei  # a00 / det
    lu[k + 7] = p * ei + q * er


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_real(Jf, c, lu, b, x):  # type: ignore[no-untyped-def]
    """Solve (c M - J) x = b, real c: J is zero but its last two columns Jf (n, 2); M is
    the identity but on the fast rows, whose 2x2 block's inverse is in lu[0:8]."""
    n = b.size
    xf0 = lu[0] * b[n - 2] + lu[2] * b[n - 1]
    xf1 = lu[4] * b[n - 2] + lu[6] * b[n - 1]
    for i in range(n - 2):
        x[i] = (b[i] + Jf[i, 0] * xf0 + Jf[i, 1] * xf1) / c
    x[n - 2] = xf0
    x[n - 1] = xf1


@njit(cache=True, nogil=True, error_model="numpy")
def _solve_complex(Jf, cr, ci, lu, br, bi, xr, xi):  # type: ignore[no-untyped-def]
    """As :func:`_solve_real` for c = cr + i ci and b = br + i bi, into xr + i xi; the
    inverse of the fast block is in lu[8:16]."""
    n = br.size
    b0r, b0i, b1r, b1i = br[n - 2], bi[n - 2], br[n - 1], bi[n - 1]
    x0r = lu[8] * b0r - lu[9] * b0i + lu[10] * b1r - lu[11] * b1i
    x0i = lu[8] * b0i + lu[9] * b0r + lu[10] * b1i + lu[11] * b1r
    x1r = lu[12] * b0r - lu[13] * b0i + lu[14] * b1r - lu[15] * b1i
    x1i = lu[12] * b0i + lu[13] * b0r + lu[14] * b1i + lu[15] * b1r
    m = cr * cr + ci * ci
    icr, ici = cr / m, -ci / m  # 1 / c
    for i in range(n - 2):
        ur = br[i] + Jf[i, 0] * x0r + Jf[i, 1] * x1r
        ui = bi[i] + Jf[i, 0] * x0i + Jf[i, 1] * x1i
        xr[i] = ur * icr - ui * ici
        xi[i] = ur * ici + ui * icr
    xr[n - 2], xi[n - 2] = x0r, x0i
    xr[n - 1], xi[n - 1] = x1r, x1i


@njit(cache=True, nogil=True, error_model="numpy")
def _scaled_sq(x, scale, w):  # type: ignore[no-untyped-def]
    """sum_i w_i (x_i / scale_i)^2: the squared error norm (weights summing to 1)."""
    s = 0.0
    for i in range(x.size):
        v = x[i] / scale[i]
        s += w[i] * v * v
    return s


@njit(cache=True, nogil=True, error_model="numpy")
def _poly(Z, Qd):  # type: ignore[no-untyped-def]
    """Coefficients (3, n) of the collocation polynomial of a step into Qd."""
    for j in range(3):
        for i in range(Z.shape[1]):
            Qd[j, i] = Z[0, i] * RP[0, j] + Z[1, i] * RP[1, j] + Z[2, i] * RP[2, j]


@njit(cache=True, nogil=True, error_model="numpy")
def _dense(Qd, t_old, h, y_old, s, out):  # type: ignore[no-untyped-def]
    """The collocation polynomial of the step [t_old, t_old + h] at time s, into out."""
    x = (s - t_old) / h
    for i in range(y_old.size):
        out[i] = y_old[i] + x * (Qd[0, i] + x * (Qd[1, i] + x * Qd[2, i]))


@njit(cache=True, nogil=True, error_model="numpy")
def _factor(h, h_old, err, err_old):  # type: ignore[no-untyped-def]
    """Gustafsson's predictive step-size factor (Hairer & Wanner IV.8)."""
    if err == 0:
        return np.inf
    mult = 1.0
    if err_old >= 0 and h_old >= 0:
        mult = h / h_old * (err_old / err) ** 0.25
    return min(1.0, mult) * err**-0.25


@njit(cache=True, nogil=True, error_model="numpy")
def _finite(x):  # type: ignore[no-untyped-def]
    for i in range(x.size):  # noqa: SIM110 (a generator does not compile)
        if not math.isfinite(x[i]):
            return False
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _predict(Zp, Qp, ratio, Z0):  # type: ignore[no-untyped-def]
    """The last step's collocation polynomial extrapolated to the new stages (Z0)."""
    for k in range(3):
        x = 1.0 + ratio * RC[k]
        for i in range(Zp.shape[1]):
            Z0[k, i] = -Zp[2, i] + x * (Qp[0, i] + x * (Qp[1, i] + x * Qp[2, i]))


@njit(cache=True, nogil=True, error_model="numpy")
def _scale(y, z, tol, scale):  # type: ignore[no-untyped-def]
    """The error scale atol_i + rtol_i max(|y_i|, |z_i|)."""
    for i in range(y.size):
        scale[i] = tol[0, i] + max(abs(y[i]), abs(z[i])) * tol[1, i]


@njit(cache=True, nogil=True, error_model="numpy")
def _newton_start(Z0, W, Zc):  # type: ignore[no-untyped-def]
    """W = T^-1 Z0 (the transformed stages), Zc = Z0."""
    for k in range(3):
        for i in range(Z0.shape[1]):
            W[k, i] = RTI[k, 0] * Z0[0, i] + RTI[k, 1] * Z0[1, i] + RTI[k, 2] * Z0[2, i]
            Zc[k, i] = Z0[k, i]


@njit(cache=True, nogil=True, error_model="numpy")
def _stages(y, Z, Y):  # type: ignore[no-untyped-def]
    """Y[k] = y + Z[k] for every row k."""
    for k in range(Z.shape[0]):
        for i in range(y.size):
            Y[k, i] = y[i] + Z[k, i]


@njit(cache=True, nogil=True, error_model="numpy")
def _error_rhs(y, Z, f, h, m0, m1, y_new, ZE, fz):  # type: ignore[no-untyped-def]
    """y_new = y + Z[2]; ZE = M (RE . Z) / h; fz = f + ZE (the error estimate's system)."""
    n = y.size
    for i in range(n):
        y_new[i] = y[i] + Z[2, i]
        ZE[i] = (RE[0] * Z[0, i] + RE[1] * Z[1, i] + RE[2] * Z[2, i]) / h
    ZE[n - 2] *= m0
    ZE[n - 1] *= m1
    for i in range(n):
        fz[i] = f[i] + ZE[i]


@njit(cache=True, nogil=True, error_model="numpy")
def _newton_residual(F, W, mr, mcr, mci, m0, m1, er, fr, fi):  # type: ignore[no-untyped-def]
    """The right-hand sides of the real and complex Newton systems (T^-1 F - mu M W)."""
    n = F.shape[1]
    r00, r01, r02 = RTI[0, 0], RTI[0, 1], RTI[0, 2]
    r10, r11, r12 = RTI[1, 0], RTI[1, 1], RTI[1, 2]
    r20, r21, r22 = RTI[2, 0], RTI[2, 1], RTI[2, 2]
    for i in range(n):
        f0 = F[0, i]
        f1 = F[1, i]
        f2 = F[2, i]
        er[i] = r00 * f0 + r01 * f1 + r02 * f2
        fr[i] = r10 * f0 + r11 * f1 + r12 * f2
        fi[i] = r20 * f0 + r21 * f1 + r22 * f2
    for i in range(n - 2):  # mass 1
        w0 = W[0, i]
        w1 = W[1, i]
        w2 = W[2, i]
        er[i] -= mr * w0
        fr[i] -= mcr * w1 - mci * w2
        fi[i] -= mcr * w2 + mci * w1
    for i, m in ((n - 2, m0), (n - 1, m1)):  # the fast rows, mass m (0: algebraic)
        w0 = W[0, i] * m
        w1 = W[1, i] * m
        w2 = W[2, i] * m
        er[i] -= mr * w0
        fr[i] -= mcr * w1 - mci * w2
        fi[i] -= mcr * w2 + mci * w1


@njit(cache=True, nogil=True, error_model="numpy")
def _newton_update(W, dW, Zc):  # type: ignore[no-untyped-def]
    """W += dW; Zc = RT @ W."""
    for i in range(W.shape[1]):
        w0 = W[0, i] + dW[0, i]
        w1 = W[1, i] + dW[1, i]
        w2 = W[2, i] + dW[2, i]
        W[0, i] = w0
        W[1, i] = w1
        W[2, i] = w2
        Zc[0, i] = RT[0, 0] * w0 + RT[0, 1] * w1 + RT[0, 2] * w2
        Zc[1, i] = RT[1, 0] * w0 + RT[1, 1] * w1 + RT[1, 2] * w2
        Zc[2, i] = RT[2, 0] * w0 + RT[2, 1] * w1 + RT[2, 2] * w2


# ============================================================================ the fast Jacobian
@njit(cache=True, nogil=True, error_model="numpy")
def jacobian(t, y, model, Jf, f, rw, ws, counters):  # type: ignore[no-untyped-def]
    """f(t, y) into ``f``; the Jacobian's columns of the fast variables (the last two) into
    Jf (n, 2), by forward differences, in one batch of three evaluations."""
    n = y.size
    probe = rw[R_PROBE:R_PROBE + 3]
    fp = rw[R_FP:R_FP + 3]
    for i in range(3):
        for j in range(n):
            probe[i, j] = y[j]
    dz0 = 1e-7 * max(1.0, abs(y[n - 2]))
    dz1 = 1e-7 * max(1.0, abs(y[n - 1]))
    probe[1, n - 2] += dz0
    probe[2, n - 1] += dz1
    ts = rw[R_TS, :3]
    for i in range(3):
        ts[i] = t
    rates(ts, probe, model, fp, ws, counters)
    counters[C_NJEV] += 1
    for j in range(n):
        Jf[j, 0] = (fp[1, j] - fp[0, j]) / dz0
        Jf[j, 1] = (fp[2, j] - fp[0, j]) / dz1
        f[j] = fp[0, j]


@njit(cache=True, nogil=True, error_model="numpy")
def fast_jacobian(t, y, model, Jf, counters):  # type: ignore[no-untyped-def]
    """f(t, y) (returned) and the fast columns into Jf (n, 2) (see :func:`jacobian`)."""
    n = y.size
    f = np.empty(n)
    jacobian(t, y, model, Jf, f, np.empty((N_R, n)), workspace(model), counters)
    return f


@njit(cache=True, nogil=True, error_model="numpy")
def project_algebraic(t, y, model, mass, counters):  # type: ignore[no-untyped-def]
    """Newton iteration on the algebraic fast variables (mass 0) to a consistent state;
    False if none is found within 60 iterations."""
    n = y.size
    Jf = np.empty((n, 2))
    for _ in range(60):
        f = fast_jacobian(t, y, model, Jf, counters)
        if not _finite(f):
            return False
        d0 = 0.0
        d1 = 0.0
        if mass[0] == 0.0 and mass[1] == 0.0:
            det = Jf[n - 2, 0] * Jf[n - 1, 1] - Jf[n - 2, 1] * Jf[n - 1, 0]
            d0 = -(Jf[n - 1, 1] * f[n - 2] - Jf[n - 2, 1] * f[n - 1]) / det
            d1 = -(-Jf[n - 1, 0] * f[n - 2] + Jf[n - 2, 0] * f[n - 1]) / det
        elif mass[0] == 0.0:
            d0 = -f[n - 2] / Jf[n - 2, 0]
        elif mass[1] == 0.0:
            d1 = -f[n - 1] / Jf[n - 1, 1]
        else:
            return True
        y[n - 2] += d0
        y[n - 1] += d1
        if abs(d0) <= 1e-14 * max(1.0, abs(y[n - 2])) and abs(d1) <= 1e-14 * max(
                1.0, abs(y[n - 1])):
            return True
    return False


# ============================================================================ one step
@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _newton(t, h, y, model, mass, ewt, newton_tol, round_off, mem, Jf, lu, rw, ws,  # type: ignore[no-untyped-def]
            counters):
    """Simplified Newton iteration for the stages of the step [t, t + h], the three stages
    in one batch, from the prediction rw[R_Z0:]; the stages into rw[R_ZC:]. The
    convergence test and the contraction rate are RADAU5's. Returns (converged, the
    number of iterations, the contraction rate)."""
    Z0 = rw[R_Z0:R_Z0 + 3]
    W = rw[R_W:R_W + 3]
    Zc = rw[R_ZC:R_ZC + 3]
    dW = rw[R_DW:R_DW + 3]
    F = rw[R_F:R_F + 3]
    Y3 = rw[R_Y3:R_Y3 + 3]
    scale = rw[R_SCALE]
    error = rw[R_ERR]
    f_re = rw[R_FRE]
    f_im = rw[R_FIM]
    ts = rw[R_TS, :3]
    mr, mcr, mci = mem[M_MR], mem[M_MCR], mem[M_MCI]
    _newton_start(Z0, W, Zc)
    for k in range(3):
        ts[k] = t + h * RC[k]
    dW_norm_old = -1.0
    rate = -1.0
    thq_old = 1.0
    faccon = max(mem[M_FACCON], EPS) ** 0.8
    converged = False
    n_iter = 0
    for k in range(NEWTON_MAXITER):
        n_iter = k + 1
        _stages(y, Zc, Y3)
        rates(ts, Y3, model, F, ws, counters)
        if not (_finite(F[0]) and _finite(F[1]) and _finite(F[2])):
            break
        _newton_residual(F, W, mr, mcr, mci, mass[0], mass[1], error, f_re, f_im)
        _solve_real(Jf, mr, lu, error, dW[0])
        _solve_complex(Jf, mcr, mci, lu, f_re, f_im, dW[1], dW[2])
        dW_norm = math.sqrt((_scaled_sq(dW[0], scale, ewt) + _scaled_sq(
            dW[1], scale, ewt) + _scaled_sq(dW[2], scale, ewt)) / 3.0)
        if dW_norm <= round_off:  # no change above round-off (algebraic rows)
            _newton_update(W, dW, Zc)
            converged = True
            break
        if k > 0:  # the contraction rate (Hairer & Wanner's RADAU5)
            thq = dW_norm / dW_norm_old
            rate = thq if k == 1 else math.sqrt(thq * thq_old)
            thq_old = thq
            if rate >= 0.99:
                break
            faccon = rate / (1.0 - rate)
            if (k < NEWTON_MAXITER - 1 and faccon * dW_norm
                    * rate ** (NEWTON_MAXITER - 2 - k) >= newton_tol):
                break  # would not converge within the iterations left
        dW_norm_old = max(dW_norm, EPS)
        _newton_update(W, dW, Zc)
        if faccon * dW_norm <= newton_tol:  # the rate of the last steps carries
            converged = True
            break
    mem[M_FACCON] = faccon
    return converged, n_iter, rate


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _solve_stages(t, h, y, model, mass, ewt, newton_tol, round_off, mem, Jf, f, lu, rw,  # type: ignore[no-untyped-def]
                  ws, counters):
    """The stages of the step [t, t + h] into rw[R_Z:] by :func:`_newton`, with the
    Newton matrix factored for h when it is not; a failure with an old Jacobian is
    retried once with a new one. Returns (converged, iterations, contraction rate)."""
    while True:
        if mem[M_HAVE_LU] < 0.5:
            mem[M_MR] = MU_REAL / h
            mem[M_MCR] = MU_CR / h
            mem[M_MCI] = MU_CI / h
            _fast_lu(Jf, mem[M_MR], 0.0, mass, lu, 0)
            _fast_lu(Jf, mem[M_MCR], mem[M_MCI], mass, lu, 8)
            mem[M_HAVE_LU] = 1.0
        converged, n_iter, rate = _newton(t, h, y, model, mass, ewt, newton_tol, round_off,
                                          mem, Jf, lu, rw, ws, counters)
        rw[R_Z:R_Z + 3] = rw[R_ZC:R_ZC + 3]
        if converged or mem[M_CURRENT_JAC] > 0.5:
            return converged, n_iter, rate
        jacobian(t, y, model, Jf, f, rw, ws, counters)
        mem[M_CURRENT_JAC] = 1.0
        mem[M_HAVE_LU] = 0.0


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _error_norm(t, h, y, model, mass, tol, rejected, mem, Jf, f, lu, rw, ws, counters):  # type: ignore[no-untyped-def]
    """The scaled norm of the embedded error estimate of the step (y + Z[2] into
    rw[R_YNEW]); after a rejection, the estimate improved by one more evaluation
    (Hairer & Wanner IV.8, (8.20))."""
    n = y.size
    Z = rw[R_Z:R_Z + 3]
    y_new = rw[R_YNEW]
    ZE = rw[R_ZE]
    f_re = rw[R_FRE]
    error = rw[R_ERR]
    scale = rw[R_SCALE]
    ewt = tol[2]
    mr = mem[M_MR]
    _error_rhs(y, Z, f, h, mass[0], mass[1], y_new, ZE, f_re)
    _solve_real(Jf, mr, lu, f_re, error)
    _scale(y, y_new, tol, scale)
    err = math.sqrt(_scaled_sq(error, scale, ewt))
    if rejected and err > 1:
        ye = rw[R_PROBE:R_PROBE + 1]
        _stages(y, error.reshape((1, n)), ye)
        ts = rw[R_TS, :1]
        ts[0] = t
        fe = rw[R_FE:R_FE + 1]
        rates(ts, ye, model, fe, ws, counters)
        if not _finite(fe[0]):
            return np.inf
        for i in range(n):
            f_re[i] = fe[0, i] + ZE[i]
        _solve_real(Jf, mr, lu, f_re, error)
        err = math.sqrt(_scaled_sq(error, scale, ewt))
    return err


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _step(t, t1, y, model, mass, rtol, tol, mem, Jf, Zp, f, lu, rw, ws, counters):  # type: ignore[no-untyped-def]
    """One accepted step from (t, y), the step size shrunk until the error estimate
    passes (the new state into rw[R_YNEW], the stages into rw[R_Z:]). Returns (h, err,
    Newton iterations, contraction rate, status): ST_END when a step was accepted."""
    Z0 = rw[R_Z0:R_Z0 + 3]
    Qp = rw[R_QP:R_QP + 3]
    round_off = 10 * EPS / rtol  # the scaled size of a round-off change
    newton_tol = max(round_off, min(0.03, rtol**0.5))
    min_step = 10 * abs(np.nextafter(t, np.inf) - t)
    rejected = False
    while True:
        h_abs = mem[M_H]
        if not h_abs >= min_step:  # (a NaN step size too: it would never be accepted)
            return h_abs, 0.0, 0, -1.0, ST_UNDERFLOW
        h = min(h_abs, t1 - t)
        rest = t1 - t - h
        if rest < 1e-12 * max(1.0, abs(t1)) and rest < 1e-3 * h:  # no sliver left
            h = t1 - t  # (relative to h too: a rejected step must shrink, even on a
            #             sliver of an interval such as until = 1e-300)
        if mem[M_HAVE_PREV] > 0.5:  # extrapolate the last collocation polynomial
            _poly(Zp, Qp)
            _predict(Zp, Qp, h / mem[M_H_PREV], Z0)
        else:
            Z0[:] = 0.0
        _scale(y, y, tol, rw[R_SCALE])
        converged, n_iter, rate = _solve_stages(t, h, y, model, mass, tol[2], newton_tol,
                                                round_off, mem, Jf, f, lu, rw, ws, counters)
        if not converged:
            mem[M_H] = 0.5 * h
            mem[M_HAVE_LU] = 0.0
            counters[C_NREJECTED] += 1
            continue
        err = _error_norm(t, h, y, model, mass, tol, rejected, mem, Jf, f, lu, rw, ws,
                          counters)
        if math.isfinite(err) and err <= 1:
            return h, err, n_iter, rate, ST_END
        fac = 0.0
        if math.isfinite(err):
            fac = _factor(h, mem[M_H_OLD], err, mem[M_ERR_OLD])
        mem[M_H] = h * max(0.2, _safety(n_iter) * fac)
        mem[M_HAVE_LU] = 0.0
        rejected = True
        counters[C_NREJECTED] += 1


@njit(cache=True, nogil=True, error_model="numpy")
def _safety(n_iter):  # type: ignore[no-untyped-def]
    """The step-size safety factor after ``n_iter`` Newton iterations (RADAU5)."""
    return 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _accept(t, t1, h, err, n_iter, rate, y, mem, Zp, rw, counters):  # type: ignore[no-untyped-def]
    """Take the accepted step: y_old <- y <- y_new, its collocation polynomial into
    rw[R_QD:], the next step size into ``mem``. Returns (the new time, whether the
    Jacobian is to be recomputed)."""
    recompute = n_iter > 2 and rate > 1e-3
    fac = min(10.0, _safety(n_iter) * _factor(h, mem[M_H_OLD], err, mem[M_ERR_OLD]))
    if not recompute and fac < 1.2:
        fac = 1.0
    else:
        mem[M_HAVE_LU] = 0.0
    y_old = rw[R_YOLD]
    y_old[:] = y
    y[:] = rw[R_YNEW]
    t_new = t + h
    if t1 - t_new < 1e-12 * max(1.0, abs(t1)):
        t_new = t1
    counters[C_NSTEPS] += 1
    Z = rw[R_Z:R_Z + 3]
    _poly(Z, rw[R_QD:R_QD + 3])
    mem[M_H_OLD] = h
    mem[M_ERR_OLD] = err
    mem[M_H] = h * fac
    Zp[:] = Z
    mem[M_HAVE_PREV] = 1.0
    mem[M_H_PREV] = h
    return t_new, recompute


# ============================================================================ events, outputs
@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _earliest_event(t_old, h, t, model, rw, ws, g_old, g_new, g):  # type: ignore[no-untyped-def]
    """(time, k) of the earliest terminal event in the step [t_old, t] (k = -1: none):
    each event that fired (g_k from >= 0 to < 0, or not finite) located by bisection on
    the dense output to round-off."""
    y_old = rw[R_YOLD]
    Qd = rw[R_QD:R_QD + 3]
    ym = rw[R_PROBE]
    best = t
    k_best = -1
    for k in range(g_new.size):
        if g_new[k] >= 0.0:
            continue
        hi = t
        if g_old[k] >= 0.0:
            lo, hi = t_old, t_old + h
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                _dense(Qd, t_old, h, y_old, mid, ym)
                events(ym, model, g, ws)
                if g[k] >= 0.0:
                    lo = mid
                else:
                    hi = mid
        if k_best < 0 or hi < best:  # the earliest ends the run (ties: the first event)
            best = hi
            k_best = k
    return best, k_best


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _watch(t_old, h, t, y, f, model, mem, rw, ws, counters):  # type: ignore[no-untyped-def]
    """The monitor's first downward crossing of zero, located in the step [t_old, t] by
    bisection (its time into mem[M_MONITOR_T]). Returns whether it ends the run."""
    if not math.isnan(mem[M_MONITOR_T]):
        return False
    value = monitor(y, f, model)
    stop = False
    if value < 0.0 <= mem[M_MONITOR_OLD]:
        y_old = rw[R_YOLD]
        Qd = rw[R_QD:R_QD + 3]
        ym = rw[R_PROBE:R_PROBE + 1]
        fm = rw[R_FP:R_FP + 1]
        ts = rw[R_TS, :1]
        lo, hi = t_old, t
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            _dense(Qd, t_old, h, y_old, mid, ym[0])
            ts[0] = mid
            rates(ts, ym, model, fm, ws, counters)
            if monitor(ym[0], fm[0], model) < 0.0:
                hi = mid
            else:
                lo = mid
            if hi - lo < 1e-10 * max(1.0, hi):
                break
        mem[M_MONITOR_T] = hi
        stop = monitor_stops(model)
    mem[M_MONITOR_OLD] = value
    return stop


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _outputs(t_old, h, t, upto, y, t_eval, outs, iw, rw):  # type: ignore[no-untyped-def]
    """The output rows of t_eval[iw:] up to ``upto`` from the step [t_old, t] (its end
    state, or its dense output before it). Returns the next output index."""
    while iw < t_eval.size and t_eval[iw] <= upto:
        if t_eval[iw] >= t:
            outs[iw] = y
        else:
            _dense(rw[R_QD:R_QD + 3], t_old, h, rw[R_YOLD], t_eval[iw], outs[iw])
        iw += 1
    return iw


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _observe_rows(t_eval, outs, fields, start, stop, model, rw, ws):  # type: ignore[no-untyped-def]
    """The model's observations of the output rows start .. stop - 1 into ``fields``."""
    for j in range(start, stop):
        observe(t_eval[j], outs[j], model, fields[j], rw[R_RATE], ws)
    return stop


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _start(t, y, model, mem, Jf, f, rw, ws, counters):  # type: ignore[no-untyped-def]
    """The first call of a run: f, the fast Jacobian and the step memory at (t, y), the
    monitor's value. Returns ST_CHUNK to go on, or the status that ends the run."""
    jacobian(t, y, model, Jf, f, rw, ws, counters)
    if not (_finite(f) and _finite(Jf.ravel())):
        return ST_NONFINITE
    mem[M_CURRENT_JAC] = 1.0
    mem[M_HAVE_PREV] = 0.0
    mem[M_H_OLD] = -1.0
    mem[M_ERR_OLD] = -1.0
    mem[M_STARTED] = 1.0
    mem[M_FACCON] = 1.0
    value = monitor(y, f, model)
    mem[M_MONITOR_OLD] = value
    if math.isnan(mem[M_MONITOR_T]) and value < 0.0:
        mem[M_MONITOR_T] = t
        if monitor_stops(model):
            return ST_MONITOR
    return ST_CHUNK


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _after_step(t, y, model, recompute, mem, Jf, f, rw, ws, counters):  # type: ignore[no-untyped-def]
    """f at the new state, with the fast Jacobian when the step asked for it; whether
    it is finite."""
    if recompute:
        jacobian(t, y, model, Jf, f, rw, ws, counters)
        mem[M_CURRENT_JAC] = 1.0
    else:
        ts = rw[R_TS, :1]
        ts[0] = t
        fe = rw[R_FE:R_FE + 1]
        rates(ts, rw[R_Y:R_Y + 1], model, fe, ws, counters)
        f[:] = fe[0]
        mem[M_CURRENT_JAC] = 0.0
    return _finite(f)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _record(row, t_old, h, rw):  # type: ignore[no-untyped-def]
    """The accepted step [t_old, t_old + h] as a row of the dense output: t_old, h, y_old
    and the coefficients of its collocation polynomial (:func:`_dense`)."""
    n = rw.shape[1]
    row[0] = t_old
    row[1] = h
    row[2:2 + n] = rw[R_YOLD]
    Qd = rw[R_QD:R_QD + 3]
    for j in range(3):
        row[2 + (j + 1) * n:2 + (j + 2) * n] = Qd[j]


def dense_states(steps: np.ndarray, ts: np.ndarray) -> np.ndarray:
    """The states at times ``ts`` (m,) from a record of accepted steps (``steps`` rows as
    :func:`radau` writes them, in time order): each time on the collocation polynomial of
    the step that holds it (the first step for a time before it, the last after it)."""
    n = (steps.shape[1] - 2) // 4
    k = np.clip(np.searchsorted(steps[:, 0], ts, side="right") - 1, 0, len(steps) - 1)
    row = steps[k]
    x = ((ts - row[:, 0]) / row[:, 1])[:, None]
    q0, q1, q2 = (row[:, 2 + j * n:2 + (j + 1) * n] for j in (1, 2, 3))
    return row[:, 2:2 + n] + x * (q0 + x * (q1 + x * q2))


# ============================================================================ the integrator
@njit(cache=True, nogil=True, error_model="numpy")
def radau(model, y0, span, control, memory, output):  # type: ignore[no-untyped-def]
    """Integrate the bound model from ``y0`` over a span; resumable.

    ``span = (t, t1, t_stop)`` [the model's time unit]: integrate from t towards t1 and
    return after the first accepted step at or past t_stop (status ST_CHUNK) without
    shortening any step, so chunking changes nothing. ``control = (mass, rtol, tol,
    max_steps)``: the masses of the two fast variables (0: algebraic; the state must be
    consistent, :func:`project_algebraic`), the relative tolerance (it sets the Newton
    tolerance), tol (3, n): component i is measured against tol[0, i] + tol[1, i] |y_i|
    and the error norm is sqrt(sum_i tol[2, i] (e_i / scale_i)^2) (weights summing to
    1), and the budget of steps (accepted and rejected, counted in ``counters``).
    ``memory = (mem, Jf, Zp, f, counters)``: the step-size state (N_MEM), the fast
    Jacobian (n, 2), the last stages (3, n), f at the current state, the counters.
    ``output = (t_eval, outs, fields, iw, steps)``: the output times, rows of the state
    reached for t_eval[iw:] (t_eval[iw] may be t itself), the model's observations of
    them (:func:`observe`), and the record of the accepted steps (the dense output):
    row k of ``steps`` (cap, 2 + 4 n) is the k-th accepted step of the run (counted in
    ``counters[C_NSTEPS]``), as t_old, h, y_old and the collocation polynomial's
    coefficients (:func:`_dense`); a call returns ST_CHUNK when the record is full, to
    go on with a larger one (cap 0: no record).

    Events end the run (model contract, module docstring). Returns (t, y, status, iw).
    """
    t, t1, t_stop = span
    mass, rtol, tol, max_steps = control
    mem, Jf, Zp, f, counters = memory
    t_eval, outs, fields, iw, steps = output
    n = y0.size
    rw = np.empty((N_R, n))
    ws = workspace(model)
    lu = np.zeros(16)  # inverses of the fast 2x2 blocks: real (0:8), complex (8:16)
    m = event_count(n)
    g_old, g_new, g = np.empty(m), np.empty(m), np.empty(m)
    y = rw[R_Y]
    y[:] = y0
    mem[M_HAVE_LU] = 0.0
    observed = iw
    while iw < t_eval.size and t_eval[iw] <= t:  # outputs at the start
        outs[iw] = y
        iw += 1
    observed = _observe_rows(t_eval, outs, fields, observed, iw, model, rw, ws)
    if mem[M_STARTED] == 0.0:
        status = _start(t, y, model, mem, Jf, f, rw, ws, counters)
        if status != ST_CHUNK:
            return t, y.copy(), status, iw
    events(y, model, g_new, ws)
    status = ST_END
    record = steps.shape[0] > 0
    while t < t1:
        if counters[C_NSTEPS] + counters[C_NREJECTED] >= max_steps:
            status = ST_MAXSTEPS
            break
        if record and counters[C_NSTEPS] >= steps.shape[0]:
            status = ST_CHUNK  # the record is full: resumed with a larger one
            break
        h, err, n_iter, rate, status = _step(t, t1, y, model, mass, rtol, tol, mem, Jf, Zp,
                                             f, lu, rw, ws, counters)
        if status != ST_END:
            break
        t_old = t
        t, recompute = _accept(t, t1, h, err, n_iter, rate, y, mem, Zp, rw, counters)
        if record:
            _record(steps[counters[C_NSTEPS] - 1], t_old, h, rw)
        g_old[:] = g_new
        events(y, model, g_new, ws)
        t_event, k = _earliest_event(t_old, h, t, model, rw, ws, g_old, g_new, g)
        if k >= 0:  # a terminal event: the state there, the outputs before it
            iw = _outputs(t_old, h, np.inf, t_event, y, t_eval, outs, iw, rw)
            _observe_rows(t_eval, outs, fields, observed, iw, model, rw, ws)
            _dense(rw[R_QD:R_QD + 3], t_old, h, rw[R_YOLD], t_event, y)
            return t_event, y.copy(), event_status(k, n), iw
        if not _after_step(t, y, model, recompute, mem, Jf, f, rw, ws, counters):
            status = ST_NONFINITE
            break
        stop = _watch(t_old, h, t, y, f, model, mem, rw, ws, counters)
        upto = mem[M_MONITOR_T] if stop else t + 1e-12 * max(1.0, abs(t))
        iw = _outputs(t_old, h, t, upto, y, t_eval, outs, iw, rw)
        observed = _observe_rows(t_eval, outs, fields, observed, iw, model, rw, ws)
        if stop:
            _dense(rw[R_QD:R_QD + 3], t_old, h, rw[R_YOLD], mem[M_MONITOR_T], y)
            return mem[M_MONITOR_T], y.copy(), ST_MONITOR, iw
        if t >= t_stop and t < t1:
            status = ST_CHUNK
            break
    return t, y.copy(), status, iw


# ============================================================================ NumPy forms
# The array helpers as NumPy expressions (the interpreted backend's loops would run element
# by element in Python). Each computes what its compiled counterpart computes
# (tests/verification/test_primitives.py checks both).
def _np_newton_update(W: np.ndarray, dW: np.ndarray, Zc: np.ndarray) -> None:
    W += dW
    np.dot(RT, W, out=Zc)


def _np_poly(Z: np.ndarray, Qd: np.ndarray) -> None:
    np.dot(RP.T, Z, out=Qd)


def _np_predict(Zp: np.ndarray, Qp: np.ndarray, ratio: float, Z0: np.ndarray) -> None:
    x = (1.0 + ratio * RC)[:, None]
    Z0[:] = -Zp[2] + x * (Qp[0] + x * (Qp[1] + x * Qp[2]))


def _np_scale(y: np.ndarray, z: np.ndarray, tol: np.ndarray, scale: np.ndarray) -> None:
    scale[:] = tol[0] + np.maximum(np.abs(y), np.abs(z)) * tol[1]


def _np_newton_start(Z0: np.ndarray, W: np.ndarray, Zc: np.ndarray) -> None:
    np.dot(RTI, Z0, out=W)
    Zc[:] = Z0


def _np_stages(y: np.ndarray, Z: np.ndarray, Y: np.ndarray) -> None:
    np.add(y, Z, out=Y)


def _np_error_rhs(y: np.ndarray, Z: np.ndarray, f: np.ndarray, h: float, m0: float, m1: float,
                  y_new: np.ndarray, ZE: np.ndarray, fz: np.ndarray) -> None:
    y_new[:] = y + Z[2]
    ZE[:] = (RE[0] * Z[0] + RE[1] * Z[1] + RE[2] * Z[2]) / h
    ZE[-2:] *= m0, m1
    fz[:] = f + ZE


def _np_newton_residual(F: np.ndarray, W: np.ndarray, mr: float, mcr: float, mci: float,
                        m0: float, m1: float, er: np.ndarray, fr: np.ndarray,
                        fi: np.ndarray) -> None:
    m = np.ones(W.shape[1])
    m[-2:] = m0, m1
    w0, w1, w2 = W[0] * m, W[1] * m, W[2] * m
    E = RTI @ F
    er[:] = E[0] - mr * w0
    fr[:] = E[1] - (mcr * w1 - mci * w2)
    fi[:] = E[2] - (mcr * w2 + mci * w1)


def _np_solve_real(Jf: np.ndarray, c: float, lu: np.ndarray, b: np.ndarray,
                   x: np.ndarray) -> None:
    xf0 = lu[0] * b[-2] + lu[2] * b[-1]
    xf1 = lu[4] * b[-2] + lu[6] * b[-1]
    x[:-2] = (b[:-2] + Jf[:-2, 0] * xf0 + Jf[:-2, 1] * xf1) / c
    x[-2:] = xf0, xf1


def _np_solve_complex(Jf: np.ndarray, cr: float, ci: float, lu: np.ndarray, br: np.ndarray,
                      bi: np.ndarray, xr: np.ndarray, xi: np.ndarray) -> None:
    inv = (lu[8:16:2] + 1j * lu[9:16:2]).reshape(2, 2)
    xf = inv @ (br[-2:] + 1j * bi[-2:])
    x = (br[:-2] + 1j * bi[:-2] + Jf[:-2] @ xf) * (1.0 / complex(cr, ci))
    xr[:-2], xi[:-2] = x.real, x.imag
    xr[-2:], xi[-2:] = xf.real, xf.imag


def _np_scaled_sq(x: np.ndarray, scale: np.ndarray, w: np.ndarray) -> float:
    return float(np.dot(w, (x / scale) ** 2))


def _np_dense(Qd: np.ndarray, t_old: float, h: float, y_old: np.ndarray, s: float,
              out: np.ndarray) -> None:
    x = (s - t_old) / h
    out[:] = y_old + x * (Qd[0] + x * (Qd[1] + x * Qd[2]))


def _np_finite(x: np.ndarray) -> bool:
    return bool(np.isfinite(x).all())




INTERPRETED = {
    "_newton_update": _np_newton_update, "_poly": _np_poly,
    "_newton_residual": _np_newton_residual, "_solve_real": _np_solve_real,
    "_solve_complex": _np_solve_complex, "_scaled_sq": _np_scaled_sq, "_dense": _np_dense,
    "_finite": _np_finite, "_predict": _np_predict, "_scale": _np_scale,
    "_newton_start": _np_newton_start, "_stages": _np_stages, "_error_rhs": _np_error_rhs,
}
