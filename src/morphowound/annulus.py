r"""The annulus model: state, right-hand side, observations and events of the dermis around
a circular wound (paper Sec 2; docs/model.md), in the form the generic integrator
(:mod:`morphowound.radau`) takes.

State of one trajectory: ``y = [ln gamma_r (N), ln gamma_theta (N), ln gamma_z (N), a,
lambda]`` (a [mm]; lambda [-]); a and lambda are the integrator's two fast variables.
The model's data is the tuple ``model = (P, seg, Q, wts, R0, hooks)``:

* ``P``: constants, one row or one per sample of a batch (``P_*`` slots, then the laws'
  numeric fields from ``P_LAW`` on, in the order of :attr:`lawgen.KernelLaws.fields`);
* ``seg``: one protocol segment (``S_*``): its boundary kinds, whether growth acts,
  which mechanics holds, whether steady state is watched;
* ``Q``, ``wts``, ``R0``: the grid's integration matrix, quadrature weights and nodes
  [mm] (:mod:`morphowound.grid`);
* ``hooks``: the laws' compiled hooks by address and whether the growth rates are affine
  in the stress (``H_*``; :mod:`morphowound.lawgen`, :mod:`morphowound.lawcalls`).

Mechanics of one instant (:func:`evaluate_row`), docs/model.md §3 and §9:

* ``MECH_BALANCE``: radial balance with drag (Eq 29b). The radial stress is affine in the
  unknowns (the edge velocity da/dt, or the edge traction when the edge is held; and
  dlambda/dt when the axial load is prescribed), each column solving one linear Volterra
  problem in which the growth-drag coupling is exact; the boundary conditions (outer
  traction T_res or outer radius held; axial load or stretch held) then fix the unknowns.
  With q = 0 the rates do not enter the stress and the free (a, lambda) are algebraic:
  their rows return the residuals of their conditions (mass 0 in the integrator).
* ``MECH_POINTWISE``: the paper's remodelling (Eqs 32-33): the whole deformation is
  fixed, so det G is conserved at every point, which fixes T_rr pointwise.

Events: the wound closing (a below ``P[0, P_A_CLOSED]``) and the state leaving the
physical domain (:func:`margin`) end a run; the steady state (every |d gamma/dt| below
``P[0, P_SS]``) is the integrator's monitor, terminal where the segment says so.

Nothing in a right-hand side allocates: every intermediate lives in the workspace
(:func:`workspace`: rows of node vectors and the n x n coupling matrix).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from morphowound.lawcalls import call_hook5, call_hook6, call_hook7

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
# -- the laws' hooks: addresses of the compiled hooks (H_DOMAIN: 0 for a strain energy without
# a bound), and whether growth is affine in T_rr
H_STRESS, H_LINEARISATION, H_RATES, H_DOMAIN, H_AFFINE = range(5)
N_HOOKS = 5
# a run ends when the elastic state comes this close to the edge of the strain energy's
# domain (its margin, e.g. Gent's 1 - (I1 - 3) / J_m): the stress grows without bound there
LAW_EDGE = 1e-3
# -- how a run ends besides the integrator's own statuses ---------------------------------------
ST_CLOSED, ST_STEADY = 1, 3  # ST_STEADY: the integrator's ST_MONITOR (steady state)
ST_INCONSISTENT, ST_UNPHYSICAL, ST_LAW_DOMAIN = -4, -5, -6
# -- the physical domain of a state (docs/validity.md): every growth stretch gamma, the
# axial stretch lambda and the hoop stretch of the edge a / A0 within [1 / STRETCH_LIMIT,
# STRETCH_LIMIT]; beyond it the run ends as failed (ST_UNPHYSICAL, an event located on the
# dense output). The lower bound of a / A0 is the closure event (a < 1e-3 A0). det G =
# exp(sum ln gamma) is positive by construction, and a < b since b^2 - a^2 = (2 / lambda)
# times a quadrature with positive weights of g R0 > 0 (Eq 4).
STRETCH_LIMIT = 1e3
LN_STRETCH_LIMIT = math.log(STRETCH_LIMIT)
# -- workspace of one state: rows of node vectors, then the n x n coupling matrix -------------
# the fields come first (T_rr, r, T_tt - T_rr, T_zz - T_rr: what `evaluate` reports)
(W_TRR, W_R, W_DT, W_DZ, W_GR, W_IGT, W_IGZ, W_J, W_R2, W_AT, W_AZ, W_AR, W_W2, W_KAP, W_S0,
 W_TLIN, W_X, W_X1, W_X2, W_XS, W_XS1, W_XS2, W_IN, W_IN1, W_IN2, W_WAX, W_GW) = range(27)
N_W = 27
C_NFEV, C_NCALLS = 0, 1  # the integrator's counters this model counts

FAST = {"contract", "reassoc"}  # FMA and vectorised reductions (primitives only)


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


# ============================================================================ the laws' hooks
# Each calls the law's compiled hook by its address (hooks[H_*]), with the laws' constants
# p[P_LAW:]; the interpreted backend binds these names to the laws' NumPy forms instead.
@njit(cache=True, nogil=True, error_model="numpy")
def stress_differences(ar, at, az, p, d_t, d_z, hooks):  # type: ignore[no-untyped-def]
    """T_tt - T_rr and T_zz - T_rr [MPa] of the elastic stretches (Eq 9)."""
    call_hook6(hooks[H_STRESS], ar.size, ar, at, az, p[P_LAW:], d_t, d_z)


@njit(cache=True, nogil=True, error_model="numpy")
def law_domain(ar, at, az, p, out, hooks):  # type: ignore[no-untyped-def]
    """The strain energy's domain margin at each node (> 0 inside) into ``out``."""
    call_hook5(hooks[H_DOMAIN], ar.size, ar, at, az, p[P_LAW:], out)


