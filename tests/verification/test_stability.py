"""The stability analysis (morphowound.wrinkling) against independent solutions.

* The incremental moduli of every law against moduli derived by hand (roundoff).
* The finite-element margin's zero against an independent shooting solution of the
  strong form of the incremental equations: equilibrium div(P') = 0 in polar components
  and the traction conditions P'n + kappa T_rr L^T n = 0 (kappa = 1 follower, 0 dead), a
  different derivation from the energy the library discretises, with the state's fields
  written in closed form (the ungrown annulus) and T_rr integrated beside the increment.
* The short-wave limit against the half-space surface-instability condition at the edge's
  stretches and load: Biot's 0.2956 for neo-Hookean with the traction off, the dead-load
  criterion with a loaded edge, and a Fung law's own criterion computed here by hand.
* Convergence under mesh refinement with its observed order, and the recoiled state.

Tolerances are set from the convergence study of ``test_margin_converges_at_fourth_order``:
at the default density the margin's discretisation error is below 1e-5 for n <= 120
(measured 4e-4 at density 0.5, falling 16-fold per doubling).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import morphowound as mw
from morphowound.grid import Grid
from morphowound.lawgen import law_parameter
from morphowound.materials import Fung, Gent, MooneyRivlin, NeoHookean, StrainEnergy
from morphowound.wrinkling import (
    AnnulusState,
    half_space_margin,
    incremental_moduli,
    state_margins,
)

MU = 0.2
NEO = NeoHookean(MU)
BIOT = float(min(r.real for r in np.roots([1, 1, 3, -1]) if abs(r.imag) < 1e-12 and r.real > 0))


# --------------------------------------------------------------------- states by hand
def grown_state(A0: float, B0: float, a: float, gr: float, gt: float, sigma_a: float,
                mu: float = MU, law: StrainEnergy | None = None,
                nodes: int = 48) -> AnnulusState:
    """An annulus of homogeneous growth (gamma_r, gamma_theta; gamma_z = lambda = 1) with
    wound radius ``a`` and inner radial stress ``sigma_a``: r^2 = a^2 + gr gt (R0^2 - A0^2)
    (Eq 11) and T_rr from the radial balance integrated from the edge (its outer value is
    the outer load)."""
    law = law or NeoHookean(mu)
    g = Grid(nodes, A0, B0, None)
    r = np.sqrt(a**2 + gr * gt * (g.R0**2 - A0**2))
    at = r / (gt * g.R0)
    ar = 1.0 / at
    d_t, _ = law.stress_differences(ar, at, np.ones_like(at))
    trr = sigma_a + g.cumulative((gr * gt * g.R0 / r) * d_t / r)
    one = np.ones_like(r)
    return AnnulusState(g, r, gr * one, gt * one, one, trr, 1.0, float(trr[0]),
                        float(trr[-1]))


def traction_free_radius(A0: float, B0: float, gr: float, gt: float, sigma_a: float = 0.0,
                         law: StrainEnergy | None = None) -> float:
    """The wound radius at which the outer edge is traction free."""
    return float(brentq(lambda a: grown_state(A0, B0, a, gr, gt, sigma_a, law=law).T_rr[-1],
                        0.05 * A0, 3.0 * A0, xtol=1e-13))


def edge_stretches(state: AnnulusState) -> tuple[float, float, float]:
    ar, at, _, trr = state.at(np.array([state.r[0]]))
    return float(ar[0]), float(at[0]), float(trr[0])


def shooting_determinant(A0: float, a: float, b: float, sigma_a: float, n: int,
                         kappa: float, gr: float = 1.0, gt: float = 1.0) -> float:
    """det of the outer traction conditions for the two solutions that meet the inner
    ones, for the neo-Hookean annulus of homogeneous growth (gr, gt; lambda = 1):
    R0^2 = A0^2 + (r^2 - a^2)/(gr gt), alpha_theta = r/(gt R0).

    Unknowns (U, V, S, Q) with u_r = U cos, u_theta = V sin, P'_rr = S cos,
    P'_theta r = Q sin; P' = A0:L + p L^T - p' I in polar components and
    div P' = 0; neo-Hookean moduli by hand (A_iiii = mu alpha_i^2, A_ijij = mu alpha_i^2,
    A_iijj = A_ijji = 0); T_rr integrated alongside (T_rr' = mu (at^2 - ar^2)/r).
    """
    def rhs(r: float, y: np.ndarray) -> list[float]:
        u, v, s, q, trr = y
        at = r / (gt * math.sqrt(A0**2 + (r**2 - a**2) / (gr * gt)))
        ar = 1.0 / at
        p = MU * ar**2 - trr
        arrrr, atttt, a1, a2, bp = MU * ar**2, MU * at**2, MU * ar**2, MU * at**2, p
        x = (n * u + v) / r
        e = (u + n * v) / r
        du = -e
        dv = (q + bp * x) / a1
        t = -a2 * x + bp * dv
        pp = (arrrr + p) * du - s
        th = (atttt + p) * e - pp
        return [du, dv, -(n * t + s - th) / r, (n * th - t - q) / r,
                MU * (at**2 - ar**2) / r]

    cols = []
    for u0, v0 in ((1.0, 0.0), (0.0, 1.0)):
        y0 = [u0, v0, kappa * sigma_a * (u0 + n * v0) / a,
              kappa * sigma_a * (n * u0 + v0) / a, sigma_a]
        sol = solve_ivp(rhs, (a, b), y0, method="DOP853", rtol=1e-11, atol=1e-14)
        u, v, s, q, sb = sol.y[:, -1]
        cols.append([s - kappa * sb * (u + n * v) / b, q - kappa * sb * (n * u + v) / b])
    return float(np.linalg.det(np.array(cols).T))


# ------------------------------------------------------------------ moduli by hand
def _invariant_moduli(w1: np.ndarray, w2: np.ndarray, w11: np.ndarray, ar: np.ndarray,
                      at: np.ndarray, az: np.ndarray) -> dict[str, np.ndarray]:
    """Moduli of a W(I1) (+ c2 (I2 - 3)) law by hand: P_i = 2 a_i^2 (W1 + W2 (I1 - a_i^2)),
    A_iijj = a_j dP_i/da_j - delta_ij P_i, D = 2 (W1 + az^2 W2)."""
    r2, t2, z2 = ar**2, at**2, az**2
    pr = 2 * r2 * (w1 + w2 * (t2 + z2))
    pt = 2 * t2 * (w1 + w2 * (r2 + z2))
    d = 2 * (w1 + z2 * w2)
    return {"P_r": pr, "P_t": pt,
            "A_rrrr": pr + 4 * r2**2 * w11, "A_tttt": pt + 4 * t2**2 * w11,
            "A_rrtt": 4 * r2 * t2 * (w11 + w2),
            "A_rtrt": r2 * d, "A_trtr": t2 * d, "A_rttr": r2 * d - pr}


@dataclass(frozen=True)
class Ogden3(StrainEnergy):
    """A user law by its principal terms: W = (mu/3)(ar^3 + at^3 + az^3 - 3)."""

    mu: float = law_parameter(0.2, unit="MPa", low=0.0, low_open=True)

    def principal_terms(self, ar, at, az):  # type: ignore[no-untyped-def]
        return self.mu * ar**3, self.mu * at**3, self.mu * az**3

    def energy(self, ar, at, az):  # type: ignore[no-untyped-def]
        return self.mu / 3 * (ar**3 + at**3 + az**3 - 3)


@pytest.mark.parametrize("name", ["neo", "mooney", "fung", "gent", "ogden"])
def test_moduli_are_derived_from_the_law(name: str) -> None:
    """Ogden's in-plane moduli from each law's one definition equal a hand derivation.
    Both are exact formulas: agreement to 1e-11 relative, or 1e-13 of the stresses' scale
    for a modulus that vanishes (roundoff)."""
    rng = np.random.default_rng(7)
    ar, at, az = (rng.uniform(0.6, 1.6, 30) for _ in range(3))
    ar[:5] = at[:5]  # equal in-plane stretches: the shear moduli by their limit
    z = np.zeros_like(ar)
    i1 = ar**2 + at**2 + az**2
    if name == "neo":
        law: StrainEnergy = NeoHookean(0.3)
        hand = _invariant_moduli(0.15 + z, z, z, ar, at, az)
    elif name == "mooney":
        law = MooneyRivlin(0.3, 0.05)
        hand = _invariant_moduli(0.1 + z, 0.05 + z, z, ar, at, az)
    elif name == "fung":
        law = Fung(0.3, 2.0)
        w1 = 0.15 * np.exp(2.0 * (i1 - 3))
        hand = _invariant_moduli(w1, z, 2.0 * w1, ar, at, az)
    elif name == "gent":
        law = Gent(0.3, 8.0)
        w1 = 0.15 * 8.0 / (8.0 - (i1 - 3))
        hand = _invariant_moduli(w1, z, w1 / (8.0 - (i1 - 3)), ar, at, az)
    else:  # a user law written by its principal terms: W = (mu/3) sum(a_i^3 - 1)
        law = Ogden3(0.3)
        pr, pt = 0.3 * ar**3, 0.3 * at**3
        d = 0.3 * (ar**2 + ar * at + at**2) / (ar + at)
        hand = {"P_r": pr, "P_t": pt, "A_rrrr": 2 * pr, "A_tttt": 2 * pt, "A_rrtt": z,
                "A_rtrt": ar**2 * d, "A_trtr": at**2 * d, "A_rttr": ar**2 * d - pr}
    got = incremental_moduli(law, ar, at, az)
    scale = float(np.max(np.abs(hand["P_r"])))  # a zero modulus is zero to roundoff of P
    for key, value in hand.items():
        np.testing.assert_allclose(got[key], value, rtol=1e-11, atol=1e-13 * scale,
                                   err_msg=key)


def test_half_space_function_is_biot_for_neo_hookean() -> None:
    """For neo-Hookean the function is zeta^3 + zeta^2 + 3 zeta - 1 (Biot's cubic, by hand
    from the secular equation with s1 = 1, s2 = zeta), whatever the follower load; its
    dead-load form is ((2 - tau)^2 zeta - (zeta^2 + 1 - tau)^2)/(1 - zeta),
    tau = T_rr/(mu ar^2). Exact formulas: 1e-9."""
    zeta = np.linspace(0.15, 0.95, 17)
    ar, at = 1 / np.sqrt(zeta), np.sqrt(zeta)
    cubic = zeta**3 + zeta**2 + 3 * zeta - 1
    for load in ("follower", "dead"):
        np.testing.assert_allclose(half_space_margin(NEO, ar, at, 1.0, 0.0, load), cubic,
                                   rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(half_space_margin(NEO, ar, at, 1.0, 0.3, "follower"), cubic,
                               rtol=1e-9, atol=1e-12)
    tau = 0.3 / (MU * ar**2)
    dead = ((2 - tau) ** 2 * zeta - (zeta**2 + 1 - tau) ** 2) / (1 - zeta)
    np.testing.assert_allclose(half_space_margin(NEO, ar, at, 1.0, 0.3, "dead"), dead,
                               rtol=1e-9, atol=1e-12)
    assert abs(BIOT - 0.295598) < 1e-6


# ------------------------------------------------------------------ annulus: exact
def test_stress_free_annulus_has_margin_one() -> None:
    """Stress free, the energy is its own reference: every eigenvalue is 1; the bisection
    of a fully degenerate pencil resolves it to roundoff times the conditioning (~1e-7)."""
    g = Grid(24, 4.0, 12.0, None)
    one = np.ones(24)
    st = AnnulusState(g, g.R0.copy(), one, one, one, 0 * one, 1.0, 0.0, 0.0)
    np.testing.assert_allclose(state_margins(st, NEO, [2, 3, 17, 64, 120]), 1.0, atol=1e-6)


def test_follower_loads_ignore_a_uniform_pressure() -> None:
    """Adding a uniform pressure to a state loaded by followers on both edges changes no
    increment (the pressure work is a null Lagrangian): margins equal to the solver's
    tolerance (1e-10; 1e-8 allowed for the assembly's roundoff)."""
    base = grown_state(4.0, 12.0, 2.6, 1.0, 1.0, 0.0)
    shifted = AnnulusState(base.grid, base.r, base.gamma_r, base.gamma_theta, base.gamma_z,
                           base.T_rr + 0.3, 1.0, base.inner + 0.3, base.outer + 0.3)
    modes = [2, 5, 40]
    np.testing.assert_allclose(state_margins(shifted, NEO, modes),
                               state_margins(base, NEO, modes), atol=1e-8)
    assert not np.allclose(state_margins(shifted, NEO, modes, load="dead"),
                           state_margins(base, NEO, modes, load="dead"), atol=1e-3)


@pytest.mark.parametrize(("sigma_a", "load", "n", "gr"), [
    (0.0, "follower", 2, 1.0), (0.2, "follower", 6, 1.0), (0.2, "dead", 3, 1.0),
    (0.0, "follower", 4, 1.6)])
def test_margin_zero_is_the_shooting_bifurcation(sigma_a: float, load: str, n: int,
                                                 gr: float) -> None:
    """The annulus (A0 = 4, B0 = 12), ungrown or with homogeneous radial growth gr, with its
    hole squeezed to radius a: the wound radius where mode n bifurcates, from the finite
    elements (root of the margin) and from shooting the strong form (a sign change of its
    determinant within 1e-5 mm of it).

    1e-5 mm: the FE margin's error at the default density is < 1e-6 here (convergence
    study) and d(margin)/da ~ 0.7 per mm, so the FE root is good to ~1e-6 mm; the
    shooting integrates at rtol 1e-11. Measured agreement: 1.4e-7 to 9.8e-7 mm, and
    1e-9 to 6e-9 mm at density 4 (the FE's own error, falling at fourth order).
    """
    A0, B0 = 4.0, 12.0

    def fe(a: float) -> float:
        return float(state_margins(grown_state(A0, B0, a, gr, 1.0, sigma_a), NEO, [n],
                                   load=load)[0])

    grid = np.linspace(1.0, 3.9, 12)
    values = [fe(a) for a in grid]
    k = max(i for i in range(11) if values[i] * values[i + 1] < 0)
    a_fe = brentq(fe, grid[k], grid[k + 1], xtol=1e-12)
    kappa = 1.0 if load == "follower" else 0.0
    dets = []
    for a in (a_fe - 1e-5, a_fe + 1e-5):
        st = grown_state(A0, B0, a, gr, 1.0, sigma_a)
        dets.append(shooting_determinant(A0, a, float(st.r[-1]), sigma_a, n, kappa, gr))
    assert dets[0] * dets[1] < 0, (a_fe, dets)


# ------------------------------------------------------------------ short-wave limit
def _critical_growth(n: int, law: StrainEnergy, sigma_a: float, load: str,
                     bracket: tuple[float, float]) -> AnnulusState:
    """The homogeneous radial growth gamma_r at which mode n bifurcates (A0 = 4, B0 = 12,
    gamma_theta = 1, outer edge traction free, inner radial stress sigma_a)."""
    A0, B0 = 4.0, 12.0

    def state(gr: float) -> AnnulusState:
        return grown_state(A0, B0, traction_free_radius(A0, B0, gr, 1.0, sigma_a, law), gr,
                           1.0, sigma_a, law=law)

    gr = brentq(lambda g: float(state_margins(state(g), law, [n], load=load)[0]), *bracket,
                xtol=1e-10)
    return state(gr)


def _extrapolate(ns: list[int], values: list[float]) -> tuple[float, float]:
    """Richardson in 1/n from the last two values, with the change from the last pair
    before them as its error estimate."""
    e2 = 2 * values[-1] - values[-2]
    e1 = 2 * values[-2] - values[-3]
    return e2, abs(e2 - e1)


def test_short_wave_limit_is_biot_with_the_traction_off() -> None:
    """Radial growth closes a traction-free annulus and compresses its edge: as n grows,
    the edge's stretch ratio at the onset of mode n tends to Biot's 0.29560 (the
    half-space criterion: the edge's curvature and the stress gradient act at O(1/n)).

    Measured: the ratio at onset approaches 0.2956 like C/n; its Richardson extrapolation
    must fall within 3 times its own change (last two extrapolations) plus 2e-4 of Biot.
    """
    ns = [40, 80, 160]
    ratios = []
    for n in ns:
        st = _critical_growth(n, NEO, 0.0, "follower", (1.2, 12.0))
        ar, at, _ = edge_stretches(st)
        ratios.append(at / ar)
    assert all(r > BIOT for r in ratios) or all(r < BIOT for r in ratios)
    assert abs(ratios[-1] - BIOT) < abs(ratios[0] - BIOT)
    limit, err = _extrapolate(ns, ratios)
    assert abs(limit - BIOT) < 3 * err + 2e-4, (ratios, limit, err)


def test_short_wave_limit_with_a_dead_loaded_edge() -> None:
    """A dead radial tension of 0.05 MPa on the edge moves the criterion; as n grows the
    annulus bifurcates where the dead-load half-space function (by hand:
    (2 - tau)^2 zeta - (zeta^2 + 1 - tau)^2, tau = T_rr/(mu ar^2)) vanishes at the edge.
    Tolerance: 3 times the change of the Richardson extrapolation, plus 2e-3."""
    ns = [40, 80, 160]
    values = []
    for n in ns:
        st = _critical_growth(n, NEO, 0.05, "dead", (1.2, 30.0))
        ar, at, trr = edge_stretches(st)
        zeta, tau = at / ar, trr / (MU * ar**2)
        values.append(((2 - tau) ** 2 * zeta - (zeta**2 + 1 - tau) ** 2) / (1 - zeta))
    limit, err = _extrapolate(ns, values)
    assert abs(values[-1]) < abs(values[0])
    assert abs(limit) < 3 * err + 2e-3, (values, limit, err)


def test_short_wave_limit_for_a_fung_law() -> None:
    """For Fung (b = 0.1) the limit is the law's own half-space criterion (ratio 0.2489),
    computed here from moduli by hand and the secular equation solved by numpy's
    polynomial roots, not Biot's value. Tolerance as for Biot's test. (Stiffer Fung laws,
    b >= 0.5, have no surface instability at all in plane strain.)"""
    b = 0.1
    law = Fung(MU, b)

    def criterion(zeta: float) -> float:  # traction free, plane strain, az = 1
        ar, at = 1 / math.sqrt(zeta), math.sqrt(zeta)
        w1 = 0.5 * MU * math.exp(b * (ar**2 + at**2 - 2))
        m = _invariant_moduli(np.array(w1), np.array(0.0), np.array(b * w1),
                              np.array(ar), np.array(at), np.array(1.0))
        alpha, gamma = float(m["A_trtr"]), float(m["A_rtrt"])
        beta = 0.5 * float(m["A_rrrr"] + m["A_tttt"] - 2 * m["A_rrtt"] - 2 * m["A_rttr"])
        s2 = np.roots([gamma, -2 * beta, alpha])  # gamma s^4 - 2 beta s^2 + alpha = 0
        s = np.sqrt(s2.astype(complex))
        s = np.where(s.real < 0, -s, s)
        f = lambda x: (gamma * x**2 + gamma) ** 2  # noqa: E731
        return float(((f(s[0]) * s[1] - f(s[1]) * s[0]) / (s[0] - s[1])).real)

    zeta_c = brentq(criterion, 0.2, 0.9, xtol=1e-13)
    assert abs(zeta_c - BIOT) > 0.02  # the stiffening moves the criterion
    ns = [40, 80, 160]
    ratios = []
    for n in ns:
        st = _critical_growth(n, law, 0.0, "follower", (1.2, 12.0))
        ar, at, _ = edge_stretches(st)
        ratios.append(at / ar)
    limit, err = _extrapolate(ns, ratios)
    assert abs(limit - zeta_c) < 3 * err + 2e-4, (ratios, limit, zeta_c)
    # and the library's half-space function vanishes there
    assert abs(float(half_space_margin(law, 1 / math.sqrt(zeta_c), math.sqrt(zeta_c),
                                       1.0))) < 1e-8


# ------------------------------------------------------------------ runs
@pytest.fixture(scope="module")
def run_f04() -> mw.Result:
    """Healing at f = 0.4 MPa/mm (twice Table 1), outputs every 0.25 day to day 12."""
    return mw.simulate(mw.parameters(f=0.4), until=12.0, times=np.arange(0.0, 12.01, 0.25))


def _state_at(result: mw.Result, t: float) -> AnnulusState:
    mod = sys.modules["morphowound.wrinkling"]
    ds = result.to_xarray()
    i = int(np.argmin(np.abs(ds.time.values - t)))
    return mod._state(ds, i, mod._grids(ds))  # type: ignore[no-any-return]


def test_margin_converges_at_fourth_order(run_f04: mw.Result) -> None:
    """Near onset (day 6.75 at f = 0.4), the margin of modes 2, 10 and 120 under mesh
    refinement (density 0.5, 1, 2, against density 8): cubic Hermite elements give an
    eigenvalue error O(h^4). Measured for n = 120: 1.9e-4, 1.3e-5, 8.1e-7 (order 3.9, 4.0);
    n = 10: 1.2e-5, 8.2e-7 then the roundoff floor (~1e-7: a mesh refined further for a
    low mode loses digits, entries ~h^-3 cancel); n = 2 at that floor throughout.
    Asserted: order >= 3.5 for n = 120 and n = 10 where the error is above 1e-7, and
    error below 2e-5 at the default density for every mode."""
    st = _state_at(run_f04, 6.75)
    modes = [2, 10, 120]
    ref = state_margins(st, NEO, modes, density=8)
    errs = np.array([np.abs(state_margins(st, NEO, modes, density=d) - ref)
                     for d in (0.5, 1, 2)])
    assert np.all(errs[1] < 2e-5), errs
    order = np.log2(errs[:-1] / errs[1:])
    assert np.all(order[:, 2] >= 3.5), (errs, order)
    assert order[0, 1] >= 3.5, (errs, order)


def test_onset_time_converges(run_f04: mw.Result) -> None:
    """The onset time (first zero of the margin, by the cubic through the outputs around
    it) under mesh refinement: changes fall with observed order >= 3 and are below 1e-4
    day at the default density (where n = 2 goes first at f = 0.4, ~day 6.9)."""
    onsets = [float(mw.stability(run_f04, "2:40", density=d)["onset_time"])
              for d in (0.5, 1, 2, 4)]
    diffs = np.abs(np.diff(onsets))
    assert np.all(np.isfinite(onsets))
    assert abs(onsets[1] - onsets[-1]) < 1e-4, onsets
    assert diffs[0] / max(diffs[1], 1e-12) > 2**3 or diffs[1] < 1e-7, onsets


def test_short_wave_limit_along_a_healing_run(run_f04: mw.Result) -> None:
    """Along healing at f = 0.4 the edge compression passes Biot's ratio (the half-space
    function at the edge crosses zero, follower load): the zero of mode n's margin
    approaches that time as n grows (monotonically), within 3 times the Richardson
    estimate plus 0.05 day of it."""
    st = mw.stability(run_f04, [40, 80, 160])
    t = st.time.values
    half = st["half_space"].values
    k = int(np.nonzero((half[:-1] > 0) & (half[1:] <= 0))[0][0])
    t_half = float(np.interp(0.0, [half[k + 1], half[k]], [t[k + 1], t[k]]))
    crossings = []
    for n in (40, 80, 160):
        y = st["margin"].sel(mode=n).values
        j = int(np.nonzero((y[:-1] > 0) & (y[1:] <= 0))[0][0])
        crossings.append(float(np.interp(0.0, [y[j + 1], y[j]], [t[j + 1], t[j]])))
    assert abs(crossings[-1] - t_half) < abs(crossings[0] - t_half)
    limit, err = _extrapolate([40, 80, 160], crossings)
    assert abs(limit - t_half) < 3 * err + 0.05, (crossings, limit, t_half)
    ratio = st["edge_stretch_ratio"].values
    assert float(np.interp(t_half, t, ratio)) == pytest.approx(BIOT, abs=2e-3)
    # dead loads: the loaded-surface criterion is never met on this run, and the short
    # waves stay stable with it
    dead = mw.stability(run_f04, [160], load="dead")
    assert np.all(dead["half_space"].values[1:] > 0)
    assert np.all(dead["margin"].values > 0)


def test_recoiled_state_is_stable(run_f04: mw.Result) -> None:
    """Between the cut and the contraction's onset (days 0.25-2) the edge's hoop stress is
    tensile and every mode 2 ... 120 is stable with a margin near that of the
    stress-free annulus (> 0.9)."""
    st = mw.stability(run_f04, "2:120")
    early = st.sel(time=slice(0.25, 2.0))
    assert np.all(early["margin"].values > 0.9)
    ds = run_f04.to_xarray().sel(time=slice(0.25, 2.0))
    assert np.all(ds["T_tt"].values[:, 0] > 0)
