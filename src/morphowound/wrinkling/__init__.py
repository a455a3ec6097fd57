r"""Linear stability of the healing annulus to wrinkles of the wound edge, :math:`\cos n\theta`.

The axisymmetric state of a run at one output time (elastic stretches
:math:`\alpha_r, \alpha_\theta, \alpha_z`, radial stress :math:`T_{rr}`, edge loads) is
perturbed by a small plane displacement :math:`u = (U(r)\cos n\theta,\, V(r)\sin n\theta, 0)`
with growth frozen and the axial stretch :math:`\lambda` held (generalized plane strain;
z-dependent modes are not treated). Incompressibility of the increment,
:math:`\operatorname{tr} L = 0`, gives :math:`nV = -(rU)'`, so the increment is one function
:math:`U`. Its energy, the second variation of the total potential energy about the state
(Ogden's incremental moduli :math:`\mathcal A^0_{ijkl}`, the state's pressure :math:`p`), is

.. math::

   Q_n[U] = \int_{a}^{b} \big(\mathcal A^0 L\!:\!L + p\,L\!:\!L^{T}\big)\,r\,dr
            + \sigma_a\,\Delta_2 A(a) - \sigma_b\,\Delta_2 A(b),

where :math:`\Delta_2 A` is the second-order change of the area enclosed by an edge and
:math:`\sigma_a = T_{rr}(a)`, :math:`\sigma_b = T_{rr}(b)` are the edge loads. The loads
are *follower* loads by default: Eq 27 prescribes the Cauchy radial stress on the current
wound edge, and the paper describes both edge loads as radial pressures (Fig 1, Sec 2.1):
a normal traction per current length, which follows the wrinkled edge.
``load="dead"`` keeps the nominal traction fixed instead (no area terms). An edge whose
displacement is prescribed (a halt, Eq 31) is clamped, :math:`U = U' = 0`.

The state is stable to mode n when :math:`Q_n` is positive definite. The **margin** is the
smallest eigenvalue :math:`\omega` of :math:`Q_n[U] = \omega\,R_n[U]`, where the reference
:math:`R_n` is the energy of the same annulus, stress free and neo-Hookean with the state's
own shear modulus :math:`\mathcal A^0_{r\theta r\theta}(r)`: :math:`\omega = 1` for a
stress-free annulus, :math:`\omega > 0` stable, :math:`\omega = 0` at bifurcation (the zero
does not depend on the reference; its local modulus keeps radially oscillating fields near
:math:`\omega = 1`, so the lowest eigenvalue is a mode, not the bottom of a continuous
spectrum). With the drag of Eq 25 a perturbation obeys :math:`q\,\dot u = -K u` with a
positive-definite drag, so the sign of :math:`\omega` also decides whether it decays.

Discretisation: :math:`U` is a C1 cubic Hermite finite element in :math:`s = \ln r`,
graded geometrically from the wound edge (elements ~ 0.5/n at the edge, one mesh per
octave of modes), so the boundary layer of width :math:`a/n` of a short wave is resolved;
the margin converges at fourth order under refinement (``density``). The smallest
eigenvalue of the banded pencil is bracketed by Sylvester inertia (the count of negative
pivots of :math:`K - \sigma R`), refined by inverse iteration and certified by inertia
(:mod:`.eigensolver`, compiled with numba).

The incremental moduli come from the strain energy's one definition: its
``principal_terms`` (the :math:`\alpha_i W_{,\alpha_i}`) are traced with SymPy,
differentiated (:math:`\mathcal A^0_{iijj} = \alpha_i\alpha_j W_{,ij}`,
:math:`\mathcal A^0_{ijij} = (\alpha_i W_{,i}-\alpha_j W_{,j})\alpha_i^2/(\alpha_i^2-\alpha_j^2)`,
:math:`\mathcal A^0_{ijji} = \mathcal A^0_{ijij} - \alpha_i W_{,i}`) and compiled to NumPy
once per law class. See docs/stability.md for the derivation, the short-wave limit and
the verification.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import math
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ..grid import Grid

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure

    from ..materials import StrainEnergy
    from ..result import Result

__all__ = [
    "LOADS",
    "AnnulusState",
    "half_space_margin",
    "incremental_moduli",
    "parse_modes",
    "plot_stability",
    "stability",
    "stability_summary",
    "state_margins",
]

Array = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: How the edge loads act on a wrinkled edge: ``follower`` (the Cauchy normal traction of
#: Eq 27 and T_res move with the edge; the default) or ``dead`` (nominal traction fixed).
LOADS = ("follower", "dead")
#: The modes analysed by default (n = 2 ... 120; n = 1 is a rigid translation).
DEFAULT_MODES = (2, 120)
#: The largest mode accepted.
MAX_MODE = 2000
_GAUSS = np.polynomial.legendre.leggauss(4)


# ---------------------------------------------------------------- incremental moduli
@contextlib.contextmanager
def _tracing() -> Any:
    """SymPy expressions get NumPy's ufunc method names while a law is traced (the
    project's tracer, which holds its lock; nothing when it is unavailable)."""
    try:
        from ..lawgen import Tracing
    except ImportError:  # pragma: no cover - the tracer moved
        yield
        return
    with Tracing():
        yield


def _fields_of(law: Any) -> tuple[str, ...]:
    from ..lawgen import law_fields

    return tuple(law_fields(law))


def _class_key(cls: type, fields: tuple[str, ...]) -> str | None:
    """A hash of the sources of a law class and its bases (None when one has no source)."""
    import hashlib
    import inspect

    parts = ["morphowound.wrinkling moduli/1", repr(fields)]
    for c in cls.__mro__:
        if c.__module__ in ("builtins", "abc"):
            continue
        try:
            parts.append(inspect.getsource(c))
        except (OSError, TypeError):
            return None
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:24]


