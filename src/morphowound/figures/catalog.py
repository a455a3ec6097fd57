"""Every figure of the paper (Figs 3-16): what computes it, what draws it, its caption.

:data:`FIGURES` maps a paper figure number to a :class:`FigureSpec`;
:func:`make_figure` computes and draws one; :func:`make_all` writes them all to a
directory, each as an image with its data as NetCDF beside it, plus an
``index.md`` listing each figure with its caption, parameter set and the command
that makes it alone (``morphowound figures --out DIR`` on the command line).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._io import all_or_none, atomic_write, check_output_folder
from ..analyses import healing as dyn
from ..analyses import static as st
from ..errors import ParameterError, SolverError
from ..parameters import Parameters, load_parameters
from . import healing as hp
from . import static as sp

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure

__all__ = ["FIGURES", "FigureSpec", "figure_data", "make_all", "make_figure",
           "paper_parameters"]

FORMATS = ("png", "pdf", "svg")


@dataclass(frozen=True)
class FigureSpec:
    """One figure: ``compute(params, **options) -> Dataset`` and ``plot(Dataset) -> Figure``.

    ``parameter_set`` is the set the paper used for it; ``quick`` holds options of
    ``compute`` that make a low-resolution version (for smoke tests).
    """

    number: int
    compute: Callable[..., xr.Dataset]
    plot: Callable[[xr.Dataset], Figure]
    caption: str
    parameter_set: str
    quick: dict[str, Any] = field(default_factory=dict)


_EQ, _RB = dyn.EQUAL_RATES, dyn.RADIAL_BIAS

FIGURES: dict[int, FigureSpec] = {s.number: s for s in (
    FigureSpec(3, st.residual_stress_vs_domain, sp.plot_residual_stress_vs_domain,
               "Residual tension T_res of the intact skin, inferred from the recoil of the "
               "wound (Eqs 16-20), against the radius B of the modelled domain, for three "
               "shear moduli.", "bowden2016",
               {"B": [6.0, 20.0, 40.0], "mu": (0.1, 0.5)}),
    FigureSpec(4, st.residual_stress_vs_modulus, sp.plot_residual_stress_vs_modulus,
               "Residual tension against the shear modulus; the band of measured skin "
               "tensions fixes the range of moduli the model allows.", "bowden2016",
               {"mu": [0.05, 0.2, 0.5]}),
    FigureSpec(5, st.contraction_alone_stress, sp.plot_contraction_alone_stress,
               "Radial stress at the wound edge when contraction alone closes the wound to "
               "1.8 mm (no growth, corrected Eq 21), against the shear modulus, per axial "
               "load; panel (b) shows how little the axial load moves it.", "bowden2016",
               {"mu": [0.1, 0.3], "N_z": (0.0, 10.0)}),
    FigureSpec(6, st.contraction_alone_profiles, sp.plot_contraction_alone_profiles,
               "Radial and circumferential stress across the dermis for contraction alone "
               "(wound held at 1.8 mm, no growth).", "bowden2016",
               {"n_points": 11, "n_nodes": 24}),
    FigureSpec(7, st.homogeneous_growth_map, sp.plot_homogeneous_growth_map,
               "The plane of homogeneous growth (gamma_r, gamma_theta): where the wound and "
               "the outer edge move in or out (Eq 23), in six regions.", "bowden2016",
               {"gamma_r": np.linspace(0.5, 2.0, 16), "gamma_theta": np.linspace(0.5, 2.0, 16)}),
    FigureSpec(8, st.homogeneous_growth_profiles, sp.plot_homogeneous_growth_profiles,
               "Stresses across the annulus under homogeneous growth gamma_r = 1.6, "
               "gamma_theta = 0.95 (Eq 22).", "bowden2016", {"n_points": 11, "n_nodes": 16}),
    FigureSpec(9, dyn.healing_curve, hp.plot_healing_curve,
               "The healing curve a(t): the wound recoils to about 110 % of its size within "
               "a day and rests until contraction and growth start at t_c; it closes fast "
               "until contraction is full at t_m and slowly after.", _EQ,
               {"output_step": 1.0}),
    FigureSpec(10, dyn.healing_fields, hp.plot_fields,
               "Stress (a-c) and growth (d-f) across the dermis at days 2, 14 and 25 of the "
               "run of Fig 9: radial tension and radial growth peak at the wound edge, the "
               "tissue there shrinks circumferentially.", _EQ),
    FigureSpec(11, dyn.wound_radius_sensitivity, hp.plot_wound_radius_sensitivity,
               "Wound radius at day 25 with k, m, n, f or mu changed by -10 % or +10 %, one "
               "at a time (for the whole run); the dashed line is the unchanged run.", _EQ,
               {"names": ("k", "mu")}),
    FigureSpec(12, dyn.volume_change_sensitivity, hp.plot_volume_change_sensitivity,
               "Net change of tissue volume at day 25 with each growth rate changed by -50 % "
               "or +50 %: equal rates lose tissue; a radial bias k > m gains it.", _EQ,
               {"names": ("k", "m")}),
    FigureSpec(13, dyn.remodelling, hp.plot_remodelling,
               "Remodelling: the wound edge, outer edge and stretch are held from day 25 "
               "(Eq 31) and growth relaxes the stress to the resting state T* (Eqs 36-37); "
               "stresses at days 25, 50, 100, growth and stress at day 200, mean growth over "
               "time.", _RB, {"output_step": 10.0}),
    FigureSpec(14, dyn.remodelling_time_sensitivity, hp.plot_remodelling_time_sensitivity,
               "Time for the halted tissue to reach steady state with k, m, n or mu changed "
               "by -10 % or +10 % from day 25 on, in both remodelling modes (the paper's "
               "first: the whole deformation fixed). Steady state: every growth rate below "
               "2e-4 per day, a reading of the paper's threshold chosen because it gives "
               "the paper's 120-150 days.", _RB, {"names": ("mu",)}),
    FigureSpec(15, dyn.rewounding, hp.plot_rewounding,
               "Rewounding: a 1 mm wound cut at day 25 after healing with high growth and "
               "low contraction (k = 0.8, f = 0.3) or low growth and high contraction "
               "(k = 0.1, f = 0.5); the healing curves are alike, the recoil after the cut "
               "is not. Both runs leave the model's regime (elastic stretches beyond [1/2, 2]; "
               "in case (a) growth stretches up to 134).", _RB, {"output_step": 0.5}),
    FigureSpec(16, dyn.pressure_therapy, hp.plot_pressure_therapy,
               "An axial load on days 5-20 (+10 N negative-pressure therapy, 0 N control, "
               "-10 N a pressure bandage) on a tissue healing load free: the wound radius "
               "hardly moves, the tissue volume and thickness do.", _RB,
               {"output_step": 1.0}),
)}


def _spec(number: int) -> FigureSpec:
    if isinstance(number, bool) or number not in FIGURES:
        raise ParameterError(
            f"figure number = {number!r} is not a figure of the paper we reproduce; valid: "
            f"{', '.join(map(str, FIGURES))}")
    return FIGURES[number]


def paper_parameters(number: int) -> Parameters:
    """The parameters of the paper's figure ``number`` (its set and options)."""
    spec = _spec(number)
    if number in dyn.PAPER_PARAMETERS:
        return dyn.paper_parameters(number)
    return load_parameters(spec.parameter_set)