@njit(cache=True, nogil=True, error_model="numpy")
def growth_linearisation(t_rr, d_t, d_z, y, p, kappa, s0, hooks):  # type: ignore[no-untyped-def]
    """kappa [1/(MPa day)] and s0 [1/day]: d(ln det G)/dt ~ kappa T_rr + s0 about t_rr."""
    call_hook7(hooks[H_LINEARISATION], t_rr.size, t_rr, d_t, d_z, y, p[P_LAW:], kappa, s0)


@njit(cache=True, nogil=True, error_model="numpy")
def growth_log_rates(t_rr, d_t, d_z, y, p, rate, hooks):  # type: ignore[no-untyped-def]
    """d(ln gamma_i)/dt [1/day] into rate[:3N] (the r, theta, z blocks; Eq 24)."""
    call_hook6(hooks[H_RATES], t_rr.size, t_rr, d_t, d_z, y, p[P_LAW:], rate)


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
def pointwise_stress(d_t, d_z, y, p, t, kappa, s0, hooks):  # type: ignore[no-untyped-def]
    """T_rr [MPa] into ``t`` for which det G does not change at any point (Eq 33a for Eq 24)."""
    for i in range(t.size):
        t[i] = 0.0
    for _ in range(1 if hooks[H_AFFINE] else 50):
        growth_linearisation(t, d_t, d_z, y, p, kappa, s0, hooks)
        change = 0.0
        for i in range(t.size):
            t_new = -s0[i] / kappa[i]
            change = max(change, abs(t_new - t[i]))
            t[i] = t_new
        if change < 1e-13:
            break


@njit(cache=True, nogil=True, error_model="numpy")
def kinematics(y, Q, R0, ws):  # type: ignore[no-untyped-def]
    """The deformation of a state: g R0, 1/gamma_theta, 1/gamma_z, J, r^2, r and the
    elastic stretches alpha_theta, alpha_z, alpha_r (Eqs 4-6) into their rows of ``ws``.
    Returns False if the deformation folds over (r^2 <= 0) or lambda <= 0."""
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
        return False
    for i in range(nn):
        ri = math.sqrt(r2[i])
        r[i] = ri
        at[i] = ri * igt[i] / R0[i]
        az[i] = lam * igz[i]
        ar[i] = 1.0 / (at[i] * az[i])
    return True


