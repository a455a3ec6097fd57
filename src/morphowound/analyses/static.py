r"""The static analyses of Sec 2 of the paper, one function per figure (Figs 3-8).

Each function returns an :class:`xarray.Dataset` whose variables and
coordinates all carry ``units`` and ``long_name``, with the parameters and
provenance in the global attributes. The mechanics is solved numerically with
the package's spectral kernel (:mod:`morphowound.mechanics`, any strain
energy); where the paper has a closed form (neo-Hookean) it is evaluated too
and the difference is recorded, so each dataset checks itself.

=========  =====================================  ==========================================
figure     function                               what
=========  =====================================  ==========================================
Fig 3      :func:`residual_stress_vs_domain`      T_res against the domain radius B (Eqs 16-20)
Fig 4      :func:`residual_stress_vs_modulus`     T_res against mu, and the mu band it implies
Fig 5      :func:`contraction_alone_stress`       edge stress for contraction alone (Eq 21)
Fig 6      :func:`contraction_alone_profiles`     T_rr, T_tt across the annulus, contraction alone
Fig 7      :func:`homogeneous_growth_map`         the (gamma_r, gamma_theta) plane (Eq 23)
Fig 8      :func:`homogeneous_growth_profiles`    stresses under homogeneous growth (Eq 22)
=========  =====================================  ==========================================
"""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt
import xarray as xr
from scipy.optimize import brentq

from .. import closed_forms as cf
from .._version import __version__
from ..errors import ParameterError, SolverError
from ..grid import Grid
from ..materials import StrainEnergy, material_from_parameters
from ..mechanics import Stress, axial_load, quasi_static_stress
from ..parameters import Parameters, describe_set, parameters
from ..reference_state import solve_reference_state
from ..validation import check_integer

__all__ = [
    "GROWTH_REGIONS",
    "contraction_alone_profiles",
    "contraction_alone_stress",
    "homogeneous_growth_map",
    "homogeneous_growth_profiles",
    "residual_stress_vs_domain",
    "residual_stress_vs_modulus",
]

Array = npt.NDArray[np.float64]

CITATION = (
    "L. G. Bowden, H. M. Byrne, P. K. Maini and D. E. Moulton, A morphoelastic model for "
    "dermal wound closure, Biomech. Model. Mechanobiol. 15 (2016) 663-681, "
    "doi:10.1007/s10237-015-0716-7"
)

#: Tissue strength quoted in Sec 2.6 (diabetic mouse dermis tears at 0.5 MPa) [MPa].
TEAR_STRESS = 0.5

#: The six regions of Fig 7, as signs of (a - A0, b - B0, gamma_r gamma_theta - 1).
#: The paper names regions 4 (isotropic growth, the wound expands) and 5, 6 (a < A0
#: on either side of b = B0); the others are numbered on around (1, 1), see
#: :func:`homogeneous_growth_map`.
GROWTH_REGIONS: dict[int, tuple[int, int, int]] = {
    1: (-1, -1, -1),
    2: (+1, -1, -1),
    3: (+1, +1, -1),
    4: (+1, +1, +1),
    5: (-1, +1, +1),
    6: (-1, -1, +1),
}


def _region_text(signs: tuple[int, int, int]) -> str:
    a, b, g = ("<" if s < 0 else ">" for s in signs)
    return f"a {a} A0, b {b} B0, gamma_r*gamma_theta {g} 1"


# --------------------------------------------------------------------------- helpers


def _params(params: Parameters | None) -> Parameters:
    return parameters() if params is None else params


def _as_positive_array(name: str, values: float | Sequence[float] | Array) -> Array:
    x = np.atleast_1d(np.asarray(values, dtype=float))
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)) or np.any(x <= 0):
        raise ParameterError(
            f"{name} = {values!r} must be a non-empty 1-D sequence of finite numbers > 0 "
            "(valid range (0, inf))"
        )
    return x


def _as_finite_array(name: str, values: float | Sequence[float] | Array) -> Array:
    x = np.atleast_1d(np.asarray(values, dtype=float))
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
        raise ParameterError(
            f"{name} = {values!r} must be a non-empty 1-D sequence of finite numbers "
            "(valid range (-inf, inf))"
        )
    return x


def _check_int(name: str, value: int, low: int) -> int:
    return check_integer(value, name, low=low)


def provenance(params: Parameters, figure: int, title: str, **extra: object) -> dict[str, object]:
    """The global attributes of a study's Dataset: what, from which paper figure, with
    which parameters and morphowound version (shared by the studies of Figs 3-16)."""
    attrs: dict[str, object] = {
        "title": title,
        "figure": f"Bowden2016 Fig {figure}",
        "source": CITATION,
        "references": "Bowden2016",
        "parameter_set": describe_set(params),
        "parameters": json.dumps(params.to_dict(), sort_keys=True),
        "material": str(params.material),
        "morphowound_version": __version__,
        "history": f"{_dt.datetime.now(_dt.UTC).isoformat(timespec='seconds')} "
        f"morphowound.analyses.static",
    }
    for key, value in extra.items():
        attrs[key] = value
    return attrs


