r"""Strain-energy functions: principal terms against the energy, and small-strain limits.

The stress of an incompressible isotropic law is :math:`T_{ii} = \alpha_i W_i - p` (Eq 9), so
the only constitutive content is the three products :math:`\alpha_i\,\partial W/\partial\alpha_i`.
They are checked here against central finite differences of ``energy`` (the energy is a
function of three independent stretches; incompressibility is imposed by ``p``, not by W).
"""

from __future__ import annotations

import numpy as np
import pytest

from morphowound import parameters
from morphowound.materials import (
    MATERIALS,
    Fung,
    Gent,
    MooneyRivlin,
    NeoHookean,
    StrainEnergy,
    material_from_parameters,
)

MU = 0.2  # MPa, Table 1

LAWS = [
    NeoHookean(MU),
    MooneyRivlin(MU, 0.0),
    MooneyRivlin(MU, 0.03),
    MooneyRivlin(MU, MU / 2),  # c1 = 0: the pure "I2" law
    NeoHookean(20.0),  # top of the literature range of mu
    MooneyRivlin(0.006, 0.002),  # bottom of it
]
IDS = ["nh", "mr-c2=0", "mr-c2=0.03", "mr-c1=0", "nh-mu=20", "mr-mu=0.006"]


def _stretches(rng: np.random.Generator, n: int = 200) -> tuple[np.ndarray, ...]:
    """Random elastic stretches in [0.4, 2.5], incompressible or not (W is defined for any)."""
    ar, at, az = rng.uniform(0.4, 2.5, size=(3, n))
    return ar, at, az


def _incompressible(rng: np.random.Generator, n: int = 200) -> tuple[np.ndarray, ...]:
    ar, at = rng.uniform(0.4, 2.5, size=(2, n))
    return ar, at, 1.0 / (ar * at)


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_principal_terms_match_finite_differences_of_energy(law: StrainEnergy, rng) -> None:
    stretches = _stretches(rng)
    terms = law.principal_terms(*stretches)
    for i in range(3):
        x = stretches[i]
        h = 1e-6 * x  # relative step
        plus = list(stretches)
        minus = list(stretches)
        plus[i] = x + h
        minus[i] = x - h
        fd = x * (law.energy(*plus) - law.energy(*minus)) / (2 * h)
        # Central differences: truncation O(h^2 W''') ~ 1e-12 * mu (W is a quartic in the
        # stretches with O(mu) coefficients, stretches <= 2.5), round-off ~ eps * W / h
        # ~ 1e-16 * 30 mu / 1e-6 ~ 3e-9 mu. 1e-7 * mu * (1 + x^4) covers both with margin
        # and is still ~1e6 times smaller than a wrong coefficient (e.g. a missing factor 2).
        scale = law.mu * (1.0 + np.max(np.abs(stretches), axis=0) ** 4)
        np.testing.assert_array_less(np.abs(fd - terms[i]), 1e-7 * scale)


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_energy_vanishes_at_identity_and_is_nonnegative(law: StrainEnergy, rng) -> None:
    one = np.ones(1)
    # W(I) = 0 exactly up to round-off in c1 (I1 - 3) with I1 = 3.
    assert abs(float(law.energy(one, one, one)[0])) <= 1e-15 * law.mu
    w = law.energy(*_incompressible(rng))
    assert np.all(w >= -1e-15 * law.mu)


@pytest.mark.parametrize("law", LAWS, ids=IDS)
def test_stress_differences_consistent_with_principal_terms(law: StrainEnergy, rng) -> None:
    stretches = _incompressible(rng)
    wr, wt, wz = law.principal_terms(*stretches)
    d_t, d_z = law.stress_differences(*stretches)
    # Same arithmetic up to reordering: round-off of terms of size mu * alpha^4 <= 40 mu.
    np.testing.assert_allclose(d_t, wt - wr, rtol=0, atol=1e-13 * law.mu * 40)
    np.testing.assert_allclose(d_z, wz - wr, rtol=0, atol=1e-13 * law.mu * 40)


