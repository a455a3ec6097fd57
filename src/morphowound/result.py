"""The result of a healing run, and its conversion to xarray / NetCDF."""

from __future__ import annotations

import enum
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ._io import atomic_write
from .mechanics import axial_load

if TYPE_CHECKING:
    import xarray as xr

    from .simulation import Model

__all__ = ["Result", "Status"]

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
    "contraction_stress": ("MPa", "wound-edge traction f_c = f a H(t)"),
    "axial_load": ("N", "axial load N_z"),
    "tissue_volume": ("mm3", "tissue volume 2 pi L0 int g R0 dR0"),
    "net_volume_change": ("mm3", "tissue volume change V - V(0)"),
    "mean_gamma_r": ("1", "area-weighted mean radial growth"),
    "mean_gamma_theta": ("1", "area-weighted mean circumferential growth"),
    "mean_gamma_z": ("1", "area-weighted mean axial growth"),
    "r": ("mm", "current radius r(R0, t)"),
    "gamma_r": ("1", "radial growth gamma_r"),
    "gamma_theta": ("1", "circumferential growth gamma_theta"),
    "gamma_z": ("1", "axial growth gamma_z"),
    "T_rr": ("MPa", "radial Cauchy stress"),
    "T_tt": ("MPa", "circumferential Cauchy stress"),
    "T_zz": ("MPa", "axial Cauchy stress"),
}


@dataclass(frozen=True)
class Result:
    """A healing run: time series [day, mm, MPa, N] and fields on the R0 grid [mm].

    ``status``/``message`` say how the run ended; ``stats`` holds solver
    statistics (function and Jacobian evaluations, wall time).
    """

    model: Model
    times: Array
    series: dict[str, Array]
    fields: dict[str, Array]
    status: Status
    message: str
    stats: dict[str, float]
    solver: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status is Status.SUCCESS

    @property
    def R0(self) -> Array:
        """Reference radii of the grid nodes [mm]."""
        return self.model.grid.R0

    def __getattr__(self, name: str) -> Array:
        series = self.__dict__.get("series", {})
        fields = self.__dict__.get("fields", {})
        if name in series:
            return series[name]
        if name in fields:
            return fields[name]
        raise AttributeError(name)

    def __repr__(self) -> str:
        a = self.series["wound_radius"]
        end = f"a({self.times[-1]:g}) = {a[-1]:.6f} mm" if a.size else "no output"
        return f"Result<{self.status.value}: {len(self.times)} times, {end}>"

    @classmethod
    def from_states(cls, model: Model, times: Array, states: Array, *, status: Status,
                    message: str, stats: dict[str, float], rtol: float, atol: float,
                    until: float, method: str) -> Result:
        """Evaluate every output variable from the solver states at the output times.

        Stresses at a protocol switch are the left limits (the piece before it).
        """
        grid = model.grid
        n = grid.n
        nt = times.size
        keys = ("r", "gamma_r", "gamma_theta", "gamma_z", "T_rr", "T_tt", "T_zz")
        flds = {k: np.empty((nt, n)) for k in keys}
        ser = {k: np.empty(nt) for k in ("contraction_stress", "axial_load")}
        pieces = model.piece_of(times, until) if nt else np.zeros(0)
        for tp in np.unique(pieces):
            sel = np.flatnonzero(pieces == tp)
            _, stress, contraction, _ = model.stress_batch(times[sel], states[sel], float(tp))
            u, a, lam = model.unpack(states[sel])
            gamma = np.exp(u)
            flds["r"][sel] = stress.r
            flds["gamma_r"][sel] = gamma[:, 0]
            flds["gamma_theta"][sel] = gamma[:, 1]
            flds["gamma_z"][sel] = gamma[:, 2]
            flds["T_rr"][sel], flds["T_tt"][sel], flds["T_zz"][sel] = (
                stress.T_rr, stress.T_tt, stress.T_zz)
            ser["contraction_stress"][sel] = contraction * a
            ser["axial_load"][sel] = axial_load(grid, gamma, stress, lam)
        g = flds["gamma_r"] * flds["gamma_theta"] * flds["gamma_z"]
        L0 = model.reference.L0
        volume = 2 * np.pi * L0 * grid.integral(g * grid.R0)
        area = grid.integral(grid.R0)
        v0 = 2 * np.pi * L0 * area  # G = I at t = 0
        lam_t = states[:, 3 * n + 1] if nt else np.zeros(0)
        ser.update(
            wound_radius=states[:, 3 * n] if nt else np.zeros(0),
            outer_radius=flds["r"][:, -1],
            axial_stretch=lam_t,
            thickness=lam_t * L0,
            tissue_volume=volume,
            net_volume_change=volume - v0,
            mean_gamma_r=grid.integral(flds["gamma_r"] * grid.R0) / area,
            mean_gamma_theta=grid.integral(flds["gamma_theta"] * grid.R0) / area,
            mean_gamma_z=grid.integral(flds["gamma_z"] * grid.R0) / area,
        )
        solver = {"method": method if model.params.q > 0 else "lsoda (quasi-static, q = 0)",
                  "rtol": rtol, "atol": atol, "nodes": n,
                  "cluster_mm": grid.cluster if grid.cluster is not None else grid.A0}
        return cls(model=model, times=times, series=ser, fields=flds, status=status,
                   message=message, stats=stats, solver=solver)

    # -- export -------------------------------------------------------------
    def to_xarray(self) -> xr.Dataset:
        """The run as an :class:`xarray.Dataset` (dims ``time`` [day], ``R0`` [mm])."""
        import xarray as xr

        from . import __version__

        ds = xr.Dataset(
            coords={
                "time": ("time", self.times, {"units": "day", "long_name": "time"}),
                "R0": ("R0", self.R0, {"units": "mm",
                                       "long_name": "stress-free reference radius R0"}),
            }
        )
        for name, values in self.series.items():
            units, long = VARIABLES[name]
            ds[name] = ("time", values, {"units": units, "long_name": long})
        for name, values in self.fields.items():
            units, long = VARIABLES[name]
            ds[name] = (("time", "R0"), values, {"units": units, "long_name": long})
        p = self.model.params
        ds.attrs.update(
            title="morphowound healing run",
            source=f"morphowound {__version__}",
            references="Bowden, Byrne, Maini & Moulton (2016), Biomech Model Mechanobiol "
                       "15:663-681, doi:10.1007/s10237-015-0716-7",
            parameter_set=p.name,
            parameters=json.dumps(p.values()),
            options=json.dumps(p.options()),
            reference_state=json.dumps(self.model.reference.as_dict()),
            protocol=repr(self.model.protocol),
            solver=json.dumps(self.solver),
            solver_stats=json.dumps(self.stats),
            status=self.status.value,
            message=self.message,
            T_res_MPa=self.model.reference.T_res,
        )
        return ds

    def to_netcdf(self, path: str | os.PathLike[str]) -> Path:
        """Write the Dataset to NetCDF-4 atomically (a temporary file, then a rename)."""
        ds = self.to_xarray()
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))
