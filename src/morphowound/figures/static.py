"""Plots of the static analyses (paper Figs 3-8).

Each ``plot_*`` function takes the Dataset of the matching function in
:mod:`morphowound.analyses.static` and returns a matplotlib ``Figure``
(matplotlib is imported inside the functions; nothing is shown).
:data:`morphowound.figures.FIGURES` pairs each with its analysis;
:func:`morphowound.figures.make_figure` runs both.

>>> from morphowound.figures import make_figure
>>> fig = make_figure(5)                      # doctest: +SKIP
>>> fig.savefig("fig5.png")                   # doctest: +SKIP
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from .style import (
    COLORS,
    LINESTYLES,
    heading,
    legend_outside,
    new_figure,
    panel_letters,
    styled,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "plot_contraction_alone_profiles",
    "plot_contraction_alone_stress",
    "plot_homogeneous_growth_map",
    "plot_homogeneous_growth_profiles",
    "plot_residual_stress_vs_domain",
    "plot_residual_stress_vs_modulus",
]


def _style(k: int) -> dict[str, Any]:
    """Line style and colour of the k-th curve of a family (the style's order)."""
    return {"linestyle": LINESTYLES[k % len(LINESTYLES)], "color": COLORS[k % len(COLORS)]}


def _mu(ds: xr.Dataset) -> float:
    return float(json.loads(ds.attrs["parameters"])["values"]["mu"])


# --------------------------------------------------------------------------- Figs 3-4


@styled
def plot_residual_stress_vs_domain(ds: xr.Dataset) -> Figure:
    """Fig 3: residual tension against the domain radius, one curve per shear modulus."""
    fig, ax = new_figure()
    for k, mu in enumerate(ds["mu"].values):
        ax.plot(ds["B"], ds["T_res"].sel(mu=mu), **_style(k), label=rf"$\mu$ = {mu:g} MPa")
    ax.axvline(20.0, color="0.6", lw=0.8, ls=":", label="B = 20 mm (chosen)")
    ax.set_xlabel(r"outer radius $B$ [mm]")
    ax.set_ylabel(r"residual stress $T_{res}$ [MPa]")
    ax.set_xlim(float(ds["B"].min()), float(ds["B"].max()))
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="lower right")
    extra = ""
    if "A" in ds.attrs and "a_R" in ds.attrs:
        extra = rf"$A$ = {ds.attrs['A']:g} mm, $a_R$ = {ds.attrs['a_R']:g} mm"
    heading(fig, ds, extra)
    return fig


@styled
def plot_residual_stress_vs_modulus(ds: xr.Dataset) -> Figure:
    """Fig 4: residual tension against the shear modulus, with the reported stress band."""
    fig, ax = new_figure()
    lo, hi = float(ds["T_res_lower"]), float(ds["T_res_upper"])
    mu_lo, mu_hi = float(ds["mu_lower"]), float(ds["mu_upper"])
    ax.axhspan(lo, hi, color=COLORS[1], alpha=0.12, lw=0,
               label=f"reported {lo:g}–{hi:g} MPa")
    ax.plot(ds["mu"], ds["T_res"], **_style(0), label=r"$T_{res}$ (Eqs 16–20)")
    for m in (mu_lo, mu_hi):
        ax.axvline(m, color=COLORS[1], lw=0.8, ls=LINESTYLES[1])
    ax.text(mu_hi, 0.5 * (lo + hi), f"μ = {mu_lo:.3f}–{mu_hi:.3f} MPa  ",
            va="center", ha="right")
    ax.set_xlabel(r"shear modulus $\mu$ [MPa]")
    ax.set_ylabel(r"residual stress $T_{res}$ [MPa]")
    ax.set_xlim(0.0, float(ds["mu"].max()))
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="upper left")
    heading(fig, ds)
    return fig


# --------------------------------------------------------------------------- Figs 5-6


def _reference_load(nz: np.ndarray) -> float:
    """N_z = 0 if the dataset has it, else the load of smallest magnitude [N]."""
    return 0.0 if np.any(nz == 0.0) else float(nz[np.argmin(np.abs(nz))])


