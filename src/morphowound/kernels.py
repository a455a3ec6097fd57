r"""One source for the time integration: a segment's right-hand side and Radau IIA.

Everything here is written in the subset of Python and NumPy that numba compiles, with
NumPy's error model: a division by zero gives inf or NaN (which the integrator treats as a
failed step), never an exception from compiled code.
The same functions run two ways (:func:`namespace`):

* **compiled** (default): the module's functions as decorated, with the strain
  energy of Mooney-Rivlin form (neo-Hookean when c2 = 0) and the growth law of
  Eq 24 compiled in;
* **interpreted**: the very same code objects (``.py_func``) bound to a namespace
  in which the three law hooks (:func:`stress_differences`,
  :func:`growth_linearisation`, :func:`growth_log_rates`) call user-defined
  Python laws (or NumPy expressions of the built-in ones), and the array primitives
  (dense linear algebra, the exponential, the integrator's state-vector updates:
  ``INTERPRETED_PRIMITIVES``) are NumPy expressions of what their compiled loops
  compute. The algorithm (right-hand side, boundary conditions, the Radau step and its
  control, events) is one source: steps, events and statistics are identical on
  both backends; only the speed differs.

State of one trajectory: ``y = [ln gamma_r (N), ln gamma_theta (N), ln gamma_z (N),
a, lambda]`` (a [mm]; lambda [-]). Model constants come as rows of ``P``
(``P_*`` indices): one row, or one per sample of a batch (the leading sample axis
of a sweep). A segment of the protocol is the vector ``seg`` (``S_*`` indices):
its boundary kinds, whether growth acts and which mechanics holds.

Mechanics of one instant (:func:`evaluate_row`), docs/model.md §3 and §9:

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

Nothing in a right-hand side or a Radau step allocates: every intermediate lives
in a workspace allocated once per call from Python (``ws``: rows of node vectors
and the n x n coupling matrix, :func:`workspace`; ``rw``: the integrator's rows).
"""

from __future__ import annotations

import math
import types
from typing import Any

import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher

# -- constants of the model, one row per sample -------------------------------------------------
P_Q, P_TRES, P_F, P_ETA, P_LAM1, P_A_CLOSED, P_SS = range(7)
P_LAW = 7  # the laws' constants follow, in the order of lawgen.KernelLaws.fields
# -- one protocol segment -------------------------------------------------------------------------
S_INNER, S_H0, S_H1, S_OUTER, S_AXIAL, S_LOAD, S_GROWTH, S_MECH, S_SS_ON, S_SS_STOP = range(10)
N_SEG = 10
INNER_TRACTION, INNER_FIXED = 0, 1
OUTER_TRACTION, OUTER_FIXED = 0, 1
AXIAL_FREE, AXIAL_SPRING, AXIAL_SPRING_INTACT, AXIAL_LOAD, AXIAL_STRETCH = range(5)
MECH_BALANCE, MECH_POINTWISE = 0, 1
# -- integrator memory (resumable between chunks) -------------------------------------------------
(M_H, M_H_OLD, M_ERR_OLD, M_H_PREV, M_HAVE_PREV, M_CURRENT_JAC, M_STARTED, M_STEADY_T,
 M_SS_OLD, M_FACCON) = range(10)
N_MEM = 10
# -- integrator status ------------------------------------------------------------------------
ST_END, ST_CLOSED, ST_CHUNK, ST_STEADY = 0, 1, 2, 3
ST_NONFINITE, ST_UNDERFLOW, ST_MAXSTEPS, ST_INCONSISTENT, ST_UNPHYSICAL = -1, -2, -3, -4, -5
# -- the physical domain of a state (docs/validity.md): every growth stretch gamma, the
# axial stretch lambda and the hoop stretch of the edge a / A0 within [1 / STRETCH_LIMIT,
# STRETCH_LIMIT]; beyond it the run ends as failed (ST_UNPHYSICAL, an event located on the
# dense output). The lower bound of a / A0 is the closure event (a < 1e-3 A0). det G =
# exp(sum ln gamma) is positive by construction, and a < b since b^2 - a^2 = (2 / lambda)
# times a quadrature with positive weights of g R0 > 0 (Eq 4).
STRETCH_LIMIT = 1e3
LN_STRETCH_LIMIT = math.log(STRETCH_LIMIT)
# -- counters -----------------------------------------------------------------------------------
C_NFEV, C_NCALLS, C_NJEV, C_NSTEPS, C_NREJECTED = range(5)
# -- workspace of one state: rows of node vectors, then the n x n coupling matrix -------------
# the fields come first (T_rr, r, T_tt - T_rr, T_zz - T_rr: what `evaluate` reports)
(W_TRR, W_R, W_DT, W_DZ, W_GR, W_IGT, W_IGZ, W_J, W_R2, W_AT, W_AZ, W_AR, W_W2, W_KAP, W_S0,
 W_TLIN, W_X, W_X1, W_X2, W_XS, W_XS1, W_XS2, W_IN, W_IN1, W_IN2, W_WAX, W_GW) = range(27)
N_W = 27
# -- rows of the integrator's workspace (vectors of the state size) --------------------------
(R_Y, R_YNEW, R_YOLD, R_Z, R_Z1, R_Z2, R_ZC, R_ZC1, R_ZC2, R_Z0, R_Z01, R_Z02, R_W, R_W1, R_W2,
 R_DW, R_DW1, R_DW2, R_F, R_F1, R_F2, R_Y3, R_Y31, R_Y32, R_QD, R_QD1, R_QD2, R_QP, R_QP1, R_QP2,
 R_SCALE, R_ERR, R_ZE, R_FRE, R_FIM, R_FE, R_PROBE, R_PROBE1, R_PROBE2, R_FP, R_FP1,
 R_FP2, R_TS, R_RATE) = range(44)