@lru_cache(maxsize=64)
def _moduli_source(cls: type, fields: tuple[str, ...]) -> tuple[Callable[..., Any], bool]:
    """The in-plane moduli of a law class as one NumPy function of (ar, at, az, *fields).

    Returns ``(fn, regular)``: ``fn`` gives (P_r, P_t, A_rrrr, A_tttt, A_rrtt, D) with
    P_i = alpha_i W_i and D = (P_r - P_t)/(alpha_r^2 - alpha_t^2), so that
    A_rtrt = alpha_r^2 D, A_trtr = alpha_t^2 D; ``regular`` says whether SymPy removed the
    removable singularity of D at alpha_r = alpha_t (else it is taken as its limit there).
    Derived once per class; the generated source is kept in the law cache folder
    (:func:`morphowound.lawgen.cache_folder`), so later processes need no SymPy.
    """
    import importlib.util

    from ..lawgen import cache_folder

    key = _class_key(cls, fields)
    path = cache_folder() / f"stability_moduli_{key}.py" if key else None
    if path is None or not path.exists():
        text = _derive_moduli(cls, fields)
        if path is None:
            namespace: dict[str, Any] = {}
            exec(compile(text, f"<moduli of {cls.__name__}>", "exec"), namespace)
            return namespace["moduli"], bool(namespace["REGULAR"])
        from .._io import atomic_write

        def write(tmp: str) -> None:
            Path(tmp).write_text(text)

        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, write)
    spec = importlib.util.spec_from_file_location(f"morphowound_stability_{key}", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.moduli, bool(mod.REGULAR)


def _derive_moduli(cls: type, fields: tuple[str, ...]) -> str:
    """The source of :func:`_moduli_source`'s function, derived with SymPy."""
    import sympy as sp
    from sympy.printing.numpy import NumPyPrinter

    proto: Any = object.__new__(cls)
    syms = [sp.Symbol(f"_q{j}", positive=True) for j in range(len(fields))]
    for f in getattr(cls, "__dataclass_fields__", {}):
        object.__setattr__(proto, f, 1.0)
    for name, s in zip(fields, syms, strict=True):
        object.__setattr__(proto, name, s)
    ar, at, az = (sp.Symbol(n, positive=True) for n in ("_ar", "_at", "_az"))
    vec = [np.array([x], dtype=object) for x in (ar, at, az)]
    try:
        with _tracing():
            terms = proto.principal_terms(*vec)
    except Exception as exc:
        raise ParameterError(f"the strain energy {cls.__name__} cannot be traced with SymPy "
                             f"for its incremental moduli ({type(exc).__name__}: {exc}); "
                             "write principal_terms (or W) with arithmetic and "
                             "morphowound.lawmath", name="material", value=cls.__name__,
                             valid="a law written as expressions") from None
    pr, pt = (sp.sympify(np.asarray(t, dtype=object).reshape(-1)[0]) for t in terms[:2])
    a_rrrr = ar * sp.diff(pr, ar) - pr
    a_tttt = at * sp.diff(pt, at) - pt
    a_rrtt = at * sp.diff(pr, at)
    d = sp.cancel(sp.together((pr - pt) / (ar**2 - at**2)))
    probe = {ar: sp.Rational(11, 10), at: sp.Rational(11, 10), az: sp.Rational(9, 10),
             **{s: sp.Rational(3, 10) for s in syms}}
    try:
        regular = bool(sp.N(d.subs(probe)).is_finite)
    except (TypeError, ValueError, ZeroDivisionError):  # pragma: no cover - SymPy's choice
        regular = False
    if not regular:
        d = (pr - pt) / (ar**2 - at**2)
    printer = NumPyPrinter()
    args = ", ".join(str(x) for x in (ar, at, az, *syms))
    body = ",\n        ".join(printer.doprint(e) for e in (pr, pt, a_rrrr, a_tttt, a_rrtt, d))
    return (f"# generated by morphowound.wrinkling from {cls.__module__}.{cls.__qualname__}\n"
            f"import numpy\n\nREGULAR = {regular}\n\n\ndef moduli({args}):\n"
            f"    return [\n        {body},\n    ]\n")


def incremental_moduli(law: StrainEnergy, ar: Any, at: Any, az: Any) -> dict[str, Array]:
    r"""Ogden's in-plane incremental moduli of ``law`` at elastic stretches [MPa].

    Keys: ``P_r``, ``P_t`` (:math:`\alpha_i W_{,i}`), ``A_rrrr``, ``A_tttt``, ``A_rrtt``
    (:math:`\alpha_i\alpha_j W_{,ij}`), ``A_rtrt``, ``A_trtr`` (the shear moduli; equal
    stretches by their limit), ``A_rttr`` (:math:`\mathcal A^0_{rtrt} - P_r`). Derived from
    the law's own ``principal_terms`` (traced once per class, then NumPy).
    """
    fields = _fields_of(law)
    fn, regular = _moduli_source(type(law), fields)
    ar_, at_, az_ = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (ar, at, az)))
    vals = [float(getattr(law, f)) for f in fields]
    with np.errstate(all="ignore"):
        pr, pt, arrrr, atttt, arrtt, d = (np.broadcast_to(np.asarray(v, dtype=float),
                                                          ar_.shape) for v in
                                          fn(ar_, at_, az_, *vals))
        if not regular:  # D at alpha_r = alpha_t: its limit (A_rrrr - A_rrtt + P_r)/(2 ar^2)
            near = np.abs(ar_**2 - at_**2) < 1e-7 * (ar_**2 + at_**2)
            lim = (arrrr - arrtt + pr) / (2 * ar_**2)
            d = np.where(near, lim, d)
        dom = law.domain(ar_, at_, az_)
        if dom is not None:
            bad = ~(np.broadcast_to(dom, ar_.shape) > 0)
            d = np.where(bad, np.nan, d)
    return {"P_r": pr, "P_t": pt, "A_rrrr": arrrr, "A_tttt": atttt, "A_rrtt": arrtt,
            "A_rtrt": ar_**2 * d, "A_trtr": at_**2 * d, "A_rttr": ar_**2 * d - pr}


def shear_modulus(law: StrainEnergy) -> float:
    """The law's small-strain shear modulus mu_0 = A_rtrt at the identity [MPa]."""
    return float(incremental_moduli(law, 1.0, 1.0, 1.0)["A_rtrt"])


