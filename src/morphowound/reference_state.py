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
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from .errors import ParameterError, SolverError
from .grid import Grid
from .materials import StrainEnergy, material_from_parameters
from .mechanics import axial_load, quasi_static_stress, solve_equilibrium
from .parameters import Parameters

__all__ = ["ReferenceState", "intact_tension", "solve_reference_state"]

_N_NODES = 48  # S2 fields are smooth: 48 nodes in ln R0 reach ~1e-14 (tests/verification)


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

    def nz(lam: float) -> float:
        return _s2_residuals(material, grid, a_R, lam)[1]

    lo, hi = _bracket_around(nz, s**-2, 1.05)
    return float(brentq(nz, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))


def solve_reference_state(
    params: Parameters, material: StrainEnergy | None = None
) -> ReferenceState:
    """Solve Eqs 16, 19 and 20 for B0 and lambda_2; return the reference state.

    With the option ``residual_stress`` set to a number, s follows from Eq 16
    and the recoiled radius a_R is computed instead (the equilibrium S2 for
    that tension, with no axial load); the input a_R is then not used.
    Results are cached on the inputs they depend on (A, a_R, B, L, the material
    and the residual-stress option), so parameter studies of the growth and
    contraction parameters solve it once.

    ``material`` replaces the strain energy chosen by the option ``material``
    (a user-defined :class:`~morphowound.materials.StrainEnergy`; not cached).

    Raises
    ------
    ParameterError
        For a geometry with no recoiled equilibrium.
    """
    if material is not None:
        return _solve_reference_state(params, material)
    return _cached(params.A, params.a_R, params.B, params.L, params.mu, params.c2,
                   params.material, params.residual_stress)


@lru_cache(maxsize=256)
def _cached(A: float, a_R: float, B: float, L: float, mu: float, c2: float, material: str,
            residual_stress: str | float) -> ReferenceState:
    geometry = Parameters(A=A, a_R=a_R, B=B, L=L, mu=mu, c2=c2, material=material,  # type: ignore[arg-type]
                          residual_stress=residual_stress)
    return _solve_reference_state(geometry)


def _solve_reference_state(
    params: Parameters, material: StrainEnergy | None = None
) -> ReferenceState:
    """The uncached solve of :func:`solve_reference_state`."""
    material = material or material_from_parameters(params)
    A, B = params.A, params.B
    if isinstance(params.residual_stress, float):
        return _imposed(params, material)
    a_R = params.a_R

    def outer(s: float) -> float:
        grid = _trial_grid(A, B, s)
        lam = _lambda_2(material, grid, a_R, s)
        return _s2_residuals(material, grid, a_R, lam)[0] - intact_tension(material, s)

    # At s -> 1 the skin carries no tension but the opened hole pulls: residual > 0.
    try:
        lo, hi = _bracket(outer, 1.0 + 1e-9, 1.0 + 1e-6, 2.0, 50.0)
        s = float(brentq(outer, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))
    except SolverError:
        raise ParameterError(
            f"no recoiled equilibrium exists for A = {A} mm, a_R = {a_R} mm, B = {B} mm; "
            "tested range: 1.001 <= a_R/A <= 1.5 and 2 <= B/a_R <= 100"
        ) from None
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

    def f(s: float) -> float:
        return intact_tension(material, s) - t_res

    lo, hi = _bracket(f, 1.0, 1.0 + 1e-6, 2.0, 100.0)
    s = float(brentq(f, lo, hi, xtol=1e-15, rtol=1e-15))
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
