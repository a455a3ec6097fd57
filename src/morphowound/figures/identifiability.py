"""Plots of the identifiability study and of the experimental design.

* :func:`plot_study_data` - the synthetic data, the truth and both fits, per sampling;
* :func:`plot_study_profiles` - the profile likelihoods, healing only against healing
  with the post-cut data;
* :func:`plot_joint_profiles` - the joint profile D(k, f) and its 95 % regions;
* :func:`plot_pairs` - two parameter sets that heal alike, rewounded (Fig 15's cases
  and the truth's ridge partner);
* :func:`plot_design` - the information of each candidate cut, the separation of the
  ridge partners, and the best candidate's recoil.

Each takes the result of :mod:`morphowound.inference.identifiability` or
:mod:`morphowound.inference.experiment_design` and returns a matplotlib Figure in the
style of :mod:`.style`. :func:`write_study` writes a study's report: the datasets, the
numbers and these plots (``morphowound identifiability --out DIR``).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._io import atomic_write, check_output_folder
from ..inference.calibration import OBSERVABLES
from ..inference.identifiability import CASES, datasets_readme
from ..parameters import parameter_info
from ..protocols import Protocol
from .style import COLORS, LINESTYLES, new_figure, panel_letters, styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..inference.experiment_design import ExperimentDesign
    from ..inference.identifiability import IdentifiabilityStudy

__all__ = ["plot_design", "plot_joint_profiles", "plot_pairs", "plot_study_data",
           "plot_study_profiles", "write_datasets", "write_study"]

_SYMBOLS = {"k": "$k$", "m": "$m$", "n": "$n$", "f": "$f$", "mu": r"$\mu$", "eta": r"$\eta$",
            "q": "$q$", "t_c": "$t_c$", "t_m": "$t_m$"}
_CASE_STYLE = {"healing": {"color": COLORS[2], "ls": LINESTYLES[1], "label": "healing only"},
               "rewound": {"color": COLORS[1], "ls": LINESTYLES[0],
                           "label": "healing + post-cut"}}
_TIME = "time since wounding [day]"


def _axis_label(name: str) -> str:
    unit = re.sub(r"([A-Za-z]+)(-?\d+)\b", r"\1$^{\2}$", parameter_info(name).unit)  # mm-2: mm^-2
    return f"{_SYMBOLS.get(name, name)} [{unit}]"


def _truth_text(study: IdentifiabilityStudy) -> str:
    return ", ".join(f"{k} = {v:g}" for k, v in study.truth.items())


def _suptitle(fig: Figure, study: IdentifiabilityStudy, what: str) -> None:
    fig.suptitle(f"{what}: SYNTHETIC data (truth {_truth_text(study)}; seed {study.seed}; "
                 f"cut {study.cut.radius:g} mm at day {study.cut.time:g})", fontsize=8.5)


@styled
def plot_study_data(study: IdentifiabilityStudy) -> Figure:
    """Per sampling (columns): the synthetic data with their sd, the truth and the model
    at each case's estimates, all with the cut; below, the days around the cut."""
    names = [s.name for s in study.samplings if s.name in study.curves]
    ncols = len(names)
    fig, axes = new_figure(2, ncols, width=3.3 * ncols + 0.4, height=5.4,
                           gridspec_kw={"height_ratios": [1.6, 1.0]})
    axes = np.asarray(axes, dtype=object).reshape(2, ncols)
    for c, name in enumerate(names):
        sd = study.data[name]
        s = sd.sampling
        curves = study.curves[name]
        t = curves["times"]
        ylabel = OBSERVABLES[s.observable].label
        for row, ax in enumerate(axes[:, c]):
            ax.plot(t, curves["truth"], color=COLORS[0], ls=LINESTYLES[0], lw=1.0,
                    label="truth")
            for case in ("healing", "rewound"):
                if case in curves:
                    st = _CASE_STYLE[case]
                    ax.plot(t, curves[case], color=st["color"], ls=st["ls"], lw=1.1,
                            label=f"fit: {st['label']}")
            pre, post = ~sd.post_cut, sd.post_cut
            ax.errorbar(sd.day[pre], sd.value[pre], yerr=sd.sd[pre], fmt="o", ms=3,
                        mfc="white", color=COLORS[0], capsize=1.5, lw=0.7,
                        label="healing data")
            if post.any():
                ax.errorbar(sd.day[post], sd.value[post], yerr=sd.sd[post], fmt="s", ms=3,
                            color=COLORS[1], capsize=1.5, lw=0.7, label="post-cut data")
            ax.axvline(study.cut.time, color="0.6", lw=0.7, ls=LINESTYLES[3])
            ax.set_xlabel(_TIME)
            ax.set_ylabel(ylabel)
            if row == 0:
                ax.set_xlim(0.0, float(t[-1]))
                ax.set_ylim(bottom=0.0)
                ax.set_title(f"{name}: {s.noise_text()}")
            else:
                lo = study.cut.time - 2.0
                ax.set_xlim(lo, float(t[-1]))
                shown = np.r_[curves["truth"][t >= lo], sd.value[sd.day >= lo]]
                shown = shown[np.isfinite(shown)]
                if shown.size:
                    span = float(shown.max() - shown.min())
                    ax.set_ylim(float(shown.min()) - 0.1 * span, float(shown.max()) + 0.1 * span)
                ax.set_title("around the cut", fontsize=7.5)
        axes[0, c].legend(loc="upper right", fontsize=6.5)
    panel_letters(axes.T.ravel())
    _suptitle(fig, study, "Identifiability study")
    return fig


