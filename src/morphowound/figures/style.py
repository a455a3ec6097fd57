"""One publication style for every figure (Figs 3-16).

Every plotting function of :mod:`morphowound.figures` draws inside :func:`styled`
and builds its axes with :func:`new_figure`, so fonts, sizes, line styles, panel
letters and the heading are the same everywhere. Curves are told apart by line
style first and colour second, so a figure stays readable in black and white.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "COLORS",
    "LINESTYLES",
    "RADIUS_LABEL",
    "RC",
    "fine_profile",
    "heading",
    "legend_outside",
    "log_radius_axis",
    "new_figure",
    "panel_letters",
    "parameter_set_of",
    "styled",
]

#: Line styles in the order curves get them: solid, dashed, dash-dot, dotted, dash-dot-dot.
LINESTYLES: tuple[Any, ...] = ("-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)))
#: Colours in the same order (colour-blind safe: Okabe-Ito).
COLORS: tuple[str, ...] = ("#000000", "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00")

#: matplotlib settings of the style (applied while a figure is drawn only).
RC: dict[str, Any] = {
    "font.family": "DejaVu Sans",
    "font.size": 8.5,
    "axes.titlesize": 8.5,
    "axes.labelsize": 8.5,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "xtick.labelsize": 7.5,
    "ytick.labelsize": 7.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "axes.linewidth": 0.7,
    "lines.linewidth": 1.3,
    "figure.dpi": 100,
    "savefig.dpi": 200,
    "mathtext.fontset": "dejavusans",
}

F = TypeVar("F", bound=Callable[..., Any])


def styled(fn: F) -> F:
    """Draw ``fn``'s figure with :data:`RC` in force (the global rcParams are untouched)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        import matplotlib as mpl

        with mpl.rc_context(RC):  # type: ignore[arg-type]
            return fn(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


def new_figure(nrows: int = 1, ncols: int = 1, *, width: float = 5.2,
               height: float | None = None, **subplot_kw: Any) -> tuple[Figure, Any]:
    """A constrained-layout Figure with a grid of axes; width and height in inches.

    Returns ``(fig, axes)``: one Axes for a 1x1 grid, else the array of axes.
    """
    from matplotlib.figure import Figure

    if height is None:
        height = 3.6 if nrows == 1 else 2.6 * nrows
    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=True, **subplot_kw)
    return fig, axes


def panel_letters(axes: Iterable[Axes], start: str = "a") -> None:
    """Put (a), (b), ... in the top-left corner of each axes, in order."""
    for k, ax in enumerate(axes):
        ax.text(-0.02, 1.015, f"({chr(ord(start) + k)})", transform=ax.transAxes,
                ha="right", va="bottom", fontweight="bold")


#: Axis label of R0 in the profile figures (their R0 axis is logarithmic).
RADIUS_LABEL = "reference radius $R_0$, log scale [mm]"

#: Points of the fine grid on which :func:`fine_profile` draws a profile.
PROFILE_POINTS = 400


def _chebyshev_grid(R0: Any) -> Any:
    """The :class:`~morphowound.grid.Grid` whose nodes are ``R0`` [mm], or None.

    The solver's nodes are Chebyshev-Gauss-Lobatto points in x = ln(R0 - A0 + eps); eps is
    found from the second node and the grid is accepted only if it reproduces every node.
    """
    import numpy as np
    from scipy.optimize import brentq

    from ..grid import Grid

    r0 = np.asarray(R0, dtype=float)
    n = r0.size
    if n < 4 or not np.all(np.isfinite(r0)) or not np.all(np.diff(r0) > 0) or r0[0] <= 0:
        return None
    a0, b0 = float(r0[0]), float(r0[-1])
    s = 0.5 * (1.0 - np.cos(np.pi / (n - 1)))  # (xi_1 + 1)/2 of the second node

    def second_node(log_eps: float) -> float:
        eps = np.exp(log_eps)
        return float(a0 - eps + eps ** (1 - s) * (b0 - a0 + eps) ** s - r0[1])

    lo, hi = np.log(1e-12), np.log(1e4)
    try:
        if second_node(lo) * second_node(hi) > 0:
            return None
        eps = float(np.exp(brentq(second_node, lo, hi, xtol=1e-14, rtol=1e-14)))
        grid = Grid(n, a0, b0, cluster=eps)
    except (ValueError, RuntimeError, ArithmeticError):
        return None
    if np.max(np.abs(grid.R0 - r0)) > 1e-9 * b0:
        return None
    return grid


def fine_profile(R0: Any, values: Any, points: int = PROFILE_POINTS) -> tuple[Any, Any]:
    """A profile on a fine grid of R0 [mm], interpolated from the solution at its nodes.

    The fields of a run are polynomials in the solver's clustered Chebyshev coordinate
    (:mod:`morphowound.grid`), so the profile is that polynomial evaluated at ``points``
    radii spread evenly in ln R0 and, near the wound edge, in the solver's coordinate. Nodes
    that are not such a grid (data from elsewhere) are joined by a monotone cubic in ln R0.
    Returns ``(R0_fine, values_fine)``.
    """
    import numpy as np

    r0 = np.asarray(R0, dtype=float)
    v = np.asarray(values, dtype=float)
    keep = np.isfinite(r0) & np.isfinite(v)
    r0, v = r0[keep], v[keep]
    if r0.size < 4:
        return r0, v
    grid = _chebyshev_grid(r0)
    a0, b0 = float(r0[0]), float(r0[-1])
    even_log = np.geomspace(a0, b0, points)
    if grid is not None:
        eps = float(grid.cluster) if grid.cluster is not None else a0
        edge = a0 - eps + np.geomspace(eps, b0 - a0 + eps, points)
        fine = np.unique(np.clip(np.concatenate([even_log, edge, r0]), a0, b0))
        return fine, grid.interpolate(v, fine)
    from scipy.interpolate import PchipInterpolator

    fine = np.unique(np.concatenate([even_log, r0]))
    return fine, PchipInterpolator(np.log(r0), v)(np.log(fine))


def log_radius_axis(ax: Axes, low: float, high: float) -> None:
    """A logarithmic R0 axis [mm] (detail at the wound edge) with plain-number ticks."""
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    ax.set_xscale("log")
    ax.set_xlim(low, high)
    ticks = [t for t in (1, 1.5, 2, 3, 4, 5, 7, 10, 15, 20, 30, 50) if low <= t <= high]
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())


def parameter_set_of(ds: xr.Dataset) -> str:
    """The name of the parameter set a dataset was made with (its ``parameters`` attribute)."""
    if ds.attrs.get("parameter_set"):
        return str(ds.attrs["parameter_set"])
    try:
        return str(json.loads(ds.attrs["parameters"]).get("name") or "custom")
    except (KeyError, TypeError, ValueError):
        return "custom"


def heading(fig: Figure, ds: xr.Dataset, extra: str = "") -> None:
    """The one heading of every figure: ``Fig N: title (parameter set; extra)``."""
    number = str(ds.attrs.get("figure", "")).removeprefix("Bowden2016 ")
    title = ds.attrs.get("title", "")
    details = "; ".join(x for x in (f"set {parameter_set_of(ds)}", extra) if x)
    fig.suptitle(f"{number}: {title}\n({details})", fontsize=8.5)


def legend_outside(ax: Axes, handles: Sequence[Any] | None = None, **kw: Any) -> None:
    """A legend below the axes (for panels whose curves fill the plot area)."""
    if handles is not None:
        kw["handles"] = handles
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=3, **kw)
