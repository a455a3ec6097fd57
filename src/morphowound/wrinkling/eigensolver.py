"""The smallest eigenvalue of the banded pencil K x = w R x of the incremental problem,
compiled with numba (cached on disk; ``lowest.py_func`` is the same source in Python).

Both matrices are symmetric and banded (half-width 3: two cubic-Hermite dofs per node),
R positive definite. By Sylvester's law of inertia the number of negative pivots of the
LDL^T factorisation of K - s R is the number of eigenvalues below s. The lowest one is
bracketed by that count, isolated (exactly one eigenvalue below the upper end), and then
found by the Illinois method on det(K - s R)/det(K - lo R), which is smooth and changes
sign only at it inside the bracket.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]


@numba.njit(cache=True)
def _factor(kk: Array, rr: Array, sig: float, dv: Array, lw: Array) -> tuple[int, float]:
    """(negative pivots, log |det|) of K - sig R (lower band storage band[d, j] = A[j+d, j])."""
    nd = kk.shape[1]
    neg = 0
    logdet = 0.0
    for j in range(nd):
        acc = kk[0, j] - sig * rr[0, j]
        for k in range(max(0, j - 3), j):
            lj = lw[j - k, k]
            acc -= lj * lj * dv[k]
        if acc == 0.0:
            acc = -1e-300
        dv[j] = acc
        if acc < 0.0:
            neg += 1
        logdet += math.log(abs(acc))
        for i in range(j + 1, min(nd, j + 4)):
            v = kk[i - j, j] - sig * rr[i - j, j]
            for k in range(max(0, i - 3), j):
                v -= lw[i - k, k] * lw[j - k, k] * dv[k]
            lw[i - j, j] = v / acc
    return neg, logdet


@numba.njit(cache=True)
def lowest(kb: Array, rb: Array, ms: Array, lo: int, hi: int, tol: float) -> Array:
    """The smallest eigenvalue of K(m) x = w R(m) x, K(m) = K0 + m K1 + m^2 K2 (same for
    R), for each m of ``ms``, on the dofs [lo, hi); NaN where K is not finite."""
    nd = hi - lo
    out = np.empty(ms.size)
    lw = np.zeros((4, nd))
    dv = np.empty(nd)
    kk = np.empty((4, nd))
    rr = np.empty((4, nd))
    x = np.empty(nd)
    y = np.empty(nd)
    for im in range(ms.size):
        m = ms[im]
        finite = True
        for d in range(4):
            for j in range(nd):
                kk[d, j] = kb[0, d, lo + j] + m * kb[1, d, lo + j] + m * m * kb[2, d, lo + j]
                rr[d, j] = rb[0, d, lo + j] + m * rb[1, d, lo + j] + m * m * rb[2, d, lo + j]
                if not np.isfinite(kk[d, j]):
                    finite = False
        if not finite:
            out[im] = np.nan
            continue
        # bracket: count(lo_s) = 0, count(hi_s) >= 1; first near the previous mode's value
        found = False
        extra = 3
        if im > 0 and np.isfinite(out[im - 1]):
            w = out[im - 1]
            half = 0.02 * max(abs(w), 0.05)
            c_lo, _ = _factor(kk, rr, w - half, dv, lw)
            if c_lo == 0:
                c_hi, _ = _factor(kk, rr, w + half, dv, lw)
                if c_hi >= 1:
                    lo_s, hi_s, found, extra = w - half, w + half, True, 0
        if not found:
            hi_s = 1.0
            c_hi, _ = _factor(kk, rr, hi_s, dv, lw)
            it = 0
            while c_hi == 0 and it < 80:
                hi_s *= 2.0
                c_hi, _ = _factor(kk, rr, hi_s, dv, lw)
                it += 1
            lo_s = 0.0
            c_lo, _ = _factor(kk, rr, lo_s, dv, lw)
            it = 0
            while c_lo > 0 and it < 80:
                lo_s = -1.0 if lo_s == 0.0 else 2.0 * lo_s
                c_lo, _ = _factor(kk, rr, lo_s, dv, lw)
                it += 1
        # isolate the lowest eigenvalue (one below hi_s) and narrow the bracket 8-fold
        while (c_hi > 1 or extra > 0) and hi_s - lo_s > tol * max(1.0, abs(lo_s)):
            if c_hi == 1:
                extra -= 1
            mid = 0.5 * (lo_s + hi_s)
            c_mid, _ = _factor(kk, rr, mid, dv, lw)
            if c_mid == 0:
                lo_s = mid
            else:
                hi_s, c_hi = mid, c_mid
        out[im] = _refine(kk, rr, lo_s, hi_s, tol, dv, lw, x, y, im == 0)
    return out


@numba.njit(cache=True)
def _matvec(band: Array, x: Array, y: Array) -> None:
    nd = x.size
    for i in range(nd):
        y[i] = band[0, i] * x[i]
    for d in range(1, 4):
        for j in range(nd - d):
            y[j + d] += band[d, j] * x[j]
            y[j] += band[d, j] * x[j + d]


@numba.njit(cache=True)
def _ldl_solve(dv: Array, lw: Array, b: Array) -> None:
    """b <- (L D L^T)^-1 b with the factors of :func:`_factor`."""
    nd = b.size
    for j in range(nd):
        for k in range(max(0, j - 3), j):
            b[j] -= lw[j - k, k] * b[k]
    for j in range(nd):
        b[j] /= dv[j]
    for j in range(nd - 1, -1, -1):
        for i in range(j + 1, min(nd, j + 4)):
            b[j] -= lw[i - j, j] * b[i]


@numba.njit(cache=True)
def _refine(kk: Array, rr: Array, lo_s: float, hi_s: float, tol: float, dv: Array,
            lw: Array, x: Array, y: Array, fresh: bool) -> float:
    """The lowest eigenvalue in (lo_s, hi_s]: inverse iteration from the shift lo_s, then
    Rayleigh-quotient steps; accepted when the inertia brackets it, else bisection. ``x``
    is the start vector (the previous mode's eigenvector unless ``fresh``)."""
    nd = x.size
    if fresh or not np.all(np.isfinite(x)):
        for i in range(nd):
            x[i] = 1.0 + 0.1 * math.sin(1.0 + 7.3 * i)
    shift = lo_s
    _factor(kk, rr, shift, dv, lw)
    rho = 0.5 * (lo_s + hi_s)
    for it in range(40):
        _matvec(rr, x, y)
        _ldl_solve(dv, lw, y)
        nrm = 0.0
        for i in range(nd):
            nrm += y[i] * y[i]
        nrm = math.sqrt(nrm)
        for i in range(nd):
            x[i] = y[i] / nrm
        _matvec(kk, x, y)
        num = 0.0
        for i in range(nd):
            num += x[i] * y[i]
        _matvec(rr, x, y)
        den = 0.0
        for i in range(nd):
            den += x[i] * y[i]
        new = num / den
        done = abs(new - rho) <= tol * max(1.0, abs(new))
        rho = new
        if done:
            break
        if it >= 3 and lo_s < rho < hi_s:
            shift = rho - 1e-3 * (hi_s - lo_s)  # Rayleigh-quotient shift, kept below rho
            c_s, _ = _factor(kk, rr, shift, dv, lw)
            if c_s > 0:
                shift = lo_s
                _factor(kk, rr, shift, dv, lw)
    delta = 4.0 * tol * max(1.0, abs(rho))
    if lo_s < rho < hi_s + delta:
        c_a, _ = _factor(kk, rr, rho - delta, dv, lw)
        c_b, _ = _factor(kk, rr, rho + delta, dv, lw)
        if c_a == 0 and c_b >= 1:
            return rho
    while hi_s - lo_s > tol * max(1.0, abs(lo_s)):  # fall back on bisection
        mid = 0.5 * (lo_s + hi_s)
        c_mid, _ = _factor(kk, rr, mid, dv, lw)
        if c_mid == 0:
            lo_s = mid
        else:
            hi_s = mid
    return 0.5 * (lo_s + hi_s)
