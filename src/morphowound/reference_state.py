r"""Stress-free reference state and residual tension from the recoil (paper Secs 2.3-2.5).

The intact skin S1 is a homogeneous stretch :math:`s = B/B_0` of the stress-free
state S0 with planar isotropic tension :math:`T_{res}` and no axial load, so
:math:`\lambda_1 = s^{-2}` and, for the neo-Hookean law,
:math:`T_{res} = \mu(s^2 - s^{-4})` (Eq 16). After the cut the annulus recoils to
S2 (no growth): :math:`r^2 = a_R^2 + (R_0^2 - A_0^2)/\lambda_2` (Eq 17), traction
free at the edge, :math:`T_{rr}(b_R) = T_{res}` (Eq 20) and no axial load
(Eq 19). These two conditions fix :math:`B_0` and :math:`\lambda_2`.

The S2 stress is integrated numerically from the balance law for any strain
energy; for the neo-Hookean law it matches the closed form of Eq 18
(:mod:`morphowound.closed_forms`, tested to 1e-12).

Numerics
--------
Eqs 19 and 20 are solved as one system of two equations in
:math:`(s, \lambda_2)` by a damped Newton iteration (forward-difference
Jacobian, natural monotonicity test), started from the root of the neo-Hookean
closed forms (Eqs 16-20, solved in scalar arithmetic). The three trial states
of each iteration (the point and its two difference steps) are evaluated in one
vectorised pass; a trial stretch s uses the grid on :math:`[A/s, B/s]`, which
for the grid in :math:`\ln R_0` is the grid on :math:`[A, B]` scaled by
:math:`1/s`. For the neo-Hookean law the closed-form start is already the
discrete root to ~1e-14, so one iteration (3 residual evaluations) suffices;
other laws take a few more. If Newton does not converge, the nested bracketing
solve (``brentq`` in s around ``brentq`` in :math:`\lambda_2`, about 180
residual evaluations) gives the same root; it needs no start and owns the error
messages. The imposed-tension option is handled in the same way: Eq 16
inverted for s by Newton, then Newton in :math:`(a_R, \lambda_2)`, with the
previous ``brentq`` / :func:`~morphowound.mechanics.solve_equilibrium` solve as
the fallback.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from .errors import ParameterError, SolverError
from .grid import Grid
from .lawgen import law_fields
from .materials import StrainEnergy, material_from_parameters
from .mechanics import axial_load, material_scale, quasi_static_stress, solve_equilibrium
from .parameters import Parameters, check_parameters

__all__ = ["ReferenceState", "intact_tension", "solve_reference_state"]

Array = npt.NDArray[np.float64]

_N_NODES = 48  # S2 fields are smooth: 48 nodes in ln R0 reach ~1e-14 (tests/verification)
_MAXITER = 12  # Newton iterations before the bracketing fallback (NH: 1, MR/Gent: 3-6)
_STEP_TOL = 1e-12  # Newton stops once its relative step is below this (error after: ~1e-20)
_FD_STEP = 2.0**-26  # relative forward-difference step of the Jacobian (~sqrt(machine eps))
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ReferenceState:
    """Reference geometry and residual stress.

    Attributes
    ----------
    A0, B0, L0 : float
        Stress-free inner radius, outer radius and thickness (S0) [mm].
    lambda_1, lambda_2 : float
        Axial stretch of the intact (S1) and recoiled (S2) states relative to S0 [-].
    b_R : float
        Outer radius after the recoil (S2) [mm].
    a_R : float
        Recoiled wound radius (the input, or computed when T_res is imposed) [mm].
    T_res : float
        Residual tension of the intact skin [MPa].
    stretch : float
        In-plane stretch s = B/B0 of S1 relative to S0 [-].
    A, B : float
        Wound and domain radius in the intact skin S1 [mm].
    """

    A0: float
    B0: float
    L0: float
    lambda_1: float
    lambda_2: float
    b_R: float
    a_R: float
    T_res: float
    stretch: float
    A: float
    B: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def table(self) -> str:
        rows = [
            ("A0", "stress-free wound radius", self.A0, "mm"),
            ("B0", "stress-free outer radius", self.B0, "mm"),
            ("L0", "stress-free thickness", self.L0, "mm"),
            ("lambda_1", "axial stretch, intact S1", self.lambda_1, "-"),
            ("lambda_2", "axial stretch, recoiled S2", self.lambda_2, "-"),
            ("a_R", "recoiled wound radius", self.a_R, "mm"),
            ("b_R", "recoiled outer radius", self.b_R, "mm"),
            ("T_res", "residual tension", self.T_res, "MPa"),
        ]
        return "\n".join(f"{s:<10}{d:<28}{v:>14.8g} {u}" for s, d, v, u in rows)


def intact_tension(material: StrainEnergy, s: float) -> float:
    """Residual tension of the homogeneous intact state for in-plane stretch s [MPa].

    With alpha = (s, s, s^-2) and T_zz = 0: T_res = alpha_r W_r - alpha_z W_z (Eq 16).
    """
    _d_t, d_z = material.stress_differences(np.array(s), np.array(s), np.array(s**-2))
    return float(-d_z)


def _intact_tensions(material: StrainEnergy, s: Array) -> Array:
    """:func:`intact_tension` (Eq 16) for an array of in-plane stretches s [-] -> [MPa]."""
    _d_t, d_z = material.stress_differences(s, s, s**-2)
    return -np.asarray(d_z, dtype=float)


# --------------------------------------------------------------------------- Newton path


class _RecoilBatch:
    r"""The recoiled state S2 (no growth) on the 48-node grid, for many trial states at once.

    Built once per geometry: ``A``, ``B`` are the wound and domain radius in S1
    [mm]. A trial in-plane stretch s uses the grid on :math:`[A/s, B/s]`
    (:func:`_trial_grid`); the grid is uniform in :math:`\ln R_0`, so its nodes,
    cumulative-quadrature matrix and weights are those of the grid on
    :math:`[A, B]` times :math:`1/s` (equal to round-off).
    """

    def __init__(self, material: StrainEnergy, A: float, B: float) -> None:
        grid = Grid(_N_NODES, A, B)
        self.material = material
        self.R0: Array = grid.R0
        self.QT: Array = np.ascontiguousarray(grid.Q.T)
        self.w: Array = grid.weights
        self.J: Array = grid.cumulative(grid.R0)  # int_A^R0 R dR on the grid of s = 1 [mm^2]

    def outer_radius(self, s: float, a: float, lam: float) -> float:
        """b_R = r(B0) [mm] from Eq 17 by the grid's quadrature (as the S2 stress uses it)."""
        return math.sqrt(a * a + 2.0 * float(self.J[-1]) / (s * s * lam))

    def __call__(self, s: Array, a: Array, lam: Array) -> tuple[Array, Array]:
        r"""Outer radial stress and axial load of S2 for trial states (arrays of shape (k,)).

        Parameters
        ----------
        s : ndarray
            In-plane stretch of S1, so that :math:`A_0 = A/s`, :math:`B_0 = B/s` [-].
        a : ndarray
            Wound radius of S2 [mm].
        lam : ndarray
            Axial stretch of S2 [-].

        Returns
        -------
        T_out : ndarray
            :math:`T_{rr}(B_0)` from the balance law integrated from the
            traction-free edge (Eq 18 for the neo-Hookean law), the left side of
            Eq 20 [MPa].
        N_z : ndarray
            :math:`(2\pi/\lambda)\int_{A_0}^{B_0} T_{zz} R_0\,dR_0`, Eq 19 [N].

        Both are NaN where the deformation folds over (:math:`r^2 \le 0`).
        """
        inv_s = (1.0 / s)[:, None]
        lam_ = lam[:, None]
        R0 = self.R0 * inv_s
        r2 = (a * a)[:, None] + 2.0 * (inv_s * inv_s) * self.J / lam_  # Eq 17
        r2[r2 <= 0.0] = np.nan
        r = np.sqrt(r2)
        a_t = r / R0
        a_z = np.repeat(lam_, r.shape[1], axis=1)
        a_r = 1.0 / (a_t * a_z)
        d_t, d_z = self.material.stress_differences(a_r, a_t, a_z)
        t_rr = ((R0 * np.asarray(d_t) / (lam_ * r2)) @ self.QT) * inv_s  # balance law (Eq 11)
        t_zz = t_rr + np.asarray(d_z)
        n_z = _TWO_PI / lam * (((t_zz * R0) @ self.w) / s)
        return t_rr[:, -1], n_z