@styled
def plot_contraction_alone_stress(ds: xr.Dataset) -> Figure:
    """Fig 5: wound-edge radial stress for contraction alone against mu, per axial load.

    (a) T_rr(A0) against mu, one curve per N_z, with the tear stress; the
    curves nearly coincide, so (b) shows each one's difference from the
    N_z = 0 curve (from the smallest |N_z| if the dataset has no N_z = 0).
    """
    fig, (ax_a, ax_b) = new_figure(2, 1, height=5.4)
    nz = ds["N_z"].values
    ref = _reference_load(nz)
    stress = ds["inner_stress"]
    delta = stress - stress.sel(N_z=ref)
    for k, load in enumerate(nz):
        label = rf"$N_z$ = {load:g} N"
        ax_a.plot(ds["mu"], stress.sel(N_z=load), **_style(k), label=label)
        ax_b.plot(ds["mu"], delta.sel(N_z=load), **_style(k), label=label)
    tear = float(ds.attrs.get("tear_stress", 0.5))
    ax_a.axhline(tear, color="0.4", lw=0.8, ls=":", label=f"{tear:g} MPa (diabetic dermis tears)")
    ax_a.set_ylabel(r"edge stress $T_{rr}(A_0)$ [MPa]")
    ax_a.legend(handles=ax_a.lines[-1:], loc="lower right")
    ax_b.set_ylabel(rf"$T_{{rr}}(A_0; N_z) - T_{{rr}}(A_0; {{{ref:g}}}\,\mathrm{{N}})$ [MPa]")
    ax_b.axhline(0.0, color="0.7", lw=0.6, zorder=0)
    ax_b.legend(handles=ax_b.lines[: nz.size], loc="center left", bbox_to_anchor=(1.01, 0.5))
    for ax in (ax_a, ax_b):
        ax.set_xlabel(r"shear modulus $\mu$ [MPa]")
        ax.set_xlim(float(ds["mu"].min()), float(ds["mu"].max()))
    panel_letters((ax_a, ax_b))
    extra = rf"$a_c$ = {ds.attrs['a_c']:g} mm" if "a_c" in ds.attrs else ""
    if ref != 0.0:
        extra += rf"; (b) against $N_z$ = {ref:g} N (no $N_z$ = 0)"
    heading(fig, ds, extra.removeprefix("; "))
    return fig


def _plot_profiles(ds: xr.Dataset, extra: str) -> Figure:
    fig, ax = new_figure()
    ax.plot(ds["r"], ds["T_rr"], **_style(0), label=r"$T_{rr}$")
    ax.plot(ds["r"], ds["T_tt"], **_style(1), label=r"$T_{\theta\theta}$")
    ax.axhline(0.0, color="0.7", lw=0.6)
    ax.set_xlabel(r"current radius $r$ [mm]")
    ax.set_ylabel("stress [MPa]")
    ax.set_xlim(float(ds["r"].min()), float(ds["r"].max()))
    ax.legend(loc="best")
    heading(fig, ds, extra)
    return fig


@styled
def plot_contraction_alone_profiles(ds: xr.Dataset) -> Figure:
    """Fig 6: T_rr and T_tt across the annulus for contraction alone, against r."""
    extra = (
        rf"$\mu$ = {_mu(ds):g} MPa, $\lambda$ = {ds.attrs['lam']:g}, "
        rf"$a_c$ = {ds.attrs['a_c']:g} mm"
    )
    return _plot_profiles(ds, extra)


# --------------------------------------------------------------------------- Figs 7-8


@styled
def plot_homogeneous_growth_map(ds: xr.Dataset) -> Figure:
    """Fig 7: the curves a = A0, b = B0, gamma_r gamma_theta = 1 and the six regions."""
    fig, ax = new_figure(width=4.8, height=5.2)
    gr = ds["gamma_r"]
    ax.plot(gr, ds["gamma_theta_inner"], **_style(0), label=r"$a = A_0$")
    ax.plot(gr, ds["gamma_theta_outer"], **_style(1), label=r"$b = B_0$")
    ax.plot(gr, ds["gamma_theta_no_growth"], **_style(2), lw=1.0,
            label=r"$\gamma_r\gamma_\theta = 1$")
    diag = np.clip(gr.values, float(ds["gamma_theta"].min()), float(ds["gamma_theta"].max()))
    ax.plot(gr, diag, **_style(3), lw=1.0, label=r"isotropic $\gamma_r = \gamma_\theta$")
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
    legend_outside(ax)
    extra = rf"$A_0$ = {ds.attrs.get('A0', 0):g} mm, $B_0$ = {ds.attrs.get('B0', 0):g} mm"
    heading(fig, ds, extra)
    return fig


@styled
def plot_homogeneous_growth_profiles(ds: xr.Dataset) -> Figure:
    """Fig 8: T_rr and T_tt across the annulus under homogeneous growth, against r."""
    extra = (
        rf"$\gamma_r$ = {ds.attrs['gamma_r']:g}, $\gamma_\theta$ = {ds.attrs['gamma_theta']:g}, "
        rf"$\mu$ = {_mu(ds):g} MPa, $A_0$ = {ds.attrs['A0']:g}, $B_0$ = {ds.attrs['B0']:g} mm"
    )
    return _plot_profiles(ds, extra)
