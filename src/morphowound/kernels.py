r"""One source for the time integration: a segment's right-hand side and Radau IIA.

Everything here is written in the subset of Python and NumPy that numba compiles.
The same functions run two ways (:func:`namespace`):

* **compiled** (default): the module's functions as decorated, with the strain
  energy of Mooney-Rivlin form (neo-Hookean when c2 = 0) and the growth law of
  Eq 24 compiled in;
* **interpreted**: the very same code objects (``.py_func``) bound to a namespace
  in which the three law hooks (:func:`stress_differences`,
  :func:`growth_linearisation`, :func:`growth_log_rates`) call user-defined
  Python laws. Steps, events and statistics are therefore identical on both
  backends; only the speed differs.

State of one trajectory: ``y = [ln gamma_r (N), ln gamma_theta (N), ln gamma_z (N),
a, lambda]`` (a [mm]; lambda [-]). Model constants come as rows of ``P``
(``P_*`` indices): one row, or one per sample of a batch (the leading sample axis
of a sweep). A segment of the protocol is the vector ``seg`` (``S_*`` indices):
its boundary kinds, whether growth acts and which mechanics holds.

Mechanics of one instant (:func:`evaluate_row`), SPEC §3 and §9:

* ``MECH_BALANCE``: radial balance with drag (Eq 29b). The radial stress is
  affine in the unknowns (the edge velocity da/dt, or the edge traction when the
  edge is held; and dlambda/dt when the axial load is prescribed), each column
  solving one linear Volterra problem in which the growth-drag coupling is exact;
  the boundary conditions (outer traction T_res or outer radius held; axial load
  or stretch held) then fix the unknowns. With q = 0 the rates do not enter the
  stress and the free (a, lambda) are algebraic: their rows return the residuals
  of their conditions (mass 0 in the integrator).
* ``MECH_POINTWISE``: the paper's remodelling (Eqs 32-33): the whole deformation
  is fixed, so det G is conserved at every point, which fixes T_rr pointwise.
"""

from __future__ import annotations

import types
from typing import Any

import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher

# -- constants of the model, one row per sample -------------------------------------------------
P_Q, P_TRES, P_C1, P_C2, P_K, P_M, P_N, P_F, P_ETA, P_LAM1, P_A_CLOSED, P_SS = range(12)
N_P = 12
# -- one protocol segment -------------------------------------------------------------------------
S_INNER, S_H0, S_H1, S_OUTER, S_AXIAL, S_LOAD, S_GROWTH, S_MECH, S_SS_ON, S_SS_STOP = range(10)
N_SEG = 10
INNER_TRACTION, INNER_FIXED = 0, 1
OUTER_TRACTION, OUTER_FIXED = 0, 1
AXIAL_FREE, AXIAL_SPRING, AXIAL_SPRING_INTACT, AXIAL_LOAD, AXIAL_STRETCH = range(5)
MECH_BALANCE, MECH_POINTWISE = 0, 1
# -- integrator memory (resumable between chunks) -------------------------------------------------
(M_H, M_H_OLD, M_ERR_OLD, M_H_PREV, M_HAVE_PREV, M_CURRENT_JAC, M_STARTED, M_STEADY_T,
 M_SS_OLD) = range(9)
N_MEM = 9
# -- integrator status ------------------------------------------------------------------------
ST_END, ST_CLOSED, ST_CHUNK, ST_STEADY = 0, 1, 2, 3
ST_NONFINITE, ST_UNDERFLOW, ST_MAXSTEPS, ST_INCONSISTENT = -1, -2, -3, -4
# -- counters -----------------------------------------------------------------------------------
C_NFEV, C_NCALLS, C_NJEV, C_NSTEPS, C_NREJECTED = range(5)

GROWTH_AFFINE = True  # the interpreted namespace sets this from the user's law