# A residual of two equations in two unknowns with its Jacobian:
# (f0, f1, df0/dx0, df0/dx1, df1/dx0, df1/dx1), or None where it is not finite.
_Jacobian = tuple[float, float, float, float, float, float]
_System = Callable[[float, float], _Jacobian | None]


def _newton(
    fun: _System,
    x: tuple[float, float],
    inside: Callable[[float, float], bool],
    maxiter: int,
    step_tol: float = _STEP_TOL,
) -> tuple[float, float] | None:
    """Damped Newton iteration for two equations in two unknowns; the root or None.

    The step is damped (halved) until the trial point is ``inside`` the domain,
    its residual finite, and the natural monotonicity test holds: the simplified
    Newton correction there, with the Jacobian of the current point, is smaller
    than the step (Deuflhard). This is invariant under a rescaling of the
    equations, so residuals of different units [MPa, N] need no weights. The
    iteration stops when the relative step is below ``step_tol``, returning the
    point plus that last step. None when it does not converge in ``maxiter``
    iterations, the Jacobian is singular, or the start or the root is not ``inside``.
    """
    if not inside(*x):
        return None
    ev = fun(*x)
    for _ in range(maxiter):
        if ev is None:
            return None
        f0, f1, a, b, c, d = ev
        det = a * d - b * c
        if not (math.isfinite(det) and det != 0.0):
            return None
        d0, d1 = (b * f1 - d * f0) / det, (c * f0 - a * f1) / det
        size = max(abs(d0 / x[0]), abs(d1 / x[1]))
        if not math.isfinite(size):
            return None
        if size <= step_tol:
            root = x[0] + d0, x[1] + d1
            return root if inside(*root) else None
        t = 1.0
        while True:
            xn = (x[0] + t * d0, x[1] + t * d1)
            evn = fun(*xn) if inside(*xn) else None
            if evn is not None:
                g0, g1 = evn[0], evn[1]
                bar = max(abs((b * g1 - d * g0) / det / xn[0]),
                          abs((c * g0 - a * g1) / det / xn[1]))
                if bar <= (1.0 - 0.25 * t) * size:
                    break
            t *= 0.5
            if t < 2.0**-10:
                return None
        x, ev = xn, evn
    return None