@styled
def plot_study_profiles(study: IdentifiabilityStudy) -> Figure:
    """Rows: samplings; columns: free parameters. D = -2 ln(L/L_max) [-] of each
    parameter, healing only (dashed) against healing with the post-cut data (solid), the
    chi-square(1) threshold and the truth."""
    rows = [s.name for s in study.samplings]
    names = list(study.free)
    fig, axes = new_figure(len(rows), len(names), width=2.7 * len(names) + 0.5,
                           height=2.5 * len(rows) + 0.6)
    axes = np.asarray(axes, dtype=object).reshape(len(rows), len(names))
    pct = f"{100 * study.level:g} %"
    for i, sname in enumerate(rows):
        for j, k in enumerate(names):
            ax = axes[i, j]
            top = 0.0
            threshold = math.nan
            for case, r in study.fits[sname].items():
                prof = r.profiles.get(k)
                if prof is None:
                    continue
                st = _CASE_STYLE[case]
                ax.plot(prof.values, prof.statistic, color=st["color"], ls=st["ls"],
                        marker="o", ms=2, lw=1.1, label=st["label"])
                threshold = prof.threshold
                top = max(top, float(np.nanmax(prof.statistic, initial=0.0)))
                lo, hi = prof.interval
                for end, x in ((lo, 0.03), (hi, 0.97)):
                    if end is None:
                        ax.text(x, 0.8 if case == "healing" else 0.65,
                                f"{'healing' if case == 'healing' else 'rewound'}: open",
                                transform=ax.transAxes, ha="left" if x < 0.5 else "right",
                                fontsize=6.5, color=st["color"])
            if math.isfinite(threshold):
                ax.axhline(threshold, color="0.5", lw=0.8, ls=LINESTYLES[2],
                           label=rf"$\chi^2_1$({pct}) = {threshold:.2f}")
            truth = study.truth.get(k)
            if truth is not None:
                ax.axvline(truth, color=COLORS[0], lw=0.8, ls=LINESTYLES[3], label="truth")
            ax.set_ylim(0.0, max(1.8 * threshold if math.isfinite(threshold) else 1.0,
                                 min(top, 4.0 * threshold if math.isfinite(threshold)
                                     else top)))
            ax.set_xlabel(_axis_label(k))
            ax.set_ylabel(r"$D = -2\ln(L/L_{max})$ [-]")
            ax.set_title(f"{sname}: {k}", fontsize=7.5)
    axes[0, 0].legend(loc="upper center", fontsize=6.5)
    panel_letters(axes.ravel())
    _suptitle(fig, study, "Profile likelihoods")
    return fig


def _ellipse(ax: Axes, center: tuple[float, float], cov: Any, level: float, **kw: Any) -> None:
    """The linearised joint region (x - c)^T cov^-1 (x - c) = level."""
    cov = np.asarray(cov, dtype=float)
    if not np.all(np.isfinite(cov)):
        return
    w, v = np.linalg.eigh(cov)
    if np.any(w <= 0):
        return
    th = np.linspace(0.0, 2.0 * math.pi, 200)
    circle = np.vstack([np.cos(th), np.sin(th)]) * np.sqrt(w[:, None] * level)
    pts = v @ circle
    ax.plot(center[0] + pts[0], center[1] + pts[1], **kw)


