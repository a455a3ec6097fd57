r"""Strain-energy functions of the dermis (paper Eqs 7-9).

For an incompressible isotropic material with elastic stretches
:math:`(\alpha_r, \alpha_\theta, \alpha_z)`, :math:`\alpha_r\alpha_\theta\alpha_z = 1`,
the Cauchy stress is :math:`T_{ii} = \alpha_i\,\partial W/\partial\alpha_i - p` (Eq 9).
Only stress differences are constitutive; the pressure :math:`p` comes from the
balance law. Every law therefore provides

* ``stress_differences(alpha_r, alpha_theta, alpha_z)`` returning
  :math:`T_{\theta\theta}-T_{rr}` and :math:`T_{zz}-T_{rr}` [MPa].

To add a law: subclass :class:`StrainEnergy`, implement ``principal_terms``
(the three :math:`\alpha_i W_i` [MPa]) and, optionally, a faster
``stress_differences``; register it in :data:`MATERIALS`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from .parameters import Parameters

__all__ = ["MATERIALS", "MooneyRivlin", "NeoHookean", "StrainEnergy", "material_from_parameters"]

Array = npt.NDArray[np.float64]


class StrainEnergy(ABC):
    """An isotropic incompressible strain-energy function W(alpha_r, alpha_theta, alpha_z)."""

    @abstractmethod
    def principal_terms(self, ar: Array, at: Array, az: Array) -> tuple[Array, Array, Array]:
        """The products alpha_i dW/dalpha_i for i = r, theta, z [MPa]."""

    @abstractmethod
    def energy(self, ar: Array, at: Array, az: Array) -> Array:
        """W [MPa]."""

    def stress_differences(self, ar: Array, at: Array, az: Array) -> tuple[Array, Array]:
        """(T_thth - T_rr, T_zz - T_rr) [MPa] from the elastic stretches (Eq 9)."""
        wr, wt, wz = self.principal_terms(ar, at, az)
        return wt - wr, wz - wr


@dataclass(frozen=True)
class NeoHookean(StrainEnergy):
    """W = (mu/2)(alpha_r^2 + alpha_theta^2 + alpha_z^2 - 3) (Eq 8); ``mu`` [MPa]."""

    mu: float

    def energy(self, ar: Array, at: Array, az: Array) -> Array:
        return 0.5 * self.mu * (ar**2 + at**2 + az**2 - 3.0)

    def principal_terms(self, ar: Array, at: Array, az: Array) -> tuple[Array, Array, Array]:
        return self.mu * ar**2, self.mu * at**2, self.mu * az**2

    def stress_differences(self, ar: Array, at: Array, az: Array) -> tuple[Array, Array]:
        ar2 = ar * ar
        return self.mu * (at * at - ar2), self.mu * (az * az - ar2)


@dataclass(frozen=True)
class MooneyRivlin(StrainEnergy):
    """W = c1 (I1 - 3) + c2 (I2 - 3) with c1 = mu/2 - c2; ``mu``, ``c2`` [MPa].

    The small-strain shear modulus is 2 (c1 + c2) = mu, so ``c2 = 0`` is the
    neo-Hookean law with the same mu.
    """

    mu: float
    c2: float

    @property
    def c1(self) -> float:
        return 0.5 * self.mu - self.c2

    def energy(self, ar: Array, at: Array, az: Array) -> Array:
        i1 = ar**2 + at**2 + az**2
        i2 = (ar * at) ** 2 + (at * az) ** 2 + (az * ar) ** 2
        return self.c1 * (i1 - 3.0) + self.c2 * (i2 - 3.0)

    def principal_terms(self, ar: Array, at: Array, az: Array) -> tuple[Array, Array, Array]:
        r2, t2, z2 = ar**2, at**2, az**2
        c1, c2 = self.c1, self.c2
        return (
            2 * c1 * r2 + 2 * c2 * r2 * (t2 + z2),
            2 * c1 * t2 + 2 * c2 * t2 * (r2 + z2),
            2 * c1 * z2 + 2 * c2 * z2 * (r2 + t2),
        )


MATERIALS: dict[str, Callable[[Parameters], StrainEnergy]] = {
    "neo_hookean": lambda p: NeoHookean(p.mu),
    "mooney_rivlin": lambda p: MooneyRivlin(p.mu, p.c2),
}


def material_from_parameters(params: Parameters) -> StrainEnergy:
    """The strain-energy object selected by the option ``material``."""
    return MATERIALS[params.material](params)