def _difference_steps(x0: float, x1: float) -> tuple[float, float]:
    """Forward-difference steps, exactly representable as (x + h) - x."""
    return (x0 + _FD_STEP * abs(x0)) - x0, (x1 + _FD_STEP * abs(x1)) - x1


def _jacobian_of(point: Callable[[float, float], tuple[float, float]]) -> _System:
    """Wrap a scalar residual with a forward-difference Jacobian (3 evaluations)."""

    def fun(x0: float, x1: float) -> _Jacobian | None:
        h0, h1 = _difference_steps(x0, x1)
        f0, f1 = point(x0, x1)
        g0, g1 = point(x0 + h0, x1)
        k0, k1 = point(x0, x1 + h1)
        out = (f0, f1, (g0 - f0) / h0, (k0 - f0) / h1, (g1 - f1) / h0, (k1 - f1) / h1)
        return out if all(map(math.isfinite, out)) else None

    return fun


def _neo_hookean_recoil(A: float, B: float, s: float, a: float, lam: float) -> tuple[float, float]:
    r"""Eqs 18-20 for the neo-Hookean law in scalar arithmetic (dimensionless).

    Parameters
    ----------
    A, B : float
        Wound and domain radius in S1 [mm].
    s : float
        In-plane stretch of S1, :math:`A_0 = A/s`, :math:`B_0 = B/s` [-].
    a : float
        Wound radius of S2 [mm].
    lam : float
        Axial stretch of S2 [-].

    Returns
    -------
    tuple of float
        :math:`(T_{rr}(b) - T_{res})/\mu` with :math:`T_{rr}(b)` from Eq 18 and
        :math:`T_{res}/\mu = s^2 - s^{-4}` from Eq 16 (the residual of Eq 20,
        :func:`morphowound.closed_forms.recoil_residual`), and
        :math:`N_z/(2\pi\mu b^2)` (Eq 19,
        :func:`morphowound.closed_forms.ungrown_axial_load`) [-]. NaN where
        :math:`b^2 = a^2 + (B_0^2 - A_0^2)/\lambda \le 0`.
    """
    A02, B02, a2 = (A / s) ** 2, (B / s) ** 2, a * a
    b2 = a2 + (B02 - A02) / lam
    if not (b2 > 0.0 and lam > 0.0 and a > 0.0):
        return math.nan, math.nan
    logs = math.log(B * B / (A * A)) - math.log(b2 / a2)
    t_b = (logs + (A02 / lam - a2) * (1.0 / b2 - 1.0 / a2)) / (2.0 * lam)
    n_z = 0.5 * t_b * b2 + (0.5 * lam * lam - 0.5 / lam) * (b2 - a2) + (
        A02 - lam * a2
    ) / (4.0 * lam * lam) * logs
    return t_b - (s * s - s**-4), n_z / b2


