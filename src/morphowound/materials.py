r"""Strain-energy functions of the dermis (paper Eqs 7-9), each written once.

For an incompressible isotropic material with elastic stretches
:math:`(\alpha_r, \alpha_\theta, \alpha_z)`, :math:`\alpha_r\alpha_\theta\alpha_z = 1`,
the Cauchy stress is :math:`T_{ii} = \alpha_i\,\partial W/\partial\alpha_i - p` (Eq 9).
Only stress differences are constitutive; the pressure :math:`p` comes from the
balance law. Every law therefore provides

* ``stress_differences(alpha_r, alpha_theta, alpha_z)`` returning
  :math:`T_{\theta\theta}-T_{rr}` and :math:`T_{zz}-T_{rr}` [MPa].

The shipped laws are energies of the invariants, :class:`InvariantEnergy`: the formula
:math:`W(I_1, I_2)` is the whole definition. Its derivatives are derived from it
(symbolically, :mod:`morphowound.lawgen`), with
:math:`\alpha_i W_{,\alpha_i} = 2\alpha_i^2 (W_1 + (I_1 - \alpha_i^2) W_2)`,
and it runs on the compiled kernel at the built-in speed. A new law is a few lines::

    @dataclass(frozen=True)
    class Fung(InvariantEnergy):
        mu: float = law_parameter(0.2, unit="MPa", low=0.0, low_open=True)
        b: float = law_parameter(1.0, unit="1", low=0.0, low_open=True, parameter="fung_b")

        def W(self, I1, I2):
            return self.mu / (2 * self.b) * (exp(self.b * (I1 - 3)) - 1)

A law may instead subclass :class:`StrainEnergy` and write ``principal_terms`` (the three
:math:`\alpha_i W_{,\alpha_i}` [MPa]) with arithmetic and :mod:`morphowound.lawmath`;
it is traced the same way. Numeric dataclass fields are the law's parameters (slots of the
kernel's constants, changed without a new compile).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .lawgen import check_law, invariant_derivatives, law_from_parameters, law_parameter
from .lawmath import exp, log

if TYPE_CHECKING:
    from .parameters import Parameters

__all__ = ["MATERIALS", "Fung", "Gent", "InvariantEnergy", "MooneyRivlin", "NeoHookean",
           "StrainEnergy", "material_from_parameters"]

Array = npt.NDArray[np.float64]


class StrainEnergy(ABC):
    """An isotropic incompressible strain-energy function W(alpha_r, alpha_theta, alpha_z)."""

    def __post_init__(self) -> None:
        check_law(self)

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

    def domain(self, ar: Any, at: Any, az: Any) -> Any:
        """Positive where the law is defined (None: everywhere). Outside it the stress
        differences are NaN, and a run that gets there fails saying so."""
        return None


class InvariantEnergy(StrainEnergy):
    """A strain energy given by one formula of the invariants, ``W(I1, I2)`` [MPa].

    I1 = alpha_r^2 + alpha_theta^2 + alpha_z^2 and I2 = the sum of the products of pairs
    of squared stretches; its derivatives and the stress differences are derived from it.
    """

    @abstractmethod
    def W(self, I1: Any, I2: Any) -> Any:
        """The strain energy [MPa] as a formula of I1 and I2."""

    @staticmethod
    def invariants(ar: Any, at: Any, az: Any) -> tuple[Any, Any]:
        r2, t2, z2 = ar * ar, at * at, az * az
        return r2 + t2 + z2, r2 * t2 + t2 * z2 + z2 * r2

    def energy(self, ar: Array, at: Array, az: Array) -> Array:
        return self.W(*self.invariants(ar, at, az))  # type: ignore[no-any-return]

    def derivatives(self, I1: Any, I2: Any) -> tuple[Any, Any]:
        """(dW/dI1, dW/dI2) [MPa], derived from :meth:`W` (symbolically, once per class)."""
        if _symbolic(I1):
            import sympy as sp

            a, b = sp.Symbol("_I1", positive=True), sp.Symbol("_I2", positive=True)
            w = sp.sympify(self.W(a, b))
            d1, d2 = sp.diff(w, a), sp.diff(w, b)

            def at(d: Any) -> Any:
                return np.vectorize(lambda x, y: d.subs({a: x, b: y}), otypes=[object])(I1, I2)

            return at(d1), at(d2)
        fn, names = invariant_derivatives(type(self))
        return fn(I1, I2, *(getattr(self, n) for n in names))  # type: ignore[no-any-return]

    def principal_terms(self, ar: Any, at: Any, az: Any) -> tuple[Any, Any, Any]:
        i1, i2 = self.invariants(ar, at, az)
        w1, w2 = self.derivatives(i1, i2)
        return tuple(2 * x * x * (w1 + (i1 - x * x) * w2) for x in (ar, at, az))  # type: ignore[return-value]

    def stress_differences(self, ar: Any, at: Any, az: Any) -> tuple[Any, Any]:
        i1, i2 = self.invariants(ar, at, az)
        w1, w2 = self.derivatives(i1, i2)
        r2, t2, z2 = ar * ar, at * at, az * az
        d_t, d_z = 2 * (t2 - r2) * (w1 + z2 * w2), 2 * (z2 - r2) * (w1 + t2 * w2)
        dom = self.domain(ar, at, az)
        if dom is None or _symbolic(i1):
            return d_t, d_z
        outside = ~(np.broadcast_to(dom, np.shape(d_t)) > 0)
        return np.where(outside, np.nan, d_t), np.where(outside, np.nan, d_z)


def _mu() -> Any:
    return law_parameter(unit="MPa", low=0.0, low_open=True)


def _symbolic(x: Any) -> bool:
    return type(x).__module__.startswith("sympy") or getattr(x, "dtype", None) == np.dtype(
        object)


@dataclass(frozen=True)
class NeoHookean(InvariantEnergy):
    """W = (mu/2)(I1 - 3) (Eq 8); ``mu`` [MPa] > 0."""

    mu: float = _mu()

    def W(self, I1: Any, I2: Any) -> Any:
        return 0.5 * self.mu * (I1 - 3)


@dataclass(frozen=True)
class MooneyRivlin(InvariantEnergy):
    """W = c1 (I1 - 3) + c2 (I2 - 3) with c1 = mu/2 - c2; ``mu``, ``c2`` [MPa].

    The small-strain shear modulus is 2 (c1 + c2) = mu, so ``c2 = 0`` is the
    neo-Hookean law with the same mu.
    """

    mu: float = _mu()
    c2: float = law_parameter(unit="MPa", low=0.0)

    @property
    def c1(self) -> Any:
        return 0.5 * self.mu - self.c2

    def W(self, I1: Any, I2: Any) -> Any:
        return self.c1 * (I1 - 3) + self.c2 * (I2 - 3)


@dataclass(frozen=True)
class Gent(InvariantEnergy):
    """W = -(mu J_m / 2) ln(1 - (I1 - 3)/J_m) (Gent 1996): stiffens as I1 - 3 nears J_m.

    ``mu`` [MPa] is the small-strain shear modulus, ``J_m`` [-] the limit of I1 - 3;
    J_m -> infinity is the neo-Hookean law. A state with I1 - 3 >= J_m is outside the law's
    domain: the stresses are not finite there and the run ends as failed.
    """

    mu: float = _mu()
    J_m: float = law_parameter(unit="1", low=0.0, low_open=True, parameter="gent_Jm")

    def W(self, I1: Any, I2: Any) -> Any:
        return -0.5 * self.mu * self.J_m * log(1 - (I1 - 3) / self.J_m)

    def domain(self, ar: Any, at: Any, az: Any) -> Any:
        """1 - (I1 - 3)/J_m: the law holds while I1 - 3 < J_m."""
        return 1 - (self.invariants(ar, at, az)[0] - 3) / self.J_m


@dataclass(frozen=True)
class Fung(InvariantEnergy):
    """W = mu/(2b) (exp(b (I1 - 3)) - 1) (an isotropic Fung-type energy).

    ``mu`` [MPa] is the small-strain shear modulus and ``b`` [-] the exponential
    stiffening; b -> 0 is the neo-Hookean law.
    """

    mu: float = _mu()
    b: float = law_parameter(unit="1", low=0.0, low_open=True, parameter="fung_b")

    def W(self, I1: Any, I2: Any) -> Any:
        return self.mu / (2 * self.b) * (exp(self.b * (I1 - 3)) - 1)


#: The strain energies the option ``material`` chooses, by name.
MATERIALS: dict[str, type[StrainEnergy]] = {
    "neo_hookean": NeoHookean, "mooney_rivlin": MooneyRivlin, "gent": Gent, "fung": Fung,
}


def material_from_parameters(params: Parameters) -> StrainEnergy:
    """The strain-energy object selected by the option ``material``, from its parameters."""
    return law_from_parameters(MATERIALS[params.material], params)  # type: ignore[no-any-return]
