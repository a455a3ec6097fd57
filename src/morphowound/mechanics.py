r"""Mechanics of the annulus at one instant (paper Eqs 3-5, 25, 29a-29d, 29h-29j).

For given growth fields :math:`\gamma_r, \gamma_\theta, \gamma_z` on the material
grid and given wound radius :math:`a` and axial stretch :math:`\lambda`:

* the deformation is a cumulative quadrature (Eq 4),
  :math:`r^2 = a^2 + (2/\lambda)\int_{A_0}^{R_0} g R\,dR`,
  :math:`g = \gamma_r\gamma_\theta\gamma_z`;
* the elastic stretches follow (Eq 5) and the constitutive stress differences
  from the strain energy;
* the radial stress is a second cumulative quadrature of the balance law
  (Eq 29b) started from the edge traction :math:`T_{rr}(A_0) = c\,a` with
  :math:`c = f\,\mathcal H(t)` (Eq 27):

  .. math:: T_{rr}(R_0) = c\,a + \int_{A_0}^{R_0} \frac{gR}{\lambda r}
            \Big[\frac{T_{\theta\theta}-T_{rr}}{r} + q\,\partial_t r\Big] dR.

Without drag (``q = 0``) the outer condition :math:`T_{rr}(B_0) = T_{res}` and
the axial condition (Eq 29j) are two equations for :math:`(a, \lambda)`
(:func:`solve_equilibrium`). With drag they are linear equations for the
rates :math:`(\dot a, \dot\lambda)`, coupled to the growth rates through the
drag term (:func:`rates_with_drag`), solved exactly rather than lagged.

The axial load is written affinely, :math:`N_z = n_0 + n_1\lambda` [N]
(free: 0; spring of Eq 29j: :math:`\eta(1-\lambda)`; prescribed: a constant).
Arrays may carry leading (sample) axes; the last axis is the node axis.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .errors import SolverError
from .grid import Grid
from .materials import StrainEnergy

__all__ = [
    "Stress",
    "axial_load",
    "deformation",
    "equilibrium_residuals",
    "quasi_static_stress",
    "rates_with_drag",
    "solve_equilibrium",
]

Array = npt.NDArray[np.float64]
TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class Stress:
    """Deformation and Cauchy stress on the grid at one instant.

    r [mm]; T_rr, T_tt, T_zz [MPa]; J = int g R dR [mm^2]; D_t = T_tt - T_rr,
    D_z = T_zz - T_rr [MPa].
    """

    r: Array
    J: Array
    T_rr: Array
    D_t: Array
    D_z: Array

    @property
    def T_tt(self) -> Array:
        return self.T_rr + self.D_t

    @property
    def T_zz(self) -> Array:
        return self.T_rr + self.D_z


def deformation(grid: Grid, g: Array, a: Array | float, lam: Array | float) -> tuple[Array, Array]:
    """Current radius r(R0) [mm] and J = int_{A0}^{R0} g R dR [mm^2] (Eq 4)."""
    J = grid.cumulative(g * grid.R0)
    a = np.asarray(a)[..., None]
    lam = np.asarray(lam)[..., None]
    r2 = a * a + 2.0 * J / lam
    if np.any(r2 <= 0.0):
        raise SolverError("the deformation folds over (r^2 <= 0): the wound has closed")
    return np.sqrt(r2), J


def stress_differences(
    grid: Grid, material: StrainEnergy, gamma: Array, r: Array, lam: Array | float
) -> tuple[Array, Array]:
    """(T_tt - T_rr, T_zz - T_rr) [MPa] from Eq 5 and the strain energy."""
    lam = np.asarray(lam)[..., None]
    at = r / (gamma[..., 1, :] * grid.R0)
    az = lam / gamma[..., 2, :]
    ar = 1.0 / (at * az)
    return material.stress_differences(ar, at, az)


def quasi_static_stress(
    grid: Grid,
    material: StrainEnergy,
    gamma: Array,
    a: Array | float,
    lam: Array | float,
    contraction: Array | float = 0.0,
) -> Stress:
    """Stress without drag for given growth (shape (..., 3, N)), a [mm], lambda [-].

    ``contraction`` is c = f*H(t) [MPa mm-1]: the edge traction is c*a.
    """
    g = gamma[..., 0, :] * gamma[..., 1, :] * gamma[..., 2, :]
    r, J = deformation(grid, g, a, lam)
    d_t, d_z = stress_differences(grid, material, gamma, r, lam)
    lam_ = np.asarray(lam)[..., None]
    w1 = g * grid.R0 / (lam_ * r)
    edge = (np.asarray(contraction) * np.asarray(a))[..., None]
    t_rr = edge + grid.cumulative(w1 * d_t / r)
    return Stress(r=r, J=J, T_rr=t_rr, D_t=d_t, D_z=d_z)


def axial_load(grid: Grid, gamma: Array, stress: Stress, lam: Array | float) -> Array:
    """N_z = (2 pi / lambda) int g T_zz R0 dR0 [N] (Eq 29j, left side)."""
    g = gamma[..., 0, :] * gamma[..., 1, :] * gamma[..., 2, :]
    return TWO_PI / np.asarray(lam) * grid.integral(g * stress.T_zz * grid.R0)


def equilibrium_residuals(
    grid: Grid,
    material: StrainEnergy,
    gamma: Array,
    a: Array | float,
    lam: Array | float,
    *,
    contraction: Array | float,
    T_res: float,
    load: tuple[float, float],
) -> tuple[Array, Array, Stress]:
    """Outer radial residual T_rr(B0) - T_res [MPa] and axial residual N_z - (n0 + n1 lam) [N]."""
    s = quasi_static_stress(grid, material, gamma, a, lam, contraction)
    n0, n1 = load
    return (
        s.T_rr[..., -1] - T_res,
        axial_load(grid, gamma, s, lam) - (n0 + n1 * np.asarray(lam)),
        s,
    )


def solve_equilibrium(
    grid: Grid,
    material: StrainEnergy,
    gamma: Array,
    *,
    contraction: float,
    T_res: float,
    load: tuple[float, float],
    guess: tuple[float, float],
    tol: float = 1e-13,
    maxiter: int = 50,
) -> tuple[float, float]:
    """Wound radius a [mm] and axial stretch lambda [-] in equilibrium without drag.

    Damped Newton iteration on the outer radial and axial conditions, with the
    2x2 Jacobian by central differences. Raises :class:`SolverError` if it does
    not converge.
    """
    x = np.array(guess, dtype=float)
    scale = np.array([max(abs(T_res), 1e-3 * material_scale(material)), 1.0])

    def res(v: Array) -> Array:
        if v[0] <= 0 or v[1] <= 0:
            return np.array([np.inf, np.inf])
        try:
            f1, f2, _ = equilibrium_residuals(
                grid, material, gamma, v[0], v[1], contraction=contraction, T_res=T_res,
                load=load,
            )
        except SolverError:
            return np.array([np.inf, np.inf])
        return np.array([float(f1), float(f2)]) / scale

    fx = res(x)
    for _ in range(maxiter):
        if np.all(np.isfinite(fx)) and np.max(np.abs(fx)) < tol:
            return float(x[0]), float(x[1])
        jac = np.empty((2, 2))
        for j in range(2):
            h = 1e-6 * max(abs(x[j]), 1e-3)
            e = np.zeros(2)
            e[j] = h
            jac[:, j] = (res(x + e) - res(x - e)) / (2 * h)
        try:
            step = np.linalg.solve(jac, -fx)
        except np.linalg.LinAlgError:
            break
        if not np.all(np.isfinite(step)):
            break
        t = 1.0
        norm0 = np.max(np.abs(fx))
        while t > 1e-4:
            xn = x + t * step
            fn = res(xn)
            if np.all(np.isfinite(fn)) and np.max(np.abs(fn)) < (1 - 0.25 * t) * norm0:
                break
            t *= 0.5
        else:
            break
        if np.max(np.abs(xn - x)) < 1e-15 * np.max(np.abs(x)):
            x, fx = xn, fn
            break
        x, fx = xn, fn
    if np.all(np.isfinite(fx)) and np.max(np.abs(fx)) < 1e3 * tol:
        return float(x[0]), float(x[1])
    raise SolverError(
        f"equilibrium (outer radial and axial conditions) did not converge from a = {guess[0]:.6g} "
        f"mm, lambda = {guess[1]:.6g}; last residuals {fx.tolist()}"
    )


def material_scale(material: StrainEnergy) -> float:
    """A stress scale of the material [MPa] (its small-strain shear modulus)."""
    return float(getattr(material, "mu", 1.0))


RateFunction = Callable[[Array, Array, Array, Array], Array]
LinearisationFunction = Callable[[Array, Array, Array, Array], tuple[Array, Array]]


def _numerical_linearisation(rates: RateFunction, affine: bool) -> LinearisationFunction:
    def linearise(t_rr: Array, d_t: Array, d_z: Array, gamma: Array) -> tuple[Array, Array]:
        h = 1.0 if affine else 1e-7
        p0 = np.sum(rates(t_rr, t_rr + d_t, t_rr + d_z, gamma), axis=-2)
        kappa = (np.sum(rates(t_rr + h, t_rr + h + d_t, t_rr + h + d_z, gamma), axis=-2) - p0) / h
        return kappa, p0 - kappa * t_rr

    return linearise




def rates_with_drag(
    grid: Grid,
    material: StrainEnergy,
    gamma: Array,
    a: Array | float,
    lam: Array | float,
    *,
    contraction: Array | float,
    q: float,
    T_res: float,
    load: tuple[float, float],
    growth_rates: RateFunction | None,
    affine: bool = True,
    linearise: LinearisationFunction | None = None,
) -> tuple[Array, Array, Array, Stress]:
    r"""Rates (da/dt [mm/day], dlambda/dt [1/day], dln(gamma)/dt [1/day]) with drag q > 0.

    The radial stress, the edge velocity and the rate of axial stretch solve one
    linear problem: the Volterra form of Eq 29b with
    :math:`\partial_t r = (a\dot a + \dot J/\lambda - \dot\lambda J/\lambda^2)/r` and
    :math:`\dot J = \int \dot g R\,dR`, plus the outer radial and the axial
    conditions (Eq 29h, 29j). The stress is affine in :math:`(\dot a, \dot\lambda)`:
    :math:`T = X_0 + \dot a X_a + \dot\lambda X_\lambda`, where the three fields solve
    :math:`(I - V) X = B` with V the drag-growth coupling; the two conditions
    then give a 2x2 system. ``growth_rates(T_rr, T_tt, T_zz, gamma)`` returns the
    relative rates d(ln gamma_i)/dt [1/day] (shape of gamma); it is linearised in
    T_rr at fixed kinematics (exact for laws affine in stress, as Eq 24;
    otherwise iterated to 1e-13). The third value returned is these relative
    rates. ``linearise(T_rr, D_t, D_z, gamma)`` may give that linearisation
    (kappa, s0) of d(ln g)/dt in closed form
    (:meth:`morphowound.growth.GrowthLaw.volumetric_linearisation`). Leading
    (sample) axes are allowed.
    """
    if growth_rates is not None and linearise is None:
        linearise = _numerical_linearisation(growth_rates, affine)
    a = np.asarray(a, dtype=float)
    lam = np.asarray(lam, dtype=float)
    R0 = grid.R0
    Q = grid.Q
    g = gamma[..., 0, :] * gamma[..., 1, :] * gamma[..., 2, :]
    gR = g * R0
    r, J = deformation(grid, g, a, lam)
    r2 = r * r
    lam_ = lam[..., None]
    d_t, d_z = stress_differences(grid, material, gamma, r, lam)
    w2 = gR / (lam_ * r2)  # (g R / (lambda r)) / r
    # B columns: the stress without the growth-coupled drag, per unit a_dot, per unit lam_dot
    Mq = Q * (q * w2)[..., None, :]  # Mq v = q int w2 v dR
    b0 = (np.asarray(contraction) * a)[..., None] + (w2 * d_t) @ Q.T
    b_a = a[..., None] * Mq.sum(axis=-1)
    b_l = -(Mq @ J[..., None])[..., 0] / lam_**2
    w_ax = (TWO_PI / lam_) * grid.weights * gR  # N_z = w_ax . T_zz

    def solve_conditions(x0: Array, xa: Array, xl: Array) -> tuple[Array, Array, Array]:
        # outer: x0[-1] + ad xa[-1] + ld xl[-1] = T_res; axial: w.(x0 + d_z) + ... = n0 + n1 lam
        r1 = T_res - x0[..., -1]
        r2_ = load[0] + load[1] * lam - np.sum(w_ax * (x0 + d_z), axis=-1)
        a11, a12 = xa[..., -1], xl[..., -1]
        a21, a22 = np.sum(w_ax * xa, axis=-1), np.sum(w_ax * xl, axis=-1)
        det = a11 * a22 - a12 * a21
        ad = (r1 * a22 - a12 * r2_) / det
        ld = (a11 * r2_ - a21 * r1) / det
        return ad, ld, x0 + ad[..., None] * xa + ld[..., None] * xl

    if growth_rates is None:
        a_dot, lam_dot, t_rr = solve_conditions(b0, b_a, b_l)
        return a_dot, lam_dot, np.zeros_like(gamma), Stress(r=r, J=J, T_rr=t_rr, D_t=d_t, D_z=d_z)

    t_lin = b0
    eye = np.eye(grid.n)
    for _ in range(1 if affine else 30):
        kappa, s0 = linearise(t_lin, d_t, d_z, gamma)  # type: ignore[misc]
        # T = B + (1/lambda) Mq Q (gR (kappa T + s0)):  (I - V) T = B + (1/lambda) Mq Q (gR s0)
        V = (Mq @ (Q * (gR * kappa)[..., None, :])) / lam_[..., None]
        extra = (Mq @ ((gR * s0) @ Q.T)[..., None])[..., 0] / lam_
        rhs = np.stack([b0 + extra, b_a, b_l], axis=-1)
        X = np.linalg.solve(eye - V, rhs)
        a_dot, lam_dot, t_new = solve_conditions(X[..., 0], X[..., 1], X[..., 2])
        if affine or np.max(np.abs(t_new - t_lin)) < 1e-13:
            break
        t_lin = t_new
    du = growth_rates(t_new, t_new + d_t, t_new + d_z, gamma)
    return a_dot, lam_dot, du, Stress(r=r, J=J, T_rr=t_new, D_t=d_t, D_z=d_z)
