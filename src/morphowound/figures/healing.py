"""Plots of the time-dependent analyses (paper Figs 9-16).

Each ``plot_*`` function takes the Dataset of the matching function of
:mod:`morphowound.analyses.healing` and returns a matplotlib ``Figure`` in the
style of :mod:`morphowound.figures.style`. :func:`plot_healing_curve` and
:func:`plot_fields` also draw any saved run (``morphowound plot RUN.nc``).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from .style import (
    COLORS,
    LINESTYLES,
    RADIUS_LABEL,
    fine_profile,
    heading,
    log_radius_axis,
    new_figure,
    panel_letters,
    styled,
)

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "default_field_times",
    "plot_fields",
    "plot_healing_curve",
    "plot_pressure_therapy",
    "plot_remodelling",
    "plot_remodelling_time_sensitivity",
    "plot_rewounding",
    "plot_volume_change_sensitivity",
    "plot_wound_radius_sensitivity",
]

_SYMBOLS = {"k": "$k$", "m": "$m$", "n": "$n$", "f": "$f$", "mu": r"$\mu$", "eta": r"$\eta$",
            "q": "$q$"}
_STRESS = {"T_rr": "$T_{rr}$", "T_tt": r"$T_{\theta\theta}$", "T_zz": "$T_{zz}$"}
_GROWTH = {"gamma_r": r"$\gamma_r$", "gamma_theta": r"$\gamma_\theta$", "gamma_z": r"$\gamma_z$"}


def _switch_times(ds: xr.Dataset) -> tuple[float | None, float | None]:
    """t_c, t_m [day] of a figure dataset or of a saved run."""
    if "t_c_day" in ds.attrs:
        return float(ds.attrs["t_c_day"]), float(ds.attrs["t_m_day"])
    p = json.loads(ds.attrs.get("parameters", "{}"))
    values = p.get("values", p)
    return values.get("t_c"), values.get("t_m")


# --------------------------------------------------------------------------- Fig 9


@styled
def plot_healing_curve(ds: xr.Dataset) -> Figure:
    """Fig 9: wound radius a(t) [mm] against time [day], the phases named and the
    contraction switch times t_c, t_m marked."""
    fig, ax = new_figure()
    t, a = ds.time.values, ds.wound_radius.values
    # one output time: a point (a line of one point is invisible)
    ax.plot(t, a, color=COLORS[0], ls=LINESTYLES[0], marker="o" if t.size == 1 else None,
            label="wound radius $a(t)$")
    t_c, t_m = _switch_times(ds)
    for k, (tt, name) in enumerate(((t_c, "$t_c$"), (t_m, "$t_m$"))):
        if tt is not None and t[0] <= tt <= t[-1]:
            ax.axvline(tt, color="0.55", lw=0.8, ls=LINESTYLES[1 + k],
                       label=f"{name} = {tt:g} day (contraction {'starts' if k == 0 else 'full'})")
    if t[-1] > t[0]:
        ax.set_xlim(float(t[0]), float(t[-1]))
    else:  # one output time: a day either side of it
        ax.set_xlim(float(t[0]) - 1.0, float(t[0]) + 1.0)
    top = float(np.nanmax(a)) * 1.22
    if not (np.isfinite(top) and top > 0):  # only a checked run is drawn; stay drawable
        top = 1.0
    ax.set_ylim(0.0, top)
    if t_c is not None and t_m is not None and t[-1] > t_m:
        # the three phases of Sec 3.2, named at the top of the axes
        # the three phases of Sec 3.2, named at the top of the axes; the first (recoil and
        # plateau) is short, so its name starts at the left edge instead of being centred
        phases = ((t[0], t_c, "recoil,\nplateau"), (t_c, t_m, "contraction and\ngrowth"),
                  (t_m, t[-1], "closure slows"))
        for k, (x0, x1, text) in enumerate(phases):
            ax.annotate(text, (x0 if k == 0 else 0.5 * (x0 + x1), 0.97 * top),
                        xytext=(2 if k == 0 else 0, 0), textcoords="offset points",
                        ha="left" if k == 0 else "center", va="top", fontsize=7,
                        color="0.3")
    ax.set_xlabel("time $t$ [day]")
    ax.set_ylabel("wound radius $a$ [mm]")
    ax.legend(loc="lower left")
    if "figure" in ds.attrs:
        heading(fig, ds, f"a({t[-1]:g}) = {a[-1]:.4f} mm")
    else:
        ax.set_title(f"healing curve (set {ds.attrs.get('parameter_set', 'custom')})")
    return fig


# --------------------------------------------------------------------------- Fig 10


def default_field_times(times: Any) -> list[float]:
    """The days of the field profiles of a run with output ``times`` [day]: every output
    (at most five), else those of days 2, 14, 25 within the run, else its first, middle and
    last output."""
    t_all = np.asarray(times, dtype=float)
    if t_all.size <= 5:
        return [float(t) for t in t_all]
    inside = [t for t in (2.0, 14.0, 25.0) if t_all[0] <= t <= t_all[-1]]
    return inside or [float(t_all[0]), float(t_all[t_all.size // 2]), float(t_all[-1])]


@styled
def plot_fields(ds: xr.Dataset, times: Sequence[float] | None = None) -> Figure:
    """Fig 10: stresses [MPa] (a-c) and growth [-] (d-f) against R0 [mm] at a few days.

    ``times`` [day] default to those of the dataset (at most five), or those of days 2, 14,
    25 within the run for a run with more output times (its first, middle and last output
    when none is).
    """
    fig, axes = new_figure(2, 3, width=7.2, height=4.6, sharex=True)
    t_all = ds.time.values
    if times is None:
        times = default_field_times(t_all)
    outside = [t for t in times if not t_all[0] <= t <= t_all[-1]]
    if outside or not len(times):
        from ..errors import ParameterError

        raise ParameterError(f"times = {list(times)} day: each must lie in the run's "
                             f"[{t_all[0]:g}, {t_all[-1]:g}] day")
    shown = list(dict.fromkeys(float(t_all[int(np.argmin(np.abs(t_all - t)))]) for t in times))
    names = [*_STRESS, *_GROWTH]
    for ax, name in zip(axes.ravel(), names, strict=True):
        for k, t in enumerate(shown):
            row = ds[name].sel(time=t)
            ax.plot(*fine_profile(row.R0, row), ls=LINESTYLES[k % 5], color=COLORS[k % 6],
                    label=f"day {t:g}")
        unit = "[MPa]" if name.startswith("T") else "[–]"
        ax.set_ylabel(f"{(_STRESS | _GROWTH)[name]} {unit}")
        if name.startswith("T"):
            ax.axhline(0.0, color="0.75", lw=0.6)
        else:
            ax.axhline(1.0, color="0.75", lw=0.6)
    r0 = ds.R0.values
    for ax in axes.ravel():
        log_radius_axis(ax, float(np.nanmin(r0)), float(np.nanmax(r0)))
    for ax in axes[1]:
        ax.set_xlabel(RADIUS_LABEL)
    axes[0, 0].legend(loc="upper right")
    panel_letters(axes.ravel())
    if "figure" in ds.attrs:
        heading(fig, ds, "wound edge at the left")
    else:
        fig.suptitle(f"stress and growth across the dermis (set "
                     f"{ds.attrs.get('parameter_set', 'custom')})")
    return fig


# --------------------------------------------------------------------------- Figs 11, 12, 14


def _bars(ax: Axes, ds: xr.Dataset, name: str, mode: Any = None) -> None:
    """Bars of ``name`` per parameter and fraction, and a dashed line at the base value."""
    sub = ds if mode is None else ds.sel(mode=mode)
    params = [str(p) for p in sub.parameter.values]
    fractions = sub.fraction.values
    width = 0.8 / len(fractions)
    base = float(sub[f"{name}_base"])
    for j, fr in enumerate(fractions):
        x = np.arange(len(params)) + (j - (len(fractions) - 1) / 2) * width
        vals = sub[name].sel(fraction=fr).values
        ax.bar(x, vals - base, width, bottom=base, color=COLORS[1 + j], edgecolor="k", lw=0.5,
               hatch=None if j % 2 else "//", label=f"{fr:+.0%}")
        for xi, v in zip(x, vals, strict=True):
            if np.isfinite(v):
                off = 3 if v >= base else -3
                ax.annotate(f"{v:.4g}", (xi, v), xytext=(0, off), textcoords="offset points",
                            ha="center", va="bottom" if v >= base else "top", fontsize=6.5)
            else:
                ax.text(xi, base, "failed", ha="center", va="bottom", fontsize=6.5,
                        rotation=90)
    ax.axhline(base, color="k", ls="--", lw=0.9, label=f"base: {base:.4g}")
    ax.set_xticks(np.arange(len(params)), [_SYMBOLS.get(p, p) for p in params])
    ax.set_xlabel("parameter varied")
    finite = sub[name].values[np.isfinite(sub[name].values)]
    if finite.size:
        lo, hi = min(finite.min(), base), max(finite.max(), base)
        pad = 0.18 * (hi - lo or abs(base) or 1.0)
        ax.set_ylim(lo - pad, hi + pad)


@styled
def plot_wound_radius_sensitivity(ds: xr.Dataset) -> Figure:
    """Fig 11: a(25) [mm] for each parameter changed by -+10 %, bars about the base run."""
    fig, ax = new_figure()
    _bars(ax, ds, "wound_radius")
    ax.set_ylabel(f"wound radius at day {ds.attrs.get('until_day', 25):g} [mm]")
    ax.legend(loc="upper left", ncol=3)
    heading(fig, ds)
    return fig


@styled
def plot_volume_change_sensitivity(ds: xr.Dataset) -> Figure:
    """Fig 12: net volume change at day 25 [mm^3] for each growth rate changed by -+50 %."""
    fig, ax = new_figure()
    _bars(ax, ds, "net_volume_change")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_ylabel(f"net volume change at day {ds.attrs.get('until_day', 25):g} [mm$^3$]")
    ax.legend(loc="upper left", ncol=3)
    heading(fig, ds, "gain above 0, loss below")
    return fig


@styled
def plot_remodelling_time_sensitivity(ds: xr.Dataset) -> Figure:
    """Fig 14: time to steady state [day] per parameter changed by -+10 % from the halt on,
    one panel per remodelling mode (the paper's mode first)."""
    modes = [str(m) for m in ds.mode.values]
    fig, axes = new_figure(1, len(modes), width=3.4 * len(modes), height=3.4)
    axes = np.atleast_1d(axes)
    for ax, mode in zip(axes, modes, strict=True):
        _bars(ax, ds, "steady_state_time", mode)
        ax.set_ylabel("remodelling: time to steady state [day]")
        ax.set_title(f"mode {mode!r}" + (" (the paper's)" if mode == "paper" else ""))
        ax.legend(loc="upper right", ncol=3)
    panel_letters(axes)
    threshold = float(ds.attrs.get("steady_state_threshold_per_day", 0))
    heading(fig, ds, f"threshold {threshold:g} day$^{{-1}}$")
    return fig


# --------------------------------------------------------------------------- Fig 13


@styled
def plot_remodelling(ds: xr.Dataset) -> Figure:
    """Fig 13: (a-c) T_rr, T_tt, T_zz [MPa] against R0 [mm] at the profile days; (d) growth
    and (e) stress at the last day; (f) mean growth [-] against time [day]."""
    fig, axes = new_figure(2, 3, width=7.2, height=4.8)
    days = json.loads(ds.attrs.get("profile_days", "[25, 50, 100]"))
    t_all = ds.time.values
    t_end = float(t_all[-1])
    halt = float(ds.attrs.get("halt_day", 25.0))
    for ax, name in zip(axes[0], _STRESS, strict=True):
        for k, d in enumerate(days):
            i = int(np.argmin(np.abs(t_all - d)))
            label = f"day {d:.0f}" + (" (just after the halt)" if abs(d - halt) < 1e-3 else "")
            ax.plot(*fine_profile(ds.R0[i], ds[name][i]), ls=LINESTYLES[k], color=COLORS[k],
                    label=label)
        ax.set_ylabel(f"{_STRESS[name]} [MPa]")
        ax.axhline(0.0, color="0.75", lw=0.6)
    t_res = float(ds.T_res)
    for k, name in enumerate(_GROWTH):
        axes[1, 0].plot(*fine_profile(ds.R0[-1], ds[name][-1]), ls=LINESTYLES[k],
                        color=COLORS[k], label=_GROWTH[name])
    axes[1, 0].set_ylabel(f"growth at day {t_end:g} [–]")
    for k, name in enumerate(_STRESS):
        axes[1, 1].plot(*fine_profile(ds.R0[-1], ds[name][-1]), ls=LINESTYLES[k],
                        color=COLORS[k], label=_STRESS[name])
    axes[1, 1].axhline(t_res, color="0.6", lw=0.8, ls=":", label=f"$T_{{res}}$ = {t_res:.4g} MPa")
    axes[1, 1].set_ylabel(f"stress at day {t_end:g} [MPa]")
    r0 = ds.R0.values
    for ax in (*axes[0], axes[1, 0], axes[1, 1]):
        log_radius_axis(ax, float(np.nanmin(r0)), float(np.nanmax(r0)))
        ax.set_xlabel(RADIUS_LABEL)
    for k, name in enumerate(("mean_gamma_r", "mean_gamma_theta", "mean_gamma_z")):
        axes[1, 2].plot(t_all, ds[name], ls=LINESTYLES[k], color=COLORS[k],
                        label=_GROWTH[name.removeprefix("mean_")])
    axes[1, 2].axvline(halt, color="0.6", lw=0.8, ls="--", label=f"halt, day {halt:g}")
    tss = float(ds.attrs.get("steady_state_time_day", np.nan))
    if np.isfinite(tss):
        axes[1, 2].axvline(tss, color="0.6", lw=0.8, ls=":", label=f"steady state, day {tss:.0f}")
    axes[1, 2].set_xlabel("time $t$ [day]")
    axes[1, 2].set_ylabel("mean growth [–]")
    axes[0, 0].legend(loc="upper right")
    for ax in axes[1, :2]:
        ax.legend(loc="best")
    # (f): the curves fill the panel from top to bottom, so its legend goes below it
    axes[1, 2].legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=2, fontsize=6.5,
                      handlelength=1.6, columnspacing=0.8)
    panel_letters(axes.ravel())
    heading(fig, ds, f"halt at day {halt:g}, mode {ds.attrs.get('remodel_mode')!r}")
    return fig