def figure_data(number: int, params: Parameters | None = None, *, quick: bool = False,
                **options: Any) -> xr.Dataset:
    """The Dataset of figure ``number``; ``params=None`` takes the paper's set for it."""
    spec = _spec(number)
    opts = {**(spec.quick if quick else {}), **options}
    return spec.compute(params, **opts)


def make_figure(number: int, params: Parameters | None = None, *, quick: bool = False,
                **options: Any) -> Figure:
    """Compute and draw paper figure ``number`` (3-16); see :data:`FIGURES`."""
    return _spec(number).plot(figure_data(number, params, quick=quick, **options))


def _command(number: int, fmt: str) -> str:
    return f"morphowound figure {number} --out fig{number:02d}.{fmt}"


def _write_dataset(ds: xr.Dataset, path: Path) -> None:
    atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


def _write_figure(fig: Figure, path: Path, fmt: str, dpi: float) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi))


def make_all(out: str | Path, *, fmt: str = "png", numbers: Sequence[int] | None = None,
             quick: bool = False, dpi: float = 200.0,
             progress: Callable[[int, int, int], None] | None = None) -> list[Path]:
    """Write figures ``numbers`` (default all) to ``out``: ``figNN.<fmt>``, ``figNN.nc`` and
    ``index.md``; ``dpi`` [dots per inch] of raster images. ``progress(done, total,
    number)`` is called after each figure.

    Returns the paths written. All or none: each file is written atomically, and if a
    figure (or a write) fails, the files this call wrote before it are removed; the error
    names the figure. The folder and every target are checked before any work.
    """
    if fmt not in FORMATS:
        raise ParameterError(f"format = {fmt!r}; choose one of {', '.join(FORMATS)}")
    if isinstance(dpi, bool) or not isinstance(dpi, (int, float)) or not 10 <= dpi <= 2000:
        raise ParameterError(f"dpi = {dpi!r} must be a number in [10, 2000]")
    todo = list(FIGURES) if numbers is None else [_spec(n).number for n in numbers]
    root = check_output_folder(out, "out")
    for target in [root / "index.md"] + [root / f"fig{n:02d}.{e}" for n in todo
                                         for e in (fmt, "nc")]:
        if target.is_dir():
            raise ParameterError(f"out {out}: {target} is a folder; it would be overwritten "
                                 "by a file")
    with all_or_none() as written:
        _make_each(root, todo, fmt, quick, dpi, progress, written)
    return written