def _linear_recoil(A: float, B: float, s: float) -> tuple[float, float]:
    r"""Small-strain (Lamé) estimate of the recoil for an in-plane stretch s: (a_R [mm], lambda_2).

    Removing the edge traction :math:`T = 6\mu(s - 1)` of an incompressible
    plane-stress annulus (E = 3 mu) opens the wound by
    :math:`a_R/A - 1 = (s-1)(A^2 + 3B^2)/(B^2 - A^2)` and thins it by
    :math:`\lambda_2/\lambda_1 - 1 = -2(s-1)A^2/(B^2 - A^2)`. Inverted for s it
    gives s - 1 within ~15 % of the nonlinear value for a_R/A <= 1.1 (1 % at the
    defaults): a start for the closed forms.
    """
    k = (s - 1.0) / (B * B - A * A)
    return A * (1.0 + k * (A * A + 3.0 * B * B)), s**-2 * (1.0 - 2.0 * k * A * A)


def _start_computed(A: float, B: float, a_R: float) -> tuple[float, float]:
    """Start (s, lambda_2) for Newton: the neo-Hookean root of Eqs 16-20, or the Lamé estimate."""
    s0 = 1.0 + (a_R / A - 1.0) * (B * B - A * A) / (A * A + 3.0 * B * B)
    lam0 = _linear_recoil(A, B, s0)[1]
    root = _newton(
        _jacobian_of(lambda s, lam: _neo_hookean_recoil(A, B, s, a_R, lam)),
        (s0, lam0), lambda s, lam: 1.0 < s < 50.0 and lam > 0.0, 40, 1e-13,
    )
    return root or (s0, lam0)


def _start_imposed(A: float, B: float, s: float) -> tuple[float, float]:
    """Start (a_R, lambda_2) for Newton at a given s: the neo-Hookean root of Eqs 17-20."""
    guess = _linear_recoil(A, B, s)
    root = _newton(
        _jacobian_of(lambda a, lam: _neo_hookean_recoil(A, B, s, a, lam)),
        guess, lambda a, lam: a > 0.0 and lam > 0.0, 40, 1e-13,
    )
    return root or guess


def _batched(
    batch: _RecoilBatch,
    point: Callable[[Array, Array], tuple[Array, Array, Array]],
    target: Callable[[Array, Array], Array],
) -> _System:
    """Residual (Eq 20, Eq 19) with its forward-difference Jacobian in one vectorised call.

    ``point(x0, x1)`` maps the two unknowns (arrays) to (s, a, lambda_2) and
    ``target`` to the right side of Eq 20 [MPa].
    """

    def fun(x0: float, x1: float) -> _Jacobian | None:
        h0, h1 = _difference_steps(x0, x1)
        u0 = np.array([x0, x0 + h0, x0])
        u1 = np.array([x1, x1, x1 + h1])
        s, a, lam = point(u0, u1)
        t_out, n_z = batch(s, a, lam)
        f = t_out - target(s, u0)
        f0, f1 = float(f[0]), float(n_z[0])
        out = (f0, f1, (float(f[1]) - f0) / h0, (float(f[2]) - f0) / h1,
               (float(n_z[1]) - f1) / h0, (float(n_z[2]) - f1) / h1)
        return out if all(map(math.isfinite, out)) else None

    return fun


