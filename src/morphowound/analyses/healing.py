r"""The time-dependent analyses of Sec 3 of the paper, one function per figure (Figs 9-16).

Each function returns an :class:`xarray.Dataset` (units and long names on every
variable, parameters and provenance in the attributes) that the matching plot of
:mod:`morphowound.figures.healing` draws. ``params=None`` takes the parameter set
the paper used for that figure: Table 1 with equal rates k = m = n = 0.2
(``bowden2016_equal_rates``) for Figs 9-12, and the radial bias m = n = 0.1
(``bowden2016``) adopted at the end of Sec 3.4 for Figs 13-16.

=========  ======================================  ===========================================
figure     function                                what
=========  ======================================  ===========================================
Fig 9      :func:`healing_curve`                   a(t): recoil, plateau, fast then slow closure
Fig 10     :func:`healing_fields`                  stress and growth against R0 at days 2, 14, 25
Fig 11     :func:`wound_radius_sensitivity`        a(25) under +-10 % of k, m, n, f, mu
Fig 12     :func:`volume_change_sensitivity`       net volume change at day 25, +-50 % of k, m, n
Fig 13     :func:`remodelling`                     the halted tissue remodels from day 25
Fig 14     :func:`remodelling_time_sensitivity`    time to steady state, +-10 % from day 25
Fig 15     :func:`rewounding`                      a 1 mm cut at day 25 in two healing regimes
Fig 16     :func:`pressure_therapy`                N_z = +10, 0, -10 N on days 5-20
=========  ======================================  ===========================================

The parameter studies (Figs 11, 12, 14) go through
:func:`morphowound.analyses.studies.one_at_a_time`, hence through the one seam
(:func:`~morphowound.analyses.studies.simulate_each`) that accepts an executor.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from typing import Any, cast

import numpy as np
import xarray as xr

from ..errors import ParameterError, SolverError
from ..parameters import Parameters, describe_set, parameters
from ..protocols import AxialCondition, Cut, Halt, Protocol
from .static import provenance, var
from .studies import one_at_a_time

__all__ = [
    "EQUAL_RATES",
    "PAPER_PARAMETERS",
    "RADIAL_BIAS",
    "healing_curve",
    "healing_fields",
    "paper_parameters",
    "pressure_therapy",
    "remodelling",
    "remodelling_time_sensitivity",
    "rewounding",
    "volume_change_sensitivity",
    "wound_radius_sensitivity",
]

#: The parameter sets of the paper's figures (module docstring).
EQUAL_RATES = "bowden2016_equal_rates"
RADIAL_BIAS = "bowden2016"
#: Figure number -> (parameter set, options) of the paper's runs for it. Fig 16 heals
#: load free so that its control is N_z = 0 throughout (docs/protocols.md).
PAPER_PARAMETERS: dict[int, tuple[str, dict[str, Any]]] = {
    9: (EQUAL_RATES, {}), 10: (EQUAL_RATES, {}), 11: (EQUAL_RATES, {}), 12: (EQUAL_RATES, {}),
    13: (RADIAL_BIAS, {}), 14: (RADIAL_BIAS, {}), 15: (RADIAL_BIAS, {}),
    16: (RADIAL_BIAS, {"axial": "free"}),
}


def paper_parameters(figure: int) -> Parameters:
    """The parameters the paper used for ``figure`` (9-16)."""
    if figure not in PAPER_PARAMETERS:
        raise ParameterError(f"figure = {figure!r}: the runs of Sec 3 are Figs 9-16")
    name, options = PAPER_PARAMETERS[figure]
    p = parameters(name, **options)
    return p

Progress = Callable[[int, int], None] | None


def _set(params: Parameters | None, figure: int) -> Parameters:
    if params is None:
        return paper_parameters(figure)
    if not isinstance(params, Parameters):
        raise ParameterError(f"params = {params!r} must be a Parameters object or None")
    return params


def _times(until: float, step: float, fine: Sequence[tuple[float, float, float]] = ()
           ) -> np.ndarray:
    """Output times [day]: every ``step`` on [0, until], finer on the (t0, t1, dt) windows."""
    if not step > 0:
        raise ParameterError(f"output_step = {step!r} day must be > 0")
    parts = [np.linspace(0.0, until, round(until / step) + 1)]
    parts += [np.arange(t0, t1 + 0.5 * dt, dt) for t0, t1, dt in fine]
    t = np.unique(np.round(np.concatenate(parts), 12))
    return t[(t >= 0) & (t <= until)]


def _attrs(params: Parameters, figure: int, title: str, **extra: object) -> dict[str, object]:
    attrs = provenance(params, figure, title, **extra)
    attrs["history"] = str(attrs["history"]).replace("analyses.static", "analyses.healing")
    attrs["parameter_set"] = describe_set(params)
    return attrs


def _run_dataset(result: Any) -> xr.Dataset:
    ds = result.to_xarray()
    keep = {k: ds.attrs[k] for k in ("reference_state", "protocol", "status", "message",
                                     "T_res_MPa", "solver_stats")}
    ds.attrs.clear()
    ds.attrs.update(keep)
    return ds


# --------------------------------------------------------------------------- Figs 9-10


def healing_curve(params: Parameters | None = None, *, until: float = 25.0,
                  output_step: float = 0.1) -> xr.Dataset:
    """Fig 9: the wound radius a(t) [mm] of a healing run, with its phases.

    Outputs every ``output_step`` [day], and every 0.01 day over the first two days so
    that the recoil is drawn smoothly. The attributes hold the phase boundaries: the
    end of the recoil (a within 1 % of its plateau value), t_c and t_m [day].
    """
    from ..simulation import simulate

    p = _set(params, 9)
    if not until > p.t_c:
        raise ParameterError(f"until = {until!r} day must exceed t_c = {p.t_c:g} day: the "
                             "healing curve runs past the plateau")
    t = _times(until, output_step, [(0.0, min(p.t_c, until), min(0.01, output_step))])
    res = simulate(p, until=until, times=t)
    ds = _run_dataset(res)[["wound_radius", "thickness", "tissue_volume"]]
    a = ds.wound_radius.values
    plateau = float(a[np.searchsorted(t, p.t_c)])
    recoiled = float(t[np.argmax(np.abs(a - plateau) <= 0.01 * abs(plateau - a[0]))])
    ds.attrs.update(_attrs(p, 9, "healing curve", t_c_day=p.t_c, t_m_day=p.t_m,
                           recoil_end_day=recoiled, plateau_radius_mm=plateau,
                           wound_radius_end_mm=float(a[-1])))
    return ds


def healing_fields(params: Parameters | None = None, *,
                   days: Sequence[float] = (2.0, 14.0, 25.0)) -> xr.Dataset:
    """Fig 10: stresses T_rr, T_tt, T_zz [MPa] and growth gamma_r, gamma_theta, gamma_z [-]
    against R0 [mm] at ``days`` [day] (node 0 is the wound edge)."""
    from ..simulation import simulate

    p = _set(params, 10)
    days = sorted(float(d) for d in days)
    if not days or days[0] <= 0:
        raise ParameterError(f"days = {days} must be positive times [day]")
    res = simulate(p, until=days[-1], times=days)
    ds = _run_dataset(res)[["T_rr", "T_tt", "T_zz", "gamma_r", "gamma_theta", "gamma_z",
                            "r", "wound_radius"]]
    ds.attrs.update(_attrs(p, 10, "stress and growth across the dermis"))
    return ds


# --------------------------------------------------------------------------- Figs 11-12


def wound_radius_sensitivity(params: Parameters | None = None, *,
                             names: Sequence[str] = ("k", "m", "n", "f", "mu"),
                             fraction: float = 0.1, until: float = 25.0,
                             executor: Executor | None = None,
                             progress: Progress = None) -> xr.Dataset:
    """Fig 11: a(until) [mm] with each of ``names`` changed by -+``fraction``, one at a time
    (for the whole run, the reference state included)."""
    p = _set(params, 11)
    ds = one_at_a_time(p, names, (-fraction, fraction), outputs=["wound_radius"],
                       until=until, times=[until], executor=executor, progress=progress)
    ds.attrs.update(_attrs(p, 11, f"wound radius at day {until:g} under one-at-a-time changes"))
    return ds


def volume_change_sensitivity(params: Parameters | None = None, *,
                              names: Sequence[str] = ("k", "m", "n"), fraction: float = 0.5,
                              until: float = 25.0, executor: Executor | None = None,
                              progress: Progress = None) -> xr.Dataset:
    """Fig 12: net volume change V(until) - V(0) [mm^3] with each growth rate changed
    by -+``fraction``, one at a time."""
    p = _set(params, 12)
    ds = one_at_a_time(p, names, (-fraction, fraction),
                       outputs=["net_volume_change", "wound_radius"], until=until,
                       times=[until], executor=executor, progress=progress)
    ds.attrs.update(_attrs(p, 12, f"net volume change at day {until:g} under changes of "
                                  "the growth rates"))
    return ds


# --------------------------------------------------------------------------- Figs 13-14


def remodelling(params: Parameters | None = None, *, halt: float = 25.0,
                until: float = 200.0, mode: str | None = None,
                profile_days: Sequence[float] = (25.0, 50.0, 100.0),
                output_step: float = 1.0) -> xr.Dataset:
    """Fig 13: healing to ``halt`` [day], then the edges and lambda held (Eq 31) while the
    tissue remodels to ``until`` [day].

    The fields at ``profile_days`` and at ``until`` are kept, and the mean growth at
    every ``output_step`` [day]. The profile at the halt is taken just after it
    (t = halt + 1e-6 day), i.e. the stress of the halted tissue (Eq 33 in the paper's
    mode), which is what the paper quotes at day 25 (docs/validation.md).
    """
    from ..simulation import simulate

    p = _set(params, 13)
    step = Halt(halt, cast(Any, mode))  # the mode is checked by Halt
    shown = [d + 1e-6 if d == halt else float(d) for d in profile_days]
    t = np.union1d(_times(until, output_step), [*shown, halt])
    res = simulate(p, Protocol((step,)), until=until, times=t)
    ds = _run_dataset(res)
    ds = ds[["T_rr", "T_tt", "T_zz", "gamma_r", "gamma_theta", "gamma_z", "r",
             "mean_gamma_r", "mean_gamma_theta", "mean_gamma_z", "wound_radius"]]
    ds["T_res"] = var((), res.reference.T_res, "MPa", "resting (residual) stress T_res")
    i = int(np.argmin(np.abs(ds.time.values - shown[0])))
    ds.attrs.update(_attrs(
        p, 13, "remodelling after the wound edge halts", halt_day=halt,
        remodel_mode=str(getattr(res.protocol.steps[0], "mode", "")),
        profile_days=json.dumps(shown),
        steady_state_time_day=float(res.steady_state_time),
        edge_T_rr_after_halt_MPa=float(ds.T_rr.values[i, 0]),
        edge_T_tt_after_halt_MPa=float(ds.T_tt.values[i, 0])))
    return ds


def remodelling_time_sensitivity(params: Parameters | None = None, *,
                                 names: Sequence[str] = ("k", "m", "n", "mu"),
                                 fraction: float = 0.1, halt: float = 25.0,
                                 until: float = 400.0,
                                 modes: Sequence[str] = ("paper", "equilibrium"),
                                 executor: Executor | None = None,
                                 progress: Progress = None) -> xr.Dataset:
    """Fig 14: the time [day] at which the remodelling tissue reaches steady state (every
    |d gamma_i/dt| below the option ``steady_state_threshold``), with each of ``names``
    changed by -+``fraction`` from the halt on (the first ``halt`` days unchanged, as
    in the paper), for each remodelling mode (dimension ``mode``)."""
    p = _set(params, 14)
    parts = []
    for k, mode in enumerate(modes):
        def bar(done: int, total: int, k: int = k) -> None:
            if progress is not None:
                progress(k * total + done, len(modes) * total)

        proto = Protocol((Halt(halt, cast(Any, mode), stop_at_steady_state=True),))
        part = one_at_a_time(p, names, (-fraction, fraction), outputs=["steady_state_time"],
                             protocol=proto, change_at=halt, until=until, times=[halt],
                             executor=executor, progress=bar)
        parts.append(part.drop_vars("status").assign_coords(mode=mode))
    ds = xr.concat(parts, dim="mode", combine_attrs="drop_conflicts")
    ds["mode"].attrs.update(long_name="remodelling mode (docs/model.md §9)", units="1")
    ds.attrs.update(_attrs(p, 14, "remodelling time under changes from the halt on",
                           halt_day=halt, steady_state_threshold_per_day=p.steady_state_threshold,
                           until_day=until))
    return ds


# --------------------------------------------------------------------------- Figs 15-16


def rewounding(params: Parameters | None = None, *,
               cases: Sequence[dict[str, float]] = ({"k": 0.8, "f": 0.3},
                                                    {"k": 0.1, "f": 0.5}),
               cut_radius: float = 1.0, cut_time: float = 25.0, until: float = 30.0,
               output_step: float = 0.1) -> xr.Dataset:
    """Fig 15: healing in each case of ``cases`` (parameter changes of the whole run), then
    a cut of current radius ``cut_radius`` [mm] at ``cut_time`` [day] and the recoil to
    ``until`` [day] (contraction stays off after the cut: the option ``rewound``).

    Besides a(t) [mm] for each case, the dataset holds the wound radius just before and
    just after the cut (the larger of the cut radius and a: a cut inside the wound only
    frees its edge), and the recoil (a minus its value just after the cut) at 0.1 day,
    1 day and ``until - cut_time`` after it.
    """
    from ..simulation import simulate

    p = _set(params, 15)
    t = _times(until, output_step, [(cut_time, min(cut_time + 1.0, until), 0.01)])
    curves, labels, before = [], [], []
    for case in cases:
        q = p.with_values(**case)
        try:
            res = simulate(q, Protocol((Cut(cut_radius, cut_time),)), until=until, times=t)
        except SolverError as exc:
            raise SolverError(f"Fig 15 case {case}: {exc}") from None
        curves.append(res.wound_radius)
        labels.append(", ".join(f"{k} = {v:g}" for k, v in case.items()))
        before.append(float(res.wound_radius[np.searchsorted(t, cut_time)]))
    ds = xr.Dataset(coords={
        "time": ("time", t, {"units": "day", "long_name": "time"}),
        "case": ("case", labels, {"units": "1", "long_name": "parameter changes of the case"})})
    ds["wound_radius"] = var(("case", "time"), np.array(curves), "mm", "wound radius a")
    ds["radius_before_cut"] = var("case", before, "mm", "wound radius just before the cut")
    after = np.array([cut_time + 0.1, cut_time + 1.0, until])
    ds = ds.assign_coords(after_cut=("after_cut", after - cut_time,
                                     {"units": "day", "long_name": "time since the cut"}))
    idx = np.searchsorted(t, after)
    opened = np.maximum(cut_radius, np.array(before))  # the edge just after the cut
    ds["radius_after_cut"] = var("case", opened, "mm",
                                  "wound radius just after the cut: max(cut radius, a before)")
    ds["recoil"] = var(("case", "after_cut"), np.array(curves)[:, idx] - opened[:, None],
                        "mm", "recoil: wound radius minus its value just after the cut")
    ds.attrs.update(_attrs(p, 15, "rewounding: a second cut at day "
                                  f"{cut_time:g}", cut_radius_mm=cut_radius,
                           cut_time_day=cut_time, cases=json.dumps(list(cases))))
    return ds


def pressure_therapy(params: Parameters | None = None, *,
                     loads: Sequence[float] = (10.0, 0.0, -10.0), start: float = 5.0,
                     end: float = 20.0, until: float = 25.0,
                     output_step: float = 0.1) -> xr.Dataset:
    """Fig 16: a prescribed axial load N_z [N] on days [start, end) (+10 N negative-pressure
    therapy, 0 the control, -10 N a pressure bandage) on a tissue that heals load free
    (option ``axial = free``: :data:`PAPER_PARAMETERS`).

    Holds a(t) [mm], tissue volume [mm^3] and thickness l(t) [mm] per load, and the
    volume added during the treatment relative to the control's.
    """
    from ..simulation import simulate

    p = _set(params, 16)
    t = np.union1d(_times(until, output_step), [start, end])
    out: dict[str, list[np.ndarray]] = {"wound_radius": [], "tissue_volume": [],
                                        "thickness": []}
    for n_z in loads:
        res = simulate(p, Protocol((AxialCondition("load", n_z, start, end),)), until=until,
                       times=t)
        for k in out:
            out[k].append(res.series[k])
    ds = xr.Dataset(coords={
        "time": ("time", t, {"units": "day", "long_name": "time"}),
        "N_z": ("N_z", np.asarray(loads, float), {"units": "N",
                                                  "long_name": "axial load during treatment"})})
    ds["wound_radius"] = var(("N_z", "time"), out["wound_radius"], "mm", "wound radius a")
    ds["tissue_volume"] = var(("N_z", "time"), out["tissue_volume"], "mm3", "tissue volume")
    ds["thickness"] = var(("N_z", "time"), out["thickness"], "mm", "tissue thickness l")
    i0, i1 = np.searchsorted(t, start), np.searchsorted(t, end)
    added = ds.tissue_volume.values[:, i1] - ds.tissue_volume.values[:, i0]
    ds["volume_added"] = var("N_z", added, "mm3",
                              f"tissue volume added during the treatment (day {start:g}-{end:g})")
    if 0.0 in list(loads):
        control = added[list(loads).index(0.0)]
        ds["volume_added_ratio"] = var("N_z", added / control, "1",
                                        "volume added during the treatment / the control's")
    ds.attrs.update(_attrs(p, 16, "axial load on the healing dermis", treatment_start_day=start,
                           treatment_end_day=end))
    return ds
