r"""Growth laws: the evolution of the growth tensor G = diag(gamma_r, gamma_theta, gamma_z).

A growth law maps the stress at a material point (and the growth already
there) to the relative growth rates :math:`d\ln\gamma_i/dt` [1/day]. The
solvers integrate :math:`\ln\gamma_i`, which keeps every component positive.

To add a law:

1. subclass :class:`GrowthLaw` (a frozen dataclass holding its constants);
2. implement ``log_rates(T_rr, T_tt, T_zz, gamma)`` returning an array of the
   shape of ``gamma`` (``(..., 3, N)``) [1/day]; stresses are [MPa];
3. set ``affine = False`` if the rates are not affine in the stress (the drag
   coupling is then solved by iteration instead of one linear solve);
4. optionally override ``volumetric_linearisation`` with a closed form;
5. register a constructor in :data:`GROWTH_LAWS`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from .parameters import Parameters

__all__ = ["GROWTH_LAWS", "GrowthLaw", "MechanosensitiveGrowth"]

Array = npt.NDArray[np.float64]


class GrowthLaw(ABC):
    """Relative growth rates from the local stress."""

    affine: ClassVar[bool] = True

    @abstractmethod
    def log_rates(self, T_rr: Array, T_tt: Array, T_zz: Array, gamma: Array) -> Array:
        """d(ln gamma_i)/dt [1/day], shape (..., 3, N), from stresses [MPa]."""

    def volumetric_linearisation(
        self, T_rr: Array, D_t: Array, D_z: Array, gamma: Array
    ) -> tuple[Array, Array]:
        """(kappa, s0) with d(ln g)/dt ~ kappa*T_rr + s0 about T_rr at fixed kinematics.

        g = gamma_r gamma_theta gamma_z; D_t = T_tt - T_rr and D_z = T_zz - T_rr [MPa]
        are fixed by the deformation. kappa [MPa-1 day-1], s0 [day-1]. Exact for
        affine laws; the default differentiates numerically.
        """
        h = 1.0 if self.affine else 1e-7
        p0 = np.sum(self.log_rates(T_rr, T_rr + D_t, T_rr + D_z, gamma), axis=-2)
        p1 = np.sum(self.log_rates(T_rr + h, T_rr + h + D_t, T_rr + h + D_z, gamma), axis=-2)
        kappa = (p1 - p0) / h
        return kappa, p0 - kappa * T_rr


@dataclass(frozen=True)
class MechanosensitiveGrowth(GrowthLaw):
    r"""Stress-driven growth towards the intact state T* = diag(T_res, T_res, 0) (Eq 24).

    .. math:: \dot\gamma_r = k(T_{rr}-T_{res})\gamma_r,\quad
              \dot\gamma_\theta = m(T_{\theta\theta}-T_{res})\gamma_\theta,\quad
              \dot\gamma_z = n\,T_{zz}\gamma_z

    ``k``, ``m``, ``n`` [MPa-1 day-1]; ``T_res`` [MPa].
    """

    k: float
    m: float
    n: float
    T_res: float

    def log_rates(self, T_rr: Array, T_tt: Array, T_zz: Array, gamma: Array) -> Array:
        return np.stack(
            [self.k * (T_rr - self.T_res), self.m * (T_tt - self.T_res), self.n * T_zz], axis=-2
        )

    def volumetric_linearisation(
        self, T_rr: Array, D_t: Array, D_z: Array, gamma: Array
    ) -> tuple[Array, Array]:
        kappa = np.full_like(T_rr, self.k + self.m + self.n)
        return kappa, self.m * D_t + self.n * D_z - (self.k + self.m) * self.T_res


GROWTH_LAWS: dict[str, Callable[[Parameters, float], GrowthLaw]] = {
    "mechanosensitive": lambda p, t_res: MechanosensitiveGrowth(p.k, p.m, p.n, t_res),
}