def _coefficients(law: StrainEnergy, ar: Array, at: Array, az: Array,
                  t_rr: Array) -> tuple[Array, Array, Array, Array]:
    """(C1, a1, a2, B) of the energy density at the points [MPa].

    2 w = C1 U'^2 + a1 V'^2 + a2 X^2 - 2 B V' X, X = (nU + V)/r, with C1 = A_rrrr +
    A_tttt - 2 A_rrtt + 2 p, a1 = A_rtrt, a2 = A_trtr, B = A_rttr + p and the state's
    pressure p = P_r - T_rr.
    """
    m = incremental_moduli(law, ar, at, az)
    p = m["P_r"] - t_rr
    c1 = m["A_rrrr"] + m["A_tttt"] - 2 * m["A_rrtt"] + 2 * p
    return c1, m["A_rtrt"], m["A_trtr"], m["A_rttr"] + p


# ------------------------------------------------------------------- the half-space
def half_space_margin(law: StrainEnergy, ar: Any, at: Any, az: Any, t_rr: Any = 0.0,
                      load: str = "follower") -> Array:
    r"""The surface-instability function of a half-space at the edge's stretches.

    A homogeneously stretched incompressible half-space (surface along :math:`\theta`,
    normal :math:`r`), its surface loaded by the normal Cauchy stress ``t_rr`` [MPa] as a
    follower or a dead load, has a static surface wrinkle when (Dowaikh & Ogden 1990 form,
    derived in docs/stability.md)

    .. math:: (\gamma s_1^2 + c)^2 s_2 - (\gamma s_2^2 + c)^2 s_1 = 0,

    with :math:`\gamma s^4 - 2\beta s^2 + \alpha = 0`, :math:`\alpha = \mathcal A^0_{\theta r
    \theta r}`, :math:`\gamma = \mathcal A^0_{r\theta r\theta}`, :math:`2\beta = \mathcal
    A^0_{rrrr} + \mathcal A^0_{\theta\theta\theta\theta} - 2\mathcal A^0_{rr\theta\theta} -
    2\mathcal A^0_{r\theta\theta r}`, :math:`c = \gamma - T_{rr}` for a dead load and
    :math:`c = \gamma` for a follower load (the load drops out). Returns that function
    divided by :math:`\gamma^2 (s_1 - s_2)` [-]: positive while stable (4 for an unstrained
    neo-Hookean surface), zero at the criterion. For neo-Hookean it is
    :math:`\zeta^3 + \zeta^2 + 3\zeta - 1`, :math:`\zeta = \alpha_\theta/\alpha_r`, zero at
    Biot's 0.2956. NaN where the equations are not elliptic.
    """
    if load not in LOADS:
        raise ParameterError(f"load = {load!r} is not one of {', '.join(LOADS)}",
                             name="load", value=load, valid=", ".join(LOADS))
    m = incremental_moduli(law, ar, at, az)
    alpha, gamma = m["A_trtr"], m["A_rtrt"]
    beta = 0.5 * (m["A_rrrr"] + m["A_tttt"] - 2 * m["A_rrtt"] - 2 * m["A_rttr"])
    c = gamma - (np.asarray(t_rr, dtype=float) if load == "dead" else 0.0)
    with np.errstate(all="ignore"):
        disc = np.sqrt(np.asarray(beta**2 - alpha * gamma, dtype=complex))
        s1 = np.sqrt((beta + disc) / gamma)
        s2 = np.sqrt((beta - disc) / gamma)
        s1 = np.where(s1.real < 0, -s1, s1)
        s2 = np.where(s2.real < 0, -s2, s2)
        f = ((gamma * s1**2 + c) ** 2 * s2 - (gamma * s2**2 + c) ** 2 * s1)
        same = np.abs(s1 - s2) < 1e-7 * np.abs(s1 + s2)
        # (s1 - s2) divides f; at a double root f/(s1 - s2) is df/ds1 there
        g = np.where(same, (gamma * s1**2 + c) * (3 * gamma * s1**2 - c),
                     f / np.where(same, 1.0, s1 - s2))
        out = np.asarray(g.real / gamma**2, dtype=float)
        elliptic = (alpha * gamma > 0) & (np.abs(g.imag) <= 1e-8 * (np.abs(g.real) + 1e-300))
    return np.where(elliptic, out, np.nan)


# ----------------------------------------------------------------------- the state
@dataclass(frozen=True)
class AnnulusState:
    """The axisymmetric state at one time, as the incremental problem needs it.

    ``grid`` is the material grid of the nodal fields (spectral interpolation);
    ``R0``, ``r``, ``gamma_*``, ``T_rr`` nodal values [mm, -, MPa]; ``lam`` the axial
    stretch [-]; ``inner``/``outer`` the edge conditions: a float (the edge's radial
    Cauchy stress [MPa], a load) or ``None`` (the edge displacement is prescribed).
    """

    grid: Grid
    r: Array
    gamma_r: Array
    gamma_theta: Array
    gamma_z: Array
    T_rr: Array
    lam: float
    inner: float | None
    outer: float | None

    def at(self, rq: Array) -> tuple[Array, Array, Array, Array]:
        """(alpha_r, alpha_theta, alpha_z, T_rr) at current radii ``rq`` [mm]."""
        g = self.grid
        # a start from the interpolant sampled finely between the nodes (clustered as they)
        r0s = np.interp(np.linspace(0.0, g.n - 1.0, 40 * g.n), np.arange(g.n), g.R0)
        rs = g.interpolate(self.r, r0s)
        R = np.interp(rq, rs, r0s)
        gg = self.gamma_r * self.gamma_theta * self.gamma_z
        for _ in range(30):  # Newton on r(R0) = rq, dr/dR0 = g R0 / (lam r) (Eq 11)
            rr, gv = g.interpolate(np.vstack([self.r, gg]), R)
            step = (rr - rq) / (gv * R / (self.lam * rr))
            R = np.clip(R - step, g.A0, g.B0)
            if np.max(np.abs(step)) < 1e-14 * g.B0:
                break
        rr, gt, gz, trr = g.interpolate(
            np.vstack([self.r, self.gamma_theta, self.gamma_z, self.T_rr]), R)
        a_t = rr / (gt * R)
        a_z = self.lam / gz
        return 1.0 / (a_t * a_z), a_t, a_z * np.ones_like(a_t), trr