# Radau IIA constants (Hairer & Wanner IV.8; as in SciPy's radau.py)
S6 = 6.0**0.5
RC = np.array([(4 - S6) / 10, (4 + S6) / 10, 1.0])
RE = np.array([-13 - 7 * S6, -13 + 7 * S6, -1.0]) / 3
MU_REAL = 3 + 3 ** (2 / 3) - 3 ** (1 / 3)
MU_COMPLEX = 3 + 0.5 * (3 ** (1 / 3) - 3 ** (2 / 3)) - 0.5j * (3 ** (5 / 6) + 3 ** (7 / 6))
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
RTI_COMPLEX = RTI[1] + 1j * RTI[2]
RP = np.array([
    [13 / 3 + 7 * S6 / 3, -23 / 3 - 22 * S6 / 3, 10 / 3 + 5 * S6],
    [13 / 3 - 7 * S6 / 3, -23 / 3 + 22 * S6 / 3, 10 / 3 - 5 * S6],
    [1 / 3, -8 / 3, 10 / 3],
])
NEWTON_MAXITER = 6


# ============================================================================ laws (hooks)
@njit(cache=True, nogil=True)
def stress_differences(ar, at, az, p):  # type: ignore[no-untyped-def]
    """(T_tt - T_rr, T_zz - T_rr) [MPa] of W = c1 (I1 - 3) + c2 (I2 - 3) (Eqs 8-9)."""
    c1, c2 = p[P_C1], p[P_C2]
    ar2 = ar * ar
    return ((at * at - ar2) * (2.0 * c1 + 2.0 * c2 * az * az),
            (az * az - ar2) * (2.0 * c1 + 2.0 * c2 * at * at))


@njit(cache=True, nogil=True)
def growth_linearisation(t_rr, d_t, d_z, gamma, p):  # type: ignore[no-untyped-def]
    """(kappa, s0): d(ln det G)/dt = kappa T_rr + s0 at fixed kinematics (Eq 24, exact)."""
    k, m, n = p[P_K], p[P_M], p[P_N]
    kappa = np.full(t_rr.size, k + m + n)
    return kappa, m * d_t + n * d_z - (k + m) * p[P_TRES]


@njit(cache=True, nogil=True)
def growth_log_rates(t_rr, d_t, d_z, gamma, p):  # type: ignore[no-untyped-def]
    """d(ln gamma_i)/dt [1/day] of Eq 24, shape (3, N)."""
    out = np.empty((3, t_rr.size))
    out[0] = p[P_K] * (t_rr - p[P_TRES])
    out[1] = p[P_M] * (t_rr + d_t - p[P_TRES])
    out[2] = p[P_N] * (t_rr + d_z)
    return out


# ============================================================================ one instant
@njit(cache=True, nogil=True)
def axial_target(lam, seg, p):  # type: ignore[no-untyped-def]
    """The prescribed axial load N_z [N] (Eq 29j and SPEC §8)."""
    kind = seg[S_AXIAL]
    if kind == AXIAL_SPRING:
        return p[P_ETA] * (1.0 - lam)
    if kind == AXIAL_SPRING_INTACT:
        return p[P_ETA] * (1.0 - lam / p[P_LAM1])
    if kind == AXIAL_LOAD:
        return seg[S_LOAD]
    return 0.0


@njit(cache=True, nogil=True)
def pointwise_stress(d_t, d_z, gamma, p):  # type: ignore[no-untyped-def]
    """T_rr [MPa] for which det G does not change at any point (Eq 33a for Eq 24)."""
    t = np.zeros(d_t.size)
    for _ in range(1 if GROWTH_AFFINE else 50):
        kappa, s0 = growth_linearisation(t, d_t, d_z, gamma, p)
        t_new = -s0 / kappa
        done = np.max(np.abs(t_new - t)) < 1e-13
        t = t_new
        if done:
            break
    return t


