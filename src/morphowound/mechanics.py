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
(:func:`solve_equilibrium`, used by the static analyses and the reference state).
The time-dependent mechanics with drag, where these conditions become linear
equations for the rates, is in :mod:`morphowound.kernels`.

The axial load is written affinely, :math:`N_z = n_0 + n_1\lambda` [N]
(free: 0; spring of Eq 29j: :math:`\eta(1-\lambda)`; prescribed: a constant).
Arrays may carry leading (sample) axes; the last axis is the node axis.
"""

from __future__ import annotations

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
    with np.errstate(over="ignore", invalid="ignore"):  # huge domains: inf, refused upstream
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