# ------------------------------------------------------------------------- the mesh
def _mesh(s_a: float, s_b: float, n_max: int, density: float) -> Array:
    """Nodes in s = ln r: spacing h(t) = min(h_max, h0 + c t) at distance t from the
    edge (geometric grading), divided by ``density``."""
    h0 = _edge_element(n_max)
    c, h_max = 0.06, 0.06
    length = s_b - s_a
    t_star = (h_max - h0) / c

    def phi(t: Array) -> Array:
        t = np.asarray(t, dtype=float)
        lin = np.log1p(c * np.minimum(t, t_star) / h0) / c
        return lin + np.maximum(t - t_star, 0.0) / h_max  # type: ignore[no-any-return]

    total = float(phi(np.array(length)))
    n_el = max(8, math.ceil(density * total))
    # invert phi at equally spaced values
    targets = np.linspace(0.0, total, n_el + 1)
    phi_star = float(phi(np.array(t_star)))
    t = np.where(targets <= phi_star, h0 * np.expm1(c * targets) / c,
                 t_star + (targets - phi_star) * h_max)
    t[-1] = length
    return s_a + np.minimum(t, length)  # type: ignore[no-any-return]


@lru_cache(maxsize=8)
def _basis() -> tuple[Array, Array, Array, Array]:
    """Cubic Hermite shape functions on [0, 1] at 4 Gauss points: values, first and
    second derivatives in the local coordinate (dofs U0, U0', U1, U1' with unit h)."""
    x, w = _GAUSS
    t = 0.5 * (x + 1.0)
    one = np.ones_like(t)
    h = np.stack([1 - 3 * t**2 + 2 * t**3, t - 2 * t**2 + t**3, 3 * t**2 - 2 * t**3,
                  -(t**2) + t**3], axis=1)
    d1 = np.stack([-6 * t + 6 * t**2, one - 4 * t + 3 * t**2, 6 * t - 6 * t**2,
                   -2 * t + 3 * t**2], axis=1)
    d2 = np.stack([-6 + 12 * t, -4 + 6 * t, 6 - 12 * t, -2 + 6 * t], axis=1)
    return t, 0.5 * w, h, np.stack([d1, d2])


def _groups(ns: IntArray) -> list[tuple[int, IntArray]]:
    """Modes grouped by octave ([2, 3], [4, 7], [8, 15], ...): (top mode of the octave,
    indices into ``ns``). Each octave has its own mesh, graded for its top mode: a mesh
    graded for n = 120 is ill-conditioned for n = 2 (entries ~ h^-3 cancel for a mode that
    varies on the scale of the annulus)."""
    octave = np.floor(np.log2(ns)).astype(int)
    groups: list[tuple[int, IntArray]] = []
    for o in np.unique(octave):
        top, idx = int(2 ** (o + 1) - 1), np.nonzero(octave == o)[0].astype(np.int64)
        if groups and _edge_element(groups[-1][0]) == _edge_element(top):  # the same mesh
            groups[-1] = (top, np.concatenate([groups[-1][1], idx]))
        else:
            groups.append((top, idx))
    return groups


def _edge_element(top: int) -> float:
    """The mesh's first element in s = ln r for modes up to ``top`` (density 1)."""
    return min(0.5 / top, 0.02)


def _quadrature(s: Array) -> tuple[Array, Array, tuple[Array, Array, Array]]:
    """Quadrature points (ne, q) in s, their weights, and the shape functions' values,
    first and second s-derivatives there (each (ne, q, 4))."""
    h = np.diff(s)
    t, w, hv, dd = _basis()
    sq = s[:-1, None] + h[:, None] * t[None, :]
    scale = np.stack([np.ones_like(h), h, np.ones_like(h), h], axis=1)  # (ne, 4)
    phi0 = hv[None, :, :] * scale[:, None, :]
    phi1 = dd[0][None] * scale[:, None, :] / h[:, None, None]
    phi2 = dd[1][None] * scale[:, None, :] / h[:, None, None] ** 2
    return sq, w[None, :] * h[:, None], (phi0, phi1, phi2)


def _forms(c1: Array, a1: Array, a2: Array, bb: Array) -> tuple[Array, Array]:
    """The (3 powers of m, 3, 3) matrices in (U, DU, D2U) of the energy density n^2 2w and
    of the reference, at the points (shape (3, 3, 3, ...)).

    The reference is the energy of a stress-free neo-Hookean annulus whose shear modulus
    is the state's own A_rtrt(r) = a1: positive definite, equal to the state's energy
    when the state is stress free, and with the same highest-order term as the state's,
    so that radially oscillating fields give ratios near 1 and the lowest eigenvalue is
    a mode of the annulus, not the bottom of a continuous spectrum (min a1/mu_0 over r),
    which a constant modulus would give (converging only at first order).
    """
    zero = np.zeros_like(c1)
    mu = a1
    hs = np.array([
        [[zero, zero, zero], [zero, c1 + a1 + a2 - 2 * bb, a1 - bb], [zero, a1 - bb, a1]],
        [[zero, bb - a2, bb], [bb - a2, c1, zero], [bb, zero, zero]],
        [[a2, zero, zero], [zero, zero, zero], [zero, zero, zero]],
    ])
    rs = np.array([
        [[zero, zero, zero], [zero, 4 * mu, zero], [zero, zero, mu]],
        [[zero, zero, mu], [zero, 4 * mu, zero], [mu, zero, zero]],
        [[mu, zero, zero], [zero, zero, zero], [zero, zero, zero]],
    ])
    return hs, rs


