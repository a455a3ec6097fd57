"""Figures of a healing run: the healing curve (paper Fig 9) and the fields (Fig 10)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure

__all__ = ["plot_fields", "plot_healing_curve"]


def plot_healing_curve(ds: xr.Dataset) -> Figure:
    """Wound radius a(t) [mm] against time [day], with the phases of Fig 9 marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6, 4), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(ds.time, ds.wound_radius, color="k")
    ax.set_xlabel("time [day]")
    ax.set_ylabel("wound radius a [mm]")
    p = json.loads(ds.attrs.get("parameters", "{}"))
    for t in (p.get("t_c"), p.get("t_m")):
        if t is not None and float(ds.time[0]) <= t <= float(ds.time[-1]):
            ax.axvline(t, color="0.7", lw=0.8, ls="--")
    ax.set_xlim(float(ds.time[0]), float(ds.time[-1]))
    ax.set_title("healing curve (cf. Bowden et al. 2016, Fig 9)")
    return fig


def plot_fields(ds: xr.Dataset, times: Sequence[float] = (2.0, 14.0, 25.0)) -> Figure:
    """Stress and growth against R0 [mm] at a few times [day] (cf. Fig 10)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 6), layout="constrained")
    axes = fig.subplots(2, 3, sharex=True)
    names = ["T_rr", "T_tt", "T_zz", "gamma_r", "gamma_theta", "gamma_z"]
    labels = ["$T_{rr}$ [MPa]", r"$T_{\theta\theta}$ [MPa]", "$T_{zz}$ [MPa]",
              r"$\gamma_r$", r"$\gamma_\theta$", r"$\gamma_z$"]
    styles = ["-", "--", "-."]
    avail = [t for t in times if float(ds.time[0]) <= t <= float(ds.time[-1])]
    for ax, name, label in zip(axes.ravel(), names, labels, strict=True):
        for t, ls in zip(avail, styles * 3, strict=False):
            row = ds[name].sel(time=t, method="nearest")
            ax.plot(row.R0, row, ls=ls, color="k", label=f"day {float(row.time):g}")
        ax.set_ylabel(label)
    for ax in axes[1]:
        ax.set_xlabel("$R_0$ [mm]")
    axes[0, 0].legend()
    fig.suptitle("stress and growth across the dermis (cf. Bowden et al. 2016, Fig 10)")
    return fig