def _newton_state(
    params: Parameters,
    material: StrainEnergy,
    start: tuple[float, float] | None = None,
    maxiter: int = _MAXITER,
) -> ReferenceState | None:
    """The reference state by Newton's method (Eqs 16-20), or None if it does not converge.

    ``start`` is (s, lambda_2) for the computed tension and (a_R [mm], lambda_2)
    for an imposed one; by default the neo-Hookean closed-form root. Any
    failure (no convergence, a non-finite or raising strain energy) returns
    None, so that the caller falls back to the bracketing solve.
    """
    A, B = params.A, params.B
    try:
        with np.errstate(all="ignore"):
            batch = _RecoilBatch(material, A, B)
            if isinstance(params.residual_stress, float):
                t_res = float(params.residual_stress)
                s = _imposed_stretch(material, t_res)
                if s is None:
                    return None
                s_arr, t_arr = np.full(3, s), np.full(3, t_res)
                root = _newton(
                    _batched(batch, lambda a, lam: (s_arr, a, lam), lambda _s, _u: t_arr),
                    start or _start_imposed(A, B, s),
                    lambda a, lam: a > 0.0 and lam > 0.0, maxiter,
                )
                if root is None:
                    return None
                a_R, lam2 = root
            else:
                a_R = params.a_R
                a_arr = np.full(3, a_R)
                root = _newton(
                    _batched(batch, lambda s, lam: (s, a_arr, lam),
                             lambda s, _u: _intact_tensions(material, s)),
                    start or _start_computed(A, B, a_R),
                    lambda s, lam: 1.0 < s < 50.0 and lam > 0.0, maxiter,
                )
                if root is None:
                    return None
                s, lam2 = root
            b_R = batch.outer_radius(s, a_R, lam2)
            state = _make(params, material, s, lam2, b_R, a_R)
    except Exception:  # any failure of the fast path: use the robust one
        return None
    values = state.as_dict().values()
    return state if all(math.isfinite(v) for v in values) else None


def _imposed_stretch(material: StrainEnergy, t_res: float) -> float | None:
    """The in-plane stretch s in (1, 100] with T_res(s) = t_res (Eq 16) by Newton, or None.

    Starts from the neo-Hookean root: u = s^2 solves u^3 - tau u^2 - 1 = 0 with
    tau = t_res / mu (mu the material's small-strain modulus [MPa]); Newton from
    u = 1 + tau decreases monotonically to it. Then Newton on the material's own
    Eq 16 with a forward-difference slope, damped to keep |T_res(s) - t_res| falling.
    """
    tau = t_res / material_scale(material)
    u = 1.0 + tau
    for _ in range(100):
        du = (u**3 - tau * u * u - 1.0) / (3.0 * u * u - 2.0 * tau * u)
        u -= du
        if abs(du) <= 1e-15 * u:
            break
    s = math.sqrt(u)
    f = math.nan
    for _ in range(2 * _MAXITER):
        h = (s + _FD_STEP * s) - s
        t = _intact_tensions(material, np.array([s, s + h]))
        f, slope = float(t[0]) - t_res, (float(t[1]) - float(t[0])) / h
        if not (math.isfinite(f) and math.isfinite(slope) and slope > 0.0):
            return None
        ds = -f / slope
        if abs(ds) <= 1e-14 * s:
            s += ds
            return s if 1.0 < s <= 100.0 else None
        step = 1.0
        while True:
            sn = s + step * ds
            if 1.0 < sn <= 100.0:
                fn = float(_intact_tensions(material, np.array([sn]))[0]) - t_res
                if abs(fn) < abs(f):
                    break
            step *= 0.5
            if step < 2.0**-10:
                return None
        s = sn
    return None


# --------------------------------------------------------------------------- bracketing path


def _s2_residuals(
    material: StrainEnergy, grid: Grid, a_R: float, lam: float
) -> tuple[float, float, float]:
    """(T_rr(B0) [MPa], N_z [N], b_R [mm]) of the recoiled state on a trial grid and lambda_2."""
    gamma = np.ones((3, grid.n))
    st = quasi_static_stress(grid, material, gamma, a_R, lam)
    return float(st.T_rr[-1]), float(axial_load(grid, gamma, st, lam)), float(st.r[-1])


def _trial_grid(A: float, B: float, s: float) -> Grid:
    """The grid on [A0, B0] = [A/s, B/s] for a trial in-plane stretch s."""
    return Grid(_N_NODES, A / s, B / s)


class _NotFinite(SolverError):
    """A residual of the bracketing solve is NaN (the strain energy is not defined there)."""


def brentq(f: Callable[[float], float], a: float, b: float, **kw: float) -> float:
    """SciPy's brentq, imported on first use: the Newton path and the CLI need no SciPy."""
    from scipy.optimize import brentq as _brentq

    return float(_brentq(f, a, b, **kw))


def _finite(fun: Callable[[float], float], what: str) -> Callable[[float], float]:
    """fun, raising :class:`_NotFinite` instead of returning NaN (brentq cannot use it)."""

    def checked(x: float) -> float:
        value = fun(x)
        if math.isnan(value):
            raise _NotFinite(f"{what} = {x!r} is NaN")
        return value

    return checked