def var(dims: str | tuple[str, ...], data: object, units: str, long_name: str
             ) -> xr.Variable:
    """A labelled variable of a study's Dataset (``units`` and ``long_name`` attributes)."""
    return xr.Variable(dims, np.asarray(data), attrs={"units": units, "long_name": long_name})


def _neo_hookean(params: Parameters) -> bool:
    if params.material == "neo_hookean":
        return True
    return params.material == "mooney_rivlin" and params.c2 == 0


def _ungrown(grid: Grid) -> Array:
    return np.ones((3, grid.n))


def _edge_held_stress(
    grid: Grid, material: StrainEnergy, a: float, lam: float, T_res: float
) -> Stress:
    """Ungrown annulus held at inner radius ``a`` with T_rr(B0) = T_res, for a given lambda.

    T_rr is affine in the edge traction, so the contraction c that gives the
    outer condition follows from one evaluation without traction.
    """
    gamma = _ungrown(grid)
    free = quasi_static_stress(grid, material, gamma, a, lam, 0.0)
    c = (T_res - float(free.T_rr[-1])) / a
    return quasi_static_stress(grid, material, gamma, a, lam, c)


def _bracket_up(fun: Callable[[float], float], lo: float, hi: float) -> tuple[float, float]:
    """Widen [lo, hi] (geometrically, both ways, within (1e-3, 1e3)) until fun changes sign."""
    f_lo, f_hi = fun(lo), fun(hi)
    while np.sign(f_lo) == np.sign(f_hi):
        if lo < 1e-3 or hi > 1e3:
            raise SolverError("no sign change found while bracketing the axial stretch")
        lo, hi = lo / 1.5, hi * 1.5
        f_lo, f_hi = fun(lo), fun(hi)
    return lo, hi


def _stretch_for_load(
    grid: Grid, material: StrainEnergy, a: float, T_res: float, N_z: float
) -> float:
    """The axial stretch for which the edge-held ungrown annulus carries the axial load N_z [N]."""
    gamma = _ungrown(grid)

    def residual(lam: float) -> float:
        s = _edge_held_stress(grid, material, a, lam, T_res)
        return float(axial_load(grid, gamma, s, lam)) - N_z

    lo, hi = _bracket_up(residual, 0.8, 1.2)
    return float(brentq(residual, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))


# --------------------------------------------------------------------------- Fig 3


def residual_stress_vs_domain(
    params: Parameters | None = None,
    *,
    B: Sequence[float] | Array | None = None,
    mu: Sequence[float] | Array = (0.1, 0.3, 0.5),
) -> xr.Dataset:
    r"""Residual tension against the domain radius for several shear moduli (Fig 3).

    For each (mu, B) the reference state is solved from the recoil
    (Eqs 16, 19, 20; :func:`morphowound.solve_reference_state`), so B0, lambda_2
    and T_res all change with B.

    Parameters
    ----------
    params : Parameters, optional
        Base parameters (A, a_R, L, material); default the ``bowden2016`` set. [-]
    B : sequence of float, optional
        Domain radii; each must exceed a_R. Default 5 to 60 mm in 1 mm steps. [mm]
    mu : sequence of float, optional
        Shear moduli, one curve each (the paper's 0.1, 0.3, 0.5). [MPa]

    Returns
    -------
    xarray.Dataset
        Coordinates ``mu`` [MPa], ``B`` [mm]; variables ``T_res`` [MPa], ``B0``,
        ``A0`` [mm], ``lambda_2`` [-] on (mu, B).

    Raises
    ------
    ParameterError
        If a value of B does not exceed a_R, or mu is not positive.
    """
    p = _params(params)
    B_ = _as_positive_array("B", np.arange(5.0, 60.5, 1.0) if B is None else B)
    mu_ = _as_positive_array("mu", mu)
    if np.any(p.a_R >= B_):
        raise ParameterError(
            f"B = {B_.min()!r} mm must exceed a_R = {p.a_R} mm (valid range B > a_R)"
        )
    out = {k: np.empty((mu_.size, B_.size)) for k in ("T_res", "B0", "A0", "lambda_2")}
    for i, m in enumerate(mu_):
        for j, b in enumerate(B_):
            rs = solve_reference_state(p.with_values(mu=m, B=b))
            out["T_res"][i, j] = rs.T_res
            out["B0"][i, j] = rs.B0
            out["A0"][i, j] = rs.A0
            out["lambda_2"][i, j] = rs.lambda_2
    dims = ("mu", "B")
    ds = xr.Dataset(
        {
            "T_res": var(dims, out["T_res"], "MPa", "residual tension T_res"),
            "B0": var(dims, out["B0"], "mm", "stress-free outer radius B0"),
            "A0": var(dims, out["A0"], "mm", "stress-free wound radius A0"),
            "lambda_2": var(dims, out["lambda_2"], "1", "axial stretch of the recoiled state"),
        },
        coords={
            "mu": var("mu", mu_, "MPa", "shear modulus"),
            "B": var("B", B_, "mm", "domain radius B (intact skin)"),
        },
        attrs=provenance(
            p, 3, "Residual stress against the domain radius (Eqs 16-20)",
            A=p.A, a_R=p.a_R, L=p.L,
        ),
    )
    return ds