N_R = 44

FAST = {"contract", "reassoc"}  # FMA and vectorised reductions (primitives only)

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


def workspace(nn: int) -> np.ndarray:
    """The workspace of :func:`evaluate_row` for ``nn`` nodes: N_W rows, then two n x n."""
    return np.empty((N_W + 2 * nn, nn))


# ============================================================================ primitives
# Dense linear algebra at n ~ 20-50: hand-written loops when compiled (no temporaries, no
# BLAS call overhead); the interpreted namespace binds them to NumPy (see `namespace`).
@njit(cache=True, nogil=True, error_model="numpy", fastmath=FAST)
def mat_rows(M, X, out):  # type: ignore[no-untyped-def]
    """out[r] = M @ X[r] for every row r of X (M: n x n; X, out: m x n)."""
    n = M.shape[0]
    for r in range(X.shape[0]):
        x = X[r]
        o = out[r]
        for i in range(n):
            mi = M[i]
            s = 0.0
            for k in range(n):
                s += mi[k] * x[k]
            o[i] = s


@njit(cache=True, nogil=True, error_model="numpy", fastmath=FAST)
def dot(a, b):  # type: ignore[no-untyped-def]
    """a . b of two vectors."""
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


LOG2E = 1.4426950408889634
LN2_HI = 6.93147180369123816490e-01  # ln 2 = LN2_HI + LN2_LO (Cody & Waite)
LN2_LO = 1.90821492927058770002e-10
ROUNDER = 6755399441055744.0  # 1.5 * 2^52: v + ROUNDER - ROUNDER rounds v to an integer
E2, E3, E4, E5, E6, E7, E8, E9, E10, E11, E12, E13 = (1.0 / math.factorial(k)
                                                      for k in range(2, 14))


@njit(cache=True, nogil=True, error_model="numpy", fastmath=FAST)
def vexp(x):  # type: ignore[no-untyped-def]
    """x = exp(x) in place, in a loop that vectorises (libm's exp does not): exp(x) =
    2^k exp(r), |r| <= ln2 / 2, exp(r) by its Taylor polynomial to r^13 (truncation
    4e-18), 2^k added to the exponent bits; within 1 ulp of libm. |x| >= 700 or not
    finite: libm's exp."""
    n = x.size
    outside = 0
    for i in range(n):
        outside += not (abs(x[i]) < 700.0)
    if outside:
        for i in range(n):
            x[i] = math.exp(x[i])
        return
    bits = x.view(np.int64)
    for i in range(n):
        v = x[i]
        k = (v * LOG2E + ROUNDER) - ROUNDER
        r = (v - k * LN2_HI) - k * LN2_LO
        p = E13 * r + E12
        p = p * r + E11
        p = p * r + E10
        p = p * r + E9
        p = p * r + E8
        p = p * r + E7
        p = p * r + E6
        p = p * r + E5
        p = p * r + E4
        p = p * r + E3
        p = p * r + E2
        p = p * r + 1.0
        x[i] = p * r + 1.0
        bits[i] += np.int64(k) << 52


@njit(cache=True, nogil=True, error_model="numpy", fastmath=FAST)
def coupling_matrix(Q, d1, d2, c, A, M):  # type: ignore[no-untyped-def]
    """A = I - c (Q diag(d1) Q) diag(d2); M (n x n) is scratch. The product is one dgemm."""
    n = Q.shape[0]
    for i in range(n):
        qi = Q[i]
        mi = M[i]
        for k in range(n):
            mi[k] = qi[k] * d1[k]
    np.dot(M, Q, A)
    for i in range(n):
        ai = A[i]
        for j in range(n):
            ai[j] = -c * ai[j] * d2[j]
        ai[i] += 1.0


@njit(cache=True, nogil=True, error_model="numpy", fastmath=FAST)
def solve_rows(A, X):  # type: ignore[no-untyped-def]
    """Solve A x = X[r] for the three rows r of X in place; A is overwritten.

    Gaussian elimination with partial pivoting, the right-hand sides eliminated
    alongside (the coupling matrix is diagonally dominant: in practice no row is
    ever exchanged, and the search costs n^2/2 comparisons).
    """
    n = A.shape[0]
    x0 = X[0]
    x1 = X[1]
    x2 = X[2]
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            v = abs(A[i, k])
            if v > big:
                big = v
                p = i
        if p != k:  # exchange rows k and p
            for j in range(n):
                v = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = v
            v = x0[k]
            x0[k] = x0[p]
            x0[p] = v
            v = x1[k]
            x1[k] = x1[p]
            x1[p] = v
            v = x2[k]
            x2[k] = x2[p]
            x2[p] = v
        ak = A[k]
        inv = 1.0 / ak[k]
        b0 = x0[k]
        b1 = x1[k]
        b2 = x2[k]
        for i in range(k + 1, n):
            ai = A[i]
            li = ai[k] * inv
            for j in range(n):  # whole rows: a fixed trip count vectorises (columns < k unused)
                ai[j] -= li * ak[j]
            x0[i] -= li * b0
            x1[i] -= li * b1
            x2[i] -= li * b2
    for i in range(n - 1, -1, -1):
        ai = A[i, i + 1:]
        y0 = x0[i + 1:]
        y1 = x1[i + 1:]
        y2 = x2[i + 1:]
        s0 = x0[i]
        s1 = x1[i]
        s2 = x2[i]
        for j in range(ai.size):
            a = ai[j]
            s0 -= a * y0[j]
            s1 -= a * y1[j]
            s2 -= a * y2[j]
        d = 1.0 / A[i, i]
        x0[i] = s0 * d
        x1[i] = s1 * d
        x2[i] = s2 * d