def _bracket(fun, lo: float, hi: float, grow: float, limit: float) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """Expand [lo, hi] geometrically upwards until fun changes sign."""
    f_lo = fun(lo)
    while hi < limit:
        f_hi = fun(hi)
        if np.sign(f_hi) != np.sign(f_lo):
            return lo, hi
        lo, f_lo, hi = hi, f_hi, hi * grow
    raise SolverError("no sign change found while bracketing the reference state")


def _bracket_around(fun, x0: float, factor: float) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """A bracket [x0/f, x0*f] of a sign change of fun, widening f until one is found."""
    while factor < 1e3:
        lo, hi = x0 / factor, x0 * factor
        if np.sign(fun(lo)) != np.sign(fun(hi)):
            return lo, hi
        factor *= factor
    raise SolverError("no sign change found while bracketing the reference state")


def _lambda_2(material: StrainEnergy, grid: Grid, a_R: float, s: float) -> float:
    """The axial stretch of S2 that makes the axial load vanish (Eq 19) on a trial grid.

    The recoil changes the axial stretch little: the search starts around the
    intact value lambda_1 = s^-2.
    """

    def axial(lam: float) -> float:
        return _s2_residuals(material, grid, a_R, lam)[1]

    nz = _finite(axial, f"the axial load N_z [N] of S2 (Eq 19) at s = {s!r}, lambda_2")
    lo, hi = _bracket_around(nz, s**-2, 1.05)
    return float(brentq(nz, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))


def solve_reference_state(
    params: Parameters, material: StrainEnergy | None = None
) -> ReferenceState:
    r"""Solve Eqs 16, 19 and 20 for B0 and lambda_2; return the reference state.

    The unknowns are the in-plane stretch :math:`s = B/B_0` [-] and the axial
    stretch :math:`\lambda_2` [-] of the recoiled state; from them
    :math:`A_0 = A/s`, :math:`B_0 = B/s`, :math:`L_0 = L s^2` [mm],
    :math:`b_R` (Eq 17) [mm] and :math:`T_{res}` (Eq 16) [MPa]. The conditions
    are :math:`T_{rr}(b_R) = T_{res}` (Eq 20, with the S2 stress of Eq 18 or its
    numerical integral for other laws) and :math:`N_z = 0` (Eq 19). They are
    solved by Newton's method from the neo-Hookean closed-form root, with a
    bracketing solve as the fallback (module docstring, "Numerics"); both give
    the same root to ~1e-13 relative.

    With the option ``residual_stress`` set to a number [MPa], s follows from
    Eq 16 and the recoiled radius a_R [mm] is computed instead (the equilibrium
    S2 for that tension, with no axial load); the input a_R is then not used.
    Results are cached on the inputs they depend on (A, a_R, B, L, the material
    and the residual-stress option), so parameter studies of the growth and
    contraction parameters solve it once.

    ``material`` replaces the strain energy chosen by the option ``material``
    (a user-defined :class:`~morphowound.materials.StrainEnergy`; not cached).

    Raises
    ------
    ParameterError
        For a geometry with no recoiled equilibrium.
    SolverError
        When the strain energy gives a non-finite stress in the states that the
        search needs, or the imposed tension has no recoiled equilibrium.
    """
    check_parameters(params)
    if material is not None and not isinstance(material, StrainEnergy):
        raise ParameterError(f"material = {material!r} must be a StrainEnergy object or None")
    law = material if material is not None else material_from_parameters(params)
    try:
        with np.errstate(all="ignore"):  # huge geometries: non-finite values are refused below
            if material is not None:
                return _solve_reference_state(params, material)
            return _solved(params)
    except SolverError as exc:
        one = np.ones(1)
        if law.domain(one, one, one) is None:
            raise
        fields = ", ".join(f"{f} = {getattr(law, f):g}" for f in law_fields(law))
        raise ParameterError(
            f"the strain energy {type(law).__name__} ({fields}) has no stress in the states "
            f"the recoil passes through: its domain ({type(law).domain.__doc__ or ''}) is too "
            f"small for this geometry ({exc})") from None


def _solved(params: Parameters) -> ReferenceState:
    # keyed on the strain-energy object itself (a frozen dataclass: its class and every
    # constant), so that each law's own parameters (gent_Jm, fung_b, ...) are in the key
    return _cached(params.A, params.a_R, params.B, params.L, params.residual_stress,
                   material_from_parameters(params))