def test_neo_hookean_closed_form(rng) -> None:
    ar, at, az = _incompressible(rng)
    law = NeoHookean(MU)
    d_t, d_z = law.stress_differences(ar, at, az)
    # docs/model.md §2: T_thth - T_rr = mu (alpha_th^2 - alpha_r^2),
    #          T_zz - T_rr = mu (alpha_z^2 - alpha_r^2).
    np.testing.assert_allclose(d_t, MU * (at**2 - ar**2), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(d_z, MU * (az**2 - ar**2), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(
        law.energy(ar, at, az), 0.5 * MU * (ar**2 + at**2 + az**2 - 3), rtol=1e-14, atol=1e-16
    )


def test_mooney_rivlin_with_c2_zero_is_neo_hookean(rng) -> None:
    nh, mr = NeoHookean(MU), MooneyRivlin(MU, 0.0)
    for stretches in (_stretches(rng), _incompressible(rng)):
        # Round-off only: the MR expressions reduce term by term (2 c1 = mu exactly in binary
        # for c1 = mu/2), so a few ulps of quantities of size mu * alpha^2 <= 7 mu.
        tol = dict(rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(mr.energy(*stretches), nh.energy(*stretches), **tol)
        terms = zip(mr.principal_terms(*stretches), nh.principal_terms(*stretches), strict=True)
        for a, b in terms:
            np.testing.assert_allclose(a, b, **tol)
        pairs = zip(mr.stress_differences(*stretches), nh.stress_differences(*stretches),
                    strict=True)
        for a, b in pairs:
            np.testing.assert_allclose(a, b, **tol)


@pytest.mark.parametrize("c2", [0.0, 0.02, 0.05, 0.099, 0.1])
def test_mooney_rivlin_small_strain_shear_modulus_is_mu(c2: float) -> None:
    law = MooneyRivlin(MU, c2)
    assert law.c1 == pytest.approx(MU / 2 - c2, abs=1e-17)
    eps = 1e-5
    # Uniaxial incompressible stretch alpha = (e^{-e/2}, e^{e}, e^{-e/2}): linear elasticity
    # gives T_thth - T_rr = 3 mu e (Young's modulus 3 mu) and T_zz - T_rr = 0.
    # Central difference in e: truncation O(e^2) ~ 1e-10 relative, round-off eps_mach/e ~ 1e-11.
    def d_t(e: float) -> float:
        a = np.array([np.exp(-e / 2)]), np.array([np.exp(e)]), np.array([np.exp(-e / 2)])
        return float(law.stress_differences(*a)[0][0])

    modulus = (d_t(eps) - d_t(-eps)) / (2 * eps) / 3
    assert modulus == pytest.approx(MU, rel=1e-8)

    # Simple (pure) shear in the r-z plane: alpha = (e^{-e}, 1, e^{e}); T_zz - T_rr = 4 mu e.
    def d_z(e: float) -> float:
        a = np.array([np.exp(-e)]), np.array([1.0]), np.array([np.exp(e)])
        return float(law.stress_differences(*a)[1][0])

    assert (d_z(eps) - d_z(-eps)) / (2 * eps) / 4 == pytest.approx(MU, rel=1e-8)


def test_mooney_rivlin_differs_from_neo_hookean_at_finite_strain() -> None:
    # Guards against a law that ignores c2: at 50 % stretch the two must differ.
    a = np.array([1 / np.sqrt(1.5)]), np.array([1.5]), np.array([1 / np.sqrt(1.5)])
    nh = NeoHookean(MU).stress_differences(*a)[0][0]
    mr = MooneyRivlin(MU, 0.05).stress_differences(*a)[0][0]
    assert abs(mr - nh) > 1e-3 * MU


def test_stress_free_at_identity() -> None:
    one = np.ones(3)
    for law in LAWS:
        d_t, d_z = law.stress_differences(one, one, one)
        assert np.all(np.abs(d_t) <= 1e-15) and np.all(np.abs(d_z) <= 1e-15)


def test_broadcasts_over_leading_axes(rng) -> None:
    ar, at = rng.uniform(0.5, 2, size=(2, 4, 7))
    az = 1 / (ar * at)
    for law in LAWS:
        d_t, d_z = law.stress_differences(ar, at, az)
        assert d_t.shape == d_z.shape == (4, 7)
        np.testing.assert_array_equal(d_t[2], law.stress_differences(ar[2], at[2], az[2])[0])


def test_material_from_parameters() -> None:
    assert material_from_parameters(parameters()) == NeoHookean(0.2)
    p = parameters(material="mooney_rivlin", c2=0.04, mu=0.3)
    assert material_from_parameters(p) == MooneyRivlin(0.3, 0.04)
    assert set(MATERIALS) == {"neo_hookean", "mooney_rivlin", "gent", "fung"}
    assert material_from_parameters(parameters(material="fung", fung_b=1.5)) == Fung(0.2, 1.5)
    assert material_from_parameters(parameters(material="gent", gent_Jm=4.0)) == Gent(0.2, 4.0)