def _make_each(root: Path, todo: list[int], fmt: str, quick: bool, dpi: float,
               progress: Callable[[int, int, int], None] | None, written: list[Path]) -> None:
    """The figures of :func:`make_all` and the index, appending each path written."""
    rows: list[tuple[FigureSpec, str, float]] = []
    for k, n in enumerate(todo):
        spec = FIGURES[n]
        start = time.perf_counter()
        try:
            ds = figure_data(n, quick=quick)
            fig = spec.plot(ds)
        except SolverError as exc:
            raise SolverError(f"Fig {n}: {exc}", result=exc.result) from exc
        except ParameterError as exc:
            raise ParameterError(f"Fig {n}: {exc}") from exc
        image, data = root / f"fig{n:02d}.{fmt}", root / f"fig{n:02d}.nc"
        root.mkdir(parents=True, exist_ok=True)  # once the first figure is ready
        _write_figure(fig, image, fmt, dpi)
        written.append(image)
        _write_dataset(ds, data)
        written.append(data)
        rows.append((spec, str(ds.attrs.get("parameter_set", spec.parameter_set)),
                     time.perf_counter() - start))
        if progress is not None:
            progress(k + 1, len(todo), n)
    index = root / "index.md"
    text = _index(rows, fmt, quick)
    def write_index(tmp: str) -> None:
        Path(tmp).write_text(text)

    atomic_write(index, write_index)
    written.append(index)


def _index(rows: list[tuple[FigureSpec, str, float]], fmt: str, quick: bool) -> str:
    from .. import __version__

    lines = ["# Figures of Bowden et al. (2016), reproduced by morphowound", "",
             f"morphowound {__version__}" + (" (quick, low-resolution versions)" if quick else "")
             + ". Each figure's data is the NetCDF file beside it. The paper's claims beside "
               "ours: docs/validation.md.", ""]
    for spec, pset, seconds in rows:
        n = spec.number
        lines += [f"## Fig {n}", "", spec.caption, "",
                  f"![Fig {n}](fig{n:02d}.{fmt})" if fmt != "pdf" else f"[fig{n:02d}.pdf]"
                  f"(fig{n:02d}.pdf)", "",
                  f"- parameter set: `{pset}`",
                  f"- data: [fig{n:02d}.nc](fig{n:02d}.nc)",
                  f"- alone: `{_command(n, fmt)}`",
                  f"- computed and drawn in {seconds:.2f} s", ""]
    return "\n".join(lines)