@lru_cache(maxsize=256)
def _cached(A: float, a_R: float, B: float, L: float, residual_stress: str | float,
            material: StrainEnergy) -> ReferenceState:
    geometry = Parameters(A=A, a_R=a_R, B=B, L=L, residual_stress=residual_stress)
    return _solve_reference_state(geometry, material)


def _solve_reference_state(
    params: Parameters,
    material: StrainEnergy | None = None,
    *,
    newton: bool = True,
    start: tuple[float, float] | None = None,
    maxiter: int = _MAXITER,
) -> ReferenceState:
    """The uncached solve of :func:`solve_reference_state`.

    Private switches (for tests and benchmarks): ``newton=False`` skips the
    Newton path; ``start`` and ``maxiter`` are passed to :func:`_newton_state`.
    """
    if material is None:
        material = material_from_parameters(params)
    if newton:
        state = _newton_state(params, material, start, maxiter)
        if state is not None:
            return state
    return _bracketed_state(params, material)


#: The trial stretches the bracketing of s evaluates before it gives up: the start 1 + 1e-9
#: and 1 + 1e-6 doubled while below 50 (:func:`_bracket` as :func:`_bracketed_state` calls it).
_TRIAL_STRETCHES = (1.0 + 1e-9, 1.0 + 1e-6, *(1.0 + 1e-6) * 2.0 ** np.arange(1, 6))


#: The widening factors of :func:`_bracket_around` (from 1.05, squared while below 1e3).
_BRACKET_FACTORS = tuple(1.05 ** 2.0 ** j for j in range(8))


def _no_recoiled_equilibrium(material: StrainEnergy, A: float, B: float, a_R: float) -> bool:
    """True when the outer residual of Eq 20 keeps one sign at every trial stretch of the
    bracketing search (:data:`_TRIAL_STRETCHES`), decided at once; False when it changes
    sign or the decision is not clear-cut (then the scalar search decides).

    The bracketing search refuses such a geometry only after its nested scalar solves
    (about 150 stress evaluations, 10 ms); a Latin hypercube over the geometry meets many
    (a_R/A far above its range). Here the axial stretch lambda_2 of every trial stretch
    is found in the bracket the scalar search takes (the first of [s^-2/f, s^-2 f] across
    which the axial load N_z of Eq 19 changes sign, f = 1.05, 1.05^2, 1.05^4, ...:
    :func:`_bracket_around`), by a vectorised Newton iteration kept inside its bracket
    (bisection when a step leaves it), on the same 48-node quadrature
    (:class:`_RecoilBatch`): about 1 ms. The answer is True only when every bracket was
    found, every inner solve converged and every residual is finite and clear of zero, so
    that the scalar search would reach the same verdict (tested on the samples of a Latin
    hypercube: tests/verification/test_reference_state.py).
    """
    s = np.asarray(_TRIAL_STRETCHES)
    k = s.size
    batch = _RecoilBatch(material, A, B)
    with np.errstate(all="ignore"):
        f = np.asarray(_BRACKET_FACTORS)[:, None]
        ends = np.concatenate([(s**-2 / f).ravel(), (s**-2 * f).ravel()])
        m = f.size * k
        n_end = batch(np.tile(s, 2 * f.size), np.full(2 * m, a_R), ends)[1]
        change = (np.sign(n_end[:m]) != np.sign(n_end[m:])).reshape(f.size, k)
        first = np.argmax(change, axis=0)  # the scalar search's bracket, if any changes
        if not np.all(change[first, np.arange(k)]):
            return False
        lo, hi = ends[:m].reshape(f.size, k)[first, np.arange(k)], \
            ends[m:].reshape(f.size, k)[first, np.arange(k)]
        sign_lo = np.sign(n_end[:m].reshape(f.size, k)[first, np.arange(k)])
        lam = np.sqrt(lo * hi)
        for _ in range(100):
            h = (lam + _FD_STEP * lam) - lam
            n_z = batch(np.concatenate([s, s]), np.full(2 * k, a_R),
                        np.concatenate([lam, lam + h]))[1]
            value = n_z[:k]
            if not np.all(np.isfinite(value)):
                return False
            below = np.sign(value) == sign_lo  # the root lies above lam
            lo, hi = np.where(below, lam, lo), np.where(below, hi, lam)
            newton = lam - value / ((n_z[k:] - value) / h)
            done = np.abs(newton - lam) <= 1e-13 * lam  # (False where not finite)
            inside = np.isfinite(newton) & (newton >= lo) & (newton <= hi)
            lam = np.where(inside | done, newton, 0.5 * (lo + hi))
            if np.all(done):
                break
        else:
            return False
        t_out = batch(s, np.full(k, a_R), lam)[0]
        residual = t_out - _intact_tensions(material, s)
    clear = np.abs(residual) > 1e-9 * np.maximum(1.0, np.abs(t_out))
    one_sign = bool(np.all(residual > 0.0) or np.all(residual < 0.0))
    return bool(np.all(np.isfinite(residual)) and np.all(clear) and one_sign)


