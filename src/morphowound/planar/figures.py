"""Figures of a planar run: the wound outline over time and a stress field."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .model import PlanarResult

__all__ = ["plot_planar"]


def _closed_outline(points: Any, reference: Any, quarter: bool) -> Any:
    """The wound edge as a closed polygon, ordered by the angle of each node in S0 (the
    current angle need not be monotone along a folded edge), mirrored from a quadrant."""
    x, y = points
    X, Y = reference
    if quarter:
        x, X = np.concatenate([x, -x, -x, x]), np.concatenate([X, -X, -X, X])
        y, Y = np.concatenate([y, y, -y, -y]), np.concatenate([Y, Y, -Y, -Y])
    order = np.argsort(np.arctan2(Y, X), kind="stable")
    x, y = x[order], y[order]
    return np.append(x, x[0]), np.append(y, y[0])


def plot_planar(res: PlanarResult, field: str = "T_tt", times: Any = None) -> Any:
    """Left: the wound outline at up to six outputs (or ``times`` [day]); right: the
    element means of ``field`` (default the hoop stress T_tt [MPa], the stress along the
    tangent of the nearest edge point) on the deformed mesh at the last output."""
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    assert res.fe is not None
    quarter = res.fe.pm.sectors == 4
    if res.fe.pm.sectors > 4:
        raise ValueError("plot_planar draws quadrant and disc runs, not a wedge")
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(10, 4.6), constrained_layout=True)
    if times is None:
        idx = np.unique(np.linspace(0, len(res.times) - 1, min(6, len(res.times))).astype(int))
    else:
        idx = np.array([int(np.argmin(np.abs(res.times - t))) for t in times])
    cmap = plt.get_cmap("viridis")
    ref = res.fe.Xn[:, res.fe.wound_nodes]
    for k, i in enumerate(idx):
        x, y = _closed_outline(res.outlines[i], ref, quarter)
        ax0.plot(x, y, color=cmap(k / max(1, len(idx) - 1)), label=f"day {res.times[i]:g}")
    ax0.set_aspect("equal")
    ax0.set_xlabel("x [mm]")
    ax0.set_ylabel("y [mm]")
    ax0.set_title(f"wound edge, {res.wound.spec()}")
    ax0.legend(fontsize=8)
    mesh: Any = res.fe.pm.mesh
    _X, x = res.nodes(-1)
    vals = res.fields(-1)[field]
    tri = Triangulation(x[0], x[1], mesh.t.T)
    ext = 2.5 * float(np.max(res.semi_axes[0]))
    pc = ax1.tripcolor(tri, facecolors=vals, cmap="RdBu_r",
                       vmin=-np.max(np.abs(vals)), vmax=np.max(np.abs(vals)))
    fig.colorbar(pc, ax=ax1, label=f"{field} [MPa]")
    ax1.set_xlim(0 if quarter else -ext, ext)
    ax1.set_ylim(0 if quarter else -ext, ext)
    ax1.set_aspect("equal")
    ax1.set_xlabel("x [mm]")
    ax1.set_title(f"{field} at day {res.times[-1]:g}")
    return fig