# ============================================================================ laws (hooks)
# The law slot. Every compiled kernel is this module with the block below replaced by the
# hooks that morphowound.lawgen generates from the law objects (materials.py, growth.py):
#   stress_differences(ar, at, az, p, d_t, d_z): T_tt - T_rr, T_zz - T_rr [MPa] (Eq 9)
#   growth_linearisation(t_rr, d_t, d_z, y, p, kappa, s0): d(ln det G)/dt ~ kappa T_rr + s0
#   growth_log_rates(t_rr, d_t, d_z, y, p, rate): d(ln gamma_i)/dt [1/day] (Eq 24)
# with GROWTH_AFFINE (rates affine in the stress), the laws' constants at p[P_LAW:N_P] and
# LAW_HOOKS_NUMPY (the same hooks as NumPy expressions, for the interpreted backend). This
# template itself holds no law: it is never compiled as it is.
# <law hooks>
GROWTH_AFFINE = True
N_LAW = 0
N_P = P_LAW
stress_differences: Any = None
growth_linearisation: Any = None
growth_log_rates: Any = None
LAW_HOOKS_NUMPY: dict[str, Any] = {}
# </law hooks>


# ============================================================================ one instant
@njit(cache=True, nogil=True, error_model="numpy")
def axial_target(lam, seg, p):  # type: ignore[no-untyped-def]
    """The prescribed axial load N_z [N] (Eq 29j and docs/model.md §8)."""
    kind = seg[S_AXIAL]
    if kind == AXIAL_SPRING:
        return p[P_ETA] * (1.0 - lam)
    if kind == AXIAL_SPRING_INTACT:
        return p[P_ETA] * (1.0 - lam / p[P_LAM1])
    if kind == AXIAL_LOAD:
        return seg[S_LOAD]
    return 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def pointwise_stress(d_t, d_z, y, p, t, kappa, s0):  # type: ignore[no-untyped-def]
    """T_rr [MPa] into ``t`` for which det G does not change at any point (Eq 33a for Eq 24)."""
    for i in range(t.size):
        t[i] = 0.0
    for _ in range(1 if GROWTH_AFFINE else 50):
        growth_linearisation(t, d_t, d_z, y, p, kappa, s0)
        change = 0.0
        for i in range(t.size):
            t_new = -s0[i] / kappa[i]
            change = max(change, abs(t_new - t[i]))
            t[i] = t_new
        if change < 1e-13:
            break


