r"""Closed-form results of the paper for the neo-Hookean dermis (Secs 2.3-2.7, 3.5.2).

Pure NumPy functions (array arguments broadcast) for the special cases of [1]_ in
which the balance law

.. math:: \frac{\partial T_{rr}}{\partial r} = \frac{T_{\theta\theta} - T_{rr}}{r}

(Eq 11) integrates exactly:

* the intact skin S1 (Eq 16) and the recoiled annulus S2 (Eqs 17-20);
* any ungrown annulus with a prescribed inner radius and axial stretch, in
  particular contraction alone (Eq 21, in its corrected form, and as printed);
* homogeneous planar growth (Eqs 22-23, with the corrected Eq 22b);
* the growth profile of the remodelled steady state (Eqs 36-37).

Conventions: lengths [mm], stresses [MPa], forces [N]. Every stress is for the
neo-Hookean law :math:`W = (\mu/2)(\alpha_r^2+\alpha_\theta^2+\alpha_z^2-3)`
(Eq 8). Dimensionless residuals (Eqs 20, 23) are stresses divided by
:math:`\mu`, as the paper writes them.

The derivations that the paper leaves out (the general ungrown stress of
which Eq 18 and Eq 21 are instances, and the closed form of the axial load of
Eq 19) are given in the Notes of each function and verified against direct
numerical integration in ``tests/verification/test_closed_forms.py``.

References
----------
.. [1] L. G. Bowden, H. M. Byrne, P. K. Maini and D. E. Moulton, "A morphoelastic
   model for dermal wound closure," *Biomech. Model. Mechanobiol.*, vol. 15,
   pp. 663-681, 2016. doi:10.1007/s10237-015-0716-7
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .errors import ParameterError

__all__ = [
    "contraction_alone_inner_stress",
    "contraction_alone_inner_stress_as_printed",
    "contraction_alone_profiles",
    "homogeneous_growth_inner_radius",
    "homogeneous_growth_outer_radius",
    "homogeneous_growth_outer_residual",
    "homogeneous_growth_profiles",
    "homogeneous_growth_residual",
    "intact_residual_stress",
    "recoil_residual",
    "remodelled_axial_growth",
    "remodelled_axial_growth_cardano",
    "remodelled_growth",
    "ungrown_axial_load",
    "ungrown_radial_stress",
    "ungrown_radius",
    "ungrown_stress_profiles",
]

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike


# --------------------------------------------------------------------------- checks


def _positive(name: str, value: ArrayLike) -> Array:
    """``value`` as a float array, every element finite and > 0, else ParameterError."""
    x = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(x <= 0.0):
        raise ParameterError(f"{name} = {value!r} must be finite and > 0 (valid range (0, inf))")
    return x


def _finite(name: str, value: ArrayLike) -> Array:
    x = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ParameterError(f"{name} = {value!r} must be finite (valid range (-inf, inf))")
    return x


def _annulus(A0: ArrayLike, B0: ArrayLike) -> tuple[Array, Array]:
    a0, b0 = _positive("A0", A0), _positive("B0", B0)
    if np.any(b0 <= a0):
        raise ParameterError(f"B0 = {B0!r} mm must exceed A0 = {A0!r} mm (valid range (A0, inf))")
    return a0, b0


# --------------------------------------------------------------------------- S1, S2


def intact_residual_stress(stretch: ArrayLike, mu: ArrayLike) -> Array:
    r"""Residual tension of the intact skin S1 (Eq 16).

    Parameters
    ----------
    stretch : array_like
        In-plane stretch :math:`s = B/B_0` of S1 relative to the stress-free state. [-]
    mu : array_like
        Shear modulus. [MPa]

    Returns
    -------
    ndarray
        :math:`T_{res} = \mu\,(s^2 - s^{-4})` (Eq 16). [MPa]

    Notes
    -----
    S1 is the homogeneous stretch :math:`\alpha = (s, s, s^{-2})` (Eq 14) with
    :math:`T_{zz} = 0`, so :math:`T_{res} = T_{rr} - T_{zz} = \mu(s^2 - s^{-4})`;
    Eq 16 writes the same with :math:`s = B/B_0`.
    """
    s = _positive("stretch", stretch)
    return _positive("mu", mu) * (s**2 - s**-4)


def ungrown_radius(R0: ArrayLike, A0: ArrayLike, a: ArrayLike, lam: ArrayLike) -> Array:
    r"""Current radius of an ungrown annulus (Eq 17 with :math:`a_R \to a`).

    Parameters
    ----------
    R0 : array_like
        Reference (stress-free) radius. [mm]
    A0 : array_like
        Reference inner radius. [mm]
    a : array_like
        Current inner radius. [mm]
    lam : array_like
        Axial stretch relative to the stress-free state. [-]

    Returns
    -------
    ndarray
        :math:`r = \sqrt{a^2 + (R_0^2 - A_0^2)/\lambda}` (Eqs 4, 17). [mm]
    """
    R0, A0 = np.asarray(R0, dtype=float), _positive("A0", A0)
    a, lam = _positive("a", a), _positive("lam", lam)
    r2 = a**2 + (R0**2 - A0**2) / lam
    if np.any(r2 <= 0.0):
        raise ParameterError("R0 must satisfy a^2 + (R0^2 - A0^2)/lam > 0 (valid range R0 >= A0)")
    return np.sqrt(r2)


def ungrown_radial_stress(
    r: ArrayLike,
    A0: ArrayLike,
    a: ArrayLike,
    lam: ArrayLike,
    mu: ArrayLike,
    edge_stress: ArrayLike = 0.0,
) -> Array:
    r"""Radial stress in an ungrown annulus with inner radius ``a`` (Eq 18, generalised).

    Parameters
    ----------
    r : array_like
        Current radius, :math:`r \ge a`. [mm]
    A0 : array_like
        Reference inner radius. [mm]
    a : array_like
        Current inner radius (:math:`a_R` in Eq 18, :math:`a_c` in Eq 21). [mm]
    lam : array_like
        Axial stretch. [-]
    mu : array_like
        Shear modulus. [MPa]
    edge_stress : array_like, optional
        Radial stress at the inner edge, :math:`T_{rr}(a)` (0 in Eq 18). [MPa]

    Returns
    -------
    ndarray
        :math:`T_{rr}(r)`. [MPa]

    Notes
    -----
    With :math:`G = I`, :math:`R_0^2 = A_0^2 + \lambda (r^2 - a^2)`,
    :math:`\alpha_\theta = r/R_0`, :math:`\alpha_r = R_0/(\lambda r)`, the
    balance (Eq 11) in :math:`u = r^2` reads
    :math:`dT_{rr}/du = (\mu/2)[1/R_0^2 - R_0^2/(\lambda^2 u^2)]`, whose integral is

    .. math:: T_{rr} = T_{rr}(a) + \frac{\mu}{2\lambda}\Big[\ln\frac{R_0^2}{A_0^2}
              - \ln\frac{r^2}{a^2} + \Big(\frac{A_0^2}{\lambda} - a^2\Big)
              \Big(\frac{1}{r^2} - \frac{1}{a^2}\Big)\Big].

    This is Eq 18 for :math:`a = a_R`, :math:`\lambda = \lambda_2`,
    :math:`T_{rr}(a) = 0`.
    """
    r, A0 = _positive("r", r), _positive("A0", A0)
    a, lam, mu = _positive("a", a), _positive("lam", lam), _positive("mu", mu)
    edge = _finite("edge_stress", edge_stress)
    R02 = A0**2 + lam * (r**2 - a**2)
    if np.any(R02 <= 0.0):
        raise ParameterError("r must satisfy A0^2 + lam (r^2 - a^2) > 0 (valid range r >= a)")
    bracket = (
        np.log(R02 / A0**2)
        - np.log(r**2 / a**2)
        + (A0**2 / lam - a**2) * (1.0 / r**2 - 1.0 / a**2)
    )
    return edge + mu / (2.0 * lam) * bracket


def ungrown_stress_profiles(
    R0: ArrayLike,
    A0: ArrayLike,
    a: ArrayLike,
    lam: ArrayLike,
    mu: ArrayLike,
    edge_stress: ArrayLike = 0.0,
) -> tuple[Array, Array, Array, Array]:
    r"""Radius and the three stresses of an ungrown annulus at reference radii ``R0``.

    Parameters
    ----------
    R0 : array_like
        Reference radius, :math:`R_0 \ge A_0`. [mm]
    A0, a : array_like
        Reference and current inner radius. [mm]
    lam : array_like
        Axial stretch. [-]
    mu : array_like
        Shear modulus. [MPa]
    edge_stress : array_like, optional
        :math:`T_{rr}` at the inner edge. [MPa]

    Returns
    -------
    r : ndarray
        Current radius (Eq 17). [mm]
    T_rr, T_tt, T_zz : ndarray
        Radial (Eq 18), circumferential and axial stress,
        :math:`T_{\theta\theta} = T_{rr} + \mu(r^2/R_0^2 - R_0^2/(\lambda^2 r^2))`,
        :math:`T_{zz} = T_{rr} + \mu(\lambda^2 - R_0^2/(\lambda^2 r^2))` (Eqs 8-9). [MPa]
    """
    R0 = np.asarray(R0, dtype=float)
    r = ungrown_radius(R0, A0, a, lam)
    lam_ = np.asarray(lam, dtype=float)
    mu_ = np.asarray(mu, dtype=float)
    t_rr = ungrown_radial_stress(r, A0, a, lam, mu, edge_stress)
    ar2 = R0**2 / (lam_ * r) ** 2
    t_tt = t_rr + mu_ * (r**2 / R0**2 - ar2)
    t_zz = t_rr + mu_ * (lam_**2 - ar2)
    return r, t_rr, t_tt, t_zz


def ungrown_axial_load(
    A0: ArrayLike,
    B0: ArrayLike,
    a: ArrayLike,
    lam: ArrayLike,
    mu: ArrayLike,
    edge_stress: ArrayLike = 0.0,
) -> Array:
    r"""Axial load on an ungrown annulus, :math:`N_z = 2\pi\int_a^b T_{zz}\,r\,dr` (Eq 19).

    Parameters
    ----------
    A0, B0 : array_like
        Reference inner and outer radius. [mm]
    a : array_like
        Current inner radius. [mm]
    lam : array_like
        Axial stretch. [-]
    mu : array_like
        Shear modulus. [MPa]
    edge_stress : array_like, optional
        :math:`T_{rr}(a)`. [MPa]

    Returns
    -------
    ndarray
        :math:`N_z`. [N]

    Notes
    -----
    Integrating :math:`\int T_{rr} r\,dr` by parts with Eq 11 and then
    integrating the constitutive terms in :math:`u = r^2` gives (our derivation)

    .. math:: \frac{N_z}{2\pi} = \frac{T_{rr}(b)\,b^2 - T_{rr}(a)\,a^2}{2}
              + \mu\Big[\Big(\frac{\lambda^2}{2} - \frac{1}{2\lambda}\Big)(b^2 - a^2)
              + \frac{A_0^2 - \lambda a^2}{4\lambda^2}
              \Big(\ln\frac{B_0^2}{A_0^2} - \ln\frac{b^2}{a^2}\Big)\Big],

    with :math:`b^2 = a^2 + (B_0^2 - A_0^2)/\lambda` and :math:`T_{rr}(b)` from
    :func:`ungrown_radial_stress`.
    """
    A0, B0 = _annulus(A0, B0)
    a, lam, mu = _positive("a", a), _positive("lam", lam), _positive("mu", mu)
    edge = _finite("edge_stress", edge_stress)
    b2 = a**2 + (B0**2 - A0**2) / lam
    t_b = ungrown_radial_stress(np.sqrt(b2), A0, a, lam, mu, edge)
    c = A0**2 - lam * a**2
    elastic = (0.5 * lam**2 - 0.5 / lam) * (b2 - a**2) + c / (4.0 * lam**2) * (
        np.log(B0**2 / A0**2) - np.log(b2 / a**2)
    )
    return 2.0 * np.pi * (0.5 * (t_b * b2 - edge * a**2) + mu * elastic)


def recoil_residual(
    stretch: ArrayLike, lambda_2: ArrayLike, A: ArrayLike, B: ArrayLike, a_R: ArrayLike
) -> Array:
    r"""Left side of Eq 20: the outer radial condition of the recoiled state, divided by mu.

    Parameters
    ----------
    stretch : array_like
        :math:`s = B/B_0`. [-]
    lambda_2 : array_like
        Axial stretch of the recoiled state S2. [-]
    A, B : array_like
        Wound and domain radius in the intact skin S1. [mm]
    a_R : array_like
        Recoiled wound radius. [mm]

    Returns
    -------
    ndarray
        :math:`\frac{1}{2\lambda_2}[\ln\frac{B^2}{A^2} - \ln\frac{b_R^2}{a_R^2}
        + (\frac{A_0^2}{\lambda_2} - a_R^2)(\frac{1}{b_R^2} - \frac{1}{a_R^2})]
        + \frac{B_0^4}{B^4} - \frac{B^2}{B_0^2}`, which vanishes in S2 (Eq 20),
        with :math:`A_0 = A/s`, :math:`B_0 = B/s` and :math:`b_R` from Eq 17. [-]
    """
    s, lam = _positive("stretch", stretch), _positive("lambda_2", lambda_2)
    A, B = _annulus(A, B)
    a_R = _positive("a_R", a_R)
    A0, B0 = A / s, B / s
    b_R2 = a_R**2 + (B0**2 - A0**2) / lam
    bracket = (
        np.log(B**2 / A**2)
        - np.log(b_R2 / a_R**2)
        + (A0**2 / lam - a_R**2) * (1.0 / b_R2 - 1.0 / a_R**2)
    )
    return bracket / (2.0 * lam) + (B0**4 / B**4 - B**2 / B0**2)


# --------------------------------------------------------------------------- contraction alone


def contraction_alone_inner_stress(
    A0: ArrayLike,
    B0: ArrayLike,
    a_c: ArrayLike,
    lam: ArrayLike,
    mu: ArrayLike,
    T_res: ArrayLike,
) -> Array:
    r"""Edge stress holding an ungrown annulus at wound radius ``a_c`` (Eq 21, corrected).

    Parameters
    ----------
    A0, B0 : array_like
        Reference inner and outer radius. [mm]
    a_c : array_like
        Contracted wound radius. [mm]
    lam : array_like
        Axial stretch (from the axial condition, Eq 19). [-]
    mu : array_like
        Shear modulus. [MPa]
    T_res : array_like
        Residual tension, the radial stress at the outer edge. [MPa]

    Returns
    -------
    ndarray
        :math:`T_{rr}(A_0) = T_{res} - \Delta T` with
        :math:`\Delta T = \frac{\mu}{2\lambda}[\ln\frac{B_0^2}{A_0^2} - \ln\frac{r_b^2}{a_c^2}
        + (\frac{A_0^2}{\lambda} - a_c^2)(\frac{1}{r_b^2} - \frac{1}{a_c^2})]`,
        :math:`r_b^2 = a_c^2 + (B_0^2 - A_0^2)/\lambda` (docs/model.md §5). [MPa]

    Notes
    -----
    This is :func:`ungrown_radial_stress` between the two edges. The paper's
    Eq 21 places the last product outside the :math:`\mu/(2\lambda)` bracket
    (:func:`contraction_alone_inner_stress_as_printed`).
    """
    A0, B0 = _annulus(A0, B0)
    a_c = _positive("a_c", a_c)
    r_b = np.sqrt(a_c**2 + (B0**2 - A0**2) / _positive("lam", lam))
    delta = ungrown_radial_stress(r_b, A0, a_c, lam, mu)
    return _finite("T_res", T_res) - delta


def contraction_alone_inner_stress_as_printed(
    A0: ArrayLike,
    B0: ArrayLike,
    a_c: ArrayLike,
    lam: ArrayLike,
    mu: ArrayLike,
    T_res: ArrayLike,
) -> Array:
    r"""Eq 21 exactly as printed in the paper (with its misplaced bracket).

    Parameters
    ----------
    A0, B0, a_c : array_like
        As in :func:`contraction_alone_inner_stress`. [mm]
    lam : array_like
        Axial stretch. [-]
    mu, T_res : array_like
        Shear modulus and residual tension. [MPa]

    Returns
    -------
    ndarray
        :math:`T_{res} - \frac{\mu}{2\lambda}[\ln\frac{B_0^2}{A_0^2}
        - \ln\frac{B_0^2 - A_0^2 + \lambda a_c^2}{\lambda a_c^2}]
        + (A_0^2 - \lambda a_c^2)(\frac{1}{B_0^2 - A_0^2 + \lambda a_c^2}
        - \frac{1}{\lambda a_c^2})`. The last term has no stress unit: the
        printed formula is dimensionally inconsistent. Kept only to document
        the typo (about -3.6 at the defaults). [MPa, nominally]
    """
    A0, B0 = _annulus(A0, B0)
    a_c, lam, mu = _positive("a_c", a_c), _positive("lam", lam), _positive("mu", mu)
    d = B0**2 - A0**2 + lam * a_c**2
    logs = np.log(B0**2 / A0**2) - np.log(d / (lam * a_c**2))
    tail = (A0**2 - lam * a_c**2) * (1.0 / d - 1.0 / (lam * a_c**2))
    return _finite("T_res", T_res) - mu / (2.0 * lam) * logs + tail


def contraction_alone_profiles(
    R0: ArrayLike,
    A0: ArrayLike,
    B0: ArrayLike,
    a_c: ArrayLike,
    lam: ArrayLike,
    mu: ArrayLike,
    T_res: ArrayLike,
) -> tuple[Array, Array, Array, Array]:
    r"""Radius and stresses across the annulus for contraction alone (Sec 2.6, Fig 6).

    Parameters
    ----------
    R0 : array_like
        Reference radius in :math:`[A_0, B_0]`. [mm]
    A0, B0, a_c : array_like
        Reference inner and outer radius, contracted wound radius. [mm]
    lam : array_like
        Axial stretch. [-]
    mu, T_res : array_like
        Shear modulus and the outer radial stress. [MPa]

    Returns
    -------
    r : ndarray
        Current radius. [mm]
    T_rr, T_tt, T_zz : ndarray
        Radial, circumferential and axial stress, with
        :math:`T_{rr}(A_0)` from the corrected Eq 21 so that
        :math:`T_{rr}(B_0) = T_{res}`. [MPa]
    """
    edge = contraction_alone_inner_stress(A0, B0, a_c, lam, mu, T_res)
    return ungrown_stress_profiles(R0, A0, a_c, lam, mu, edge)


# --------------------------------------------------------------------------- homogeneous growth


def _growth_factors(gamma_r: ArrayLike, gamma_theta: ArrayLike) -> tuple[Array, Array]:
    return _positive("gamma_r", gamma_r), _positive("gamma_theta", gamma_theta)


def homogeneous_growth_residual(
    a: ArrayLike, gamma_r: ArrayLike, gamma_theta: ArrayLike, A0: ArrayLike, B0: ArrayLike
) -> Array:
    r"""Right side of Eq 23: :math:`T_{rr}(B_0)/\mu` for a stress-free inner edge at radius ``a``.

    Parameters
    ----------
    a : array_like
        Current inner radius. [mm]
    gamma_r, gamma_theta : array_like
        Constant radial and circumferential growth (:math:`\gamma_z = \lambda = 1`). [-]
    A0, B0 : array_like
        Reference inner and outer radius. [mm]

    Returns
    -------
    ndarray
        :math:`\frac{\gamma_r}{2\gamma_\theta}\ln\frac{B_0^2}{A_0^2}
        - \frac{\gamma_\theta}{2\gamma_r}\ln\frac{b^2}{a^2}
        + \frac{\gamma_\theta}{2\gamma_r}(a^2 - \gamma_r\gamma_\theta A_0^2)
        (\frac{1}{a^2} - \frac{1}{b^2})`, :math:`b^2 = a^2 + \gamma_r\gamma_\theta(B_0^2 - A_0^2)`.
        Zero at the wound radius of the stress-free-edged grown annulus (Eq 23).
        Increasing in ``a``. [-]

    Notes
    -----
    Eq 23 is the exact integral of Eq 22b with :math:`\alpha_r = \gamma_\theta R_0/r`,
    i.e. with :math:`\gamma_\theta^2 R_0^2/r^2` as the second term; the printed
    Eq 22b has :math:`\gamma_r^2` there (a typo, docs/model.md §6, verified in
    ``tests/verification/test_paper_typos.py``).
    """
    a = _positive("a", a)
    gr, gt = _growth_factors(gamma_r, gamma_theta)
    A0, B0 = _annulus(A0, B0)
    g2 = gr * gt
    b2 = a**2 + g2 * (B0**2 - A0**2)
    return (
        gr / (2.0 * gt) * np.log(B0**2 / A0**2)
        - gt / (2.0 * gr) * np.log(b2 / a**2)
        + gt / (2.0 * gr) * (a**2 - g2 * A0**2) * (1.0 / a**2 - 1.0 / b2)
    )


def homogeneous_growth_outer_residual(
    b: ArrayLike, gamma_r: ArrayLike, gamma_theta: ArrayLike, A0: ArrayLike, B0: ArrayLike
) -> Array:
    r"""Eq 23 written for the outer radius ``b`` (Sec 2.7, "similarly ... for b").

    Parameters
    ----------
    b : array_like
        Current outer radius; must exceed :math:`\sqrt{\gamma_r\gamma_\theta(B_0^2-A_0^2)}`. [mm]
    gamma_r, gamma_theta : array_like
        Constant growth factors. [-]
    A0, B0 : array_like
        Reference radii. [mm]

    Returns
    -------
    ndarray
        :func:`homogeneous_growth_residual` at :math:`a^2 = b^2 - \gamma_r\gamma_\theta
        (B_0^2 - A_0^2)` (Eq 22a integrated). [-]
    """
    b = _positive("b", b)
    gr, gt = _growth_factors(gamma_r, gamma_theta)
    A0, B0 = _annulus(A0, B0)
    a2 = b**2 - gr * gt * (B0**2 - A0**2)
    if np.any(a2 <= 0.0):
        raise ParameterError(
            f"b = {b!r} mm is too small for this growth: b^2 must exceed "
            "gamma_r gamma_theta (B0^2 - A0^2) (valid range b > sqrt of that)"
        )
    return homogeneous_growth_residual(np.sqrt(a2), gr, gt, A0, B0)


def homogeneous_growth_inner_radius(
    gamma_r: ArrayLike, gamma_theta: ArrayLike, A0: ArrayLike, B0: ArrayLike
) -> Array:
    r"""The wound radius ``a`` solving Eq 23 (stress-free edges, homogeneous growth).

    Parameters
    ----------
    gamma_r, gamma_theta : array_like
        Constant growth factors (broadcast together). [-]
    A0, B0 : array_like
        Reference radii. [mm]

    Returns
    -------
    ndarray
        The unique root :math:`a > 0` of Eq 23, to about 1e-15 relative. [mm]

    Notes
    -----
    The residual of Eq 23 increases with :math:`a` from :math:`-\infty`
    (:math:`a \to 0`) to :math:`(\gamma_r/2\gamma_\theta)\ln(B_0^2/A_0^2) > 0`
    (:math:`a \to \infty`), so the root is unique; it is bracketed and found by
    bisection in :math:`\ln a`, vectorised over the inputs.
    """
    gr, gt = _growth_factors(gamma_r, gamma_theta)
    A0, B0 = _annulus(A0, B0)
    gr, gt, A0, B0 = np.broadcast_arrays(gr, gt, A0, B0)

    def f(t: Array) -> Array:
        return homogeneous_growth_residual(A0 * np.exp(t), gr, gt, A0, B0)

    lo = np.full(gr.shape, -1.0)
    hi = np.full(gr.shape, 1.0)
    for _ in range(60):  # widen until the sign changes (e^{+-60} is far beyond any case)
        low_bad = f(lo) >= 0.0
        high_bad = f(hi) <= 0.0
        if not (np.any(low_bad) or np.any(high_bad)):
            break
        lo = np.where(low_bad, 2.0 * lo, lo)
        hi = np.where(high_bad, 2.0 * hi, hi)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        up = f(mid) > 0.0
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
        if np.all(hi - lo <= 2e-16 * np.maximum(1.0, np.abs(mid))):
            break
    return A0 * np.exp(0.5 * (lo + hi))


def homogeneous_growth_outer_radius(
    gamma_r: ArrayLike, gamma_theta: ArrayLike, A0: ArrayLike, B0: ArrayLike
) -> Array:
    r"""Outer radius of the annulus under homogeneous growth (Eqs 22a, 23).

    Parameters
    ----------
    gamma_r, gamma_theta : array_like
        Constant growth factors. [-]
    A0, B0 : array_like
        Reference radii. [mm]

    Returns
    -------
    ndarray
        ``b``, with ``a`` from :func:`homogeneous_growth_inner_radius` (Eq 22a). [mm]
    """
    a = homogeneous_growth_inner_radius(gamma_r, gamma_theta, A0, B0)
    g2 = np.asarray(gamma_r, dtype=float) * np.asarray(gamma_theta, dtype=float)
    A0_, B0_ = np.asarray(A0, dtype=float), np.asarray(B0, dtype=float)
    return np.sqrt(a**2 + g2 * (B0_**2 - A0_**2))


def homogeneous_growth_profiles(
    R0: ArrayLike,
    gamma_r: float,
    gamma_theta: float,
    A0: float,
    B0: float,
    mu: float,
) -> tuple[Array, Array, Array, Array]:
    r"""Radius and stresses of the annulus under homogeneous planar growth (Sec 2.7, Fig 8).

    Parameters
    ----------
    R0 : array_like
        Reference radius in :math:`[A_0, B_0]`. [mm]
    gamma_r, gamma_theta : float
        Constant growth factors (:math:`\gamma_z = \lambda = 1`). [-]
    A0, B0 : float
        Reference radii. [mm]
    mu : float
        Shear modulus. [MPa]

    Returns
    -------
    r : ndarray
        :math:`r^2 = a^2 + \gamma_r\gamma_\theta(R_0^2 - A_0^2)` (Eq 22a). [mm]
    T_rr, T_tt, T_zz : ndarray
        Stresses with :math:`T_{rr}(A_0) = T_{rr}(B_0) = 0`:
        :math:`T_{rr} = \frac{\mu}{2}[\frac{\gamma_r}{\gamma_\theta}\ln\frac{R_0^2}{A_0^2}
        - \frac{\gamma_\theta}{\gamma_r}\ln\frac{r^2}{a^2}
        + \frac{\gamma_\theta}{\gamma_r}(\gamma_r\gamma_\theta A_0^2 - a^2)
        (\frac{1}{r^2} - \frac{1}{a^2})]`
        (Eq 22b integrated), :math:`T_{\theta\theta} = T_{rr} + \mu(\alpha_\theta^2 - \alpha_r^2)`,
        :math:`T_{zz} = T_{rr} + \mu(1 - \alpha_r^2)`,
        :math:`\alpha_\theta = r/(\gamma_\theta R_0)`,
        :math:`\alpha_r = 1/\alpha_\theta`. [MPa]
    """
    R0 = _positive("R0", R0)
    mu_ = _positive("mu", mu)
    a = float(homogeneous_growth_inner_radius(gamma_r, gamma_theta, A0, B0))
    gr, gt = float(gamma_r), float(gamma_theta)
    g2 = gr * gt
    r2 = a**2 + g2 * (R0**2 - A0**2)
    t_rr = 0.5 * mu_ * (
        gr / gt * np.log(R0**2 / A0**2)
        - gt / gr * np.log(r2 / a**2)
        + gt / gr * (g2 * A0**2 - a**2) * (1.0 / r2 - 1.0 / a**2)
    )
    at2 = r2 / (gt * R0) ** 2
    t_tt = t_rr + mu_ * (at2 - 1.0 / at2)
    t_zz = t_rr + mu_ * (1.0 - 1.0 / at2)
    return np.sqrt(r2), t_rr, t_tt, t_zz


# ------------------------------------------------------------------ remodelled steady state


def _cubic_limit(T_res: Array, mu: Array) -> None:
    if np.any(T_res <= -((27.0 / 4.0) ** (1.0 / 3.0)) * mu):
        raise ParameterError(
            f"T_res = {T_res!r} MPa: the closed form of Eq 37 needs "
            "T_res > -(27/4)^(1/3) mu (valid range (-1.8899 mu, inf))"
        )


def remodelled_axial_growth(T_res: ArrayLike, mu: ArrayLike, lam: ArrayLike = 1.0) -> Array:
    r"""Axial growth of the remodelled steady state: the positive root of Eq 36c, times lambda.

    Parameters
    ----------
    T_res : array_like
        Residual tension, the steady stress :math:`T^* = diag(T_{res}, T_{res}, 0)`. [MPa]
    mu : array_like
        Shear modulus. [MPa]
    lam : array_like, optional
        Fixed axial stretch of the remodelling phase. [-]

    Returns
    -------
    ndarray
        :math:`\gamma_z = x\lambda` where :math:`x > 0` solves
        :math:`x^3 - (T_{res}/\mu)x^2 - 1 = 0` (Eq 36c), found by Newton's method
        from :math:`x = 1 + \max(T_{res}/\mu, 0)` (the cubic is convex and
        increasing to the right of its positive root, so the iteration is monotone). [-]

    Notes
    -----
    At :math:`T = T^*`, :math:`T_{\theta\theta} = T_{rr}` gives
    :math:`\alpha_\theta = \alpha_r` and :math:`T_{zz} - T_{rr} = -T_{res}` gives
    :math:`\mu(\alpha_z^2 - \alpha_r^2) = -T_{res}` with
    :math:`\alpha_z = \lambda/\gamma_z = 1/x` and :math:`\alpha_r^2 = x`: Eq 36c.
    The cubic has exactly one positive root for every :math:`T_{res}`.
    """
    tau = _finite("T_res", T_res) / _positive("mu", mu)
    lam = _positive("lam", lam)
    x = 1.0 + np.maximum(tau, 0.0)  # f(x) = x^2 (x - tau) - 1 >= 0 here
    for _ in range(100):
        f = x**3 - tau * x**2 - 1.0
        step = f / (3.0 * x**2 - 2.0 * tau * x)
        x = x - step
        if np.all(np.abs(step) <= 1e-16 * np.abs(x)):
            break
    return x * lam


def remodelled_axial_growth_cardano(T_res: ArrayLike, mu: ArrayLike, lam: ArrayLike = 1.0) -> Array:
    r"""Axial growth of the remodelled steady state from the closed form of Eq 37.

    Parameters
    ----------
    T_res : array_like
        Residual tension; must exceed :math:`-(27/4)^{1/3}\mu`. [MPa]
    mu : array_like
        Shear modulus. [MPa]
    lam : array_like, optional
        Fixed axial stretch. [-]

    Returns
    -------
    ndarray
        :math:`\gamma_z = (\frac{C}{6\mu} + \frac{2T_{res}^2}{3\mu C}
        + \frac{T_{res}}{3\mu})\lambda`, with
        :math:`C = [12\mu^2\sqrt{(12T_{res}^3 + 81\mu^3)/\mu}
        + 8T_{res}^3 + 108\mu^3]^{1/3}` (Eq 37). [-]

    Raises
    ------
    ParameterError
        If :math:`T_{res} \le -(27/4)^{1/3}\mu` (three real roots; Eq 37 then
        involves complex cube roots).
    """
    T = _finite("T_res", T_res)
    mu = _positive("mu", mu)
    lam = _positive("lam", lam)
    _cubic_limit(T, mu)
    root = np.sqrt((12.0 * T**3 + 81.0 * mu**3) / mu)
    C = np.cbrt(12.0 * mu**2 * root + 8.0 * T**3 + 108.0 * mu**3)
    return (C / (6.0 * mu) + 2.0 * T**2 / (3.0 * mu * C) + T / (3.0 * mu)) * lam


def remodelled_growth(
    R0: ArrayLike,
    r: ArrayLike,
    dr_dR0: ArrayLike,
    lam: float,
    T_res: float,
    mu: float,
) -> tuple[Array, Array, Array]:
    r"""Growth profile of the remodelled steady state for a fixed deformation (Eqs 36-37).

    Parameters
    ----------
    R0 : array_like
        Reference radius. [mm]
    r : array_like
        The fixed current radius r(R0). [mm]
    dr_dR0 : array_like
        Its derivative :math:`\partial r/\partial R_0`. [-]
    lam : float
        Fixed axial stretch. [-]
    T_res : float
        Residual tension. [MPa]
    mu : float
        Shear modulus. [MPa]

    Returns
    -------
    gamma_r, gamma_theta, gamma_z : ndarray
        :math:`\gamma_r = \sqrt{\lambda/\gamma_z}\,\partial r/\partial R_0` (Eq 36b),
        :math:`\gamma_\theta = \sqrt{\lambda/\gamma_z}\,r/R_0` (Eq 36a),
        :math:`\gamma_z` from Eq 36c (constant in space). [-]
    """
    R0, r, drd = _positive("R0", R0), _positive("r", r), _positive("dr_dR0", dr_dR0)
    gz = remodelled_axial_growth(T_res, mu, lam)
    root = np.sqrt(_positive("lam", lam) / gz)
    return root * drd, root * r / R0, np.broadcast_to(gz, np.broadcast(R0, r).shape).copy()
