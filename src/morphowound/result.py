"""The result of a run: arrays and provenance, and their conversion to xarray / NetCDF.

A :class:`Result` holds no model: :func:`morphowound.simulate` evaluates every
field before it builds one. The grid may change during a run (a cut moves the
inner edge; a segment may be refined), so fields are on a ``node`` axis with the
reference radius ``R0(time, node)`` [mm] beside them. Outputs of a segment run on
fewer nodes than the finest segment are moved onto as many nodes (spectral
interpolation of the state, fields re-evaluated), so node 0 is always the wound
edge and the last node the outer edge.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ._io import atomic_write
from .grid import Grid

if TYPE_CHECKING:
    import xarray as xr

    from .parameters import Parameters
    from .protocols import Protocol
    from .reference_state import ReferenceState

__all__ = ["CONVENTIONS", "DENSE_VARIABLE", "FORMAT", "VARIABLES", "Result", "Status",
           "read_result_dataset", "run_from_dataset"]

#: The format of a saved run (NetCDF attribute ``format``); bumped when the layout changes.
FORMAT = "morphowound.result/1"
_FORMAT_NAME, _FORMAT_VERSION = FORMAT.split("/")
#: The metadata conventions a saved run follows (NetCDF attribute ``Conventions``): units
#: and long names on every variable, the global attributes title, history, source and
#: references of the CF conventions.
CONVENTIONS = "CF-1.10"
#: The variable of a saved run that holds its dense output (Result.to_netcdf).
DENSE_VARIABLE = "dense_steps"

Array = npt.NDArray[np.float64]


class Status(enum.Enum):
    """How a run ended."""

    SUCCESS = "success"
    CLOSED = "closed"  # the wound radius reached the closure threshold
    FAILED = "failed"  # the solver failed; the result holds the run up to the failure


# name: (units, long name) of every output variable
VARIABLES: dict[str, tuple[str, str]] = {
    "wound_radius": ("mm", "wound radius a(t)"),
    "outer_radius": ("mm", "outer radius b(t)"),
    "axial_stretch": ("1", "axial stretch lambda(t) relative to S0"),
    "thickness": ("mm", "dermal thickness l = lambda L0"),
    "contraction_stress": ("MPa", "prescribed wound-edge traction f a H(t) (NaN: edge held)"),
    "inner_traction": ("MPa", "radial stress at the wound edge T_rr(A0) (a reaction when held)"),
    "outer_traction": ("MPa", "radial stress at the outer edge T_rr(B0) (a reaction when held)"),
    "axial_load": ("N", "axial load N_z (a reaction when lambda is held)"),
    "tissue_volume": ("mm3", "tissue volume 2 pi L0 int g R0 dR0"),
    "net_volume_change": ("mm3", "tissue volume change V - V(0)"),
    "mean_gamma_r": ("1", "area-weighted mean radial growth"),
    "mean_gamma_theta": ("1", "area-weighted mean circumferential growth"),
    "mean_gamma_z": ("1", "area-weighted mean axial growth"),
    "R0": ("mm", "stress-free reference radius R0 of the node"),
    "r": ("mm", "current radius r(R0, t)"),
    "gamma_r": ("1", "radial growth gamma_r"),
    "gamma_theta": ("1", "circumferential growth gamma_theta"),
    "gamma_z": ("1", "axial growth gamma_z"),
    "T_rr": ("MPa", "radial Cauchy stress"),
    "T_tt": ("MPa", "circumferential Cauchy stress"),
    "T_zz": ("MPa", "axial Cauchy stress"),
}


#: The time series of a run (on ``time``), and its fields (on ``time``, ``node``).
SERIES_NAMES = ("wound_radius", "outer_radius", "axial_stretch", "thickness",
                "contraction_stress", "inner_traction", "outer_traction", "axial_load",
                "tissue_volume", "net_volume_change", "mean_gamma_r", "mean_gamma_theta",
                "mean_gamma_z")
FIELD_NAMES = ("R0", "r", "gamma_r", "gamma_theta", "gamma_z", "T_rr", "T_tt", "T_zz")


#: The most rows :meth:`Result.table` shows before it abbreviates the list of output times,
#: and about how many rows an abbreviated list keeps.
TABLE_ROWS = 25
ABBREVIATED_ROWS = 12


@dataclass(frozen=True)
class Result:
    """A run: time series [day, mm, MPa, N] and fields on the nodes, with provenance.

    ``status``/``message`` say how the run ended, ``end_time`` [day] when (the end time,
    or the time of the event that ended it: closure, steady state, the physical domain's
    bound, a failure); ``steady_state_time`` [day] is the
    time of the run at which remodelling reached steady state (NaN if it did not);
    ``stats`` holds solver statistics; ``solver`` the settings and the grids used;
    ``segments`` the protocol segments that ran; ``warnings`` says which parameters lie
    outside the ranges the paper supports (:mod:`morphowound.parameters._plausible`,
    first) and where the run left the regime the model was made for
    (:data:`morphowound.simulation.REGIME`);
    ``history`` how the run was made (the command line of ``morphowound heal``; empty:
    the Python API), written to the NetCDF attribute ``history``.

    Every series (:data:`SERIES_NAMES`, on ``time``) and field (:data:`FIELD_NAMES`, on
    ``time`` and ``node``) is an attribute: ``res.wound_radius`` [mm], ``res.T_rr``
    [MPa]; they are listed by ``dir(res)`` (so tab completion offers them), and a
    misspelt name is refused with the nearest names. :meth:`sol` evaluates the run at any
    time inside it (the integrator's dense output), :meth:`fields_at` the fields at any
    reference radius and time; :func:`morphowound.open_run` reopens a saved run.
    """

    times: Array
    series: dict[str, Array]
    fields: dict[str, Array]
    status: Status
    message: str
    params: Parameters
    reference: ReferenceState
    protocol: Protocol
    stats: dict[str, float] = field(default_factory=dict)
    solver: dict[str, Any] = field(default_factory=dict)
    segments: list[dict[str, Any]] = field(default_factory=list)
    steady_state_time: float = math.nan
    warnings: list[str] = field(default_factory=list)
    end_time: float = math.nan
    history: str = ""
    #: the run's dense output (:class:`morphowound.simulation.DenseSolution`; None for a
    #: run of ``method="bdf"`` or one reopened from a file without it)
    dense: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        # the parameters' values outside the ranges the paper supports (and the residual
        # tension), first among the warnings, once (a copy by dataclasses.replace or a
        # reopened run holds them already)
        from .parameters import Parameters
        from .parameters._plausible import plausibility

        if not isinstance(self.params, Parameters):
            return
        T_res = getattr(self.reference, "T_res", None)
        found = [f.message for f in plausibility(self.params, T_res)]
        self.warnings[:0] = [text for text in found if text not in self.warnings]

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    @property
    def R0(self) -> Array:
        """Reference radii of the nodes at each output time [mm] (time, node)."""
        return self.fields["R0"]

    def grid(self, i: int) -> Grid:
        """The grid of output ``i`` (its nodes are ``R0[i]``)."""
        i = range(self.times.size)[i]
        for g in self.solver.get("grids", []):
            if g["rows"][0] <= i < g["rows"][1]:
                return Grid(g["nodes"], g["A0"], g["B0"], g["cluster_mm"])
        raise IndexError(f"output {i} has no grid")

    def __getattr__(self, name: str) -> Array:
        series = self.__dict__.get("series", {})
        fields = self.__dict__.get("fields", {})
        if name in series:
            return series[name]
        if name in fields:
            return fields[name]
        if name.startswith("__"):  # copy, pickle and friends probe for dunders
            raise AttributeError(name)
        import difflib

        known = [*series, *fields, *(f.name for f in dataclasses.fields(Result))]
        close = difflib.get_close_matches(name, known, n=3, cutoff=0.6)
        hint = (f"; did you mean {' or '.join(map(repr, close))}?" if close else
                f"; its series: {', '.join(series)}; its fields: {', '.join(fields)}")
        raise AttributeError(f"Result has no attribute {name!r}{hint}", name=name, obj=self)

    def __dir__(self) -> list[str]:
        return sorted({*super().__dir__(), *self.series, *self.fields})

    def __repr__(self) -> str:
        a = self.series["wound_radius"]
        end = f"a({self.times[-1]:g}) = {a[-1]:.6f} mm" if a.size else "no output"
        return f"Result<{self.status.value}: {len(self.times)} times, {end}>"

    # -- summaries ------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The run as plain JSON values (``json.dumps(result.summary(), allow_nan=False)``
        works: NaN and infinities are None): the times [day], the scalar series, the
        edge stresses T_rr, T_tt, T_zz at node 0 (the wound edge) [MPa], T_res [MPa], the
        steady-state and end times [day], the protocol, the laws that ran (their classes
        and constants, ``solver["laws"]``), status, message and warnings."""
        def col(values: Any) -> list[float | None]:
            return [_json_number(v) for v in values]

        names = ("wound_radius", "outer_radius", "axial_stretch", "thickness",
                 "tissue_volume", "net_volume_change", "contraction_stress",
                 "inner_traction", "outer_traction", "axial_load")
        out: dict[str, Any] = {"times": col(self.times)}
        out.update({name: col(self.series[name]) for name in names})
        out.update({f"edge_{name}": col(self.fields[name][:, 0])
                    for name in ("T_rr", "T_tt", "T_zz")})
        out.update(T_res=_json_number(self.reference.T_res),
                   steady_state_time=_json_number(self.steady_state_time),
                   end_time=_json_number(self.end_time), protocol=self.protocol.as_dict(),
                   laws=self.solver.get("laws", {}), status=self.status.value, message=self.message,
                   warnings=list(self.warnings))
        return out

    def table(self, until: float | None = None, max_rows: int = TABLE_ROWS) -> str:
        """A readable summary: T_res, then time [day], wound radius [mm], area closed [%],
        volume change [mm3] and thickness [mm] at the output times; the protocol in words
        (:meth:`Protocol.describe`), the steady state of a halt (by ``until`` [day], the end
        time asked for), status and statistics.

        Every output time has a row when there are at most ``max_rows`` of them; a longer
        list shows about :data:`ABBREVIATED_ROWS`: the first and last output, the protocol's
        switches and the outputs nearest to multiples of a round step (1, 2, 2.5 or 5
        times a power of ten [day]), and each gap says how many outputs it leaves out
        (``...``): none is hidden silently. Times print as given (12.75 as ``12.75``); no
        value prints as ``-0``. The statistics give the run's wall time [s] and, when the
        caller measured it (``stats["startup_s"]``, as ``morphowound heal`` does), the
        start-up [s] (loading the compiled kernels) apart from it.
        """
        a = self.series["wound_radius"]
        t = self.times
        lines = [f"residual tension T_res = {self.reference.T_res:.6g} MPa", "",
                 f"{'time [day]':>10} {'a [mm]':>10} {'closed [%]':>11} {'dV [mm3]':>10} "
                 f"{'l [mm]':>9}"]
        a0 = self.reference.A  # the wound as cut [mm]
        switches: set[float] = set()
        for step in self.protocol.steps:  # the output times at the switches, too
            switches |= set(step.times())
        rows = _table_rows(t, switches, max_rows)
        previous = -1
        for i in rows:
            if i - previous > 1:
                skipped = i - previous - 1
                lines.append(f"{'...':>10} ({skipped} more output time"
                             f"{'' if skipped == 1 else 's'})")
            previous = i
            closed = 100.0 * (1.0 - (a[i] / a0) ** 2)
            lines.append(f"{_time_text(t[i]):>10} {_fixed(a[i], 5):>10} {_fixed(closed, 2):>11} "
                         f"{_fixed(self.series['net_volume_change'][i], 4):>10} "
                         f"{_fixed(self.series['thickness'][i], 5):>9}")
        if len(rows) < t.size:
            lines.append(f"({len(rows)} of {t.size} output times shown; every one is in "
                         "summary(), the saved run and heal --json)")
        lines.append("")
        lines.append("closed [%]: wound area closed relative to the cut (1 - (a/A)^2)")
        steps = self.protocol.steps
        if steps:
            lines.append("protocol: " + self.protocol.describe())
        halts = [s for s in steps if s.type == "halt"]
        if halts:
            end = float(until) if until is not None and self.success else (
                float(t[-1]) if t.size else 0.0)
            tss = float(self.steady_state_time)
            threshold = self.params.steady_state_threshold
            at = getattr(halts[0], "time", math.nan)
            if math.isfinite(tss):
                lines.append(f"steady state at t = {tss:.6g} day (every |d gamma/dt| < "
                             f"{threshold:g} day-1; remodelling from day {at:g})")
            else:
                lines.append(f"steady state not reached by day {end:g} (threshold "
                             f"{threshold:g} day-1; remodelling from day {at:g})")
        stats = self.stats
        timing = (f"{int(stats.get('nfev', 0))} evaluations in "
                  f"{stats.get('wall_time_s', 0):.3f} s")
        if "startup_s" in stats:
            timing += (f"; start-up (loading the compiled kernels) "
                       f"{stats['startup_s']:.3f} s")
        lines.append(f"status: {self.status.value} ({self.message}); {timing}")
        return "\n".join(lines)

    # -- the solution at any time ---------------------------------------------
    def sol(self, t: float | Sequence[float] | Array) -> xr.Dataset:
        """The run at any time ``t`` [day] inside it: every series and field, from the
        integrator's own interpolant (the collocation polynomial of the Radau IIA step
        that holds t), evaluated as an output at t would be.

        ``t`` is one time (the Dataset's variables are then scalars and fields on
        ``node``) or several in any order (on ``time``, in the order given); the layout,
        units and attributes are those of :meth:`to_xarray`, so ``res.sol(7.3)
        ["wound_radius"]`` [mm] and ``res.sol([2, 7.3]).T_rr`` [MPa] work. At an output
        time the value is the output's to round-off; between outputs it matches a run
        with t among its output times to the integrator's accuracy (docs/numerics.md).
        At a protocol switch it is the left limit, as an output there is.

        Raises ParameterError for a time outside the run (the span is named) or a run
        without a dense output (``method="bdf"``, or reopened from a file saved without
        one).
        """
        from .errors import ParameterError

        ts = np.asarray(t, dtype=float)
        scalar = ts.ndim == 0
        ts = np.atleast_1d(ts)
        if ts.ndim != 1 or ts.size == 0:
            raise ParameterError(f"t = {t!r} must be one time or a list of times [day]",
                                 name="t", value=t, valid="times in day")
        if self.dense is None:
            raise ParameterError(
                "this run has no dense output (a run of method='bdf', or reopened from a "
                "file saved without it); evaluate it at its output times, or run it again "
                "with times=... including t", name="t", value=t,
                valid="a run of method='radau'")
        t0, t1 = self.dense.span
        slack = 1e-12 * max(1.0, abs(t1))
        bad = ts[~((ts >= t0 - slack) & (ts <= t1 + slack))]
        if bad.size:
            raise ParameterError(
                f"t = {float(bad[0])!r} day lies outside the run (from {t0:g} to {t1:.6g} "
                "day)", name="t", value=float(bad[0]), valid=f"[{t0:g}, {t1:.6g}] day")
        order = np.argsort(ts, kind="stable")
        _, series, fields, grids = self.dense(np.clip(ts[order], t0, t1))
        part = dataclasses.replace(self, times=ts[order], series=series, fields=fields,
                                   solver={**self.solver, "grids": grids}, warnings=[])
        ds = part.to_xarray().isel(time=np.argsort(order))
        return ds.isel(time=0) if scalar else ds

    # -- fields anywhere in the tissue ---------------------------------------
    def fields_at(self, R0: float | Sequence[float] | Array | None = None,
                  time: float | Sequence[float] | Array | None = None, *,
                  r: float | Sequence[float] | Array | None = None) -> xr.Dataset:
        """The fields at reference radii ``R0`` [mm] (or current radii ``r`` [mm]) at times
        ``time`` [day], by the spectral interpolation of the grid at that time
        (:meth:`~morphowound.grid.Grid.interpolate`: the Chebyshev interpolant of the nodal
        values in the grid's mapped coordinate, as accurate as the run's spatial
        resolution).

        Returns a Dataset on (``time``, ``R0``) with ``r`` [mm], ``gamma_r``,
        ``gamma_theta``, ``gamma_z`` [-] and ``T_rr``, ``T_tt``, ``T_zz`` [MPa], units and
        long names as in :meth:`to_xarray`. ``time``: one time, several, or None (every
        output); a time between outputs is evaluated by the dense output (:meth:`sol`).
        A radius outside the tissue at a time (cut away by a rewounding ``Cut``) is NaN
        there.

        With ``r`` instead of ``R0`` the Dataset is on (``time``, ``r``), the current
        radius, and holds ``R0`` [mm] too: the material point at r at that time, found by
        bisection on the interpolant of r(R0) (monotone), to 1e-12 mm. A current radius
        outside the tissue at a time (inside the wound, or beyond b) is NaN there.

        Raises ParameterError for a time outside the run, or, in a run without a dense
        output, one that is not an output time (the nearest are named); or for a radius
        outside the tissue at every requested time (the range is named).
        """
        import xarray as xr

        from .errors import ParameterError

        if (R0 is None) == (r is None):
            raise ParameterError("fields_at: give the reference radii R0 or the current radii "
                                 "r [mm], one of them", name="R0", value=R0,
                                 valid="R0 or r")
        name = "R0" if r is None else "r"
        given = R0 if r is None else r
        radii = np.atleast_1d(np.asarray(given, dtype=float))
        if radii.ndim != 1 or radii.size == 0 or not np.all(np.isfinite(radii)):
            raise ParameterError(f"{name} = {given!r} must be one or more finite radii [mm]",
                                 name=name, value=given, valid="finite radii in mm")
        if time is not None and self.dense is not None:
            wanted = np.atleast_1d(np.asarray(time, dtype=float))
            if not np.all(np.isin(wanted, self.times)):  # between outputs: the dense output
                ds = self.sol(wanted)
                part = dataclasses.replace(
                    self, times=ds.time.values, series={}, warnings=[], dense=None,
                    fields={k: ds[k].values for k in FIELD_NAMES},
                    solver={**self.solver, "grids": json.loads(ds.attrs["solver"])["grids"]})
                return part.fields_at(None if r is not None else radii, part.times,
                                      r=radii if r is not None else None)
        if time is None:
            rows = list(range(self.times.size))
        else:
            rows = []
            for t in map(float, np.atleast_1d(np.asarray(time, dtype=float))):
                hit = np.flatnonzero(np.isclose(self.times, t, rtol=1e-12, atol=1e-12))
                if hit.size == 0:
                    near = self.times[np.argsort(np.abs(self.times - t))[:2]]
                    raise ParameterError(
                        f"time = {t!r} day is not an output time of the run (the nearest: "
                        f"{', '.join(f'{v:g}' for v in sorted(near))} day); fields_at "
                        "evaluates the outputs (give the time to simulate(times=...))",
                        name="time", value=t, valid="an output time of the run")
                rows.append(int(hit[0]))
        if r is not None:
            return self._at_current_radii(radii, rows)
        r0 = self.fields["R0"]
        lo, hi = r0[rows, 0], r0[rows, -1]
        inside = (radii[None, :] >= lo[:, None] * (1 - 1e-12)) & (
            radii[None, :] <= hi[:, None] * (1 + 1e-12))
        if not inside.any(axis=0).all():
            bad = float(radii[~inside.any(axis=0)][0])
            raise ParameterError(
                f"R0 = {bad!r} mm lies outside the tissue at every requested output "
                f"(R0 from {lo.min():.6g} to {hi.max():.6g} mm)", name="R0",
                value=bad, valid=f"[{lo.min():.6g}, {hi.max():.6g}] mm")
        out = {name: np.full((len(rows), radii.size), np.nan) for name in FIELD_NAMES
               if name != "R0"}
        for k, i in enumerate(rows):
            grid = self.grid(i)
            cols = inside[k]
            if not cols.any():
                continue
            x = np.clip(radii[cols], grid.A0, grid.B0)  # round-off at the edges
            for name, values in out.items():
                values[k, cols] = grid.interpolate(self.fields[name][i], x)
        ds = xr.Dataset(coords={
            "time": ("time", self.times[rows], {"units": "day", "long_name": "time"}),
            "R0": ("R0", radii, {"units": "mm", "long_name": VARIABLES["R0"][1]})})
        for name, values in out.items():
            units, long = VARIABLES[name]
            ds[name] = (("time", "R0"), values, {"units": units, "long_name": long})
        return ds

    def _at_current_radii(self, radii: Array, rows: list[int]) -> xr.Dataset:
        """:meth:`fields_at` at current radii: R0(r) by bisection at each output row."""
        import xarray as xr

        out = {name: np.full((len(rows), radii.size), np.nan) for name in FIELD_NAMES}
        for k, i in enumerate(rows):
            grid = self.grid(i)
            r_nodes = self.fields["r"][i]
            cols = (radii >= r_nodes[0]) & (radii <= r_nodes[-1])
            if not cols.any():
                continue
            lo = np.full(int(cols.sum()), grid.A0)
            hi = np.full(lo.size, grid.B0)
            for _ in range(60):  # r(R0) increases: halve [lo, hi] to ~1e-17 of B0 - A0
                mid = 0.5 * (lo + hi)
                below = grid.interpolate(r_nodes, mid) < radii[cols]
                lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
                if np.max(hi - lo) < 1e-13:
                    break
            at = 0.5 * (lo + hi)
            out["R0"][k, cols] = at
            for name, values in out.items():
                if name != "R0":
                    values[k, cols] = grid.interpolate(self.fields[name][i], at)
        ds = xr.Dataset(coords={
            "time": ("time", self.times[rows], {"units": "day", "long_name": "time"}),
            "r": ("r", radii, {"units": "mm", "long_name": VARIABLES["r"][1]})})
        for name, values in out.items():
            if name != "r":
                units, long = VARIABLES[name]
                ds[name] = (("time", "r"), values, {"units": units, "long_name": long})
        return ds

    # -- export -------------------------------------------------------------
    def to_xarray(self, *, by_radius: bool = False) -> xr.Dataset:
        """The run as an :class:`xarray.Dataset`: the series on ``time`` [day], the fields
        on (``time``, ``node``) with the node radii ``R0(time, node)`` [mm] beside them
        (the layout a saved run has), ``node`` the node's index (0: the wound edge).

        ``by_radius=True`` puts the fields of a run with one grid (no cut, no refinement
        between outputs) on (``time``, ``R0``) instead, R0 a one-dimensional coordinate
        [mm], so that ``ds.T_rr.sel(R0=5.0, method="nearest")`` works (``node`` stays as
        a coordinate on ``R0``); a run whose grid changes is refused (use
        :meth:`fields_at`).

        Attributes: ``Conventions``, ``title``, ``history`` (when the Dataset was made, and
        :attr:`history`: the command, which ``command`` holds alone), ``source``,
        ``references``; the parameters one attribute each,
        ``parameter_<symbol>`` with ``parameter_<symbol>_units``, and the options as
        ``option_<name>``; beside them the JSON provenance of the run (``parameters``,
        ``options``, ``reference_state``, ``protocol``, ``segments``, ``solver``,
        ``solver_stats``, ``warnings``) that :func:`morphowound.open_run` reads back.
        """
        import xarray as xr

        from ._version import __version__
        from .parameters import PARAMETERS

        # one constructor call: adding variables one by one merges and aligns each time
        # (about 20 times the cost of the whole Dataset built at once)
        data_vars: dict[str, Any] = {}
        coords: dict[str, Any] = {"time": ("time", self.times, {"units": "day",
                                                                 "long_name": "time"})}
        for name, values in self.series.items():
            units, long = VARIABLES[name]
            data_vars[name] = ("time", values, {"units": units, "long_name": long})
        for name, values in self.fields.items():
            units, long = VARIABLES[name]
            target = coords if name == "R0" else data_vars
            target[name] = (("time", "node"), values, {"units": units, "long_name": long})
        n_nodes = self.fields["R0"].shape[1] if "R0" in self.fields else 0
        coords["node"] = ("node", np.arange(n_nodes), {
            "units": "1",
            "long_name": "index of the grid node (0: the wound edge, last: the outer edge)"})
        ds = xr.Dataset(data_vars, coords=coords)
        if by_radius:
            ds = _by_radius(ds)
        p = self.params
        unit_of = {info.symbol: info.unit for info in PARAMETERS}
        per_parameter: dict[str, Any] = {}
        for symbol, value in p.values().items():
            per_parameter[f"parameter_{symbol}"] = float(value)
            per_parameter[f"parameter_{symbol}_units"] = unit_of.get(symbol, "")
        for option, value in p.options().items():
            per_parameter[f"option_{option}"] = (value if isinstance(value, (int, float, str))
                                                 and not isinstance(value, bool)
                                                 else json.dumps(value))
        made_by = self.history or "morphowound.simulate (Python API)"
        ds.attrs.update(
            Conventions=CONVENTIONS,
            title="morphowound run",
            history=f"{_utc_now()}: {made_by} (morphowound {__version__})",
            command=self.history,
            format=FORMAT,
            source=f"morphowound {__version__}",
            references="Bowden, Byrne, Maini & Moulton (2016), Biomech Model Mechanobiol "
                       "15:663-681, doi:10.1007/s10237-015-0716-7",
            parameter_set=p.name,
            parameters=json.dumps(p.values()),
            options=json.dumps(p.options()),
            reference_state=json.dumps(self.reference.as_dict()),
            protocol=json.dumps(self.protocol.as_dict()),
            segments=json.dumps(self.segments),
            solver=json.dumps(self.solver),
            solver_stats=json.dumps(self.stats),
            status=self.status.value,
            message=self.message,
            steady_state_time_day=self.steady_state_time,
            end_time_day=self.end_time,
            warnings=json.dumps(self.warnings),
            T_res_MPa=self.reference.T_res,
        )
        ds.attrs.update(per_parameter)
        return ds

    def to_netcdf(self, path: str | os.PathLike[str]) -> Path:
        """Write the Dataset to NetCDF-4 atomically (a temporary file, then a rename), with
        the run's dense output (the variable ``dense_steps`` and the attribute ``dense``)
        so that :func:`morphowound.open_run` can evaluate it at any time again (not for
        laws passed to simulate, which a file cannot rebuild)."""
        ds = self.to_xarray()
        record = self.dense.record() if self.dense is not None else None
        if record is not None:
            rows, meta = record
            ds[DENSE_VARIABLE] = (("dense_step", "dense_column"), rows, {
                "units": "1", "long_name": "the accepted integrator steps: t_old [day], "
                "h [day], the state and its collocation polynomial (see the attribute dense)"})
            ds.attrs["dense"] = json.dumps(meta)
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


def _time_text(t: float) -> str:
    """A time as it was given: the shortest text that reads back as the same float
    (12.75 -> ``12.75``, 25.0 -> ``25``)."""
    text = repr(float(t))
    return text[:-2] if text.endswith(".0") else text


def _fixed(v: float, digits: int) -> str:
    """``v`` with ``digits`` decimals, never ``-0.000`` (a value that rounds to zero
    prints without a sign)."""
    x = round(float(v), digits) + 0.0  # -0.0 + 0.0 is +0.0
    return f"{x:.{digits}f}"


def _table_rows(t: Array, switches: set[float], max_rows: int) -> list[int]:
    """The indices of the output times :meth:`Result.table` shows: all of them when there
    are at most ``max_rows``; else the first, the last, those at the protocol's switches
    and those nearest to multiples of the smallest round step [day] that keeps the rows
    within :data:`ABBREVIATED_ROWS` (the switches may add a few)."""
    n = t.size
    if n <= max(max_rows, 2):
        return list(range(n))
    t0, t1 = float(t[0]), float(t[-1])
    span = t1 - t0
    step = span
    for power in range(-3, 7):
        found = next((m * 10.0 ** power for m in (1.0, 2.0, 2.5, 5.0)
                      if span / (m * 10.0 ** power) + 2 <= ABBREVIATED_ROWS), None)
        if found is not None:
            step = found
            break
    marks = [t0, t1, *np.arange(math.ceil(t0 / step), math.floor(t1 / step) + 1) * step]
    marks += [s for s in switches if t0 <= s <= t1]
    return sorted({int(np.abs(t - m).argmin()) for m in marks})


def _utc_now() -> str:
    import datetime

    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _by_radius(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with its fields on (time, R0), R0 one-dimensional, for a run with one grid."""
    from .errors import ParameterError

    r0 = np.asarray(ds["R0"].values, dtype=float)
    if r0.shape[0] and not np.all(r0 == r0[:1]):
        changed = int(np.argmax(np.any(r0 != r0[:1], axis=1)))
        raise ParameterError(
            f"by_radius: the run's grid changes at t = {float(ds.time.values[changed]):g} "
            "day (a cut or a refinement), so R0 is not one axis; keep the node layout or "
            "evaluate the fields at chosen radii with Result.fields_at(R0, time)",
            name="by_radius", value=True, valid="a run with one grid")
    radius = r0[0] if r0.shape[0] else np.zeros(0)
    out = ds.drop_vars("R0").rename({"node": "R0"})
    out = out.assign_coords(R0=("R0", radius, dict(ds["R0"].attrs)),
                            node=("R0", np.arange(radius.size), dict(ds["node"].attrs)))
    return out


def run_from_dataset(ds: xr.Dataset, path: str | os.PathLike[str] = "") -> Result:
    """The :class:`Result` a checked saved run (:func:`read_result_dataset`) holds, without
    its dense output (:func:`morphowound.open_run` adds it); ``path`` names the file in
    errors."""
    from .errors import ParameterError
    from .parameters import Parameters
    from .protocols import Protocol
    from .reference_state import ReferenceState

    attrs = ds.attrs

    def parsed(name: str, default: Any) -> Any:
        return json.loads(attrs[name]) if name in attrs else default

    try:
        params = Parameters.from_dict({"values": parsed("parameters", {}),
                                       "options": parsed("options", {})},
                                      name=str(attrs.get("parameter_set", "custom")))
        reference = ReferenceState(**parsed("reference_state", {}))
        protocol = Protocol.from_dict(parsed("protocol", {}))
        status = Status(str(attrs.get("status", "success")))
    except (ParameterError, TypeError, ValueError) as exc:
        raise ParameterError(f"{path}: the run's provenance does not read back "
                             f"({type(exc).__name__}: {exc})") from None
    fields = {name: np.asarray(ds[name].values, dtype=float) for name in FIELD_NAMES}
    return Result(
        times=np.asarray(ds["time"].values, dtype=float),
        series={name: np.asarray(ds[name].values, dtype=float) for name in SERIES_NAMES},
        fields=fields, status=status, message=str(attrs.get("message", "")),
        params=params, reference=reference, protocol=protocol,
        stats=parsed("solver_stats", {}), solver=parsed("solver", {}),
        segments=parsed("segments", []),
        steady_state_time=float(attrs.get("steady_state_time_day", math.nan)),
        warnings=parsed("warnings", []), end_time=float(attrs.get("end_time_day", math.nan)),
        history=str(attrs.get("command", "")))


def _json_number(v: Any) -> float | None:
    """A float, or None (JSON null) for NaN and infinities, which JSON cannot hold."""
    x = float(v)
    return x if math.isfinite(x) else None


def read_result_dataset(path: str | os.PathLike[str]) -> xr.Dataset:
    """A saved run (:meth:`Result.to_netcdf`), checked before use.

    Raises :class:`~morphowound.ParameterError` naming the file when it is not NetCDF,
    not a morphowound result, of a newer format, or not the layout and content of a run:
    a variable missing, on other dimensions or not numeric; no output times, or times
    not finite and strictly increasing; fewer than two nodes; an infinite value; node
    radii R0 not finite, positive and increasing; no finite wound radius, or one not
    between 0 and the outer radius; a JSON attribute (parameters, options,
    reference_state, protocol, segments, solver, solver_stats, warnings) that does not
    parse or is not of its type. Every reader of saved runs (``morphowound plot``,
    ``morphowound report``) relies on these checks.
    """
    import xarray as xr

    from .errors import ParameterError

    try:
        with xr.open_dataset(path, engine="h5netcdf") as ds:
            ds.load()
    except (OSError, ValueError) as exc:
        raise ParameterError(f"{path}: not a NetCDF-4 file written by morphowound "
                             f"({type(exc).__name__}: {exc})") from None
    fmt = str(ds.attrs.get("format", ""))
    name, _, version = fmt.partition("/")
    if name != _FORMAT_NAME:
        raise ParameterError(f"{path}: not a morphowound result (attribute format = "
                             f"{fmt or 'missing'!r}; expected {FORMAT!r}; results written by "
                             "morphowound heal --out or Result.to_netcdf)")
    if not version.isdigit():
        raise ParameterError(f"{path}: unknown result format {fmt!r} (this morphowound reads "
                             f"{FORMAT!r})")
    if int(version) > int(_FORMAT_VERSION):
        raise ParameterError(f"{path}: result format {fmt!r} is newer than this morphowound "
                             f"reads ({FORMAT!r}); upgrade morphowound")
    missing = [v for v in ("time", *VARIABLES) if v not in ds.variables]
    if missing:
        raise ParameterError(f"{path}: the result misses the variables {', '.join(missing)}")
    problem = _layout_problem(ds) or _value_problem(ds) or _attribute_problem(ds.attrs)
    if problem:
        raise ParameterError(f"{path}: not a valid morphowound result: {problem}")
    return ds


#: The JSON attributes of a saved run and the type each holds.
_JSON_ATTRIBUTES: dict[str, type] = {
    "parameters": dict, "options": dict, "reference_state": dict, "protocol": dict,
    "segments": list, "solver": dict, "solver_stats": dict, "warnings": list,
}


_JSON_KIND: dict[type, str] = {dict: "a JSON object", list: "a JSON list", str: "a JSON string",
                               int: "a JSON number", float: "a JSON number",
                               bool: "a JSON boolean", type(None): "JSON null"}


def _layout_problem(ds: xr.Dataset) -> str | None:
    """What is wrong with the dimensions and types of the variables, if anything."""
    for name in ("time", *VARIABLES):
        dims = ("time",) if name == "time" or name in SERIES_NAMES else ("time", "node")
        var = ds[name]
        if var.dims != dims:
            return (f"the variable {name} is on the dimensions ({', '.join(map(str, var.dims))})"
                    f", not ({', '.join(dims)})")
        if var.dtype.kind not in "iuf":
            return f"the variable {name} is not numeric (it holds {var.dtype} values)"
    if ds.sizes["time"] == 0:
        return "the result has no output times"
    if ds.sizes["node"] < 2:
        n = ds.sizes["node"]
        return f"the result has {n} node{'' if n == 1 else 's'} (a run has at least 2)"
    return None


def _value_problem(ds: xr.Dataset) -> str | None:
    """What is wrong with the values (times, node radii, wound radius), if anything."""
    t = np.asarray(ds["time"].values, dtype=float)
    if not np.all(np.isfinite(t)):
        return f"{int(np.sum(~np.isfinite(t)))} of its {t.size} output times are not finite"
    if t.size > 1 and not np.all(np.diff(t) > 0):
        i = int(np.argmax(~(np.diff(t) > 0)))
        return (f"the output times are not strictly increasing (day {t[i]:g} is followed by "
                f"day {t[i + 1]:g})")
    for name in VARIABLES:
        values = np.asarray(ds[name].values, dtype=float)
        if np.any(np.isinf(values)):
            return f"the variable {name} holds infinite values"
    r0 = np.asarray(ds["R0"].values, dtype=float)
    if not (np.all(np.isfinite(r0)) and np.all(r0 > 0) and np.all(np.diff(r0, axis=1) > 0)):
        return ("the node radii R0 are not finite, positive and increasing from the wound "
                "edge at every output time")
    a = np.asarray(ds["wound_radius"].values, dtype=float)
    b = np.asarray(ds["outer_radius"].values, dtype=float)
    finite = np.isfinite(a)
    if not np.any(finite):
        return "the wound radius has no finite value"
    if np.any(a[finite] <= 0):
        i = int(np.argmax(finite & (a <= 0)))
        return (f"the wound radius is not positive ({a[i]:g} mm at day {t[i]:g}); a run "
                "never writes such a state")
    both = finite & np.isfinite(b)
    if np.any(a[both] >= b[both]):
        i = int(np.argmax(both & (a >= b)))
        return (f"the wound radius {a[i]:g} mm is not below the outer radius {b[i]:g} mm at "
                f"day {t[i]:g}; a run never writes such a state")
    return None


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _attribute_problem(attrs: dict[str, Any]) -> str | None:
    """What is wrong with the JSON attributes, if anything. Absent ones (of older files)
    are left to the readers' defaults, except ``reference_state``, which they need."""
    if "reference_state" not in attrs:
        return "the attribute reference_state is missing"
    parsed: dict[str, Any] = {}
    for name, kind in _JSON_ATTRIBUTES.items():
        if name not in attrs:
            continue
        text = attrs[name]
        try:
            if not isinstance(text, str):
                raise TypeError(f"a {type(text).__name__}, not JSON text")
            parsed[name] = value = json.loads(text)
        except (TypeError, ValueError) as exc:
            return f"the attribute {name} is not valid JSON ({exc})"
        if not isinstance(value, kind):
            return (f"the attribute {name} holds {_JSON_KIND.get(type(value), 'a value')}, "
                    f"not {_JSON_KIND[kind]}")
    numbers = {"parameters": "parameter values", "reference_state": "reference-state values"}
    for name, what in numbers.items():
        bad = [k for k, v in parsed.get(name, {}).items() if not _is_number(v)]
        if bad:
            return f"the attribute {name} has {what} that are not finite numbers: {', '.join(bad)}"
    if not parsed["reference_state"].get("A", 0) > 0:
        return "the attribute reference_state gives no positive wound radius A as cut"
    steps = parsed.get("protocol", {}).get("step", [])
    if not (isinstance(steps, list) and all(
            isinstance(s, dict) and isinstance(s.get("values", {}), dict) for s in steps)):
        return "the attribute protocol does not hold a list of steps (JSON objects) under 'step'"
    if not all(isinstance(s, dict) for s in parsed.get("segments", [])):
        return "the attribute segments is not a list of JSON objects"
    grids = parsed.get("solver", {}).get("grids", [])
    if not (isinstance(grids, list) and all(
            isinstance(g, dict) and isinstance(g.get("rows"), list) and len(g["rows"]) == 2
            and all(_is_number(r) for r in g["rows"]) for g in grids)):
        return "the attribute solver has grids that are not objects with two output rows"
    if not all(isinstance(w, str) for w in parsed.get("warnings", [])):
        return "the attribute warnings is not a list of texts"
    return None