@njit(cache=True, nogil=True, error_model="numpy")
def evaluate_row(t, y, p, seg, Q, wts, R0, rate, ws):  # type: ignore[no-untyped-def]
    """Rates dy/dt of one state into ``rate``; T_rr, r, D_t, D_z into ws[:4] (the fields).

    ``ws`` is the workspace (:func:`workspace`). Returns False (and NaN rows) if the
    deformation folds over (r^2 <= 0) or lambda <= 0.
    """
    nn = R0.size
    n3 = 3 * nn
    a = y[n3]
    lam = y[n3 + 1]
    gR = ws[W_GR]
    igt = ws[W_IGT]
    igz = ws[W_IGZ]
    for i in range(nn):
        ut = y[nn + i]
        uz = y[2 * nn + i]
        gR[i] = y[i] + ut + uz
        igt[i] = -ut
        igz[i] = -uz
    vexp(ws[W_GR:W_GR + 3].reshape(3 * nn))  # g, 1 / gamma_theta, 1 / gamma_z
    for i in range(nn):
        gR[i] *= R0[i]
    mat_rows(Q, ws[W_GR:W_GR + 1], ws[W_J:W_J + 1])
    J = ws[W_J]
    r2 = ws[W_R2]
    r = ws[W_R]
    at = ws[W_AT]
    az = ws[W_AZ]
    ar = ws[W_AR]
    ok = lam > 0.0
    for i in range(nn):
        v = a * a + 2.0 * J[i] / lam
        r2[i] = v
        ok = ok and v > 0.0 and math.isfinite(v)
    if not ok:
        for i in range(rate.size):
            rate[i] = np.nan
        for k in range(4):
            for i in range(nn):
                ws[W_TRR + k, i] = np.nan
        return False
    for i in range(nn):
        ri = math.sqrt(r2[i])
        r[i] = ri
        at[i] = ri * igt[i] / R0[i]
        az[i] = lam * igz[i]
        ar[i] = 1.0 / (at[i] * az[i])
    d_t = ws[W_DT]
    d_z = ws[W_DZ]
    stress_differences(ar, at, az, p, d_t, d_z)
    growth = seg[S_GROWTH] > 0.5
    t_rr = ws[W_TRR]
    if seg[S_MECH] == MECH_POINTWISE:
        pointwise_stress(d_t, d_z, y, p, t_rr, ws[W_KAP], ws[W_S0])
        a_rate = 0.0
        l_rate = 0.0
    else:
        a_rate, l_rate = _balance(t, a, lam, y, growth, p, seg, Q, wts, ws)
    if growth:
        growth_log_rates(t_rr, d_t, d_z, y, p, rate)
    else:
        for i in range(n3):
            rate[i] = 0.0
    rate[n3] = a_rate
    rate[n3 + 1] = l_rate
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def _balance(t, a, lam, y, growth, p, seg, Q, wts, ws):  # type: ignore[no-untyped-def]
    """Radial balance with drag (Eq 29b) and the boundary conditions of the segment.

    T_rr into ws[W_TRR]; returns (rate of a, rate of lambda); with q = 0 a free a or
    lambda is algebraic and its "rate" is the residual of its condition.
    """
    nn = Q.shape[0]
    q = p[P_Q]
    T_res = p[P_TRES]
    inner_fixed = seg[S_INNER] == INNER_FIXED
    outer_fixed = seg[S_OUTER] == OUTER_FIXED
    free_lam = seg[S_AXIAL] != AXIAL_STRETCH
    gR = ws[W_GR]
    J = ws[W_J]
    r2 = ws[W_R2]
    d_t = ws[W_DT]
    d_z = ws[W_DZ]
    w2 = ws[W_W2]
    kappa = ws[W_KAP]
    s0 = ws[W_S0]
    t_lin = ws[W_TLIN]
    t_rr = ws[W_TRR]
    w_ax = ws[W_WAX]
    gw = ws[W_GW]
    X = ws[W_X:W_X + 3]
    Xs = ws[W_XS:W_XS + 3]
    IN = ws[W_IN:W_IN + 3]
    A = ws[N_W:N_W + nn]
    M = ws[N_W + nn:]
    # columns of T_rr: known part; per unit of the inner unknown; per unit dlambda/dt.
    # Q diag(q w2) v = q int_{A0}^{R0} w2 v dR
    c_ax = 2.0 * np.pi / lam
    for i in range(nn):
        w = gR[i] / (lam * r2[i])
        w2[i] = w
        IN[0, i] = w * d_t[i]
        IN[1, i] = q * w
        IN[2, i] = q * w * J[i]
        w_ax[i] = c_ax * wts[i] * gR[i]  # N_z = w_ax . T_zz (Eq 29j)
    mat_rows(Q, IN, X)
    contraction = p[P_F] * (seg[S_H0] + seg[S_H1] * t) * a  # f a H(t) (Eqs 27-28)
    for i in range(nn):
        if inner_fixed:
            X[1, i] = 1.0  # the edge traction is the unknown (a reaction)
        else:
            X[0, i] += contraction
            X[1, i] *= a
        X[2, i] = -X[2, i] / (lam * lam)
        t_lin[i] = X[0, i]
        kappa[i] = 0.0
        s0[i] = 0.0
    alg_a = q == 0.0 and not inner_fixed
    alg_l = q == 0.0 and free_lam
    a_rate = 0.0
    l_rate = 0.0
    coupled = growth and q > 0.0
    for _ in range(1 if GROWTH_AFFINE else 30):
        if growth:
            growth_linearisation(t_lin, d_t, d_z, y, p, kappa, s0)
        if coupled:
            # drag of the growth-driven motion: (I - V) Xs = B (exact coupling, not lagged)
            for i in range(nn):
                IN[0, i] = gR[i] * s0[i]
                IN[1, i] = gR[i] * kappa[i]
                IN[2, i] = q * w2[i]
            mat_rows(Q, IN[0:1], Xs[0:1])  # int gR s0
            for i in range(nn):
                IN[0, i] = q * w2[i] * Xs[0, i]
            mat_rows(Q, IN[0:1], Xs[1:2])
            for i in range(nn):
                Xs[0, i] = X[0, i] + Xs[1, i] / lam
                Xs[1, i] = X[1, i]
                Xs[2, i] = X[2, i]
            coupling_matrix(Q, IN[2], IN[1], 1.0 / lam, A, M)
            solve_rows(A, Xs)
        else:
            for k in range(3):
                for i in range(nn):
                    Xs[k, i] = X[k, i]
        # the conditions, each affine in the unknowns x1, x2: F0 + x1 F1 + x2 F2 = 0
        if outer_fixed:  # b held: a da/dt + dJ(B0)/dt / lam - dlam/dt J(B0) / lam^2 = 0
            for i in range(nn):
                gw[i] = wts[i] * gR[i] * kappa[i]
                IN[0, i] = wts[i] * gR[i]
            f0_1 = (dot(gw, Xs[0]) + dot(IN[0], s0)) / lam
            f1_1 = (0.0 if inner_fixed else a) + dot(gw, Xs[1]) / lam
            f2_1 = dot(gw, Xs[2]) / lam - J[nn - 1] / (lam * lam)
        else:  # T_rr(B0) = T_res (Eq 29h)
            f0_1 = Xs[0, nn - 1] - T_res
            f1_1 = Xs[1, nn - 1]
            f2_1 = Xs[2, nn - 1]
        f0_2 = dot(w_ax, Xs[0]) + dot(w_ax, d_z) - axial_target(lam, seg, p)
        f1_2 = dot(w_ax, Xs[1])
        f2_2 = dot(w_ax, Xs[2])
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
        change = 0.0
        for i in range(nn):
            v = Xs[0, i] + x1 * Xs[1, i] + x2 * Xs[2, i]
            t_rr[i] = v
            change = max(change, abs(v - t_lin[i]))
            t_lin[i] = v
        if GROWTH_AFFINE or not growth or change < 1e-13:
            break
    return a_rate, l_rate


@njit(cache=True, nogil=True, error_model="numpy")
def _rates(ts, Y, P, seg, Q, wts, R0, out, ws, counters):  # type: ignore[no-untyped-def]
    """Rates of the rows of Y at times ts into the rows of ``out``; counted."""
    for b in range(Y.shape[0]):
        pb = P[b] if P.shape[0] > 1 else P[0]
        evaluate_row(ts[b], Y[b], pb, seg, Q, wts, R0, out[b], ws)
    counters[C_NFEV] += Y.shape[0]
    counters[C_NCALLS] += 1


@njit(cache=True, nogil=True, error_model="numpy")
def evaluate(ts, Y, P, seg, Q, wts, R0, out, fields):  # type: ignore[no-untyped-def]
    """Batched right-hand side: rows of Y (B, 3N+2) at times ts (B,) into ``out``.

    ``P`` has one row (shared) or one per row of Y; ``fields`` (B, 4, N) receives
    T_rr, r, T_tt - T_rr, T_zz - T_rr. A folded state gives a row of NaN.
    """
    nn = R0.size
    ws = np.empty((N_W + 2 * nn, nn))
    for b in range(Y.shape[0]):
        pb = P[b] if P.shape[0] > 1 else P[0]
        evaluate_row(ts[b], Y[b], pb, seg, Q, wts, R0, out[b], ws)
        for k in range(4):
            for i in range(nn):
                fields[b, k, i] = ws[W_TRR + k, i]
    return out