@njit(cache=True, nogil=True, error_model="numpy")
def evaluate_row(t, y, p, seg, Q, wts, R0, hooks, rate, ws):  # type: ignore[no-untyped-def]
    """Rates dy/dt of one state into ``rate``; T_rr, r, D_t, D_z into ws[:4] (the fields).

    ``ws`` is the workspace (:func:`workspace`). Returns False (and NaN rows) if the
    deformation folds over (r^2 <= 0) or lambda <= 0.
    """
    nn = R0.size
    n3 = 3 * nn
    a = y[n3]
    lam = y[n3 + 1]
    if not kinematics(y, Q, R0, ws):
        for i in range(rate.size):
            rate[i] = np.nan
        for k in range(4):
            for i in range(nn):
                ws[W_TRR + k, i] = np.nan
        return False
    ar = ws[W_AR]
    at = ws[W_AT]
    az = ws[W_AZ]
    d_t = ws[W_DT]
    d_z = ws[W_DZ]
    stress_differences(ar, at, az, p, d_t, d_z, hooks)
    growth = seg[S_GROWTH] > 0.5
    t_rr = ws[W_TRR]
    if seg[S_MECH] == MECH_POINTWISE:
        pointwise_stress(d_t, d_z, y, p, t_rr, ws[W_KAP], ws[W_S0], hooks)
        a_rate = 0.0
        l_rate = 0.0
    else:
        a_rate, l_rate = _balance(t, a, lam, y, growth, p, seg, Q, wts, hooks, ws)
    if growth:
        growth_log_rates(t_rr, d_t, d_z, y, p, rate, hooks)
    else:
        for i in range(n3):
            rate[i] = 0.0
    rate[n3] = a_rate
    rate[n3 + 1] = l_rate
    return True


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _growth_drag_columns(X, Xs, q, lam, Q, ws):  # type: ignore[no-untyped-def]
    """The columns of T_rr with the drag of the growth-driven motion (Eq 29b): solves
    (I - V) Xs = B, the growth-drag coupling exact, not lagged."""
    nn = Q.shape[0]
    gR = ws[W_GR]
    w2 = ws[W_W2]
    kappa = ws[W_KAP]
    s0 = ws[W_S0]
    IN = ws[W_IN:W_IN + 3]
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
    coupling_matrix(Q, IN[2], IN[1], 1.0 / lam, ws[N_W:N_W + nn], ws[N_W + nn:])
    solve_rows(ws[N_W:N_W + nn], Xs)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _conditions(a, lam, p, seg, wts, Xs, ws):  # type: ignore[no-untyped-def]
    """The outer and the axial condition, each affine in the unknowns x1, x2 of the
    columns Xs: (F0, F1, F2) of F0 + x1 F1 + x2 F2 = 0 for each."""
    nn = wts.size
    gR = ws[W_GR]
    kappa = ws[W_KAP]
    s0 = ws[W_S0]
    gw = ws[W_GW]
    w_ax = ws[W_WAX]
    inner_fixed = seg[S_INNER] == INNER_FIXED
    if seg[S_OUTER] == OUTER_FIXED:  # b held: a da/dt + dJ(B0)/dt / lam - ... = 0
        IN = ws[W_IN]
        for i in range(nn):
            gw[i] = wts[i] * gR[i] * kappa[i]
            IN[i] = wts[i] * gR[i]
        f0_1 = (dot(gw, Xs[0]) + dot(IN, s0)) / lam
        f1_1 = (0.0 if inner_fixed else a) + dot(gw, Xs[1]) / lam
        f2_1 = dot(gw, Xs[2]) / lam - ws[W_J, nn - 1] / (lam * lam)
    else:  # T_rr(B0) = T_res (Eq 29h)
        f0_1 = Xs[0, nn - 1] - p[P_TRES]
        f1_1 = Xs[1, nn - 1]
        f2_1 = Xs[2, nn - 1]
    f0_2 = dot(w_ax, Xs[0]) + dot(w_ax, ws[W_DZ]) - axial_target(lam, seg, p)
    f1_2 = dot(w_ax, Xs[1])
    f2_2 = dot(w_ax, Xs[2])
    return f0_1, f1_1, f2_1, f0_2, f1_2, f2_2