# --------------------------------------------------------------------------- Fig 4


def _mu_for_tension(p: Parameters, target: float, mu_guess: float) -> float:
    """The shear modulus whose computed residual tension equals ``target`` [MPa]."""

    def f(m: float) -> float:
        return solve_reference_state(p.with_values(mu=m)).T_res - target

    lo, hi = mu_guess / 2.0, mu_guess * 2.0
    while f(lo) > 0.0:
        lo /= 2.0
    while f(hi) < 0.0:
        hi *= 2.0
    return float(brentq(f, lo, hi, xtol=1e-14, rtol=1e-13))


def residual_stress_vs_modulus(
    params: Parameters | None = None,
    *,
    mu: Sequence[float] | Array | None = None,
    band: tuple[float, float] = (0.005, 0.1),
) -> xr.Dataset:
    r"""Residual tension against the shear modulus, and the modulus band it implies (Fig 4).

    Parameters
    ----------
    params : Parameters, optional
        Base parameters (A, a_R, B, material). [-]
    mu : sequence of float, optional
        Shear moduli; default 0.005 to 0.7 MPa. [MPa]
    band : (float, float), optional
        Range of residual stress reported in the literature (Sec 2.5). [MPa]

    Returns
    -------
    xarray.Dataset
        Coordinate ``mu`` [MPa]; variables ``T_res`` [MPa], ``T_res_per_mu`` [-]
        and the 0-d ``mu_lower``, ``mu_upper`` [MPa]: the moduli whose residual
        tension equals the band ends (the paper reads 0.02 < mu < 0.52), and
        ``T_res_lower``, ``T_res_upper`` [MPa], the band itself.

    Notes
    -----
    For the neo-Hookean law the recoil conditions (Eqs 19, 20) are
    homogeneous in mu, so B0 and lambda_2 do not depend on mu and
    T_res = mu (s^2 - s^-4) is exactly linear in mu (Eq 16).
    """
    p = _params(params)
    mu_ = _as_positive_array("mu", np.linspace(0.005, 0.7, 140) if mu is None else mu)
    lo, hi = float(band[0]), float(band[1])
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ParameterError(f"band = {band!r} MPa must satisfy 0 < low < high")
    t_res = np.array([solve_reference_state(p.with_values(mu=m)).T_res for m in mu_])
    slope = float(solve_reference_state(p).T_res / p.mu)
    mu_lo = _mu_for_tension(p, lo, lo / slope)
    mu_hi = _mu_for_tension(p, hi, hi / slope)
    ds = xr.Dataset(
        {
            "T_res": var("mu", t_res, "MPa", "residual tension T_res"),
            "T_res_per_mu": var("mu", t_res / mu_, "1", "residual tension over shear modulus"),
            "mu_lower": var((), mu_lo, "MPa", "shear modulus giving the lowest reported T_res"),
            "mu_upper": var((), mu_hi, "MPa", "shear modulus giving the highest reported T_res"),
            "T_res_lower": var((), lo, "MPa", "lowest residual stress reported (Sec 2.5)"),
            "T_res_upper": var((), hi, "MPa", "highest residual stress reported (Sec 2.5)"),
        },
        coords={"mu": var("mu", mu_, "MPa", "shear modulus")},
        attrs=provenance(
            p, 4, "Residual stress against the shear modulus (Eq 16)",
            paper_mu_range="0.02 < mu < 0.52 MPa",
        ),
    )
    return ds


# --------------------------------------------------------------------------- Fig 5