@njit(cache=True, nogil=True, error_model="numpy")
def _call(ts, Y, P, seg, Q, wts, R0, counters):  # type: ignore[no-untyped-def]
    """The rates of the rows of Y, allocated and counted (SciPy's BDF calls this)."""
    out = np.empty(Y.shape)
    _rates(ts, Y, P, seg, Q, wts, R0, out, np.empty((N_W + 2 * R0.size, R0.size)), counters)
    return out


# ============================================================================ Radau IIA
@njit(cache=True, nogil=True, error_model="numpy")
def _jacobian(t, y, P, seg, Q, wts, R0, Jf, f, rw, ws, counters):  # type: ignore[no-untyped-def]
    """f(t, y) into ``f``; the columns of the fast variables (a, lambda: the last two) into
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
    _rates(ts, probe, P, seg, Q, wts, R0, fp, ws, counters)
    counters[C_NJEV] += 1
    for j in range(n):
        Jf[j, 0] = (fp[1, j] - fp[0, j]) / dz0
        Jf[j, 1] = (fp[2, j] - fp[0, j]) / dz1
        f[j] = fp[0, j]


@njit(cache=True, nogil=True, error_model="numpy")
def fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters):  # type: ignore[no-untyped-def]
    """f(t, y) (returned) and the fast columns into Jf (n, 2) (see :func:`_jacobian`)."""
    n = y.size
    f = np.empty(n)
    _jacobian(t, y, P, seg, Q, wts, R0, Jf, f, np.empty((N_R, n)),
              np.empty((N_W + 2 * R0.size, R0.size)), counters)
    return f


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
def growth_speed(y, f):  # type: ignore[no-untyped-def]
    """max_i |d gamma_i / dt| over every node [1/day] (steady-state measure, model §11)."""
    s = 0.0
    for i in range(y.size - 2):
        s = max(s, abs(math.exp(y[i]) * f[i]))
    return s


@njit(cache=True, nogil=True, error_model="numpy")
def _finite(x):  # type: ignore[no-untyped-def]
    for i in range(x.size):  # noqa: SIM110 (a generator does not compile)
        if not math.isfinite(x[i]):
            return False
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def margin(v, j, n, a0):  # type: ignore[no-untyped-def]
    """How far component j (of n) of a state, value v, lies inside the physical domain:
    ln STRETCH_LIMIT - |ln stretch| (>= 0 inside; a0: the edge's radius in the reference
    state [mm]). The one definition of the domain (the BDF path's event uses it too)."""
    if j < n - 2:  # ln gamma
        return LN_STRETCH_LIMIT - abs(v)
    if j == n - 1:  # lambda
        return LN_STRETCH_LIMIT - abs(math.log(v)) if v > 0.0 else -LN_STRETCH_LIMIT
    # a / A0, from above only (from below: the closure event)
    return LN_STRETCH_LIMIT - math.log(v / a0) if v > 0.0 else LN_STRETCH_LIMIT


@njit(cache=True, nogil=True, error_model="numpy")
def domain_margin(y, a0):  # type: ignore[no-untyped-def]
    """The smallest :func:`margin` of the state y: >= 0 inside the physical domain."""
    n = y.size
    m = np.inf
    for j in range(n):
        m = min(m, margin(y[j], j, n, a0))
    return m


@njit(cache=True, nogil=True, error_model="numpy")
def _inside(v, j, n, a0):  # type: ignore[no-untyped-def]
    """Whether component j (of n) of a state, value v, lies in the physical domain
    (False for NaN)."""
    return margin(v, j, n, a0) >= 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _bound(v, j, n, a0):  # type: ignore[no-untyped-def]
    """The bound of the physical domain that component j, value v outside, crossed."""
    if j < n - 2:
        return LN_STRETCH_LIMIT if v > 0.0 else -LN_STRETCH_LIMIT
    if j == n - 1:
        return STRETCH_LIMIT if v > 1.0 else 1.0 / STRETCH_LIMIT
    return STRETCH_LIMIT * a0


@njit(cache=True, nogil=True, error_model="numpy")
def outside_domain(y, a0):  # type: ignore[no-untyped-def]
    """The first component of the state y outside the physical domain, or -1 (a0: the
    edge's radius in the reference state, R0[0] [mm])."""
    n = y.size
    for j in range(n):
        if not _inside(y[j], j, n, a0):
            return j
    return -1


@njit(cache=True, nogil=True, error_model="numpy")
def _crossing(Qd, t_old, h, y_old, j, level):  # type: ignore[no-untyped-def]
    """The first time in [t_old, t_old + h] at which component j of the step's dense
    output reaches ``level`` from the side of y_old[j] (bisection to round-off)."""
    below = y_old[j] < level
    lo, hi = t_old, t_old + h
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        x = (mid - t_old) / h
        v = y_old[j] + x * (Qd[0, j] + x * (Qd[1, j] + x * Qd[2, j]))
        if (v < level) != below:
            hi = mid
        else:
            lo = mid
    return hi


# (inline: no compile of its own; it calls the RHS)
@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _fill_fields(t_eval, outs, fields, iw, P, seg, Q, wts, R0, rate, ws, start):  # type: ignore[no-untyped-def]
    """The fields of the output rows start .. iw - 1 into ``fields``; returns iw."""
    nn = R0.size
    for j in range(start, iw):
        evaluate_row(t_eval[j], outs[j], P[0], seg, Q, wts, R0, rate, ws)
        for k in range(4):
            for i in range(nn):
                fields[j, k, i] = ws[W_TRR + k, i]
    return iw


@njit(cache=True, nogil=True, error_model="numpy")
def project_algebraic(t, y, P, seg, Q, wts, R0, mass, counters):  # type: ignore[no-untyped-def]
    """Newton iteration on the algebraic fast variables (mass 0) to a consistent state."""
    n = y.size
    Jf = np.empty((n, 2))
    for _ in range(60):
        f = fast_jacobian(t, y, P, seg, Q, wts, R0, Jf, counters)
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


@njit(cache=True, nogil=True, error_model="numpy")
def radau(t, t1, t_stop, y0, P, seg, Q, wts, R0, mass, rtol, tol, t_eval, iw, outs,  # type: ignore[no-untyped-def]
          fields, mem, Jf, Zp, f, counters, max_steps):
    """Radau IIA (order 5, L-stable) on [t, t1] for one trajectory, resumable.

    The algorithm of RADAU5 (Hairer & Wanner IV.8, as in SciPy's ``Radau``) with a
    Newton matrix that keeps only the columns of the fast variables (a, lambda),
    a diagonal mass matrix on them (0: algebraic; the state must be consistent:
    :func:`project_algebraic`), the three stages evaluated as one batch, and Newton
    iterated to convergence (so the solution is the Radau solution itself). Returns
    after the first accepted step at or past ``t_stop`` (status ST_CHUNK) without
    shortening any step, so chunking changes nothing; the step-size state lives in
    ``mem``, ``Jf``, ``Zp``, ``f``.

    Error control: component i is measured against tol[0, i] + tol[1, i] |y_i|, and
    the error norm is sqrt(sum_i tol[2, i] (e_i / scale_i)^2) (weights summing to 1);
    ``rtol`` sets the Newton tolerance.

    Outputs: rows of ``outs`` for ``t_eval[iw:]`` reached (t_eval[iw] may be t itself),
    and their fields T_rr, r, T_tt - T_rr, T_zz - T_rr into ``fields`` (rows, 4, N).
    Events: the wound closing (a < P[0, P_A_CLOSED], terminal, ST_CLOSED), the state
    leaving the physical domain (:func:`outside_domain`; terminal, ST_UNPHYSICAL; the
    earliest crossing of any component) and, where the segment asks for it, steady
    state (every |d gamma/dt| < P[0, P_SS]; time in mem[M_STEADY_T]; terminal if
    seg[S_SS_STOP]). Returns (t, y, status, iw).
    """
    n = y0.size
    nn = R0.size
    rw = np.empty((N_R, n))
    ws = np.empty((N_W + 2 * nn, nn))
    y = rw[R_Y]
    y_new = rw[R_YNEW]
    y_old = rw[R_YOLD]
    Z = rw[R_Z:R_Z + 3]
    Zc = rw[R_ZC:R_ZC + 3]
    Z0 = rw[R_Z0:R_Z0 + 3]
    W = rw[R_W:R_W + 3]
    dW = rw[R_DW:R_DW + 3]
    F = rw[R_F:R_F + 3]
    Y3 = rw[R_Y3:R_Y3 + 3]
    Qd = rw[R_QD:R_QD + 3]
    Qp = rw[R_QP:R_QP + 3]
    scale = rw[R_SCALE]
    error = rw[R_ERR]
    ZE = rw[R_ZE]
    f_re = rw[R_FRE]
    f_im = rw[R_FIM]
    fe = rw[R_FE:R_FE + 1]
    ts = np.empty(3)
    ewt = tol[2]
    y[:] = y0
    round_off = 10 * 2.220446049250313e-16 / rtol  # the scaled size of a round-off change
    newton_tol = max(round_off, min(0.03, rtol**0.5))
    a_closed = P[0, P_A_CLOSED]
    ss_on = seg[S_SS_ON] > 0.5
    ss_thr = P[0, P_SS]
    m0 = mass[0]
    m1 = mass[1]
    iw0 = iw
    while iw < t_eval.size and t_eval[iw] <= t:  # an output at the start
        outs[iw] = y
        iw += 1
    n_fields = _fill_fields(t_eval, outs, fields, iw, P, seg, Q, wts, R0, rw[R_RATE], ws, iw0)
    if mem[M_STARTED] == 0.0:
        _jacobian(t, y, P, seg, Q, wts, R0, Jf, f, rw, ws, counters)
        if not (_finite(f) and _finite(Jf.ravel())):
            return t, y.copy(), ST_NONFINITE, iw
        mem[M_CURRENT_JAC] = 1.0
        mem[M_HAVE_PREV] = 0.0
        mem[M_H_OLD] = -1.0
        mem[M_ERR_OLD] = -1.0
        mem[M_STARTED] = 1.0
        mem[M_FACCON] = 1.0
        mem[M_SS_OLD] = growth_speed(y, f)
        if ss_on and np.isnan(mem[M_STEADY_T]) and mem[M_SS_OLD] < ss_thr:
            mem[M_STEADY_T] = t
            if seg[S_SS_STOP] > 0.5:
                return t, y.copy(), ST_STEADY, iw
    current_jac = mem[M_CURRENT_JAC] > 0.5
    h_abs = mem[M_H]
    h_abs_old = mem[M_H_OLD]
    err_old = mem[M_ERR_OLD]
    have_prev = mem[M_HAVE_PREV] > 0.5
    h_prev = mem[M_H_PREV]
    faccon = mem[M_FACCON]
    have_lu = False
    lu = np.zeros(16)  # inverses of the fast 2x2 blocks: real (0:8), complex (8:16)
    n_iter = 0
    rate = -1.0
    err = 0.0
    safety = 0.9
    h = h_abs
    status = ST_END
    mr = MU_REAL
    mcr = MU_CR
    mci = MU_CI
    t_old = t
    while t < t1:
        if counters[C_NSTEPS] + counters[C_NREJECTED] >= max_steps:
            status = ST_MAXSTEPS
            break
        min_step = 10 * abs(np.nextafter(t, np.inf) - t)
        accepted = False
        rejected = False
        converged = False
        while not accepted:
            if not h_abs >= min_step:  # (a NaN step size too: it would never be accepted)
                status = ST_UNDERFLOW
                break
            h = min(h_abs, t1 - t)
            rest = t1 - t - h
            if rest < 1e-12 * max(1.0, abs(t1)) and rest < 1e-3 * h:  # no sliver left
                h = t1 - t  # (relative to h too: a rejected step must shrink, even on a
                #             sliver of an interval such as until = 1e-300)
            if have_prev:  # extrapolate the last collocation polynomial to the new stages
                _poly(Zp, Qp)
                _predict(Zp, Qp, h / h_prev, Z0)
            else:
                Z0[:] = 0.0
            _scale(y, y, tol, scale)
            converged = False
            while not converged:
                if not have_lu:
                    mr = MU_REAL / h
                    mcr = MU_CR / h
                    mci = MU_CI / h
                    _fast_lu(Jf, mr, 0.0, mass, lu, 0)
                    _fast_lu(Jf, mcr, mci, mass, lu, 8)
                    have_lu = True
                # simplified Newton iteration, the three stages in one batch
                _newton_start(Z0, W, Zc)
                for k in range(3):
                    ts[k] = t + h * RC[k]
                dW_norm_old = -1.0
                rate = -1.0
                thq_old = 1.0
                faccon = max(faccon, 2.220446049250313e-16) ** 0.8
                converged = False
                for k in range(NEWTON_MAXITER):
                    n_iter = k + 1
                    _stages(y, Zc, Y3)
                    _rates(ts, Y3, P, seg, Q, wts, R0, F, ws, counters)
                    if not (_finite(F[0]) and _finite(F[1]) and _finite(F[2])):
                        break
                    _newton_residual(F, W, mr, mcr, mci, m0, m1, error, f_re, f_im)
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
                    dW_norm_old = max(dW_norm, 2.220446049250313e-16)
                    _newton_update(W, dW, Zc)
                    if faccon * dW_norm <= newton_tol:  # the rate of the last steps carries
                        converged = True
                        break
                Z[:] = Zc
                if not converged:
                    if current_jac:
                        break
                    _jacobian(t, y, P, seg, Q, wts, R0, Jf, f, rw, ws, counters)
                    current_jac = True
                    have_lu = False
            if not converged:
                h_abs = 0.5 * h
                have_lu = False
                counters[C_NREJECTED] += 1
                continue
            _error_rhs(y, Z, f, h, m0, m1, y_new, ZE, f_re)
            _solve_real(Jf, mr, lu, f_re, error)
            _scale(y, y_new, tol, scale)
            err = math.sqrt(_scaled_sq(error, scale, ewt))
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            if rejected and err > 1:
                ye = rw[R_PROBE:R_PROBE + 1]
                _stages(y, error.reshape((1, n)), ye)
                ts[0] = t
                _rates(ts[:1], ye, P, seg, Q, wts, R0, fe, ws, counters)
                if _finite(fe[0]):
                    for i in range(n):
                        f_re[i] = fe[0, i] + ZE[i]
                    _solve_real(Jf, mr, lu, f_re, error)
                    err = math.sqrt(_scaled_sq(error, scale, ewt))
                else:
                    err = np.inf
            if not math.isfinite(err) or err > 1:
                fac = 0.0
                if math.isfinite(err):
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
        y_old[:] = y
        y[:] = y_new
        t = t + h
        if t1 - t < 1e-12 * max(1.0, abs(t1)):
            t = t1
        counters[C_NSTEPS] += 1
        _poly(Z, Qd)
        closes = y[n - 2] < a_closed <= y_old[n - 2]
        if closes or outside_domain(y, R0[0]) >= 0:  # a terminal event: locate it, stop
            hi = t
            event = ST_UNPHYSICAL
            if closes:
                hi = _crossing(Qd, t_old, h, y_old, n - 2, a_closed)
                event = ST_CLOSED
            for j in range(n):
                if _inside(y[j], j, n, R0[0]) or not _inside(y_old[j], j, n, R0[0]):
                    continue
                tj = _crossing(Qd, t_old, h, y_old, j, _bound(y[j], j, n, R0[0]))
                if tj < hi:  # the earliest event ends the run
                    hi = tj
                    event = ST_UNPHYSICAL
            while iw < t_eval.size and t_eval[iw] <= hi:
                _dense(Qd, t_old, h, y_old, t_eval[iw], outs[iw])
                iw += 1
            _fill_fields(t_eval, outs, fields, iw, P, seg, Q, wts, R0, rw[R_RATE], ws, n_fields)
            _dense(Qd, t_old, h, y_old, hi, y)
            return hi, y.copy(), event, iw
        h_abs_old = h
        err_old = err
        h_abs = h * fac
        Zp[:] = Z
        have_prev = True
        h_prev = h
        if recompute:
            _jacobian(t, y, P, seg, Q, wts, R0, Jf, f, rw, ws, counters)
            current_jac = True
        else:
            ts[0] = t
            _rates(ts[:1], rw[R_Y:R_Y + 1], P, seg, Q, wts, R0, fe, ws, counters)
            f[:] = fe[0]
            current_jac = False
        if not _finite(f):
            status = ST_NONFINITE
            break
        steady_now = False
        if ss_on and np.isnan(mem[M_STEADY_T]):
            speed = growth_speed(y, f)
            if speed < ss_thr <= mem[M_SS_OLD]:  # locate the crossing on the dense output
                lo, hi = t_old, t
                ym = rw[R_PROBE:R_PROBE + 1]
                fm = rw[R_FP:R_FP + 1]
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    _dense(Qd, t_old, h, y_old, mid, ym[0])
                    ts[0] = mid
                    _rates(ts[:1], ym, P, seg, Q, wts, R0, fm, ws, counters)
                    if growth_speed(ym[0], fm[0]) < ss_thr:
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
                _dense(Qd, t_old, h, y_old, t_eval[iw], outs[iw])
            iw += 1
        n_fields = _fill_fields(t_eval, outs, fields, iw, P, seg, Q, wts, R0, rw[R_RATE], ws,
                                n_fields)
        if steady_now:
            t_s = mem[M_STEADY_T]
            _dense(Qd, t_old, h, y_old, t_s, y)
            return t_s, y.copy(), ST_STEADY, iw
        if t >= t_stop and t < t1:
            status = ST_CHUNK
            break
    mem[M_H] = h_abs
    mem[M_H_OLD] = h_abs_old
    mem[M_ERR_OLD] = err_old
    mem[M_HAVE_PREV] = 1.0 if have_prev else 0.0
    mem[M_H_PREV] = h_prev
    mem[M_CURRENT_JAC] = 1.0 if current_jac else 0.0
    mem[M_FACCON] = faccon
    return t, y.copy(), status, iw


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


# ============================================================================ backends
def _np_mat_rows(M: np.ndarray, X: np.ndarray, out: np.ndarray) -> None:
    out[:] = X @ M.T


def _np_coupling_matrix(Q: np.ndarray, d1: np.ndarray, d2: np.ndarray, c: float,
                        A: np.ndarray, M: np.ndarray) -> None:
    A[:] = np.eye(Q.shape[0]) - c * ((Q * d1) @ Q) * d2


def _np_solve_rows(A: np.ndarray, X: np.ndarray) -> None:
    X[:] = np.linalg.solve(A, X.T).T


def _np_vexp(x: np.ndarray) -> None:
    np.exp(x, out=x)


# The state-vector helpers of the integrator, as NumPy expressions (the interpreted
# backend's loops would run element by element in Python). Each computes what its
# compiled counterpart computes (tests/verification/test_backends.py checks both).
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


def _np_growth_speed(y: np.ndarray, f: np.ndarray) -> float:
    return float(np.max(np.abs(np.exp(y[:-2]) * f[:-2]), initial=0.0))


INTERPRETED_PRIMITIVES = {
    "mat_rows": _np_mat_rows, "coupling_matrix": _np_coupling_matrix,
    "solve_rows": _np_solve_rows, "dot": np.dot, "vexp": _np_vexp,
    "_newton_update": _np_newton_update, "_poly": _np_poly,
    "_newton_residual": _np_newton_residual, "_solve_real": _np_solve_real,
    "_solve_complex": _np_solve_complex, "_scaled_sq": _np_scaled_sq, "_dense": _np_dense,
    "_finite": _np_finite, "growth_speed": _np_growth_speed, "_predict": _np_predict,
    "_scale": _np_scale, "_newton_start": _np_newton_start, "_stages": _np_stages,
    "_error_rhs": _np_error_rhs,
}


def namespace(interpreted: bool = False, material: Any = None,
              growth: Any = None) -> dict[str, Any]:
    """The kernel functions by name: compiled (default) or interpreted.

    Interpreted, every function of this module is re-bound, from its own code object, to
    a namespace in which the dense linear algebra is NumPy's and the law hooks are the
    NumPy forms generated with the compiled ones (``LAW_HOOKS_NUMPY``): the same
    algorithm, run by the Python interpreter. With ``material`` (a
    :class:`~morphowound.materials.StrainEnergy`) and ``growth`` (a
    :class:`~morphowound.growth.GrowthLaw`) the hooks call those objects' own methods
    instead (for laws that cannot be traced into expressions).
    """
    g = globals()
    if not interpreted:
        return g
    ns: dict[str, Any] = dict(g)
    for name, obj in g.items():
        if isinstance(obj, CPUDispatcher):
            fn = obj.py_func
            ns[name] = types.FunctionType(fn.__code__, ns, name, fn.__defaults__, fn.__closure__)
    ns.update(INTERPRETED_PRIMITIVES)
    ns.update(LAW_HOOKS_NUMPY)
    if material is None and growth is None:
        return ns

    def stress_differences(ar: Any, at: Any, az: Any, p: Any, d_t: Any, d_z: Any) -> None:
        d_t[:], d_z[:] = material.stress_differences(ar, at, az)

    def gamma(y: Any, nn: int) -> Any:
        return np.exp(y[:3 * nn]).reshape(3, nn)

    def growth_linearisation(t_rr: Any, d_t: Any, d_z: Any, y: Any, p: Any, kappa: Any,
                             s0: Any) -> None:
        kappa[:], s0[:] = growth.volumetric_linearisation(t_rr, d_t, d_z, gamma(y, t_rr.size))

    def growth_log_rates(t_rr: Any, d_t: Any, d_z: Any, y: Any, p: Any, rate: Any) -> None:
        nn = t_rr.size
        rate[:3 * nn] = np.asarray(growth.log_rates(
            t_rr, t_rr + d_t, t_rr + d_z, gamma(y, nn))).ravel()

    ns.update(GROWTH_AFFINE=bool(growth.affine), stress_differences=stress_differences,
              growth_linearisation=growth_linearisation, growth_log_rates=growth_log_rates)
    return ns