@njit(cache=True, nogil=True, error_model="numpy")
def _balance(t, a, lam, y, growth, p, seg, Q, wts, hooks, ws):  # type: ignore[no-untyped-def]
    """Radial balance with drag (Eq 29b) and the boundary conditions of the segment.

    T_rr into ws[W_TRR]; returns (rate of a, rate of lambda); with q = 0 a free a or
    lambda is algebraic and its "rate" is the residual of its condition.
    """
    nn = Q.shape[0]
    q = p[P_Q]
    inner_fixed = seg[S_INNER] == INNER_FIXED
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
    X = ws[W_X:W_X + 3]
    Xs = ws[W_XS:W_XS + 3]
    IN = ws[W_IN:W_IN + 3]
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
    affine = hooks[H_AFFINE] != 0
    for _ in range(1 if affine else 30):
        if growth:
            growth_linearisation(t_lin, d_t, d_z, y, p, kappa, s0, hooks)
        if coupled:
            _growth_drag_columns(X, Xs, q, lam, Q, ws)
        else:
            for k in range(3):
                for i in range(nn):
                    Xs[k, i] = X[k, i]
        f0_1, f1_1, f2_1, f0_2, f1_2, f2_2 = _conditions(a, lam, p, seg, wts, Xs, ws)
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
        if affine or not growth or change < 1e-13:
            break
    return a_rate, l_rate


# ==================================================================== the integrator's contract
@njit(cache=True, nogil=True, error_model="numpy")
def workspace(model):  # type: ignore[no-untyped-def]
    """The workspace of :func:`evaluate_row`: N_W node rows, then two n x n matrices."""
    nn = model[4].size
    return np.empty((N_W + 2 * nn, nn))


@njit(cache=True, nogil=True, error_model="numpy")
def rates(ts, Y, model, out, ws, counters):  # type: ignore[no-untyped-def]
    """Rates of the rows of Y at times ts into the rows of ``out``; counted."""
    P, seg, Q, wts, R0, hooks = model
    for b in range(Y.shape[0]):
        pb = P[b] if P.shape[0] > 1 else P[0]
        evaluate_row(ts[b], Y[b], pb, seg, Q, wts, R0, hooks, out[b], ws)
    counters[C_NFEV] += Y.shape[0]
    counters[C_NCALLS] += 1


@njit(cache=True, nogil=True, error_model="numpy")
def observe(t, y, model, out, rate, ws):  # type: ignore[no-untyped-def]
    """The fields of an output row into ``out`` (4, N): T_rr, r, T_tt - T_rr, T_zz - T_rr."""
    P, seg, Q, wts, R0, hooks = model
    evaluate_row(t, y, P[0], seg, Q, wts, R0, hooks, rate, ws)
    for k in range(4):
        for i in range(R0.size):
            out[k, i] = ws[W_TRR + k, i]


@njit(cache=True, nogil=True, error_model="numpy")
def event_count(n):  # type: ignore[no-untyped-def]
    """The terminal events of a state of n components: closure, one per component (the
    physical domain), the strain energy's domain."""
    return n + 2


@njit(cache=True, nogil=True, error_model="numpy")
def events(y, model, g, ws):  # type: ignore[no-untyped-def]
    """g[0] = a - a_closed (the wound closes); g[1 + j] = :func:`margin` of component j;
    g[n + 1] = the smallest margin of the strain energy's domain over the nodes less
    LAW_EDGE (1 for a law without a bound)."""
    P, Q, R0, hooks = model[0], model[2], model[4], model[5]
    n = y.size
    g[0] = y[n - 2] - P[0, P_A_CLOSED]
    for j in range(n):
        g[1 + j] = margin(y[j], j, n, R0[0])
    g[n + 1] = 1.0
    if hooks[H_DOMAIN] != 0 and kinematics(y, Q, R0, ws):
        out = ws[W_GW]
        law_domain(ws[W_AR], ws[W_AT], ws[W_AZ], P[0], out, hooks)
        low = np.inf
        for i in range(R0.size):
            low = min(low, out[i])
        g[n + 1] = low - LAW_EDGE