@styled
def plot_joint_profiles(study: IdentifiabilityStudy) -> Figure:
    """Per sampling: the joint profile D(x, y) [-] of the healing-only fit (shaded), its
    joint region D < chi-square(2) (dashed) and that with the post-cut data (solid, on
    its own finer grid), the linearised regions from the fits' covariances (thin
    dotted), the truth (star) and the estimates (dots)."""
    from matplotlib.lines import Line2D

    names = [s.name for s in study.samplings if study.joint.get(s.name)]
    if not names:
        from ..errors import ParameterError

        raise ParameterError("the study has no joint profile (it ran with grid = 0)")
    fig, axes = new_figure(1, len(names), width=3.4 * len(names) + 0.6, height=3.8)
    flat = np.atleast_1d(np.asarray(axes, dtype=object)).ravel()
    pct = f"{100 * study.level:g} %"
    for ax, sname in zip(flat, names, strict=True):
        joint = study.joint[sname]
        handles = []
        shade = joint.get("healing") or next(iter(joint.values()))
        a, b = shade.names
        X, Y = np.meshgrid(shade.x, shade.y)
        from matplotlib.colors import BoundaryNorm

        levels = [0.0, *(shade.threshold * 2.0**i for i in range(6))]
        norm = BoundaryNorm(levels, ncolors=256, extend="max")
        cs = ax.contourf(X, Y, np.nan_to_num(shade.statistic, nan=1e12), levels=levels,
                         cmap="Greys", norm=norm, alpha=0.55, extend="max")
        cbar = fig.colorbar(cs, ax=ax, shrink=0.8, pad=0.02)
        cbar.set_ticks(levels)
        cbar.set_ticklabels([f"{v:.3g}" for v in levels])
        cbar.set_label("healing only: $D$ [-]", fontsize=7)
        for case, jp in joint.items():
            st = _CASE_STYLE[case]
            Xc, Yc = np.meshgrid(jp.x, jp.y)
            ax.contour(Xc, Yc, np.nan_to_num(jp.statistic, nan=1e12), levels=[jp.threshold],
                       colors=[st["color"]], linestyles=[st["ls"]], linewidths=1.4)
            handles.append(Line2D([], [], color=st["color"], ls=st["ls"],
                                  label=f"{st['label']}: $D$ < {jp.threshold:.2f}"))
            r = study.fits[sname][case]
            i, j = r.names.index(a), r.names.index(b)
            cov = r.covariance[np.ix_([i, j], [i, j])]
            _ellipse(ax, (r.estimates[a], r.estimates[b]), cov, jp.threshold,
                     color=st["color"], lw=0.7, ls=LINESTYLES[3])
            ax.plot([r.estimates[a]], [r.estimates[b]], marker="o", ms=3.5, color=st["color"],
                    ls="none")
        handles.append(Line2D([], [], color="0.3", lw=0.7, ls=LINESTYLES[3],
                              label="linearised (covariance)"))
        if a in study.truth and b in study.truth:
            ax.plot([study.truth[a]], [study.truth[b]], marker="*", ms=9, color=COLORS[0],
                    ls="none")
            handles.append(Line2D([], [], marker="*", ms=8, color=COLORS[0], ls="none",
                                  label="truth"))
        ax.set_xlim(float(shade.x[0]), float(shade.x[-1]))
        ax.set_ylim(float(shade.y[0]), float(shade.y[-1]))
        ax.set_xlabel(_axis_label(a))
        ax.set_ylabel(_axis_label(b))
        extra = f"; {', '.join(shade.reoptimised)} re-optimised" if shade.reoptimised else ""
        ax.set_title(f"{sname}: joint {pct} regions\n({shade.x.size} x {shade.y.size} "
                     f"grid per case{extra})", fontsize=7.0)
        ax.legend(handles=handles, loc="upper right", fontsize=6.0)
    panel_letters(flat)
    _suptitle(fig, study, "Joint profile")
    return fig


