"""The typos of the paper's Sec 2.6-2.7 (docs/model.md §5, §6, §13), each pinned independently.

Each test shows both sides: the corrected formula agrees with direct numerical
integration of the balance law, and the printed one does not.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import morphowound as mw
from morphowound import closed_forms as cf

ODE = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-13}


@pytest.fixture(scope="module")
def fig5_state():
    """Reference state at the defaults and lambda from N_z = 0 for a_c = 1.8 mm, mu = 0.2."""
    ref = mw.solve_reference_state(mw.parameters())
    a_c, mu = 1.8, 0.2

    def axial(lam: float) -> float:
        edge = cf.contraction_alone_inner_stress(ref.A0, ref.B0, a_c, lam, mu, ref.T_res)
        return float(cf.ungrown_axial_load(ref.A0, ref.B0, a_c, lam, mu, edge))

    lam = brentq(axial, 0.5, 1.5, xtol=1e-15)
    return ref, a_c, mu, lam


def test_eq21_bracket_misplaced(fig5_state):
    """Eq 21 as printed gives about -3.6 MPa; corrected, 0.598 MPa (docs/model.md §14).

    The integration starts from each candidate edge stress; only the corrected one
    reaches T_res at the outer edge.
    """
    ref, a_c, mu, lam = fig5_state
    corrected = float(cf.contraction_alone_inner_stress(ref.A0, ref.B0, a_c, lam, mu, ref.T_res))
    printed = float(
        cf.contraction_alone_inner_stress_as_printed(ref.A0, ref.B0, a_c, lam, mu, ref.T_res)
    )
    # docs/model.md §14 quotes "about 0.598" and §13 "about -3.6": half a unit in the last digit
    assert corrected == pytest.approx(0.598, abs=5e-4)
    assert printed == pytest.approx(-3.6, abs=0.05)

    r_b = float(cf.ungrown_radius(ref.B0, ref.A0, a_c, lam))

    def outer_stress(edge: float) -> float:
        def rhs(r, t):
            R0 = np.sqrt(ref.A0**2 + lam * (r**2 - a_c**2))
            return [mu * (r**2 / R0**2 - R0**2 / (lam * r) ** 2) / r]

        return float(solve_ivp(rhs, (a_c, r_b), [edge], **ODE).y[0, -1])

    assert abs(outer_stress(corrected) - ref.T_res) < 1e-10
    assert abs(outer_stress(printed) - ref.T_res) > 4.0
    # the printed form is also dimensionally inconsistent: its last term does not scale with mu
    doubled = cf.contraction_alone_inner_stress_as_printed(
        ref.A0, ref.B0, a_c, lam, 2 * mu, 2 * ref.T_res
    )
    assert abs(doubled - 2 * printed) > 1.0
    assert cf.contraction_alone_inner_stress(
        ref.A0, ref.B0, a_c, lam, 2 * mu, 2 * ref.T_res
    ) == pytest.approx(2 * corrected, rel=1e-13)


def _outer_stress_eq22b(a, gr, gt, A0, B0, mu, *, printed):
    """T_rr(B0) from Eq 22b, T_rr(A0) = 0: second term gamma_theta^2 (corrected) or gamma_r^2."""

    def rhs(R0, t):
        r2 = a**2 + gr * gt * (R0**2 - A0**2)
        second = (gr if printed else gt) ** 2 * R0**2 / r2
        return [mu * gr * gt * R0 / r2 * (r2 / (gt**2 * R0**2) - second)]

    return float(solve_ivp(rhs, (A0, B0), [0.0], **ODE).y[0, -1])


@pytest.mark.parametrize(("gr", "gt"), [(1.6, 0.95), (0.8, 1.25)])
def test_eq22b_gamma_r_squared_should_be_gamma_theta_squared(gr, gt):
    """Eq 23 is the exact integral of Eq 22b with gamma_theta^2, not with the printed gamma_r^2."""
    A0, B0, mu = 4.0, 5.0, 0.2
    for a in (2.5, 3.5036, 4.5):
        eq23 = mu * float(cf.homogeneous_growth_residual(a, gr, gt, A0, B0))
        assert abs(eq23 - _outer_stress_eq22b(a, gr, gt, A0, B0, mu, printed=False)) < 1e-10
        assert abs(eq23 - _outer_stress_eq22b(a, gr, gt, A0, B0, mu, printed=True)) > 1e-3
    # and the wound radius of Eq 23 is that of the corrected form only
    a23 = float(cf.homogeneous_growth_inner_radius(gr, gt, A0, B0))

    def printed_root(a: float) -> float:
        return _outer_stress_eq22b(a, gr, gt, A0, B0, mu, printed=True)

    a_printed = brentq(printed_root, 0.5, 20.0, xtol=1e-13)
    assert abs(_outer_stress_eq22b(a23, gr, gt, A0, B0, mu, printed=False)) < 1e-10
    assert abs(a_printed - a23) > 0.05


def test_eq22b_typo_is_invisible_for_isotropic_growth():
    """With gamma_r = gamma_theta both readings coincide: the typo only shows under anisotropy."""
    A0, B0, mu, g = 4.0, 5.0, 0.2, 1.3
    a = 4.7
    corrected = _outer_stress_eq22b(a, g, g, A0, B0, mu, printed=False)
    printed = _outer_stress_eq22b(a, g, g, A0, B0, mu, printed=True)
    assert abs(corrected - printed) < 1e-12