@njit(cache=True, nogil=True, error_model="numpy")
def event_status(k, n):  # type: ignore[no-untyped-def]
    """How a run that event k (of a state of n components) ended ends."""
    if k == 0:
        return ST_CLOSED
    return ST_LAW_DOMAIN if k == n + 1 else ST_UNPHYSICAL


@njit(cache=True, nogil=True, error_model="numpy")
def monitor(y, f, model):  # type: ignore[no-untyped-def]
    """max |d gamma/dt| less the steady-state threshold [1/day] (NaN: not watched)."""
    if model[1][S_SS_ON] > 0.5:
        return growth_speed(y, f) - model[0][0, P_SS]
    return np.nan


@njit(cache=True, nogil=True, error_model="numpy")
def monitor_stops(model):  # type: ignore[no-untyped-def]
    """Whether reaching steady state ends the segment."""
    return model[1][S_SS_STOP] > 0.5


# ============================================================================ batched entry points
@njit(cache=True, nogil=True, error_model="numpy")
def evaluate(ts, Y, model, out, fields):  # type: ignore[no-untyped-def]
    """Batched right-hand side: rows of Y (B, 3N+2) at times ts (B,) into ``out``;
    ``fields`` (B, 4, N) receives T_rr, r, T_tt - T_rr, T_zz - T_rr. P (model[0]) has one
    row (shared) or one per row of Y. A folded state gives a row of NaN."""
    P, seg, Q, wts, R0, hooks = model
    ws = workspace(model)
    for b in range(Y.shape[0]):
        pb = P[b] if P.shape[0] > 1 else P[0]
        evaluate_row(ts[b], Y[b], pb, seg, Q, wts, R0, hooks, out[b], ws)
        for k in range(4):
            for i in range(R0.size):
                fields[b, k, i] = ws[W_TRR + k, i]
    return out


@njit(cache=True, nogil=True, error_model="numpy")
def call(ts, Y, model, counters):  # type: ignore[no-untyped-def]
    """The rates of the rows of Y, allocated and counted (SciPy's BDF calls this)."""
    out = np.empty(Y.shape)
    rates(ts, Y, model, out, workspace(model), counters)
    return out


# ============================================================================ the physical domain
@njit(cache=True, nogil=True, error_model="numpy")
def growth_speed(y, f):  # type: ignore[no-untyped-def]
    """max_i |d gamma_i / dt| over every node [1/day] (steady-state measure, model §11)."""
    s = 0.0
    for i in range(y.size - 2):
        s = max(s, abs(math.exp(y[i]) * f[i]))
    return s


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
def outside_domain(y, a0):  # type: ignore[no-untyped-def]
    """The first component of the state y outside the physical domain, or -1 (a0: the
    edge's radius in the reference state, R0[0] [mm])."""
    n = y.size
    for j in range(n):
        if not _inside(y[j], j, n, a0):
            return j
    return -1


# ============================================================================ NumPy forms
# The dense algebra as NumPy expressions (the interpreted backend); each computes what its
# compiled loop computes (tests/verification/test_primitives.py).
def _np_mat_rows(M: np.ndarray, X: np.ndarray, out: np.ndarray) -> None:
    out[:] = X @ M.T


def _np_coupling_matrix(Q: np.ndarray, d1: np.ndarray, d2: np.ndarray, c: float,
                        A: np.ndarray, M: np.ndarray) -> None:
    A[:] = np.eye(Q.shape[0]) - c * ((Q * d1) @ Q) * d2


def _np_solve_rows(A: np.ndarray, X: np.ndarray) -> None:
    X[:] = np.linalg.solve(A, X.T).T


def _np_vexp(x: np.ndarray) -> None:
    np.exp(x, out=x)


def _np_growth_speed(y: np.ndarray, f: np.ndarray) -> float:
    return float(np.max(np.abs(np.exp(y[:-2]) * f[:-2]), initial=0.0))


INTERPRETED = {
    "mat_rows": _np_mat_rows, "coupling_matrix": _np_coupling_matrix,
    "solve_rows": _np_solve_rows, "dot": np.dot, "vexp": _np_vexp,
    "growth_speed": _np_growth_speed,
}
