"""Change the model: a Gent strain energy and a growth law with a basal radial rate.

Both are small classes that fit the interfaces of `morphowound.materials` and
`morphowound.growth`; `simulate` takes them as arguments.

    python examples/custom_laws.py
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import morphowound as mw
from morphowound.growth import MechanosensitiveGrowth
from morphowound.materials import StrainEnergy


@dataclass(frozen=True)
class Gent(StrainEnergy):
    """W = -(mu J_m / 2) ln(1 - (I1 - 3)/J_m): stiffens as I1 - 3 approaches J_m.

    ``mu`` [MPa], ``J_m`` [-]. J_m -> infinity is the neo-Hookean law.
    """

    mu: float
    J_m: float

    def energy(self, ar, at, az):  # type: ignore[no-untyped-def]
        i1 = ar**2 + at**2 + az**2
        return -0.5 * self.mu * self.J_m * np.log(1.0 - (i1 - 3.0) / self.J_m)

    def principal_terms(self, ar, at, az):  # type: ignore[no-untyped-def]
        i1 = ar**2 + at**2 + az**2
        factor = self.mu / (1.0 - (i1 - 3.0) / self.J_m)
        return factor * ar**2, factor * at**2, factor * az**2


@dataclass(frozen=True)
class BasalRadialGrowth(MechanosensitiveGrowth):
    """Eq 24 plus a stress-independent radial growth rate ``basal`` [1/day]."""

    basal: float = 0.0

    def log_rates(self, T_rr, T_tt, T_zz, gamma):  # type: ignore[no-untyped-def]
        rates = super().log_rates(T_rr, T_tt, T_zz, gamma)
        rates[..., 0, :] += self.basal
        return rates

    def volumetric_linearisation(self, T_rr, D_t, D_z, gamma):  # type: ignore[no-untyped-def]
        kappa, s0 = super().volumetric_linearisation(T_rr, D_t, D_z, gamma)
        return kappa, s0 + self.basal


def main(until: float = 25.0) -> dict[str, float]:
    p = mw.parameters()
    times = [until]
    out = {"neo-Hookean": mw.simulate(p, times=times).wound_radius[-1]}
    for jm in (1e6, 5.0):
        out[f"Gent J_m={jm:g}"] = mw.simulate(p, times=times,
                                              material=Gent(p.mu, jm)).wound_radius[-1]
    t_res = mw.solve_reference_state(p).T_res
    law = BasalRadialGrowth(p.k, p.m, p.n, t_res, basal=0.005)
    out["basal radial growth 0.005/day"] = mw.simulate(p, times=times,
                                                       growth=law).wound_radius[-1]
    for name, a in out.items():
        print(f"{name:32s} a({until:g}) = {a:.5f} mm")
    return out


if __name__ == "__main__":
    main()