def contraction_alone_stress(
    params: Parameters | None = None,
    *,
    mu: Sequence[float] | Array | None = None,
    N_z: Sequence[float] | Array = (-10.0, -5.0, 0.0, 5.0, 10.0),
    a_c: float = 1.8,
    n_nodes: int = 64,
) -> xr.Dataset:
    r"""Edge stress needed to hold the ungrown wound at radius ``a_c`` (Fig 5, Eq 21).

    For each mu the reference state (A0, B0, T_res) is solved from the recoil;
    then, with G = I and a = a_c, the spectral mechanics gives T_rr across
    the annulus for the edge traction that makes T_rr(B0) = T_res, and lambda
    is found so that the axial load equals N_z (Eq 19). The inner stress is
    T_rr(A0).

    Parameters
    ----------
    params : Parameters, optional
        Base parameters (A, a_R, B, material). [-]
    mu : sequence of float, optional
        Shear moduli; default 0.01 to 0.5 MPa. [MPa]
    N_z : sequence of float, optional
        Applied axial loads, one curve each. [N]
    a_c : float, optional
        Contracted wound radius (Sec 2.6: 1.8 mm, an 80 % area reduction). [mm]
    n_nodes : int, optional
        Grid nodes (64 gives about 1e-13 MPa). [-]

    Returns
    -------
    xarray.Dataset
        Coordinates ``N_z`` [N], ``mu`` [MPa]; variables on (N_z, mu):
        ``inner_stress`` (T_rr at the wound edge) and ``inner_hoop_stress`` [MPa],
        ``lam`` [-], ``inner_stress_eq21`` (corrected Eq 21 at the same lambda,
        neo-Hookean only, else NaN) [MPa]; on mu: ``T_res`` [MPa]; on N_z:
        ``mu_at_tear_stress`` (the mu above which the edge stress exceeds
        0.5 MPa, NaN if not within the mu range) [MPa].
    """
    p = _params(params)
    mu_ = _as_positive_array("mu", np.linspace(0.01, 0.5, 50) if mu is None else mu)
    nz = _as_finite_array("N_z", N_z)
    a_c = float(_as_positive_array("a_c", a_c)[0])
    n_nodes = _check_int("n_nodes", n_nodes, 8)
    shape = (nz.size, mu_.size)
    inner, hoop, lam, eq21 = (np.full(shape, np.nan) for _ in range(4))
    t_res = np.empty(mu_.size)
    for j, m in enumerate(mu_):
        pm = p.with_values(mu=m)
        rs = solve_reference_state(pm)
        t_res[j] = rs.T_res
        if a_c >= rs.B0:
            raise ParameterError(f"a_c = {a_c!r} mm must be below B0 = {rs.B0:.6g} mm")
        grid = Grid(n_nodes, rs.A0, rs.B0)
        material = material_from_parameters(pm)
        for i, load in enumerate(nz):
            lam_ij = _stretch_for_load(grid, material, a_c, rs.T_res, float(load))
            s = _edge_held_stress(grid, material, a_c, lam_ij, rs.T_res)
            lam[i, j] = lam_ij
            inner[i, j] = s.T_rr[0]
            hoop[i, j] = s.T_tt[0]
            if _neo_hookean(pm):
                eq21[i, j] = cf.contraction_alone_inner_stress(
                    rs.A0, rs.B0, a_c, lam_ij, m, rs.T_res
                )
    tear = np.array([_first_crossing(mu_, inner[i], TEAR_STRESS) for i in range(nz.size)])
    diff = np.nanmax(np.abs(inner - eq21)) if np.any(np.isfinite(eq21)) else np.nan
    dims = ("N_z", "mu")
    return xr.Dataset(
        {
            "inner_stress": var(dims, inner, "MPa", "radial stress at the wound edge T_rr(A0)"),
            "inner_hoop_stress": var(
                dims, hoop, "MPa", "circumferential stress at the wound edge T_tt(A0)"
            ),
            "lam": var(dims, lam, "1", "axial stretch lambda"),
            "inner_stress_eq21": var(
                dims, eq21, "MPa", "radial stress at the wound edge from the corrected Eq 21"
            ),
            "T_res": var("mu", t_res, "MPa", "residual tension T_res"),
            "mu_at_tear_stress": var(
                "N_z", tear, "MPa", "shear modulus above which T_rr(A0) exceeds 0.5 MPa"
            ),
        },
        coords={
            "N_z": var("N_z", nz, "N", "applied axial load N_z"),
            "mu": var("mu", mu_, "MPa", "shear modulus"),
        },
        attrs=provenance(
            p, 5, "Wound-edge stress for closure by contraction alone (Eq 21)",
            a_c=a_c, n_nodes=n_nodes, tear_stress=TEAR_STRESS,
            eq21_max_abs_difference=float(diff),
        ),
    )