@styled
def plot_pairs(study: IdentifiabilityStudy) -> Figure:
    """Same healing curve, different recoil: per pair (columns) a(t) [mm] of both sets
    with the cut, and below their difference a_1 - a_2 [mm]."""
    keys = list(study.pairs)
    if not keys:
        from ..errors import ParameterError

        raise ParameterError("the study has no pairs (it ran with pairs = False)")
    fig, axes = new_figure(2, len(keys), width=3.3 * len(keys) + 0.4, height=5.0,
                           sharex="col", gridspec_kw={"height_ratios": [1.6, 1.0]})
    axes = np.asarray(axes, dtype=object).reshape(2, len(keys))
    titles = {"fig15": "Fig 15's cases (bowden2016)",
              "partner": "the truth and its ridge partner"}
    for c, key in enumerate(keys):
        p = study.pairs[key]
        top, bottom = axes[0, c], axes[1, c]
        for n in range(2):
            top.plot(p.times, p.radius[n], color=COLORS[n], ls=LINESTYLES[n],
                     label=f"{p.labels[n]}")
        top.axvline(p.cut.time, color="0.6", lw=0.7, ls=LINESTYLES[3])
        top.set_ylabel("wound radius $a$ [mm]")
        top.set_ylim(bottom=0.0)
        top.set_title(titles.get(key, key), fontsize=7.5)
        top.legend(loc="upper right", fontsize=6.5)
        diff = p.radius[0] - p.radius[1]
        bottom.plot(p.times, diff, color=COLORS[0], ls=LINESTYLES[0])
        bottom.axhline(0.0, color="0.6", lw=0.6)
        bottom.axvline(p.cut.time, color="0.6", lw=0.7, ls=LINESTYLES[3])
        bottom.set_ylabel(r"$a_1 - a_2$ [mm]")
        bottom.set_xlabel(_TIME)
        bottom.set_xlim(0.0, float(p.times[-1]))
        bottom.text(0.02, 0.05, f"up to the cut: |diff| <= {p.healing_max_difference:.3g} mm\n"
                    f"recoil at 1 day: {p.recoil_1day[0]:.3g} vs {p.recoil_1day[1]:.3g} mm",
                    transform=bottom.transAxes, va="bottom", fontsize=6.5)
    panel_letters(axes.T.ravel())
    fig.suptitle(f"Same healing curve, different recoil (cut {study.cut.radius:g} mm at day "
                 f"{study.cut.time:g}; model runs, no noise)", fontsize=8.5)
    return fig


@styled
def plot_design(design: ExperimentDesign) -> Figure:
    """(a) the D-optimality gain ln det F - ln det F_h [-] of each candidate against its
    cut day, a line per cut radius (infeasible candidates marked x on the axis); (b) the
    separation [sd] of the ridge partners' recoils; (c) the best candidate's recoil for
    the set and its partner, the post-cut samples marked."""
    from ..parameters import describe_set

    fig, axes = new_figure(1, 3, width=9.0, height=3.4)
    ax_gain, ax_sep, ax_curve = axes
    radii = list(dict.fromkeys(c.cut_radius for c in design.candidates))
    for n, R in enumerate(radii):
        cs = [c for c in design.candidates if c.cut_radius == R]
        ok = [c for c in cs if c.feasible]
        style = {"color": COLORS[n % len(COLORS)], "ls": LINESTYLES[n % len(LINESTYLES)],
                 "marker": "os^Dv"[n % 5], "ms": 3.5, "mfc": "white"}
        if ok:
            ax_gain.plot([c.cut_day for c in ok], [c.log_det_gain for c in ok],
                         label=f"R = {R:g} mm", **style)
            seps = [c for c in ok if math.isfinite(c.separation)]
            if seps:
                ax_sep.plot([c.cut_day for c in seps], [c.separation for c in seps],
                            label=f"R = {R:g} mm", **style)
        bad = [c for c in cs if not c.feasible]
        if bad:
            ax_gain.plot([c.cut_day for c in bad], [0.0] * len(bad), ls="none", marker="x",
                         color=style["color"], ms=5,
                         label=f"R = {R:g} mm infeasible" if not ok else None)
    best = design.best
    if best is not None:
        ax_gain.plot([best.cut_day], [best.log_det_gain], marker="*", ms=11, color=COLORS[5],
                     ls="none", label=f"best: {best.label}", zorder=5)
    by_sep = design.best_by_separation
    if by_sep is not None:
        ax_sep.plot([by_sep.cut_day], [by_sep.separation], marker="*", ms=11,
                    color=COLORS[5], ls="none", label=f"largest: {by_sep.label}", zorder=5)
    ax_gain.set_xlabel("cut day $T$ [day]")
    ax_gain.set_ylabel(r"$\ln\det F - \ln\det F_h$ [-]")
    ax_gain.set_title("information added (D-optimality)", fontsize=7.5)
    ax_gain.set_ylim(bottom=min(0.0, ax_gain.get_ylim()[0]))
    ax_gain.legend(loc="best", fontsize=6.0)
    ax_sep.set_xlabel("cut day $T$ [day]")
    ax_sep.set_ylabel("separation of the recoils [sd]")
    pt = design.partner
    if pt is not None:
        ax_sep.set_title("partners: " + ", ".join(f"{k} = {v:.4g}" for k, v in
                                                   pt.values.items()), fontsize=7.0)
        ax_sep.legend(loc="best", fontsize=6.0)
    else:
        ax_sep.text(0.5, 0.5, "one free parameter:\nno ridge partner", ha="center",
                    va="center", transform=ax_sep.transAxes)
    ax_sep.set_ylim(bottom=0.0)
    curves = design.curves
    if best is not None and curves:
        t = curves["times"]
        ax_curve.plot(t, curves["radius"], color=COLORS[0], ls=LINESTYLES[0],
                      label="set: " + ", ".join(f"{k} = {v:.4g}" for k, v in
                                                design.values.items()))
        if "partner_radius" in curves and pt is not None:
            ax_curve.plot(t, curves["partner_radius"], color=COLORS[2], ls=LINESTYLES[1],
                          label="partner")
        ax_curve.plot(best.times, best.radius, ls="none", marker="o", ms=3, mfc="white",
                      color=COLORS[0], label="post-cut samples")
        ax_curve.axvline(best.cut_day, color="0.6", lw=0.7, ls=LINESTYLES[3])
        ax_curve.set_title(f"best cut: {best.label}", fontsize=7.5)
        ax_curve.legend(loc="lower right", fontsize=6.0)
    else:
        ax_curve.text(0.5, 0.5, "no feasible candidate", ha="center", va="center",
                      transform=ax_curve.transAxes)
    ax_curve.set_xlabel(_TIME)
    ax_curve.set_ylabel("wound radius $a$ [mm]")
    panel_letters(axes)
    fig.suptitle(f"Rewounding design for {', '.join(design.free)} (set "
                 f"{describe_set(design.base)}; healing radii sd {design.sd:g} mm, post-cut "
                 f"sd {design.cut_sd:g} mm)", fontsize=8.5)
    return fig