@njit(cache=True, nogil=True)
def evaluate_row(t, y, p, seg, Q, wts, R0, rate, fields):  # type: ignore[no-untyped-def]
    """Rates dy/dt of one state into ``rate``; T_rr, r, D_t, D_z into ``fields`` (4, N).

    Returns False (and NaN rows) if the deformation folds over (r^2 <= 0) or lambda <= 0.
    """
    nn = R0.size
    n3 = 3 * nn
    a = y[n3]
    lam = y[n3 + 1]
    gamma = np.exp(y[:n3]).reshape((3, nn))
    gR = gamma[0] * gamma[1] * gamma[2] * R0
    J = Q @ gR
    r2 = a * a + 2.0 * J / lam
    if not (lam > 0.0 and np.min(r2) > 0.0 and np.all(np.isfinite(r2))):
        rate[:] = np.nan
        fields[:] = np.nan
        return False
    r = np.sqrt(r2)
    at = r / (gamma[1] * R0)
    az = lam / gamma[2]
    ar = 1.0 / (at * az)
    d_t, d_z = stress_differences(ar, at, az, p)
    growth = seg[S_GROWTH] > 0.5
    if seg[S_MECH] == MECH_POINTWISE:
        t_rr = pointwise_stress(d_t, d_z, gamma, p)
        a_rate = 0.0
        l_rate = 0.0
    else:
        t_rr, a_rate, l_rate = _balance(t, a, lam, gamma, gR, J, r2, d_t, d_z, growth, p, seg,
                                        Q, wts)
    if growth:
        du = growth_log_rates(t_rr, d_t, d_z, gamma, p)
        for i in range(3):
            rate[i * nn:(i + 1) * nn] = du[i]
    else:
        rate[:n3] = 0.0
    rate[n3] = a_rate
    rate[n3 + 1] = l_rate
    fields[0] = t_rr
    fields[1] = r
    fields[2] = d_t
    fields[3] = d_z
    return True


@njit(cache=True, nogil=True)
def _balance(t, a, lam, gamma, gR, J, r2, d_t, d_z, growth, p, seg, Q, wts):  # type: ignore[no-untyped-def]
    """Radial balance with drag (Eq 29b) and the boundary conditions of the segment.

    Returns (T_rr, rate of a, rate of lambda); with q = 0 a free a or lambda is
    algebraic and its "rate" is the residual of its condition.
    """
    nn = gR.size
    q = p[P_Q]
    T_res = p[P_TRES]
    inner_fixed = seg[S_INNER] == INNER_FIXED
    outer_fixed = seg[S_OUTER] == OUTER_FIXED
    free_lam = seg[S_AXIAL] != AXIAL_STRETCH
    w2 = gR / (lam * r2)
    # columns of T_rr: known part; per unit of the inner unknown; per unit dlambda/dt
    X = np.zeros((nn, 3))
    X[:, 0] = Q @ (w2 * d_t)
    Mq = Q * (q * w2)  # Mq v = q int_{A0}^{R0} w2 v dR
    if inner_fixed:
        X[:, 1] = 1.0  # the edge traction is the unknown (a reaction)
    else:
        X[:, 0] += p[P_F] * (seg[S_H0] + seg[S_H1] * t) * a  # f a H(t) (Eqs 27-28)
        X[:, 1] = a * Mq.sum(axis=1)
    X[:, 2] = -(Mq @ J) / (lam * lam)
    w_ax = (2.0 * np.pi / lam) * wts * gR  # N_z = w_ax . T_zz (Eq 29j)
    alg_a = q == 0.0 and not inner_fixed
    alg_l = q == 0.0 and free_lam
    t_lin = X[:, 0].copy()
    t_rr = t_lin
    kappa = np.zeros(nn)
    s0 = np.zeros(nn)
    a_rate = 0.0
    l_rate = 0.0
    for _ in range(1 if GROWTH_AFFINE else 30):
        if growth:
            kappa, s0 = growth_linearisation(t_lin, d_t, d_z, gamma, p)
        if growth and q > 0.0:
            # drag of the growth-driven motion: (I - V) X = B (exact coupling, not lagged)
            A = -(Mq @ (Q * (gR * kappa))) / lam
            for i in range(nn):
                A[i, i] += 1.0
            B = X.copy()
            B[:, 0] += Mq @ (Q @ (gR * s0)) / lam
            Xs = np.linalg.solve(A, B)
        else:
            Xs = X
        # the conditions, each affine in the unknowns x1, x2: F0 + x1 F1 + x2 F2 = 0
        if outer_fixed:  # b held: a da/dt + dJ(B0)/dt / lam - dlam/dt J(B0) / lam^2 = 0
            gw = wts * gR * kappa
            f0_1 = (np.sum(gw * Xs[:, 0]) + np.sum(wts * gR * s0)) / lam
            f1_1 = (0.0 if inner_fixed else a) + np.sum(gw * Xs[:, 1]) / lam
            f2_1 = np.sum(gw * Xs[:, 2]) / lam - J[nn - 1] / (lam * lam)
        else:  # T_rr(B0) = T_res (Eq 29h)
            f0_1 = Xs[nn - 1, 0] - T_res
            f1_1 = Xs[nn - 1, 1]
            f2_1 = Xs[nn - 1, 2]
        f0_2 = np.sum(w_ax * (Xs[:, 0] + d_z)) - axial_target(lam, seg, p)
        f1_2 = np.sum(w_ax * Xs[:, 1])
        f2_2 = np.sum(w_ax * Xs[:, 2])
        x1 = 0.0
        x2 = 0.0
        if alg_a or alg_l:
            if inner_fixed:
                x1 = -f0_1 / f1_1
            a_rate = f0_1 if alg_a else 0.0
            l_rate = f0_2 if alg_l else 0.0
        elif free_lam:
            det = f1_1 * f2_2 - f2_1 * f1_2
            x1 = (f2_1 * f0_2 - f0_1 * f2_2) / det
            x2 = (f1_2 * f0_1 - f1_1 * f0_2) / det
            a_rate = 0.0 if inner_fixed else x1
            l_rate = x2
        else:
            x1 = -f0_1 / f1_1
            a_rate = 0.0 if inner_fixed else x1
        t_rr = Xs[:, 0] + x1 * Xs[:, 1] + x2 * Xs[:, 2]
        if GROWTH_AFFINE or not growth or np.max(np.abs(t_rr - t_lin)) < 1e-13:
            break
        t_lin = t_rr
    return t_rr, a_rate, l_rate