# --------------------------------------------------------------------------- Fig 15


@styled
def plot_rewounding(ds: xr.Dataset) -> Figure:
    """Fig 15: a(t) [mm] for each case, with the cut at day 25 (a, b), and the recoil after
    the cut, a - a(cut), against the days since the cut (c)."""
    cases = [str(c) for c in ds.case.values]
    fig, axes = new_figure(1, len(cases) + 1, width=7.2, height=3.0)
    t_cut = float(ds.attrs.get("cut_time_day", 25.0))
    radius = float(ds.attrs.get("cut_radius_mm", 1.0))
    t = ds.time.values
    for k, (ax, case) in enumerate(zip(axes[:-1], cases, strict=True)):
        ax.plot(t, ds.wound_radius.sel(case=case), color=COLORS[k], ls=LINESTYLES[k])
        ax.axvline(t_cut, color="0.7", ls="-", lw=2.5, alpha=0.6,
                   label=f"cut to {radius:g} mm at day {t_cut:g}")
        ax.axhline(radius, color="0.6", ls=":", lw=0.8)
        ax.set_title(case)
        ax.set_xlabel("time $t$ [day]")
        ax.set_ylabel("wound radius $a$ [mm]")
        ax.set_xlim(float(t[0]), float(t[-1]))
        ax.set_ylim(bottom=0.0)
        ax.legend(loc="upper right")
    ax = axes[-1]
    after = t > t_cut
    for k, case in enumerate(cases):
        a = ds.wound_radius.sel(case=case).values[after]
        opened = float(ds.radius_after_cut.sel(case=case))
        ax.plot(t[after] - t_cut, a - opened, color=COLORS[k], ls=LINESTYLES[k],
                label=f"{case}\n(edge at {opened:.3f} mm after the cut)")
    ax.set_xscale("log")  # the recoil is fast (drag time ~0.1 day), then growth goes on
    ax.set_xlabel("time since the cut [day]")
    ax.set_ylabel("recoil $a - a(t_{cut}^+)$ [mm]")
    ax.set_ylim(bottom=0.0)
    ax.legend(loc="lower right", fontsize=6.5)
    panel_letters(axes)
    heading(fig, ds)
    return fig