def _no_equilibrium_error(A: float, a_R: float, B: float) -> ParameterError:
    return ParameterError(
        f"no recoiled equilibrium exists for A = {A} mm, a_R = {a_R} mm, B = {B} mm; "
        "tested range: 1.001 <= a_R/A <= 1.5 and 2 <= B/a_R <= 100"
    )


def _bracketed_state(params: Parameters, material: StrainEnergy) -> ReferenceState:
    """The reference state by nested bracketing (brentq in s around brentq in lambda_2)."""
    A, B = params.A, params.B
    if isinstance(params.residual_stress, float):
        return _imposed(params, material)
    a_R = params.a_R
    if _no_recoiled_equilibrium(material, A, B, a_R):
        raise _no_equilibrium_error(A, a_R, B)

    def residual(s: float) -> float:
        grid = _trial_grid(A, B, s)
        lam = _lambda_2(material, grid, a_R, s)
        return _s2_residuals(material, grid, a_R, lam)[0] - intact_tension(material, s)

    outer = _finite(residual, "the outer residual T_rr(b_R) - T_res [MPa] of S2 (Eq 20) at s")
    # At s -> 1 the skin carries no tension but the opened hole pulls: residual > 0.
    try:
        lo, hi = _bracket(outer, 1.0 + 1e-9, 1.0 + 1e-6, 2.0, 50.0)
        s = float(brentq(outer, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))
    except _NotFinite as exc:
        raise SolverError(
            f"no recoiled equilibrium found for A = {A} mm, a_R = {a_R} mm, B = {B} mm: "
            f"{exc} (the strain energy {type(material).__name__} gives no finite stress "
            "there)"
        ) from None
    except SolverError:
        raise _no_equilibrium_error(A, a_R, B) from None
    grid = _trial_grid(A, B, s)
    lam2 = _lambda_2(material, grid, a_R, s)
    _, _, b_R = _s2_residuals(material, grid, a_R, lam2)
    return _make(params, material, s, lam2, b_R, a_R)


def _make(
    params: Parameters, material: StrainEnergy, s: float, lam2: float, b_R: float, a_R: float
) -> ReferenceState:
    lam1 = s**-2
    return ReferenceState(
        A0=params.A / s,
        B0=params.B / s,
        L0=params.L / lam1,
        lambda_1=lam1,
        lambda_2=lam2,
        b_R=b_R,
        a_R=a_R,
        T_res=intact_tension(material, s),
        stretch=s,
        A=params.A,
        B=params.B,
    )


def _imposed(params: Parameters, material: StrainEnergy) -> ReferenceState:
    t_res = float(params.residual_stress)

    def excess(s: float) -> float:
        return intact_tension(material, s) - t_res

    f = _finite(excess, "the intact tension T_res(s) - T_res [MPa] (Eq 16) at s")
    try:
        lo, hi = _bracket(f, 1.0, 1.0 + 1e-6, 2.0, 100.0)
        s = float(brentq(f, lo, hi, xtol=1e-15, rtol=1e-15))
    except _NotFinite as exc:
        raise SolverError(
            f"no stretch of the intact skin gives T_res = {t_res} MPa: {exc} (the strain "
            f"energy {type(material).__name__} gives no finite stress there)"
        ) from None
    grid = Grid(_N_NODES, params.A / s, params.B / s)
    gamma = np.ones((3, grid.n))
    a_R, lam2 = solve_equilibrium(
        grid, material, gamma, contraction=0.0, T_res=t_res, load=(0.0, 0.0),
        guess=(params.A * 1.05, 1.0 / s**2),
    )
    b_R = float(quasi_static_stress(grid, material, gamma, a_R, lam2).r[-1])
    if not math.isfinite(b_R):
        raise SolverError("recoiled state not finite")
    return _make(params, material, s, lam2, b_R, a_R)