@njit(cache=True, nogil=True)
def evaluate(ts, Y, P, seg, Q, wts, R0, out, fields):  # type: ignore[no-untyped-def]
    """Batched right-hand side: rows of Y (B, 3N+2) at times ts (B,) into ``out``.

    ``P`` has one row (shared) or one per row of Y; ``fields`` (B, 4, N) receives
    T_rr, r, T_tt - T_rr, T_zz - T_rr. A folded state gives a row of NaN.
    """
    for b in range(Y.shape[0]):
        pb = P[b] if P.shape[0] > 1 else P[0]
        evaluate_row(ts[b], Y[b], pb, seg, Q, wts, R0, out[b], fields[b])
    return out


# ============================================================================ Radau IIA
@njit(cache=True, nogil=True)
def _call(ts, Y, P, seg, Q, wts, R0, counters):  # type: ignore[no-untyped-def]
    nb, n = Y.shape
    out = np.empty((nb, n))
    evaluate(ts, Y, P, seg, Q, wts, R0, out, np.empty((nb, 4, R0.size)))
    counters[C_NFEV] += nb
    counters[C_NCALLS] += 1
    return out


@njit(cache=True, nogil=True)
def fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters):  # type: ignore[no-untyped-def]
    """f(t, y); the columns of the fast variables (a, lambda: the last two) into Jf (n, 2),
    by forward differences, in one batch of three evaluations."""
    n = y.size
    probe = np.empty((3, n))
    for i in range(3):
        probe[i] = y
    dz0 = 1e-7 * max(1.0, abs(y[n - 2]))
    dz1 = 1e-7 * max(1.0, abs(y[n - 1]))
    probe[1, n - 2] += dz0
    probe[2, n - 1] += dz1
    fp = _call(np.full(3, t), probe, P, seg, Q, wts, R0, counters)
    counters[C_NJEV] += 1
    Jf[:, 0] = (fp[1] - fp[0]) / dz0
    Jf[:, 1] = (fp[2] - fp[0]) / dz1
    return fp[0].copy()