def _integrate(form: Array, phi: Array) -> Array:
    """Element matrices sum_q phi_ia form_kij phi_jb (3, ne, 4, 4) of a form (3, 3, 3, ne, q)
    already multiplied by the quadrature weights; phi (ne, q, 3, 4)."""
    tmp = np.matmul(form.transpose(3, 4, 0, 1, 2), phi[:, :, None, :, :])  # e q k i b
    return np.einsum("eqia,eqkib->keab", phi, tmp, optimize=True)  # type: ignore[no-any-return]


def _band(el: Array, ne: int) -> Array:
    """Element matrices (3, ne, 4, 4) assembled in lower band storage (3, 4, ndof)."""
    ndof = 2 * (ne + 1)
    band = np.zeros((3, 4, ndof))
    cols = 2 * np.arange(ne)
    for li in range(4):
        for lj in range(li + 1):  # within one (li, lj) the target columns are distinct
            band[:, li - lj, cols + lj] += el[:, :, li, lj]
    return band


def _assemble(state: AnnulusState, law: StrainEnergy, mu0: float, load: str,
              tops: Sequence[int], density: float
              ) -> list[tuple[Array, Array, int, int, Array]]:
    """Banded matrices of Q = K0 + m K1 + m^2 K2 and of the reference energy, m = n^2 - 1,
    on the mesh of each top mode of ``tops``.

    Returns per mesh ``(K, R, lo, hi, S)``: ``K`` and ``R`` of shape (3, 4, ndof) in lower
    band storage (band[d, j] = A[j + d, j]), Jacobi-scaled by ``S`` (dofs x = S y); the
    slice [lo, hi) of free dofs.
    """
    a, b = float(state.r[0]), float(state.r[-1])
    meshes = [_quadrature(_mesh(math.log(a), math.log(b), top, density)) for top in tops]
    points = np.concatenate([q[0].ravel() for q in meshes])
    ar, at, az, trr = state.at(np.exp(points))
    coefs = _coefficients(law, ar, at, az, trr)
    out = []
    start = 0
    for top, (sq, wq, phis) in zip(tops, meshes, strict=True):
        size = sq.size
        c1, a1, a2, bb = (c[start:start + size].reshape(sq.shape) for c in coefs)
        start += size
        phi = np.stack(phis, axis=2)  # (ne, q, 3, 4)
        hs, rs = _forms(c1, a1, a2, bb)
        ne = sq.shape[0]
        kmat = _band(_integrate(hs * wq, phi), ne)
        rmat = _band(_integrate(rs * wq, phi), ne)
        ndof = kmat.shape[2]
        lo, hi = 0, ndof
        # the edges: follower area terms sigma [(DU)^2 - 2 m U DU - m U^2], or clamped
        for edge, sigma, d0 in (("inner", state.inner, 0), ("outer", state.outer, ndof - 2)):
            if sigma is None:
                lo, hi = (2, hi) if edge == "inner" else (lo, ndof - 2)
            elif load == "follower":
                sg = (1.0 if edge == "inner" else -1.0) * float(sigma)
                kmat[0, 0, d0 + 1] += sg  # (DU)^2
                kmat[1, 0, d0] -= sg      # -m U^2
                kmat[1, 1, d0] -= sg      # -2 m U DU (the (DU, U) entry)
        # Jacobi scaling by the reference's diagonal at the octave's top mode (the
        # eigenvalues do not change; the conditioning improves)
        m_top = float(top) ** 2 - 1.0
        diag = rmat[0, 0] + m_top * rmat[1, 0] + m_top**2 * rmat[2, 0]
        scale = 1.0 / np.sqrt(diag)
        for d in range(4):
            fac = scale[d:] * scale[: ndof - d]
            kmat[:, d, : ndof - d] *= fac
            rmat[:, d, : ndof - d] *= fac
        out.append((kmat, rmat, lo, hi, scale))
    return out


def _lowest(compiled: bool = True) -> Callable[..., Array]:
    """The margin solver (:mod:`.eigensolver`): compiled with numba (cached on disk), or the
    same source run by Python (``compiled=False``)."""
    from . import eigensolver

    return eigensolver.lowest if compiled else eigensolver.lowest.py_func  # type: ignore[no-any-return]


def _margins(state: AnnulusState, law: StrainEnergy, ns: IntArray, load: str,
             density: float, tol: float = 1e-10) -> Array:
    groups = _groups(ns)
    mats = _assemble(state, law, shear_modulus(law), load, [g[0] for g in groups], density)
    out = np.empty(ns.size)
    lowest = _lowest()
    for (_, idx), (kb, rb, lo, hi, _) in zip(groups, mats, strict=True):
        out[idx] = lowest(kb, rb, ns[idx].astype(float) ** 2 - 1.0, lo, hi, tol)
    return out


def state_margins(state: AnnulusState, law: StrainEnergy, modes: Iterable[int], *,
                  load: str = "follower", density: float = 1.0,
                  tol: float = 1e-10) -> Array:
    """The margin (smallest eigenvalue of Q_n against the stress-free Q^0_n, [-]) of
    ``state`` for each mode n of ``modes``; NaN where the law's domain is left."""
    return _margins(state, law, parse_modes(list(modes)), load, density, tol)


def _eigenmode(state: AnnulusState, law: StrainEnergy, n: int, load: str,
               density: float) -> tuple[float, float, float]:
    """(margin, U(a), V(a)) of mode n's lowest eigenvector, normalised max(|U|,|V|) = 1."""
    import scipy.linalg as sla

    top = _groups(np.array([n]))[0][0]
    kb, rb, lo, hi, scale = _assemble(state, law, shear_modulus(law), load, [top],
                                      density)[0]
    m = n * n - 1.0

    def full(band: Array) -> Array:
        bb = band[0] + m * band[1] + m * m * band[2]
        nd = bb.shape[1]
        a = np.zeros((nd, nd))
        for d in range(4):
            idx = np.arange(nd - d)
            a[idx + d, idx] = bb[d, : nd - d]
            a[idx, idx + d] = bb[d, : nd - d]
        return a[lo:hi, lo:hi]

    w, v = sla.eigh(full(kb), full(rb), subset_by_index=[0, 0])
    x = np.zeros(kb.shape[2])
    x[lo:hi] = v[:, 0]
    u, du = x[0] * scale[0], x[1] * scale[1]  # undo the scaling: x = S y
    vv = -(u + du) / n
    size = max(abs(u), abs(vv)) or 1.0
    sign = 1.0 if u >= 0 else -1.0
    return float(w[0]), sign * u / size, sign * vv / size