def _first_crossing(x: Array, y: Array, level: float) -> float:
    """The first x at which y rises through ``level`` (linear interpolation), NaN if none."""
    above = np.nonzero(y >= level)[0]
    if above.size == 0:
        return float("nan")
    k = int(above[0])
    if k == 0:
        return float("nan") if y[0] > level else float(x[0])
    return float(x[k - 1] + (level - y[k - 1]) * (x[k] - x[k - 1]) / (y[k] - y[k - 1]))


# --------------------------------------------------------------------------- Fig 6


def contraction_alone_profiles(
    params: Parameters | None = None,
    *,
    mu: float = 0.2,
    lam: float = 1.0,
    a_c: float = 1.8,
    n_points: int = 201,
    n_nodes: int = 64,
) -> xr.Dataset:
    r"""Radial and circumferential stress across the annulus for contraction alone (Fig 6).

    Parameters
    ----------
    params : Parameters, optional
        Base parameters (A, a_R, B, material); ``mu`` overrides its modulus. [-]
    mu : float, optional
        Shear modulus (Fig 6: 0.2). [MPa]
    lam : float, optional
        Axial stretch, imposed (Fig 6: the planar case 1). [-]
    a_c : float, optional
        Contracted wound radius. [mm]
    n_points : int, optional
        Output points, uniform in R0 on [A0, B0]. [-]
    n_nodes : int, optional
        Spectral grid nodes. [-]

    Returns
    -------
    xarray.Dataset
        Coordinate ``R0`` [mm]; variables ``r`` [mm], ``T_rr``, ``T_tt``,
        ``T_zz`` [MPa]; 0-d ``inner_stress``, ``T_res`` [MPa] and ``axial_load``
        [N] (the load that this lambda implies). Attribute
        ``closed_form_max_abs_difference`` [MPa]: against the corrected Eq 21
        profile (neo-Hookean).
    """
    p = _params(params).with_values(mu=mu)
    lam = float(_as_positive_array("lam", lam)[0])
    a_c = float(_as_positive_array("a_c", a_c)[0])
    n_points = _check_int("n_points", n_points, 2)
    n_nodes = _check_int("n_nodes", n_nodes, 8)
    rs = solve_reference_state(p)
    grid = Grid(n_nodes, rs.A0, rs.B0)
    s = _edge_held_stress(grid, material_from_parameters(p), a_c, lam, rs.T_res)
    nz = float(axial_load(grid, _ungrown(grid), s, lam))
    R0 = np.linspace(rs.A0, rs.B0, n_points)
    fields = {k: grid.interpolate(getattr(s, k), R0) for k in ("r", "T_rr", "T_tt", "T_zz")}
    diff = float("nan")
    if _neo_hookean(p):
        _, t_rr, t_tt, t_zz = cf.contraction_alone_profiles(
            R0, rs.A0, rs.B0, a_c, lam, p.mu, rs.T_res
        )
        pairs = (("T_rr", t_rr), ("T_tt", t_tt), ("T_zz", t_zz))
        diff = float(max(np.max(np.abs(t - fields[k])) for k, t in pairs))
    return xr.Dataset(
        {
            "r": var("R0", fields["r"], "mm", "current radius r"),
            "T_rr": var("R0", fields["T_rr"], "MPa", "radial stress T_rr"),
            "T_tt": var("R0", fields["T_tt"], "MPa", "circumferential stress T_tt"),
            "T_zz": var("R0", fields["T_zz"], "MPa", "axial stress T_zz"),
            "inner_stress": var((), s.T_rr[0], "MPa", "radial stress at the wound edge"),
            "T_res": var((), rs.T_res, "MPa", "residual tension T_res"),
            "axial_load": var((), nz, "N", "axial load N_z implied by lambda"),
        },
        coords={"R0": var("R0", R0, "mm", "reference radius R0")},
        attrs=provenance(
            p, 6, "Stresses across the annulus for contraction alone",
            a_c=a_c, lam=lam, A0=rs.A0, B0=rs.B0, n_nodes=n_nodes,
            closed_form_max_abs_difference=diff,
        ),
    )


# --------------------------------------------------------------------------- Fig 7


def _outer_curve_residual(gr: Array, gt: Array, A0: float, B0: float) -> Array:
    """Eq 23 at the inner radius for which b = B0; -inf where none exists (then b > B0)."""
    a2 = B0**2 - gr * gt * (B0**2 - A0**2)
    ok = a2 > 0
    out = np.full(np.broadcast(gr, gt).shape, -np.inf)
    a = np.sqrt(np.where(ok, a2, 1.0))
    val = cf.homogeneous_growth_residual(a, gr, gt, A0, B0)
    out[ok] = np.broadcast_to(val, out.shape)[ok]
    return out


def _inner_curve_residual(gr: Array, gt: Array, A0: float, B0: float) -> Array:
    """Eq 23 at a = A0 (its zero set is the curve a = A0 of Fig 7)."""
    return cf.homogeneous_growth_residual(A0, gr, gt, A0, B0)


