"""Plots of a calibration (:func:`morphowound.inference.calibration.fit`).

:func:`plot_fit` draws the data with their error bars, the fitted model and the
weighted residuals; :func:`plot_profiles` draws the profile likelihood of each free
parameter with the threshold of its confidence interval. Both take a
:class:`~morphowound.inference.calibration.FitResult` and return a matplotlib Figure
in the style of :mod:`morphowound.figures.style`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..inference.calibration import OBSERVABLES, FitResult
from ..parameters import parameter_info
from .style import COLORS, LINESTYLES, new_figure, panel_letters, styled

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_fit", "plot_profiles"]

_MARKERS = ("o", "s", "^", "D", "v", "P", "X")
_SYMBOLS = {"k": "$k$", "m": "$m$", "n": "$n$", "f": "$f$", "mu": r"$\mu$", "eta": r"$\eta$",
            "q": "$q$", "t_c": "$t_c$", "t_m": "$t_m$"}


def _title(result: FitResult) -> str:
    from ..parameters import describe_set

    names = ", ".join(result.names)
    obs = " and ".join(OBSERVABLES[o].name for o in result.data.observables)
    nw = len(result.data.wounds)
    sd = {"column": "sd from the data", "given": f"sd = {result.sd[0]:.3g}",
          "estimated": f"sd estimated = {result.sd[0]:.3g}"}[result.sd_source]
    return (f"Calibration: {names} fitted to {result.n_data} values of the wound {obs} "
            f"({nw} wound{'s' if nw != 1 else ''})\n(set {describe_set(result.base)}; {sd}; "
            f"status {result.status})")


def _axis_label(name: str) -> str:
    import re

    unit = re.sub(r"([A-Za-z]+)(-?\d+)\b", r"\1$^{\2}$", parameter_info(name).unit)  # mm-2: mm^-2
    return f"{_SYMBOLS.get(name, name)} [{unit}]"


@styled
def plot_fit(result: FitResult) -> Figure:
    """The data (error bars: the sd used, one per row) and the model at the estimates per
    wound, one panel per observable, above the weighted residuals (model - data)/sd [-]."""
    data = result.data
    observables = data.observables
    ncols = len(observables)
    fig, axes = new_figure(2, ncols, width=5.2 if ncols == 1 else 3.4 * ncols, height=5.0,
                           sharex=True, gridspec_kw={"height_ratios": [2.2, 1.0]})
    axes = np.asarray(axes).reshape(2, ncols)
    curves = result.curves()
    wounds = data.wounds
    obs_arr = np.array(data.observable)
    wound_arr = np.array(data.wound)
    groups: dict[int, list[str]] = {}  # wounds that share a protocol share a curve
    keys: list[object] = []
    for w in wounds:
        proto = result.protocols.get(w)
        if proto not in keys:
            keys.append(proto)
        groups.setdefault(keys.index(proto), []).append(w)
    for c, name in enumerate(observables):
        top, bottom = axes[0, c], axes[1, c]
        for k, w in enumerate(wounds):
            color = COLORS[k % len(COLORS)] if len(wounds) > 1 else COLORS[1]
            marker = _MARKERS[k % len(_MARKERS)]
            rows = (obs_arr == name) & (wound_arr == w)
            if not rows.any():
                continue
            label = f"wound {w}" if len(wounds) > 1 else "data"
            top.errorbar(data.day[rows], data.value[rows], yerr=result.sd[rows], fmt=marker,
                         ms=3.5, mfc="white", color=color, capsize=2, lw=0.8, label=label)
            bottom.plot(data.day[rows], result.residuals[rows], marker, ms=3.5, mfc="white",
                        color=color, ls="none")
        for g, members in groups.items():
            t, values = curves[members[0]]
            if name not in values:
                continue
            label = "model" if len(groups) == 1 else f"model (wound {', '.join(members)})"
            top.plot(t, values[name], color=COLORS[0], ls=LINESTYLES[g % len(LINESTYLES)],
                     lw=1.2, label=label)
        top.set_ylabel(f"{OBSERVABLES[name].label}")
        top.set_ylim(bottom=0.0)
        top.legend(loc="best")
        bottom.axhline(0.0, color="0.4", lw=0.8)
        for s in (-2.0, 2.0):
            bottom.axhline(s, color="0.6", lw=0.7, ls=LINESTYLES[1])
        bottom.set_ylabel("(model $-$ data)/sd [-]")
        bottom.set_xlabel("time since wounding [day]")
        bottom.set_xlim(0.0, result.until)
    panel_letters(axes.ravel())
    fig.suptitle(_title(result), fontsize=8.5)
    return fig


@styled
def plot_profiles(result: FitResult) -> Figure:
    """The profile of each free parameter: D = -2 ln(L/L_max) [-] against the parameter,
    the threshold chi-square(1) at the level, the estimate and the interval ends (an open
    end, where the profile does not reach the threshold within the bounds, is marked)."""
    names = [n for n in result.names if n in result.profiles]
    if not names:
        from ..errors import ParameterError

        raise ParameterError("the fit has no profiles (it ran with profile = False)")
    ncols = min(len(names), 3)
    nrows = math.ceil(len(names) / ncols)
    fig, axes = new_figure(nrows, ncols, width=2.6 * ncols + 0.6, height=2.6 * nrows + 0.5)
    flat = np.atleast_1d(np.asarray(axes, dtype=object)).ravel()
    pct = f"{100 * result.level:g} %"
    for ax, name in zip(flat, names, strict=False):
        prof = result.profiles[name]
        ax.plot(prof.values, prof.statistic, color=COLORS[0], ls=LINESTYLES[0], marker="o",
                ms=2.5, label="profile")
        ax.axhline(prof.threshold, color=COLORS[2], ls=LINESTYLES[1], lw=1.0,
                   label=rf"$\chi^2_1$({pct}) = {prof.threshold:.2f}")
        est = result.estimates[name]
        ax.plot([est], [0.0], marker="*", ms=8, color=COLORS[1], ls="none", label="estimate")
        lo, hi = prof.interval
        for end, side in ((lo, "left"), (hi, "right")):
            if end is not None:
                ax.axvline(end, color=COLORS[3], ls=LINESTYLES[2], lw=0.9)
            else:
                x = 0.03 if side == "left" else 0.97
                ax.text(x, 0.55, "open\n(not identifiable)", transform=ax.transAxes,
                        ha=side, va="center", fontsize=7, color=COLORS[2])
        top = max(1.6 * prof.threshold, float(np.nanmax(prof.statistic, initial=0.0)) * 1.05)
        ax.set_ylim(min(0.0, float(np.nanmin(prof.statistic, initial=0.0))), top)
        ax.set_xlabel(_axis_label(name))
        ax.set_ylabel(r"$D = -2\ln(L/L_{max})$ [-]")
        text = ", ".join("open" if e is None else f"{e:.4g}" for e in (lo, hi))
        ax.set_title(f"{name}: {pct} interval [{text}]")
    flat[0].legend(loc="upper center")
    for ax in flat[len(names):]:
        ax.set_visible(False)
    panel_letters(flat[: len(names)])
    fig.suptitle(_title(result), fontsize=8.5)
    return fig