# ------------------------------------------------------------------ runs and modes
def parse_modes(modes: Any) -> IntArray:
    """Modes from ``"2:120"``, ``"2,4,8"``, an int (2 ... n), a range or a sequence."""
    valid = f"integers 2 ... {MAX_MODE} (e.g. '2:120', '2,4,8' or a list)"
    if modes is None:
        return np.arange(DEFAULT_MODES[0], DEFAULT_MODES[1] + 1)
    vals: list[Any]
    if isinstance(modes, str):
        text = modes.strip()
        try:
            if ":" in text:
                lo_s, _, hi_s = text.partition(":")
                vals = list(range(int(lo_s), int(hi_s) + 1))
            else:
                vals = [int(x) for x in text.split(",") if x.strip()]
        except ValueError:
            raise ParameterError(f"modes = {modes!r} is not a list of modes; valid: {valid}",
                                 name="modes", value=modes, valid=valid) from None
    elif isinstance(modes, (int, np.integer)) and not isinstance(modes, bool):
        vals = list(range(2, int(modes) + 1))
    else:
        try:
            vals = list(modes)
        except TypeError:
            raise ParameterError(f"modes = {modes!r} is not a list of modes; valid: {valid}",
                                 name="modes", value=modes, valid=valid) from None
    ok = [isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in vals]
    if not vals or not all(ok):
        raise ParameterError(f"modes = {modes!r} gives no modes or a mode that is not an "
                             f"integer; valid: {valid}", name="modes", value=modes,
                             valid=valid)
    arr = np.unique(np.asarray(vals, dtype=np.int64))
    if arr[0] < 2 or arr[-1] > MAX_MODE:
        bad = int(arr[0] if arr[0] < 2 else arr[-1])
        raise ParameterError(f"modes = {modes!r}: mode {bad} is outside {valid} (n = 1 is "
                             "a rigid translation, n = 0 axisymmetric)", name="modes",
                             value=modes, valid=valid)
    return arr


def _import_law(desc: dict[str, Any]) -> StrainEnergy:
    path = str(desc["class"])
    module, _, qual = path.rpartition(".")
    try:
        obj: Any = importlib.import_module(module)
        for part in qual.split("."):
            obj = getattr(obj, part)
        return obj(**desc.get("fields", {}))  # type: ignore[no-any-return]
    except Exception as exc:
        raise ParameterError(f"the run's strain energy {path} cannot be rebuilt "
                             f"({type(exc).__name__}: {exc}); pass material= (the law "
                             "object that ran)", name="material", value=path,
                             valid="an importable law class") from None


def _laws_of(ds: xr.Dataset, material: StrainEnergy | None) -> Callable[[float], Any]:
    """The strain energy that ran at each time (the run's record, or ``material``)."""
    if material is not None:
        return lambda t: material
    solver = json.loads(ds.attrs.get("solver", "{}"))
    laws = solver.get("laws", {})
    if "material" in laws:
        base = _import_law(laws["material"])
        segs = [(float(s["t0"]), _import_law(s["material"]))
                for s in laws.get("by_segment", []) if "material" in s]
    else:  # an older run: rebuild the law from its parameters
        from ..materials import material_from_parameters
        from ..parameters import Parameters

        params = Parameters.from_dict({**json.loads(ds.attrs["parameters"]),
                                       **json.loads(ds.attrs["options"])})
        base, segs = material_from_parameters(params), []

    def law_at(t: float) -> Any:
        law = base
        for t0, seg_law in segs:
            if t >= t0 - 1e-12:
                law = seg_law
        return law

    return law_at


def _grids(ds: xr.Dataset) -> list[dict[str, Any]]:
    solver = json.loads(ds.attrs.get("solver", "{}"))
    return list(solver.get("grids", []))


def _state(ds: xr.Dataset, i: int, grids: list[dict[str, Any]]) -> AnnulusState:
    r0 = np.asarray(ds["R0"].values[i], dtype=float)
    grid = None
    for g in grids:
        if g["rows"][0] <= i < g["rows"][1]:
            grid = Grid(int(g["nodes"]), float(g["A0"]), float(g["B0"]), g.get("cluster_mm"))
            break
    if grid is None or grid.n != r0.size or not np.allclose(grid.R0, r0, rtol=1e-9):
        raise ParameterError(f"output {i} (t = {float(ds.time.values[i]):g} day) of the run "
                             "has no record of its grid (solver attribute 'grids')",
                             name="result", value=i, valid="a run written by morphowound")

    def node(name: str) -> Array:
        return np.asarray(ds[name].values[i], dtype=float)

    held = not np.isfinite(float(ds["contraction_stress"].values[i]))
    t_rr = node("T_rr")
    inner = None if held else float(t_rr[0])
    outer = None if held else float(t_rr[-1])
    return AnnulusState(grid, node("r"), node("gamma_r"), node("gamma_theta"),
                        node("gamma_z"), t_rr, float(ds["axial_stretch"].values[i]),
                        inner, outer)


def _as_dataset(result: Any) -> xr.Dataset:
    import xarray as xr

    from ..result import Result, read_result_dataset

    if isinstance(result, Result):
        return result.to_xarray()
    if isinstance(result, xr.Dataset):
        return result
    if isinstance(result, (str, os.PathLike)):
        return read_result_dataset(result)
    raise ParameterError(f"result = {type(result).__name__} is not a run; give a Result, its "
                         "Dataset or the path of a saved run (.nc)", name="result",
                         value=type(result).__name__, valid="Result, xarray.Dataset or path")