def _curve(
    fun: Callable[[Array, Array, float, float], Array],
    gamma_r: Array,
    gamma_theta: Array,
    A0: float,
    B0: float,
) -> Array:
    """For each gamma_r, the gamma_theta in the window where fun changes sign (NaN if none)."""
    out = np.full(gamma_r.size, np.nan)
    for i, gr in enumerate(gamma_r):
        vals = fun(np.full(gamma_theta.size, gr), gamma_theta, A0, B0)
        idx = np.nonzero(np.isfinite(vals[:-1]) & np.isfinite(vals[1:])
                         & (np.sign(vals[:-1]) != np.sign(vals[1:])))[0]
        if idx.size:
            k = int(idx[0])
            out[i] = brentq(
                lambda t, gr=gr: float(fun(np.array(gr), np.array(t), A0, B0)),
                gamma_theta[k], gamma_theta[k + 1], xtol=1e-14, rtol=1e-14,
            )
    return out


def homogeneous_growth_map(
    params: Parameters | None = None,
    *,
    A0: float = 4.0,
    B0: float = 5.0,
    gamma_r: Sequence[float] | Array | None = None,
    gamma_theta: Sequence[float] | Array | None = None,
) -> xr.Dataset:
    r"""The (gamma_r, gamma_theta) plane of homogeneous planar growth (Fig 7, Eq 23).

    Parameters
    ----------
    params : Parameters, optional
        Recorded for provenance only: the curves of Fig 7 do not depend on mu. [-]
    A0, B0 : float, optional
        Reference radii (Fig 7: 4 and 5 mm, a 1 mm proliferative band). [mm]
    gamma_r, gamma_theta : sequence of float, optional
        Window of the plane, increasing; default 0.5 to 2 in steps of 0.01. [-]

    Returns
    -------
    xarray.Dataset
        Coordinates ``gamma_r``, ``gamma_theta`` [-] and ``region`` (1-6).
        On gamma_r: ``gamma_theta_inner`` (the curve a = A0),
        ``gamma_theta_outer`` (b = B0), ``gamma_theta_no_growth``
        (gamma_r gamma_theta = 1); NaN where a curve leaves the window.
        On (gamma_theta, gamma_r): ``a`` and ``b`` [mm], the grown radii
        (Eq 23, 22a), and ``region_number``. On region: ``label_gamma_r``,
        ``label_gamma_theta`` (a point inside each region, for labels).

    Notes
    -----
    The three curves all pass through (1, 1) and cut the plane into six
    sectors, each with fixed signs of (a - A0, b - B0, gamma_r gamma_theta - 1).
    Two of the eight sign patterns cannot occur: area growth
    (gamma_r gamma_theta > 1) with a > A0 forces b > B0, and area loss with
    b > B0 forces a > A0. The paper gives the numbering only through its text:
    region 4 contains isotropic growth gamma_r = gamma_theta > 1 (the wound
    expands: a, b > A0, B0), and regions 5 and 6 are those with a < A0 on
    either side of b = B0. Numbering the sectors in order around (1, 1) from
    there gives :data:`GROWTH_REGIONS` (an inference, not the paper's word).
    """
    p = _params(params)
    A0f, B0f = float(A0), float(B0)
    if not (np.isfinite(A0f) and np.isfinite(B0f) and 0 < A0f < B0f):
        raise ParameterError(f"A0 = {A0!r}, B0 = {B0!r} mm must satisfy 0 < A0 < B0")
    default = np.round(np.arange(0.5, 2.0 + 1e-9, 0.01), 10)
    gr = _as_positive_array("gamma_r", default if gamma_r is None else gamma_r)
    gt = _as_positive_array("gamma_theta", default if gamma_theta is None else gamma_theta)
    for name, v in (("gamma_r", gr), ("gamma_theta", gt)):
        if v.size < 2 or np.any(np.diff(v) <= 0):
            raise ParameterError(f"{name} must be increasing with at least 2 values")
    inner = _curve(_inner_curve_residual, gr, gt, A0f, B0f)
    outer = _curve(_outer_curve_residual, gr, gt, A0f, B0f)
    no_growth = np.where((1.0 / gr >= gt[0]) & (1.0 / gr <= gt[-1]), 1.0 / gr, np.nan)
    GR, GT = np.meshgrid(gr, gt)  # shape (gamma_theta, gamma_r)
    a = cf.homogeneous_growth_inner_radius(GR, GT, A0f, B0f)
    b = np.sqrt(a**2 + GR * GT * (B0f**2 - A0f**2))
    region = _classify(a - A0f, b - B0f, GR * GT - 1.0)
    label_r, label_t = _label_points(region, GR, GT)
    regions = np.arange(1, 7)
    return xr.Dataset(
        {
            "gamma_theta_inner": var("gamma_r", inner, "1", "gamma_theta on the curve a = A0"),
            "gamma_theta_outer": var("gamma_r", outer, "1", "gamma_theta on the curve b = B0"),
            "gamma_theta_no_growth": var(
                "gamma_r", no_growth, "1", "gamma_theta on the line gamma_r gamma_theta = 1"
            ),
            "a": var(("gamma_theta", "gamma_r"), a, "mm", "grown wound radius a (Eq 23)"),
            "b": var(("gamma_theta", "gamma_r"), b, "mm", "grown outer radius b (Eq 22a)"),
            "region_number": var(
                ("gamma_theta", "gamma_r"), region, "1", "region of Fig 7 (0: on a boundary)"
            ),
            "label_gamma_r": var("region", label_r, "1", "gamma_r of the region's label"),
            "label_gamma_theta": var("region", label_t, "1", "gamma_theta of the region's label"),
        },
        coords={
            "gamma_r": var("gamma_r", gr, "1", "radial growth gamma_r"),
            "gamma_theta": var("gamma_theta", gt, "1", "circumferential growth gamma_theta"),
            "region": var("region", regions, "1", "region number of Fig 7"),
        },
        attrs=provenance(
            p, 7, "Grown configurations under homogeneous planar growth (Eq 23)",
            A0=A0f, B0=B0f,
            **{f"region_{k}": _region_text(v) for k, v in GROWTH_REGIONS.items()},
            region_numbering="regions 4-6 from Sec 2.7; 1-3 numbered on around (1, 1) (inferred)",
        ),
    )