@njit(cache=True, nogil=True)
def _inv2(A):  # type: ignore[no-untyped-def]
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    inv = np.empty_like(A)
    inv[0, 0], inv[0, 1] = A[1, 1] / det, -A[0, 1] / det
    inv[1, 0], inv[1, 1] = -A[1, 0] / det, A[0, 0] / det
    return inv


@njit(cache=True, nogil=True)
def _solve_fast(Jf, c, inv, b):  # type: ignore[no-untyped-def]
    """Solve (c M - J) x = b where J is zero but its last two columns Jf (n, 2); M is the
    identity except on the fast rows, whose 2x2 block (c M_f - J_ff) is inverted in ``inv``."""
    n = b.size
    xf0 = inv[0, 0] * b[n - 2] + inv[0, 1] * b[n - 1]
    xf1 = inv[1, 0] * b[n - 2] + inv[1, 1] * b[n - 1]
    x = (b + Jf[:, 0] * xf0 + Jf[:, 1] * xf1) / c
    x[n - 2] = xf0
    x[n - 1] = xf1
    return x


@njit(cache=True, nogil=True)
def _fast_inverse(Jf, c, mass):  # type: ignore[no-untyped-def]
    n = Jf.shape[0]
    A = -Jf[n - 2:, :].astype(np.complex128)
    A[0, 0] += c * mass[0]
    A[1, 1] += c * mass[1]
    return _inv2(A)


@njit(cache=True, nogil=True)
def _rms(x):  # type: ignore[no-untyped-def]
    return np.sqrt(np.sum(x * x) / x.size)


@njit(cache=True, nogil=True)
def _poly(Z):  # type: ignore[no-untyped-def]
    """Coefficients (n, 3) of the collocation polynomial of a step."""
    n = Z.shape[1]
    Qd = np.empty((n, 3))
    for j in range(3):
        Qd[:, j] = Z[0] * RP[0, j] + Z[1] * RP[1, j] + Z[2] * RP[2, j]
    return Qd


@njit(cache=True, nogil=True)
def _dense(Qd, t_old, h, y_old, s):  # type: ignore[no-untyped-def]
    x = (s - t_old) / h
    return y_old + Qd[:, 0] * x + Qd[:, 1] * x * x + Qd[:, 2] * x * x * x


@njit(cache=True, nogil=True)
def _factor(h, h_old, err, err_old):  # type: ignore[no-untyped-def]
    """Gustafsson's predictive step-size factor (Hairer & Wanner IV.8)."""
    if err == 0:
        return np.inf
    mult = 1.0
    if err_old >= 0 and h_old >= 0:
        mult = h / h_old * (err_old / err) ** 0.25
    return min(1.0, mult) * err**-0.25


@njit(cache=True, nogil=True)
def growth_speed(y, f):  # type: ignore[no-untyped-def]
    """max_i |d gamma_i / dt| over every node [1/day] (the steady-state measure, SPEC §11)."""
    n3 = y.size - 2
    return np.max(np.abs(np.exp(y[:n3]) * f[:n3]))


@njit(cache=True, nogil=True)
def project_algebraic(t, y, P, seg, Q, wts, R0, mass, counters):  # type: ignore[no-untyped-def]
    """Newton iteration on the algebraic fast variables (mass 0) to a consistent state."""
    n = y.size
    Jf = np.empty((n, 2))
    for _ in range(60):
        f = fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters)
        if not np.all(np.isfinite(f)):
            return False
        d0 = 0.0
        d1 = 0.0
        if mass[0] == 0.0 and mass[1] == 0.0:
            inv = _inv2(Jf[n - 2:, :].copy())
            d0 = -(inv[0, 0] * f[n - 2] + inv[0, 1] * f[n - 1])
            d1 = -(inv[1, 0] * f[n - 2] + inv[1, 1] * f[n - 1])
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