def _dense_dataset(result: Any, times: Any, every: float | None) -> xr.Dataset:
    """The run at ``times`` [day], or every ``every`` days, from its dense output, laid out
    as a saved run."""
    import xarray as xr

    from ..result import Result
    from ..validation import check_number

    if times is not None and every is not None:
        raise ParameterError("give times or every, not both", name="every", value=every,
                             valid="times or every")

    if isinstance(result, (str, os.PathLike)):
        from ..simulation import open_run

        result = open_run(result)
    if isinstance(result, xr.Dataset) or not isinstance(result, Result):
        raise ParameterError("times: a Dataset holds only its outputs; give the Result or "
                             "the saved run (.nc) to analyse other times from its dense "
                             "output", name="times", value=times,
                             valid="with a Result or a saved run")
    if result.dense is None:
        raise ParameterError("times/every: this run has no dense output (a run of "
                             "method='bdf', or saved from laws passed to simulate); analyse "
                             "its outputs", name="times", value=times if every is None
                             else every, valid="a run with a dense output")
    if every is not None:
        every = check_number(every, "every", low=1e-3, unit="day")
        t0, t1 = result.dense.span
        times = np.append(np.arange(t0, t1, every), t1)
    ts = np.atleast_1d(np.asarray(times, dtype=float))
    if ts.ndim != 1 or ts.size == 0 or not np.all(np.isfinite(ts)):
        raise ParameterError(f"times = {times!r} must be one or more finite times [day]",
                             name="times", value=times, valid="finite times in day")
    return result.sol(np.unique(ts))


def _crossing(t: Array, y: Array, i: int) -> float:
    """The root of the cubic through the outputs around [t_i, t_i+1] (y_i > 0 >= y_i+1)."""
    from scipy.optimize import brentq

    lo, hi = max(0, i - 1), min(t.size, i + 3)
    idx = [j for j in range(lo, hi) if np.isfinite(y[j])]
    tt, yy = t[idx], y[idx]
    if y[i + 1] == 0.0:
        return float(t[i + 1])

    def f(x: float) -> float:
        return float(np.polyval(np.polyfit(tt - t[i], yy, len(tt) - 1), x - t[i]))

    return float(brentq(f, t[i], t[i + 1], xtol=1e-12))


def stability(result: Result | xr.Dataset | str | os.PathLike[str], modes: Any = None, *,
              times: Any = None, every: float | None = None, load: str = "follower",
              density: float = 1.0,
              material: StrainEnergy | None = None) -> xr.Dataset:
    r"""Stability of each output of a run to edge wrinkles :math:`\cos n\theta`.

    Parameters
    ----------
    result : Result, xarray.Dataset or path
        A run (:func:`morphowound.simulate`), its Dataset, or a saved run (NetCDF).
    modes : str, int or sequence of int, optional
        The modes n (default 2 ... 120): ``"2:120"``, ``"2,4,8"``, ``120`` (2 ... 120).
    times : sequence of float, optional
        The times to analyse [day], from the run's dense output (:meth:`Result.sol
        <morphowound.result.Result.sol>`; a Result or a saved run, not a Dataset): e.g.
        ``numpy.arange(0, 25, 0.05)`` to catch a short unstable window that the outputs
        straddle. Default: the run's output times.
    every : float, optional
        Analyse every ``every`` days of the run [day] from its dense output, its end
        included (instead of ``times``).
    load : {"follower", "dead"}
        How the edge loads (Eq 27 at the wound edge, T_res outside) act on a wrinkled
        edge; default ``follower`` (see the module text).
    density : float
        Mesh density of the incremental problem (1 = default; the margin converges at
        fourth order in it).
    material : StrainEnergy, optional
        The law that ran, when the run's record cannot be imported (a law defined in a
        script).

    Returns
    -------
    xarray.Dataset
        ``margin(time, mode)`` [-] (the smallest eigenvalue of the incremental energy
        against the stress-free one: > 0 stable, 1 stress free), ``critical_mode(time)``,
        ``critical_margin(time)``, scalars ``onset_time`` [day] (NaN: stable throughout;
        the first crossing of zero, by the root of a cubic in time through the outputs
        around it), ``onset_mode``, the edge's stretch ratio
        ``edge_stretch_ratio(time)``, the half-space criterion ``half_space(time)`` and
        the edge shape of the critical eigenmode at onset ``edge_radial(theta)``,
        ``edge_tangential(theta)`` (normalised displacements of the wound edge).
    """
    import xarray as xr

    from ..validation import check_number

    ns = parse_modes(modes)
    if load not in LOADS:
        raise ParameterError(f"load = {load!r} is not one of {', '.join(LOADS)}",
                             name="load", value=load, valid=", ".join(LOADS))
    density = check_number(density, "density", low=0.25, high=64.0)
    dense = times is not None or every is not None
    ds = _dense_dataset(result, times, every) if dense else _as_dataset(result)
    times = np.asarray(ds.time.values, dtype=float)
    law_at = _laws_of(ds, material)
    grids = _grids(ds)
    margin = np.full((times.size, ns.size), np.nan)
    ratio = np.full(times.size, np.nan)
    half = np.full(times.size, np.nan)
    states: list[AnnulusState] = []
    for i, t in enumerate(times):
        st = _state(ds, i, grids)
        states.append(st)
        law = law_at(float(t))
        margin[i] = _margins(st, law, ns, load, density)
        ar, at, az, trr = st.at(np.array([st.r[0]]))
        ratio[i] = float(at[0] / ar[0])
        if st.inner is not None:
            half[i] = float(half_space_margin(law, ar, at, az, trr, load)[0])
    crit_idx = np.where(np.all(np.isnan(margin), axis=1), 0,
                        np.nanargmin(np.where(np.isnan(margin), np.inf, margin), axis=1))
    crit_margin = margin[np.arange(times.size), crit_idx]
    crit_mode = ns[crit_idx].astype(float)
    crit_mode[np.isnan(crit_margin)] = np.nan
    onset, onset_mode, onset_index = math.nan, math.nan, -1
    note = "stable at every output"
    if times.size and crit_margin[0] <= 0:
        onset, onset_mode, onset_index = float(times[0]), float(crit_mode[0]), 0
        note = "unstable at the first output"
    else:
        first: list[tuple[float, int]] = []
        for k in range(ns.size):
            y = margin[:, k]
            neg = np.nonzero((y[1:] <= 0) & (y[:-1] > 0))[0]
            if neg.size:
                first.append((_crossing(times, y, int(neg[0])), k))
        if first:
            onset, k = min(first)
            onset_mode = float(ns[k])
            onset_index = int(np.searchsorted(times, onset))
            note = "unstable from the onset time"
    theta = np.linspace(0.0, 2 * np.pi, 721)
    edge_r = np.full(theta.size, np.nan)
    edge_t = np.full(theta.size, np.nan)
    if onset_index >= 0:
        i = min(onset_index, times.size - 1)
        n = int(onset_mode)
        _, u, v = _eigenmode(states[i], law_at(float(times[i])), n, load, density)
        edge_r, edge_t = u * np.cos(n * theta), v * np.sin(n * theta)
    out = xr.Dataset(
        coords={"time": ("time", times, {"units": "day", "long_name": "time"}),
                "mode": ("mode", ns, {"units": "1", "long_name": "circumferential mode n"}),
                "theta": ("theta", theta, {"units": "rad", "long_name": "polar angle"})})
    out["margin"] = (("time", "mode"), margin, {
        "units": "1", "long_name": "stability margin: lowest eigenvalue of the incremental "
        "energy against the stress-free one (> 0 stable)"})
    out["critical_mode"] = ("time", crit_mode, {"units": "1",
                                                 "long_name": "mode of least margin"})
    out["critical_margin"] = ("time", crit_margin, {"units": "1",
                                                     "long_name": "least margin over modes"})
    out["edge_stretch_ratio"] = ("time", ratio, {
        "units": "1", "long_name": "elastic stretch ratio alpha_theta/alpha_r at the edge"})
    out["half_space"] = ("time", half, {
        "units": "1", "long_name": "half-space surface-instability function at the edge's "
        "stretches and load (> 0 stable; its zero is the short-wave limit)"})
    out["onset_time"] = ((), onset, {"units": "day", "long_name": "first loss of stability"})
    out["onset_mode"] = ((), onset_mode, {"units": "1", "long_name": "mode at onset"})
    out["edge_radial"] = ("theta", edge_r, {
        "units": "1", "long_name": "radial displacement of the wound edge in the critical "
        "eigenmode at onset (normalised)"})
    out["edge_tangential"] = ("theta", edge_t, {
        "units": "1", "long_name": "circumferential displacement of the wound edge in the "
        "critical eigenmode at onset (normalised)"})
    a_onset = (float(np.interp(onset, times, ds["wound_radius"].values))
               if math.isfinite(onset) else math.nan)
    out.attrs.update(
        title="morphowound stability analysis", load=load, density=density,
        modes=f"{int(ns[0])}:{int(ns[-1])}" if ns.size == ns[-1] - ns[0] + 1 else
        ",".join(str(int(x)) for x in ns),
        note=note, wound_radius_at_onset_mm=a_onset,
        critical_mode_at_cap=int(math.isfinite(onset_mode) and onset_mode == ns[-1]),
        perturbations="plane, cos(n theta), lambda held, growth frozen; z modes not treated",
        run_parameters=ds.attrs.get("parameters", "{}"),
    )
    return out