# -- the report: files ------------------------------------------------------------------
def _write_text(path: Path, text: str) -> Path:
    def write(tmp: str) -> None:
        Path(tmp).write_text(text, encoding="utf-8")

    atomic_write(path, write)
    return path


def write_datasets(study: IdentifiabilityStudy, folder: str | Path) -> list[Path]:
    """The datasets (``<sampling>_healing.csv``, ``<sampling>_rewound.csv``), the cut's
    protocol (``cut.toml``) and a ``README.md`` into ``folder``."""
    root = Path(folder)
    root.mkdir(parents=True, exist_ok=True)
    paths: list[Path] = []
    for s in study.samplings:
        d = study.data[s.name]
        for case in CASES:
            if case == "rewound" and not s.post_cut_days:
                continue
            paths.append(_write_text(root / d.file_name(case), d.csv(case)))
    paths.append(Protocol((study.cut,)).save(root / "cut.toml"))
    paths.append(_write_text(root / "README.md", datasets_readme(study)))
    return paths


def _save_figure(fig: Any, target: Path, fmt: str, dpi: float) -> None:
    def write(tmp: str) -> None:
        fig.savefig(tmp, format=fmt, dpi=dpi)

    atomic_write(target, write)


def write_study(study: IdentifiabilityStudy, out: str | Path, *, images: bool = True,
                fmt: str = "png", dpi: float = 200.0) -> list[Path]:
    """Everything into ``out``: ``data/`` (:func:`write_datasets`), ``results.json``,
    ``results.md`` and (``images``) the plots ``data.png``, ``profiles.png``,
    ``joint.png`` and ``pairs.png``."""
    root = check_output_folder(out, "out")
    root.mkdir(parents=True, exist_ok=True)
    paths = write_datasets(study, root / "data")
    paths.append(_write_text(root / "results.json",
                             json.dumps(study.to_json(), indent=1, allow_nan=False) + "\n"))
    paths.append(_write_text(root / "results.md", study.markdown()))
    if images:
        figures = {"data": plot_study_data, "profiles": plot_study_profiles}
        if any(study.joint.values()):
            figures["joint"] = plot_joint_profiles
        if study.pairs:
            figures["pairs"] = plot_pairs
        for name, draw in figures.items():
            if name == "profiles" and not any(r.profiles for c in study.fits.values()
                                              for r in c.values()):
                continue
            if name == "data" and not study.curves:
                continue
            target = root / f"{name}.{fmt}"
            _save_figure(draw(study), target, fmt, dpi)
            paths.append(target)
    return paths