# --------------------------------------------------------------------------- Fig 16


@styled
def plot_pressure_therapy(ds: xr.Dataset) -> Figure:
    """Fig 16: (a) a(t) [mm], (b) tissue volume [mm^3], (c) thickness l(t) [mm] for each
    axial load N_z [N] applied on the treatment window (shaded)."""
    fig, axes = new_figure(1, 3, width=7.2, height=3.3)
    names = {10.0: "negative-pressure therapy", 0.0: "control", -10.0: "pressure bandage"}
    t = ds.time.values
    t0, t1 = float(ds.attrs["treatment_start_day"]), float(ds.attrs["treatment_end_day"])
    for ax, var, label in zip(axes, ("wound_radius", "tissue_volume", "thickness"),
                              ("wound radius $a$ [mm]", "tissue volume [mm$^3$]",
                               "thickness $l$ [mm]"), strict=True):
        ax.axvspan(t0, t1, color="0.92", lw=0)
        for k, n_z in enumerate(ds.N_z.values):
            what = names.get(float(n_z), "")
            ax.plot(t, ds[var].sel(N_z=n_z), color=COLORS[k], ls=LINESTYLES[k],
                    label=f"$N_z$ = {n_z:+g} N".replace("+0 ", "0 ")
                    + (f" ({what})" if what else ""))
        ax.set_xlabel("time $t$ [day]")
        ax.set_ylabel(label)
        ax.set_xlim(float(t[0]), float(t[-1]))
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels),
               title=f"axial load on days {t0:g}–{t1:g} (shaded)", title_fontsize=7)
    panel_letters(axes)
    extra = ""
    if "volume_added_ratio" in ds:
        r = float(ds.volume_added_ratio.sel(N_z=ds.N_z.values[0]))
        extra = f"{ds.N_z.values[0]:+g} N adds {r:.2f}x the control's volume"
    heading(fig, ds, extra)
    return fig