@njit(cache=True, nogil=True)
def radau(t, t1, t_stop, y, P, seg, Q, wts, R0, mass, rtol, atol, t_eval, iw, outs,  # type: ignore[no-untyped-def]
          mem, Jf, Zp, f, counters, max_steps):
    """Radau IIA (order 5, L-stable) on [t, t1] for one trajectory, resumable.

    The algorithm of RADAU5 (Hairer & Wanner IV.8, as in SciPy's ``Radau``) with a
    Newton matrix that keeps only the columns of the fast variables (a, lambda),
    a diagonal mass matrix on them (0: algebraic), the three stages evaluated as
    one batch, and Newton iterated to convergence (so the solution is the Radau
    solution itself). Returns after the first accepted step at or past ``t_stop``
    (status ST_CHUNK) without shortening any step, so chunking changes nothing; the
    step-size state lives in ``mem``, ``Jf``, ``Zp``, ``f``.

    Outputs: rows of ``outs`` for ``t_eval[iw:]`` reached. Events: the wound closing
    (a < P[0, P_A_CLOSED], terminal) and, where the segment asks for it, steady
    state (every |d gamma/dt| < P[0, P_SS]; time in mem[M_STEADY_T]; terminal if
    seg[S_SS_STOP]). Returns (t, y, status, iw).
    """
    n = y.size
    round_off = 10 * 2.220446049250313e-16 / rtol  # the scaled size of a round-off change
    newton_tol = max(round_off, min(0.03, rtol**0.5))
    a_closed = P[0, P_A_CLOSED]
    ss_on = seg[S_SS_ON] > 0.5
    ss_thr = P[0, P_SS]
    if mem[M_STARTED] == 0.0:
        if (mass[0] == 0.0 or mass[1] == 0.0) and not project_algebraic(
                t, y, P, seg, Q, wts, R0, mass, counters):
            return t, y, ST_INCONSISTENT, iw
        f[:] = fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters)
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(Jf))):
            return t, y, ST_NONFINITE, iw
        mem[M_CURRENT_JAC] = 1.0
        mem[M_HAVE_PREV] = 0.0
        mem[M_H_OLD] = -1.0
        mem[M_ERR_OLD] = -1.0
        mem[M_STARTED] = 1.0
        mem[M_SS_OLD] = growth_speed(y, f)
        if ss_on and np.isnan(mem[M_STEADY_T]) and mem[M_SS_OLD] < ss_thr:
            mem[M_STEADY_T] = t
            if seg[S_SS_STOP] > 0.5:
                return t, y, ST_STEADY, iw
    current_jac = mem[M_CURRENT_JAC] > 0.5
    h_abs = mem[M_H]
    h_abs_old = mem[M_H_OLD]
    err_old = mem[M_ERR_OLD]
    have_prev = mem[M_HAVE_PREV] > 0.5
    h_prev = mem[M_H_PREV]
    have_lu = False
    inv_r = np.empty((2, 2), dtype=np.complex128)
    inv_c = np.empty((2, 2), dtype=np.complex128)
    Jc = Jf.astype(np.complex128)
    Z = np.zeros((3, n))
    n_iter = 0
    rate = -1.0
    err = 0.0
    safety = 0.9
    h = h_abs
    status = ST_END
    mr = MU_REAL
    while t < t1:
        if counters[C_NSTEPS] + counters[C_NREJECTED] >= max_steps:
            status = ST_MAXSTEPS
            break
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        accepted = False
        rejected = False
        while not accepted:
            if h_abs < min_step:
                status = ST_UNDERFLOW
                break
            h = min(h_abs, t1 - t)
            if t1 - t - h < 1e-12 * max(1.0, abs(t1)):
                h = t1 - t
            Z0 = np.zeros((3, n))
            if have_prev:  # extrapolate the last collocation polynomial to the new stages
                Qp = _poly(Zp)
                for i in range(3):
                    Z0[i] = _dense(Qp, t - h_prev, h_prev, y - Zp[2], t + h * RC[i]) - y
            scale = atol + np.abs(y) * rtol
            converged = False
            while not converged:
                if not have_lu:
                    mr = MU_REAL / h
                    inv_r = _fast_inverse(Jf, mr, mass)
                    inv_c = _fast_inverse(Jf, MU_COMPLEX / h, mass)
                    Jc = Jf.astype(np.complex128)
                    have_lu = True
                # simplified Newton iteration, the three stages in one batch
                W = RTI @ Z0
                Zc = Z0.copy()
                ts = t + h * RC
                dW_norm_old = -1.0
                rate = -1.0
                converged = False
                for k in range(NEWTON_MAXITER):
                    n_iter = k + 1
                    Y3 = np.empty((3, n))
                    for i in range(3):
                        Y3[i] = y + Zc[i]
                    F = _call(ts, Y3, P, seg, Q, wts, R0, counters)
                    if not np.all(np.isfinite(F)):
                        break
                    MW0 = W[0].copy()
                    MW1 = W[1] + 1j * W[2]
                    MW0[n - 2:] *= mass
                    MW1[n - 2:] *= mass
                    f_real = RTI[0, 0] * F[0] + RTI[0, 1] * F[1] + RTI[0, 2] * F[2] - mr * MW0
                    f_cplx = (RTI_COMPLEX[0] * F[0] + RTI_COMPLEX[1] * F[1]
                              + RTI_COMPLEX[2] * F[2] - (MU_COMPLEX / h) * MW1)
                    dW0 = _solve_fast(Jc, mr + 0j, inv_r, f_real + 0j).real
                    dWc = _solve_fast(Jc, MU_COMPLEX / h, inv_c, f_cplx)
                    dW = np.empty((3, n))
                    dW[0] = dW0
                    dW[1] = dWc.real
                    dW[2] = dWc.imag
                    dW_norm = _rms((dW / scale).ravel())
                    if dW_norm <= round_off:  # no change above round-off (algebraic rows)
                        W = W + dW
                        Zc = RT @ W
                        converged = True
                        break
                    if dW_norm_old >= 0:
                        rate = dW_norm / dW_norm_old
                    if rate >= 0 and (rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate)
                                      * dW_norm > newton_tol):
                        break
                    W = W + dW
                    Zc = RT @ W
                    if dW_norm == 0 or (rate >= 0 and rate / (1 - rate) * dW_norm < newton_tol):
                        converged = True
                        break
                    dW_norm_old = dW_norm
                Z = Zc
                if not converged:
                    if current_jac:
                        break
                    f[:] = fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters)
                    current_jac = True
                    have_lu = False
            if not converged:
                h_abs = 0.5 * h
                have_lu = False
                counters[C_NREJECTED] += 1
                continue
            y_new = y + Z[2]
            ZE = (RE[0] * Z[0] + RE[1] * Z[1] + RE[2] * Z[2]) / h
            ZE[n - 2:] *= mass
            error = _solve_fast(Jc, mr + 0j, inv_r, f + ZE + 0j).real
            scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * rtol
            err = _rms(error / scale)
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and err > 1:
                fe = _call(np.full(1, t), (y + error).reshape((1, n)), P, seg, Q, wts, R0,
                           counters)[0]
                if np.all(np.isfinite(fe)):
                    err = _rms(_solve_fast(Jc, mr + 0j, inv_r, fe + ZE + 0j).real / scale)
                else:
                    err = np.inf
            if not np.isfinite(err) or err > 1:
                fac = 0.0
                if np.isfinite(err):
                    fac = _factor(h, h_abs_old, err, err_old)
                h_abs = h * max(0.2, safety * fac)
                have_lu = False
                rejected = True
                counters[C_NREJECTED] += 1
            else:
                accepted = True
        if not accepted:
            if status == ST_END:
                status = ST_NONFINITE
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
        counters[C_NSTEPS] += 1
        Qd = _poly(Z)
        if y[n - 2] < a_closed <= y_old[n - 2]:  # the wound closes: locate it, stop
            lo, hi = t_old, t
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if _dense(Qd, t_old, h, y_old, mid)[n - 2] < a_closed:
                    hi = mid
                else:
                    lo = mid
            while iw < t_eval.size and t_eval[iw] <= hi:
                outs[iw] = _dense(Qd, t_old, h, y_old, t_eval[iw])
                iw += 1
            return hi, _dense(Qd, t_old, h, y_old, hi), ST_CLOSED, iw
        h_abs_old = h
        err_old = err
        h_abs = h * fac
        Zp[:] = Z
        have_prev = True
        h_prev = h
        if recompute:
            f[:] = fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters)
            current_jac = True
        else:
            f[:] = _call(np.full(1, t), y.reshape((1, n)), P, seg, Q, wts, R0, counters)[0]
            current_jac = False
        if not np.all(np.isfinite(f)):
            status = ST_NONFINITE
            break
        steady_now = False
        if ss_on and np.isnan(mem[M_STEADY_T]):
            speed = growth_speed(y, f)
            if speed < ss_thr <= mem[M_SS_OLD]:  # locate the crossing on the dense output
                lo, hi = t_old, t
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    ym = _dense(Qd, t_old, h, y_old, mid)
                    fm = _call(np.full(1, mid), ym.reshape((1, n)), P, seg, Q, wts, R0,
                               counters)[0]
                    if growth_speed(ym, fm) < ss_thr:
                        hi = mid
                    else:
                        lo = mid
                    if hi - lo < 1e-10 * max(1.0, hi):
                        break
                mem[M_STEADY_T] = hi
                steady_now = seg[S_SS_STOP] > 0.5
            mem[M_SS_OLD] = speed
        t_out_end = t + 1e-12 * max(1.0, abs(t))
        if steady_now:
            t_out_end = mem[M_STEADY_T]
        while iw < t_eval.size and t_eval[iw] <= t_out_end:
            if t_eval[iw] >= t:
                outs[iw] = y
            else:
                outs[iw] = _dense(Qd, t_old, h, y_old, t_eval[iw])
            iw += 1
        if steady_now:
            t_s = mem[M_STEADY_T]
            return t_s, _dense(Qd, t_old, h, y_old, t_s), ST_STEADY, iw
        if t >= t_stop and t < t1:
            status = ST_CHUNK
            break
    mem[M_H] = h_abs
    mem[M_H_OLD] = h_abs_old
    mem[M_ERR_OLD] = err_old
    mem[M_HAVE_PREV] = 1.0 if have_prev else 0.0
    mem[M_H_PREV] = h_prev
    mem[M_CURRENT_JAC] = 1.0 if current_jac else 0.0
    return t, y, status, iw