def stability_summary(st: xr.Dataset) -> dict[str, Any]:
    """The JSON object of ``morphowound stability --json``."""

    def num(x: Any) -> float | None:
        v = float(x)
        return v if math.isfinite(v) else None

    onset = num(st["onset_time"].values)
    return {
        "times": [float(t) for t in st.time.values],
        "modes": [int(n) for n in st.mode.values],
        "critical_mode": [None if not np.isfinite(v) else int(v)
                          for v in st["critical_mode"].values],
        "critical_margin": [num(v) for v in st["critical_margin"].values],
        "margin": [[num(v) for v in row] for row in st["margin"].values],
        "onset_time": onset,
        "onset_mode": None if onset is None else int(st["onset_mode"].values),
        "critical_mode_at_cap": bool(st.attrs.get("critical_mode_at_cap", 0)),
        "load": st.attrs.get("load"),
        "note": st.attrs.get("note"),
    }


def plot_stability(st: xr.Dataset, modes: Sequence[int] | None = None) -> Figure:
    """Margin against time for a few modes, and the wrinkled edge at onset over the circle."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4.2), layout="constrained")
    ax, ax2 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.6, 1]})
    ns = [int(n) for n in st.mode.values]
    if modes is None:
        picks = {ns[0], ns[-1], ns[len(ns) // 2]}
        if np.isfinite(float(st["onset_mode"].values)):
            picks.add(int(st["onset_mode"].values))
        modes = sorted(picks)
    t = st.time.values
    for n in modes:
        ax.plot(t, st["margin"].sel(mode=n).values, label=f"n = {n}")
    ax.axhline(0.0, color="k", lw=0.8)
    onset = float(st["onset_time"].values)
    if math.isfinite(onset):
        ax.axvline(onset, color="0.4", ls="--", lw=0.8)
    ax.set_xlabel("time [day]")
    ax.set_ylabel("stability margin [-]")
    ax.set_title(f"margin ({st.attrs.get('load', '')} edge loads)")
    ax.legend(fontsize=8)
    th = st.theta.values
    ax2.plot(np.cos(th), np.sin(th), color="0.6", lw=1, label="circular edge")
    if math.isfinite(onset):
        n = int(st["onset_mode"].values)
        eps = 0.6 / max(n, 1) ** 0.5 * 0.25
        rr = 1.0 + eps * st["edge_radial"].values
        tt = th + eps * st["edge_tangential"].values
        ax2.plot(rr * np.cos(tt), rr * np.sin(tt), color="C3", lw=1.2,
                 label=f"mode {n} at t = {onset:.2f} day")
        ax2.set_title("edge at onset (exaggerated)")
    else:
        ax2.set_title("no wrinkling at any output")
    ax2.set_aspect("equal")
    ax2.axis("off")
    ax2.legend(fontsize=8, loc="lower center", bbox_to_anchor=(0.5, -0.15))
    return fig