def _classify(da: Array, db: Array, dg: Array) -> npt.NDArray[np.int64]:
    """Region number (1-6) of each point from the signs of a - A0, b - B0, g - 1 (0 on a curve)."""
    out = np.zeros(da.shape, dtype=np.int64)
    for number, (sa, sb, sg) in GROWTH_REGIONS.items():
        out[(np.sign(da) == sa) & (np.sign(db) == sb) & (np.sign(dg) == sg)] = number
    return out


def _label_points(
    region: npt.NDArray[np.int64], GR: Array, GT: Array
) -> tuple[Array, Array]:
    """A point well inside each region: farthest from other regions and from the window edge.

    Distances are measured in the window scaled to the unit square.
    """
    lr, lt = np.full(6, np.nan), np.full(6, np.nan)
    span_r = GR.max() - GR.min()
    span_t = GT.max() - GT.min()
    x = (GR.ravel() - GR.min()) / span_r
    y = (GT.ravel() - GT.min()) / span_t
    pts = np.column_stack([x, y])
    lab = region.ravel()
    for k in range(1, 7):
        inside = pts[lab == k]
        outside = pts[lab != k]
        if inside.size == 0:
            continue
        cand = inside[:: max(1, inside.shape[0] // 400)]
        edge = np.minimum.reduce([cand[:, 0], 1 - cand[:, 0], cand[:, 1], 1 - cand[:, 1]])
        far = np.array([np.min(np.hypot(*(outside - c).T)) for c in cand])
        best = cand[int(np.argmax(np.minimum(far, edge)))]
        lr[k - 1] = GR.min() + best[0] * span_r
        lt[k - 1] = GT.min() + best[1] * span_t
    return lr, lt


# --------------------------------------------------------------------------- Fig 8


def _grown_stress(grid: Grid, material: StrainEnergy, gamma: Array, a: float) -> Stress:
    return quasi_static_stress(grid, material, gamma, a, 1.0, 0.0)


def homogeneous_growth_profiles(
    params: Parameters | None = None,
    *,
    gamma_r: float = 1.6,
    gamma_theta: float = 0.95,
    A0: float = 4.0,
    B0: float = 5.0,
    mu: float | None = None,
    n_points: int = 201,
    n_nodes: int = 64,
) -> xr.Dataset:
    r"""Stresses across the annulus under homogeneous planar growth (Fig 8, Eq 22).

    The annulus grows with constant gamma_r, gamma_theta (gamma_z = lambda = 1)
    and both edges are stress free; the spectral mechanics is solved for the
    wound radius a that makes T_rr(B0) = 0 and compared with Eq 23.

    Parameters
    ----------
    params : Parameters, optional
        Base parameters (material, mu). [-]
    gamma_r, gamma_theta : float, optional
        Growth factors (Fig 8: 1.6, 0.95, close to the curve b = B0 of Fig 7). [-]
    A0, B0 : float, optional
        Reference radii. Default: Fig 7's 4 and 5 mm (see Notes). [mm]
    mu : float, optional
        Shear modulus; default that of ``params`` (0.2, as in Fig 8). [MPa]
    n_points : int, optional
        Output points, uniform in R0. [-]
    n_nodes : int, optional
        Spectral grid nodes (64 reach 1e-14 MPa for B0/A0 up to 5). [-]

    Returns
    -------
    xarray.Dataset
        Coordinate ``R0`` [mm]; variables ``r`` [mm], ``T_rr``, ``T_tt``,
        ``T_zz`` [MPa]; 0-d ``a``, ``b`` [mm] (numerical) and ``a_eq23`` [mm]
        (closed form, neo-Hookean; NaN otherwise), ``region_number``.

    Notes
    -----
    Fig 8's caption quotes A = 4, a_R = 4.4, B = 20 mm (the reference-state
    geometry A0 = 3.876, B0 = 19.38 mm) but also says that
    (1.6, 0.95) is close to the curve b = B0 of Fig 7. Eq 23 depends on
    the geometry only through B0/A0; with B0/A0 = 5 the point (1.6, 0.95)
    gives b = 1.21 B0, far from b = B0 (the curve there is at gamma_theta =
    0.649), while with Fig 7's A0 = 4, B0 = 5 it gives b = 1.019 B0. We
    therefore default to A0 = 4, B0 = 5; pass the reference-state radii to
    get the other reading.
    """
    p = _params(params)
    if mu is not None:
        p = p.with_values(mu=mu)
    A0f, B0f = float(A0), float(B0)
    if not (np.isfinite(A0f) and np.isfinite(B0f) and 0 < A0f < B0f):
        raise ParameterError(f"A0 = {A0!r}, B0 = {B0!r} mm must satisfy 0 < A0 < B0")
    gr = float(_as_positive_array("gamma_r", gamma_r)[0])
    gt = float(_as_positive_array("gamma_theta", gamma_theta)[0])
    n_points = _check_int("n_points", n_points, 2)
    n_nodes = _check_int("n_nodes", n_nodes, 8)
    grid = Grid(n_nodes, A0f, B0f)
    gamma = np.vstack([np.full(grid.n, gr), np.full(grid.n, gt), np.ones(grid.n)])
    material = material_from_parameters(p)

    def outer(a: float) -> float:
        return float(_grown_stress(grid, material, gamma, a).T_rr[-1])

    guess = float(cf.homogeneous_growth_inner_radius(gr, gt, A0f, B0f))
    lo, hi = guess / 1.5, guess * 1.5
    while outer(lo) > 0:
        lo /= 1.5
    while outer(hi) < 0:
        hi *= 1.5
    a = float(brentq(outer, lo, hi, xtol=1e-15, rtol=1e-15, maxiter=200))
    s = _grown_stress(grid, material, gamma, a)
    R0 = np.linspace(A0f, B0f, n_points)
    fields = {k: grid.interpolate(getattr(s, k), R0) for k in ("r", "T_rr", "T_tt", "T_zz")}
    a23 = guess if _neo_hookean(p) else float("nan")
    diff = float("nan")
    if _neo_hookean(p):
        _, t_rr, t_tt, _ = cf.homogeneous_growth_profiles(R0, gr, gt, A0f, B0f, p.mu)
        diff = float(
            max(np.max(np.abs(t_rr - fields["T_rr"])), np.max(np.abs(t_tt - fields["T_tt"])))
        )
    b = float(s.r[-1])
    region = int(_classify(np.array(a - A0f), np.array(b - B0f), np.array(gr * gt - 1.0)))
    return xr.Dataset(
        {
            "r": var("R0", fields["r"], "mm", "current radius r"),
            "T_rr": var("R0", fields["T_rr"], "MPa", "radial stress T_rr"),
            "T_tt": var("R0", fields["T_tt"], "MPa", "circumferential stress T_tt"),
            "T_zz": var("R0", fields["T_zz"], "MPa", "axial stress T_zz"),
            "a": var((), a, "mm", "grown wound radius a"),
            "b": var((), b, "mm", "grown outer radius b"),
            "a_eq23": var((), a23, "mm", "grown wound radius from Eq 23"),
            "region_number": var((), region, "1", "region of Fig 7 containing this growth"),
        },
        coords={"R0": var("R0", R0, "mm", "reference radius R0")},
        attrs=provenance(
            p, 8, "Stresses under homogeneous planar growth (Eq 22)",
            gamma_r=gr, gamma_theta=gt, A0=A0f, B0=B0f, lam=1.0, n_nodes=n_nodes,
            closed_form_max_abs_difference=diff,
            geometry_choice="A0 = 4, B0 = 5 (Fig 7) by default; see the function's Notes",
        ),
    )
