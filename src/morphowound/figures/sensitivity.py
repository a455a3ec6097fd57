"""Plots of global sensitivity indices (:func:`morphowound.inference.sensitivity.sensitivity`).

* :func:`plot_index_bars`: per parameter, bars of S1 and ST (Sobol') or of mu* and sigma
  (Morris) with their confidence intervals, for one output at one time (or a scalar output);
* :func:`plot_indices_over_time`: the indices of a series output, e.g. a(t), against time
  [day], with their confidence bands;
* :func:`plot_sensitivity`: both, side by side (``morphowound sensitivity --plot``).

Indices that could not be computed (NaN: failed runs, a constant output) are left out of
the bars and break the curves; the figure says so.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .style import COLORS, LINESTYLES, new_figure, panel_letters, styled

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_index_bars", "plot_indices_over_time", "plot_sensitivity"]

_SYMBOLS = {"k": "$k$", "m": "$m$", "n": "$n$", "f": "$f$", "mu": r"$\mu$", "eta": r"$\eta$",
            "q": "$q$", "t_c": "$t_c$", "t_m": "$t_m$", "A": "$A$", "a_R": "$a_R$",
            "B": "$B$", "L": "$L$", "c2": "$c_2$"}
_OUTPUTS = {"wound_radius": "wound radius $a$", "outer_radius": "outer radius $b$",
            "thickness": "thickness $l$", "axial_stretch": r"axial stretch $\lambda$",
            "tissue_volume": "tissue volume", "net_volume_change": "net volume change",
            "steady_state_time": "steady-state time"}


def _label(p: str) -> str:
    return _SYMBOLS.get(p, p)


def _select(ds: xr.Dataset, output: str | None, time: float | None
            ) -> tuple[xr.Dataset, str, str, str, float | None]:
    """The indices of one output (at one time): (subset, suffix, output, unit, time)."""
    series = [str(o) for o in ds.output.values] if "output" in ds.dims else []
    scalars = [str(o) for o in ds.scalar_output.values] if "scalar_output" in ds.dims else []
    if output is None:
        output = (series or scalars)[0]
    if output in series:
        t = float(ds.time.values[-1]) if time is None else float(time)
        sub = ds.sel(output=output).sel(time=t, method="nearest")
        return sub, "", output, str(ds.output_units.sel(output=output).item()), float(
            sub.time)
    if output in scalars:
        return (ds.sel(scalar_output=output), "_scalar", output,
                str(ds.scalar_output_units.sel(scalar_output=output).item()), None)
    from ..errors import ParameterError

    raise ParameterError(f"output {output!r} is not in the dataset; it has "
                         f"{', '.join(series + scalars)}")


def _what(output: str, unit: str, t: float | None) -> str:
    name = _OUTPUTS.get(output, output)
    at = f" at $t$ = {t:g} day" if t is not None else ""
    return f"{name} [{unit}]{at}"


def _bars(ax: Axes, ds: xr.Dataset, output: str | None, time: float | None) -> None:
    sub, suffix, output, unit, t = _select(ds, output, time)
    params = [str(p) for p in ds.parameter.values]
    x = np.arange(len(params))
    width = 0.38
    if ds.attrs["method"] == "sobol":
        pairs = (("S1", "first order $S_1$"), ("ST", "total $S_T$"))
        ylabel = "Sobol' index [-]"
    else:
        pairs = (("mu_star", r"$\mu^*$"), ("sigma", r"$\sigma$"))
        ylabel = f"elementary effect [{unit}]"
    for k, (name, label) in enumerate(pairs):
        v = np.asarray(sub[name + suffix].values, dtype=float)
        conf_name = f"{name}_conf{suffix}"
        ok = np.isfinite(v)
        err = (np.where(ok, np.asarray(sub[conf_name].values, dtype=float), 0.0)
               if conf_name in sub else None)
        ax.bar(x + (k - 0.5) * width, np.where(ok, v, 0.0), width, yerr=err, capsize=2.5,
               color=COLORS[1 + 2 * k], edgecolor=COLORS[0], linewidth=0.6,
               hatch=("", "///")[k], label=label, error_kw={"elinewidth": 0.8})
    ax.set_xticks(x, [_label(p) for p in params])
    ax.set_xlabel("parameter")
    ax.set_ylabel(ylabel)
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_title(_what(output, unit, t))
    note = str(sub["note" + suffix].item())
    if "not computed" in note or "too few" in note or "constant" in note:
        ax.text(0.5, 0.5, "indices not computed:\n" + note.split(";")[0], ha="center",
                va="center", transform=ax.transAxes, fontsize=6.5, wrap=True)
    ax.legend(loc="upper left")


def _over_time(ax: Axes, ds: xr.Dataset, output: str | None) -> None:
    if "output" not in ds.dims:
        from ..errors import ParameterError

        raise ParameterError("the dataset has no output resolved in time")
    output = str(ds.output.values[0]) if output is None else output
    sub = ds.sel(output=output)
    unit = str(ds.output_units.sel(output=output).item())
    t = ds.time.values
    sobol = ds.attrs["method"] == "sobol"
    names = (("S1", "ST") if sobol else ("mu_star",))
    for j, p in enumerate(ds.parameter.values):
        color = COLORS[j % len(COLORS)]
        for k, name in enumerate(names):
            v = sub[name].sel(parameter=p).values
            c = sub[f"{name}_conf"].sel(parameter=p).values
            style = LINESTYLES[k if sobol else j % len(LINESTYLES)]
            label = _label(str(p)) if k == 0 else None
            ax.plot(t, v, color=color, ls=style, marker="o" if t.size < 8 else None,
                    ms=2.5, label=label)
            ax.fill_between(t, v - c, v + c, color=color, alpha=0.12, lw=0)
    ax.set_xlabel("time $t$ [day]")
    ax.set_ylabel("Sobol' index [-]" if sobol else rf"$\mu^*$ [{unit}]")
    title = _OUTPUTS.get(output, output)
    ax.set_title(f"{title}: " + ("$S_1$ solid, $S_T$ dashed" if sobol else r"$\mu^*$"))
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.legend(loc="best", ncol=2)


def _heading(fig: Figure, ds: xr.Dataset) -> None:
    a = ds.attrs
    method = "Sobol' indices (Saltelli)" if a["method"] == "sobol" else "Morris screening"
    unit = "base samples" if a["method"] == "sobol" else "trajectories"
    failed = f"; {a['failed']} runs failed" if a.get("failed") else ""
    fig.suptitle(f"{method}: n = {a['n']} {unit}, {a['runs']} runs, seed {a['seed']}, "
                 f"{100 * a['conf_level']:g} % intervals{failed}", fontsize=8.5)


@styled
def plot_index_bars(ds: xr.Dataset, output: str | None = None, time: float | None = None
                    ) -> Figure:
    """Bars of S1 and ST (or mu* and sigma) per parameter with their confidence
    intervals, for ``output`` (default the first) at ``time`` [day] (default the last)."""
    fig, ax = new_figure()
    _bars(ax, ds, output, time)
    _heading(fig, ds)
    return fig


@styled
def plot_indices_over_time(ds: xr.Dataset, output: str | None = None) -> Figure:
    """The indices of a series output (default the first) against time [day]."""
    fig, ax = new_figure()
    _over_time(ax, ds, output)
    _heading(fig, ds)
    return fig


@styled
def plot_sensitivity(ds: xr.Dataset, output: str | None = None, time: float | None = None
                     ) -> Figure:
    """(a) the index bars at ``time``; (b) the indices against time, when ``output`` is
    resolved at more than one time."""
    timed = "output" in ds.dims and ds.sizes.get("time", 0) > 1 and (
        output is None or output in ds.output.values)
    if not timed:
        return plot_index_bars(ds, output, time)
    fig, axes = new_figure(1, 2, width=7.2, height=3.3)
    _bars(axes[0], ds, output, time)
    _over_time(axes[1], ds, output)
    panel_letters(axes)
    _heading(fig, ds)
    return fig
