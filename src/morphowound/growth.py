r"""Growth laws: the evolution of the growth tensor G = diag(gamma_r, gamma_theta, gamma_z).

A growth law maps the stress at a material point (and the growth already there) to the
relative growth rates :math:`d\ln\gamma_i/dt` [1/day]; the solvers integrate
:math:`\ln\gamma_i`, which keeps every component positive. ``log_rates`` is the law's
whole definition: the solver's linearisation
:math:`d\ln\det G/dt \approx \kappa T_{rr} + s_0` (at fixed kinematics) and whether the
rates are affine in the stress are derived from it (:mod:`morphowound.lawgen`), and it runs
on the compiled kernel.

To add a law, subclass :class:`GrowthLaw` as a frozen dataclass whose numeric fields are its
constants (:func:`~morphowound.lawgen.law_parameter` gives each a unit and a range) and
write ``log_rates(T_rr, T_tt, T_zz, gamma)`` with arithmetic and :mod:`morphowound.lawmath`,
returning an array of the shape of ``gamma`` (``(3, N)``: rows r, theta, z) [1/day];
stresses are [MPa]. For example Eq 24 with a basal radial rate::

    @dataclass(frozen=True)
    class Basal(MechanosensitiveGrowth):
        b_r: float = law_parameter(0.0, unit="day-1", parameter="basal_r")

        def log_rates(self, T_rr, T_tt, T_zz, gamma):
            return super().log_rates(T_rr, T_tt, T_zz, gamma) + [[self.b_r], [0], [0]]
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import numpy.typing as npt

from .lawgen import check_law, law_from_parameters, law_parameter
from .lawmath import tanh

if TYPE_CHECKING:
    from .parameters import Parameters

__all__ = ["GROWTH_LAWS", "BasalGrowth", "GrowthLaw", "MechanosensitiveGrowth",
           "SaturatingGrowth", "growth_from_parameters"]

Array = npt.NDArray[np.float64]


class GrowthLaw(ABC):
    """Relative growth rates from the local stress."""

    #: Whether the rates are affine in the stress. Used only by a law that cannot be
    #: traced (and so runs interpreted with its own methods); otherwise it is derived.
    affine: ClassVar[bool] = True

    def __post_init__(self) -> None:
        check_law(self)

    @abstractmethod
    def log_rates(self, T_rr: Array, T_tt: Array, T_zz: Array, gamma: Array) -> Array:
        """d(ln gamma_i)/dt [1/day], shape (..., 3, N), from stresses [MPa]."""

    def volumetric_linearisation(
        self, T_rr: Array, D_t: Array, D_z: Array, gamma: Array
    ) -> tuple[Array, Array]:
        """(kappa, s0) with d(ln g)/dt ~ kappa*T_rr + s0 about T_rr at fixed kinematics.

        g = gamma_r gamma_theta gamma_z; D_t = T_tt - T_rr and D_z = T_zz - T_rr [MPa]
        are fixed by the deformation. kappa [MPa-1 day-1], s0 [day-1]. A numerical
        derivative of :meth:`log_rates`, exact for affine laws; the compiled kernel uses
        the symbolic one.
        """
        h = 1.0 if self.affine else 1e-7
        p0 = np.sum(self.log_rates(T_rr, T_rr + D_t, T_rr + D_z, gamma), axis=-2)
        p1 = np.sum(self.log_rates(T_rr + h, T_rr + h + D_t, T_rr + h + D_z, gamma), axis=-2)
        kappa = (p1 - p0) / h
        return kappa, p0 - kappa * T_rr


def _rate() -> Any:
    return law_parameter(unit="MPa-1 day-1", low=0.0)


@dataclass(frozen=True)
class MechanosensitiveGrowth(GrowthLaw):
    r"""Stress-driven growth towards the intact state T* = diag(T_res, T_res, 0) (Eq 24).

    .. math:: \dot\gamma_r = k(T_{rr}-T_{res})\gamma_r,\quad
              \dot\gamma_\theta = m(T_{\theta\theta}-T_{res})\gamma_\theta,\quad
              \dot\gamma_z = n\,T_{zz}\gamma_z

    ``k``, ``m``, ``n`` [MPa-1 day-1]; ``T_res`` [MPa] (chosen by the parameters: the
    residual tension of the reference state).
    """

    k: float = _rate()
    m: float = _rate()
    n: float = _rate()
    T_res: float = law_parameter(unit="MPa")

    def log_rates(self, T_rr: Any, T_tt: Any, T_zz: Any, gamma: Any) -> Any:
        return np.stack(
            [self.k * (T_rr - self.T_res), self.m * (T_tt - self.T_res), self.n * T_zz], axis=-2
        )


@dataclass(frozen=True)
class BasalGrowth(MechanosensitiveGrowth):
    """Eq 24 plus stress-independent (basal) rates per direction, ``b_r``, ``b_theta``,
    ``b_z`` [1/day] (parameters ``basal_r``, ``basal_theta``, ``basal_z``).

    The paper (Sec 4) names basal growth as an extension; zero rates are Eq 24.
    """

    b_r: float = law_parameter(0.0, unit="day-1", parameter="basal_r")
    b_theta: float = law_parameter(0.0, unit="day-1", parameter="basal_theta")
    b_z: float = law_parameter(0.0, unit="day-1", parameter="basal_z")

    def log_rates(self, T_rr: Any, T_tt: Any, T_zz: Any, gamma: Any) -> Any:
        basal = np.array([self.b_r, self.b_theta, self.b_z])[:, None]
        return super().log_rates(T_rr, T_tt, T_zz, gamma) + basal


@dataclass(frozen=True)
class SaturatingGrowth(MechanosensitiveGrowth):
    r"""Eq 24 with a bounded stress response: each stress difference ``s`` of Eq 24
    enters as :math:`T_s \tanh(s / T_s)`.

    ``T_s`` [MPa] (parameter ``T_sat``) is the stress at which the response saturates;
    the rates are bounded by k T_s, m T_s and n T_s, and T_s -> infinity is Eq 24. The
    rates are not affine in the stress (the kernel couples growth and drag by Newton
    iterations).
    """

    affine: ClassVar[bool] = False
    T_s: float = law_parameter(1.0, unit="MPa", low=0.0, low_open=True, parameter="T_sat")

    def log_rates(self, T_rr: Any, T_tt: Any, T_zz: Any, gamma: Any) -> Any:
        s = self.T_s
        return np.stack([self.k * s * tanh((T_rr - self.T_res) / s),
                         self.m * s * tanh((T_tt - self.T_res) / s),
                         self.n * s * tanh(T_zz / s)], axis=-2)


#: The growth laws the option ``growth`` chooses, by name.
GROWTH_LAWS: dict[str, type[GrowthLaw]] = {
    "mechanosensitive": MechanosensitiveGrowth, "basal": BasalGrowth,
    "saturating": SaturatingGrowth,
}


def growth_from_parameters(params: Parameters, T_res: float) -> GrowthLaw:
    """The growth law selected by the option ``growth``, from its parameters, with the
    residual tension ``T_res`` [MPa] of the reference state."""
    return law_from_parameters(GROWTH_LAWS[params.growth], params,  # type: ignore[no-any-return]
                               T_res=T_res)
