"""Plots of the static analyses (paper Figs 3-8).

Each ``plot_*`` function takes the Dataset of the matching function in
:mod:`morphowound.analyses.static` and returns a matplotlib ``Figure``
(matplotlib is imported inside the functions; nothing is shown).
:data:`STATIC_FIGURES` maps a paper figure number to ``(compute, plot)``;
:func:`make_figure` runs both.

>>> from morphowound.figures import make_figure
>>> fig = make_figure(5)                      # doctest: +SKIP
>>> fig.savefig("fig5.png")                   # doctest: +SKIP
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from ..analyses import static as analyses
from ..errors import ParameterError
from ..parameters import Parameters

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "STATIC_FIGURES",
    "make_figure",
    "plot_contraction_alone_profiles",
    "plot_contraction_alone_stress",
    "plot_homogeneous_growth_map",
    "plot_homogeneous_growth_profiles",
    "plot_residual_stress_vs_domain",
    "plot_residual_stress_vs_modulus",
]

_STYLES = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)))


def _new_figure(size: tuple[float, float] = (5.2, 3.9)) -> tuple[Figure, Axes]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def _caption(ax: Axes, ds: xr.Dataset) -> None:
    ax.set_title(f"{ds.attrs.get('figure', '')}: {ds.attrs.get('title', '')}", fontsize=8.5)


# --------------------------------------------------------------------------- Figs 3-4


def plot_residual_stress_vs_domain(ds: xr.Dataset) -> Figure:
    """Fig 3: residual tension against the domain radius, one curve per shear modulus."""
    fig, ax = _new_figure()
    for k, mu in enumerate(ds["mu"].values):
        ax.plot(ds["B"], ds["T_res"].sel(mu=mu), linestyle=_STYLES[k % len(_STYLES)],
                color="k", label=rf"$\mu$ = {mu:g} MPa")
    ax.axvline(20.0, color="0.6", lw=0.8, ls=":", label="B = 20 mm (chosen)")
    ax.set_xlabel(r"outer radius $B$ [mm]")
    ax.set_ylabel(r"residual stress $T_{res}$ [MPa]")
    ax.set_xlim(float(ds["B"].min()), float(ds["B"].max()))
    ax.set_ylim(bottom=0.0)
    ax.legend(frameon=False, fontsize=8, loc="lower right")
    _caption(ax, ds)
    return fig


def plot_residual_stress_vs_modulus(ds: xr.Dataset) -> Figure:
    """Fig 4: residual tension against the shear modulus, with the reported stress band."""
    fig, ax = _new_figure()
    lo, hi = float(ds["T_res_lower"]), float(ds["T_res_upper"])
    mu_lo, mu_hi = float(ds["mu_lower"]), float(ds["mu_upper"])
    ax.axhspan(lo, hi, color="tab:blue", alpha=0.12, lw=0,
               label=f"reported {lo:g}–{hi:g} MPa")
    ax.plot(ds["mu"], ds["T_res"], color="k", label=r"$T_{res}$ (Eqs 16–20)")
    for m in (mu_lo, mu_hi):
        ax.axvline(m, color="tab:blue", lw=0.8, ls="--")
    ax.text(mu_hi, 0.5 * (lo + hi), f"  μ = {mu_lo:.3f}–{mu_hi:.3f} MPa",
            fontsize=8, va="center", ha="right")
    ax.set_xlabel(r"shear modulus $\mu$ [MPa]")
    ax.set_ylabel(r"residual stress $T_{res}$ [MPa]")
    ax.set_xlim(0.0, float(ds["mu"].max()))
    ax.set_ylim(bottom=0.0)
    ax.legend(frameon=False, fontsize=8, loc="upper left")
    _caption(ax, ds)
    return fig


# --------------------------------------------------------------------------- Figs 5-6


def plot_contraction_alone_stress(ds: xr.Dataset) -> Figure:
    """Fig 5: wound-edge radial stress for contraction alone against mu, per axial load."""
    fig, ax = _new_figure()
    for k, nz in enumerate(ds["N_z"].values):
        ax.plot(ds["mu"], ds["inner_stress"].sel(N_z=nz), linestyle=_STYLES[k % len(_STYLES)],
                color=f"C{k}", label=rf"$N_z$ = {nz:g} N")
    tear = float(ds.attrs.get("tear_stress", 0.5))
    ax.axhline(tear, color="0.4", lw=0.8, ls=":", label=f"{tear:g} MPa (diabetic dermis tears)")
    ax.set_xlabel(r"shear modulus $\mu$ [MPa]")
    ax.set_ylabel(r"radial stress at the wound edge $T_{rr}(A_0)$ [MPa]")
    ax.set_xlim(float(ds["mu"].min()), float(ds["mu"].max()))
    ax.legend(frameon=False, fontsize=8)
    _caption(ax, ds)
    return fig


def _plot_profiles(ds: xr.Dataset, details: str) -> Figure:
    fig, ax = _new_figure()
    ax.plot(ds["r"], ds["T_rr"], color="k", label=r"$T_{rr}$")
    ax.plot(ds["r"], ds["T_tt"], color="k", ls="--", label=r"$T_{\theta\theta}$")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel(r"current radius $r$ [mm]")
    ax.set_ylabel("stress [MPa]")
    ax.set_xlim(float(ds["r"].min()), float(ds["r"].max()))
    ax.legend(frameon=False, title=details, title_fontsize=8, loc="best")
    _caption(ax, ds)
    return fig


def _mu(ds: xr.Dataset) -> float:
    return float(json.loads(ds.attrs["parameters"])["values"]["mu"])


def plot_contraction_alone_profiles(ds: xr.Dataset) -> Figure:
    """Fig 6: T_rr and T_tt across the annulus for contraction alone, against r."""
    details = (
        rf"$\mu$ = {_mu(ds):g} MPa, $\lambda$ = {ds.attrs['lam']:g}, "
        rf"$a_c$ = {ds.attrs['a_c']:g} mm"
    )
    return _plot_profiles(ds, details)


# --------------------------------------------------------------------------- Figs 7-8


def plot_homogeneous_growth_map(ds: xr.Dataset) -> Figure:
    """Fig 7: the curves a = A0, b = B0, gamma_r gamma_theta = 1 and the six regions."""
    fig, ax = _new_figure((4.8, 4.4))
    gr = ds["gamma_r"]
    ax.plot(gr, ds["gamma_theta_inner"], color="tab:blue", label=r"$a = A_0$")
    ax.plot(gr, ds["gamma_theta_outer"], color="tab:red", ls="--", label=r"$b = B_0$")
    ax.plot(gr, ds["gamma_theta_no_growth"], color="k", ls="--", lw=1.0,
            label=r"$\gamma_r\gamma_\theta = 1$")
    diag = np.clip(gr.values, float(ds["gamma_theta"].min()), float(ds["gamma_theta"].max()))
    ax.plot(gr, diag, color="0.5", ls=":", lw=1.0, label=r"isotropic $\gamma_r = \gamma_\theta$")
    ax.plot([1.6], [0.95], marker="o", ms=4, color="0.3", ls="none", label="Fig 8 (1.6, 0.95)")
    for k in ds["region"].values:
        x = float(ds["label_gamma_r"].sel(region=k))
        y = float(ds["label_gamma_theta"].sel(region=k))
        if np.isfinite(x):
            ax.text(x, y, str(k), ha="center", va="center", fontsize=12, weight="bold")
    ax.set_xlim(float(gr.min()), float(gr.max()))
    ax.set_ylim(float(ds["gamma_theta"].min()), float(ds["gamma_theta"].max()))
    ax.set_xlabel(r"radial growth $\gamma_r$ [–]")
    ax.set_ylabel(r"circumferential growth $\gamma_\theta$ [–]")
    ax.legend(frameon=True, fontsize=7.5, loc="upper right", framealpha=0.9)
    ax.set_title(
        f"{ds.attrs.get('figure', '')}: $A_0$ = {ds.attrs.get('A0', 0):g} mm, "
        f"$B_0$ = {ds.attrs.get('B0', 0):g} mm", fontsize=8.5,
    )
    return fig


def plot_homogeneous_growth_profiles(ds: xr.Dataset) -> Figure:
    """Fig 8: T_rr and T_tt across the annulus under homogeneous growth, against r."""
    details = (
        rf"$\gamma_r$ = {ds.attrs['gamma_r']:g}, $\gamma_\theta$ = {ds.attrs['gamma_theta']:g}, "
        rf"$\mu$ = {_mu(ds):g} MPa, $A_0$ = {ds.attrs['A0']:g}, $B_0$ = {ds.attrs['B0']:g} mm"
    )
    return _plot_profiles(ds, details)


# --------------------------------------------------------------------------- registry

Compute = Callable[..., xr.Dataset]
Plot = Callable[[xr.Dataset], "Figure"]

#: Paper figure number -> (function computing its Dataset, function plotting it).
STATIC_FIGURES: dict[int, tuple[Compute, Plot]] = {
    3: (analyses.residual_stress_vs_domain, plot_residual_stress_vs_domain),
    4: (analyses.residual_stress_vs_modulus, plot_residual_stress_vs_modulus),
    5: (analyses.contraction_alone_stress, plot_contraction_alone_stress),
    6: (analyses.contraction_alone_profiles, plot_contraction_alone_profiles),
    7: (analyses.homogeneous_growth_map, plot_homogeneous_growth_map),
    8: (analyses.homogeneous_growth_profiles, plot_homogeneous_growth_profiles),
}


def make_figure(number: int, params: Parameters | None = None, **options: Any) -> Figure:
    """Compute and plot paper figure ``number`` (3-8).

    Parameters
    ----------
    number : int
        Figure number of the paper. [-]
    params : Parameters, optional
        Parameters passed to the analysis; default the ``bowden2016`` set. [-]
    **options
        Keyword arguments of the analysis function (resolution, ranges).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ParameterError
        If ``number`` is not a static figure.
    """
    if number not in STATIC_FIGURES:
        raise ParameterError(
            f"figure number = {number!r} has no static reproduction; valid: "
            f"{', '.join(map(str, sorted(STATIC_FIGURES)))}"
        )
    compute, plot = STATIC_FIGURES[number]
    return plot(compute(params, **options))