# ============================================================================ backends


def namespace(material: Any = None, growth: Any = None) -> dict[str, Any]:
    """The kernel functions by name: compiled (no arguments) or interpreted.

    With ``material`` (a :class:`~morphowound.materials.StrainEnergy`) and/or
    ``growth`` (a :class:`~morphowound.growth.GrowthLaw`), every function of this
    module is re-bound, from its own code object, to a namespace in which the law
    hooks call those objects: the same algorithm, run by the Python interpreter.
    ``False`` for a law keeps the built-in one, interpreted.
    """
    g = globals()
    if material is None and growth is None:
        return g
    ns: dict[str, Any] = dict(g)
    for name, obj in g.items():
        if isinstance(obj, CPUDispatcher):
            fn = obj.py_func
            ns[name] = types.FunctionType(fn.__code__, ns, name, fn.__defaults__, fn.__closure__)
    if material not in (None, False):
        ns["stress_differences"] = lambda ar, at, az, p: material.stress_differences(ar, at, az)
    if growth not in (None, False):
        ns["GROWTH_AFFINE"] = bool(growth.affine)
        ns["growth_linearisation"] = (
            lambda t_rr, d_t, d_z, gamma, p: growth.volumetric_linearisation(t_rr, d_t, d_z,
                                                                             gamma))
        ns["growth_log_rates"] = (
            lambda t_rr, d_t, d_z, gamma, p: growth.log_rates(t_rr, t_rr + d_t, t_rr + d_z,
                                                              gamma))
    return ns
