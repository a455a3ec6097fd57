r"""``simulate_planar``: the morphoelastic wound model on a planar mesh (non-circular wounds).

The run follows the axisymmetric model's start (paper Secs 2.3 and 2.9): the intact skin
S1 is the stress-free disc S0 stretched by s = B/B0 with isotropic tension T_res
(Eq 16, :func:`morphowound.reference_state.solve_reference_state`, calibrated on the
circular punch of radius A recoiling to a_R); at t = 0 the wound (any shape of
:mod:`morphowound.planar.geometry`) is cut and the edge becomes traction free; the tissue
recoils against the drag q (Eq 25); contraction f a H(t) (Eqs 27-28) acts on the wound
edge from t_c, a being the radius of the circle of the current wound area; growth by the
growth law of the parameters (Eq 24) acts from the growth onset, in the frame of the
normal and tangent of the nearest point of the wound edge in S0 (on a circle: the radial
and circumferential directions). The axial condition (Eq 29j and its alternatives) and
the load windows of a :class:`~morphowound.protocols.Protocol` apply as in the
axisymmetric model. Not supported (refused with a ParameterError): the halt and
remodelling step, cuts, parameter changes, the ``recoiled`` start, and q = 0.
"""

from __future__ import annotations

import functools
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._io import atomic_write
from ..errors import ParameterError, SolverError
from ..growth import GrowthLaw, growth_from_parameters
from ..materials import StrainEnergy, material_from_parameters
from ..parameters import Parameters
from ..protocols import AxialCondition, Protocol, compile_protocol
from ..reference_state import ReferenceState, solve_reference_state
from ..result import Status
from .geometry import PlanarMesh, WoundShape, build_mesh, parse_wound
from .mechanics import Constitutive
from .solver import Loads, PlanarFE, State, march

__all__ = ["DEFAULT_MESH_SIZE", "PlanarResult", "simulate_planar"]

Array = npt.NDArray[np.float64]

#: Element edge length along the wound edge [mm] (S1) of the verified default mesh.
DEFAULT_MESH_SIZE = 0.5
#: Local error tolerance of the time stepping at the wound edge [mm per step].
DEFAULT_TOL = 1e-4
#: Distance [mm] from a mirror axis at which a wound-edge node joins the other side.
JOIN_GAP = 1e-3


@dataclass
class PlanarResult:
    """A planar run: series at the output ``times`` [day] and the final fields.

    ``area`` [mm^2] and ``equivalent_radius`` sqrt(area/pi) [mm] of the wound,
    ``semi_axes`` (n, 2): half-extents of the open wound along x and y [mm],
    ``joined_length`` [mm]: the length of the line along which its sides have joined
    (whole disc; ``closure="join"``),
    ``axial_stretch`` lambda [-], ``thickness`` lambda L0 [mm], ``outlines``: the wound
    edge (2, k) [mm] at each output; ``states`` the FE states (for fields and files);
    ``status``/``message``; ``elements`` (of the whole disc), ``seconds``, ``stats``;
    :mod:`morphowound.planar.linear` takes the growth rates of perturbations of its states.
    """

    times: Array
    area: Array
    equivalent_radius: Array
    semi_axes: Array
    joined_length: Array
    axial_stretch: Array
    thickness: Array
    outlines: list[Array]
    status: Status
    message: str
    wound: WoundShape
    elements: int
    seconds: float
    stats: dict[str, Any]
    params: Parameters
    reference: ReferenceState
    fe: PlanarFE | None = field(default=None, repr=False)
    states: list[State] = field(default_factory=list, repr=False)
    #: the protocol as run: (t0 [day], t1 [day], loads) per segment
    segments: list[tuple[float, float, Loads]] = field(default_factory=list, repr=False)

    def as_json(self) -> dict[str, Any]:
        """The JSON object of ``morphowound planar --json``."""
        return {
            "wound": self.wound.spec(),
            "times": [float(t) for t in self.times],
            "area": [float(v) for v in self.area],
            "equivalent_radius": [float(v) for v in self.equivalent_radius],
            "semi_axes": [[float(x), float(y)] for x, y in self.semi_axes],
            "joined_length": [float(v) for v in self.joined_length],
            "axial_stretch": [float(v) for v in self.axial_stretch],
            "status": self.status.value, "message": self.message,
            "elements": self.elements, "seconds": round(self.seconds, 3),
            "newton_iterations": int(self.stats.get("newton_iterations", 0)),
            "steps": int(self.stats.get("steps", 0)),
        }

    def fields(self, i: int = -1) -> dict[str, Array]:
        """Element means of the fields at output ``i`` (default the last): Cauchy stress
        components T11, T12, T22, T_zz, T_rr, T_tt [MPa] and gamma_r, gamma_theta,
        gamma_z [-] (in the local frame)."""
        assert self.fe is not None
        st = self.states[i]
        T = self.fe.cauchy(st)
        w = self.fe.dx / self.fe.dx.sum(axis=1, keepdims=True)
        out = {k: np.sum(T[k] * w, axis=1) for k in ("T11", "T12", "T22", "T_zz", "T_rr",
                                                     "T_tt")}
        g = np.exp(self.fe.at_points(st.lng))
        for k, name in enumerate(("gamma_r", "gamma_theta", "gamma_z")):
            out[name] = np.sum(g[k] * w, axis=1)
        return out

    def nodes(self, i: int = -1) -> tuple[Array, Array]:
        """(reference positions (2, n) in S0, current positions (2, n)) [mm] of the mesh
        vertices at output ``i``."""
        assert self.fe is not None
        mesh: Any = self.fe.pm.mesh
        nv = mesh.p.shape[1]
        U = self.states[i].U
        X = mesh.p
        return X, X + np.stack([U[0:2 * nv:2], U[1:2 * nv:2]])

    def to_xarray(self) -> Any:
        """The run as an xarray Dataset: series on ``time``, the deformed mesh of every
        output UGRID-style (``node_x``/``node_y`` on (time, node), ``face_nodes`` on
        (face, 3) vertices) and the element fields of the last output on ``face``."""
        import xarray as xr

        assert self.fe is not None
        mesh: Any = self.fe.pm.mesh
        xs = np.stack([self.nodes(i)[1] for i in range(len(self.states))])
        flds = self.fields()
        ds = xr.Dataset(
            {"area": ("time", self.area, {"units": "mm2", "long_name": "wound area"}),
             "equivalent_radius": ("time", self.equivalent_radius,
                                   {"units": "mm", "long_name": "sqrt(area / pi)"}),
             "semi_axis_x": ("time", self.semi_axes[:, 0], {"units": "mm"}),
             "semi_axis_y": ("time", self.semi_axes[:, 1], {"units": "mm"}),
             "joined_length": ("time", self.joined_length,
                               {"units": "mm", "long_name": "length of the joined line"}),
             "axial_stretch": ("time", self.axial_stretch, {"units": "1"}),
             "thickness": ("time", self.thickness, {"units": "mm"}),
             "node_x": (("time", "node"), xs[:, 0], {"units": "mm"}),
             "node_y": (("time", "node"), xs[:, 1], {"units": "mm"}),
             "node_X0": ("node", mesh.p[0], {"units": "mm", "long_name": "S0 position x"}),
             "node_Y0": ("node", mesh.p[1], {"units": "mm", "long_name": "S0 position y"}),
             "face_nodes": (("face", "vertex"), mesh.t.T.astype(np.int64),
                            {"cf_role": "face_node_connectivity", "start_index": 0}),
             **{k: ("face", v, {"units": "MPa" if k.startswith("T") else "1"})
                for k, v in flds.items()},
             "mesh": ((), 0, {"cf_role": "mesh_topology", "topology_dimension": 2,
                              "node_coordinates": "node_X0 node_Y0",
                              "face_node_connectivity": "face_nodes"})},
            coords={"time": ("time", self.times, {"units": "day"})},
            attrs={"format": "morphowound.planar/1", "wound": self.wound.spec(),
                   "status": self.status.value, "message": self.message,
                   "elements": self.elements, "quarter": int(self.fe.pm.quarter),
                   "parameters": json.dumps(self.params.to_dict()),
                   "T_res": self.reference.T_res})
        return ds

    def to_netcdf(self, path: str | Path) -> Path:
        """Write :meth:`to_xarray` to ``path`` (NetCDF4, atomically)."""
        ds = self.to_xarray()
        return atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))

    def to_vtk(self, folder: str | Path) -> list[Path]:
        """One VTU file per output (deformed mesh, element fields of that output) in
        ``folder``, for ParaView; written atomically."""
        import meshio

        assert self.fe is not None
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        mesh: Any = self.fe.pm.mesh
        paths = []
        for i, t in enumerate(self.times):
            _X, x = self.nodes(i)
            pts = np.column_stack([x[0], x[1], np.zeros(x.shape[1])])
            cells = [("triangle", mesh.t.T.astype(np.int64))]
            data = {k: [v] for k, v in self.fields(i).items()}
            m = meshio.Mesh(pts, cells, cell_data=data)
            p = out / f"planar_{i:04d}_t{t:08.3f}.vtu"
            atomic_write(p, functools.partial(_write_vtu, m))
            paths.append(p)
        return paths


    def to_xdmf(self, path: str | Path) -> Path:
        """All outputs in one XDMF time series (``path``, ``.xdmf``, with its heavy data in
        the HDF5 file of the same stem beside it) for ParaView: the S0 mesh once, at every
        output time the displacement from S0 as point data (``displacement`` [mm]; ParaView's
        Warp By Vector shows the deformed mesh) and the element fields of :meth:`fields`.
        Both files are written in a temporary folder and moved into place together."""
        import contextlib
        import os
        import tempfile

        import meshio

        assert self.fe is not None
        target = Path(path)
        if target.suffix != ".xdmf":
            raise ParameterError(f"the XDMF file {str(path)!r} must end in .xdmf",
                                 name="xdmf", value=str(path), valid="a name ending in .xdmf")
        folder = (target.parent if str(target.parent) else Path(".")).resolve()
        folder.mkdir(parents=True, exist_ok=True)
        mesh: Any = self.fe.pm.mesh
        X = mesh.p
        pts = np.column_stack([X[0], X[1], np.zeros(X.shape[1])])
        cells = [("triangle", mesh.t.T.astype(np.int64))]
        with tempfile.TemporaryDirectory(dir=folder, prefix=f".{target.stem}-") as tmp:
            # meshio's writer puts the HDF5 file in the working folder, whatever the path
            # of the XDMF file: write both from inside the temporary folder
            with contextlib.chdir(tmp), meshio.xdmf.TimeSeriesWriter(target.name) as w:
                w.write_points_cells(pts, cells)
                for i, t in enumerate(self.times):
                    _X, x = self.nodes(i)
                    disp = np.column_stack([x[0] - X[0], x[1] - X[1], np.zeros(X.shape[1])])
                    w.write_data(float(t), point_data={"displacement": disp},
                                 cell_data={k: [v] for k, v in self.fields(i).items()})
            for f in sorted(Path(tmp).iterdir(), key=lambda q: q.suffix == ".xdmf"):
                os.replace(f, folder / f.name)  # the HDF5 file first, the index last
        return target


def _write_vtu(mesh: Any, path: str) -> None:
    import meshio

    meshio.write(path, mesh, file_format="vtu")


def _segments(params: Parameters, protocol: Protocol | None, until: float
              ) -> list[tuple[float, float, Loads]]:
    if protocol is not None:
        for s in protocol.steps:
            if not isinstance(s, AxialCondition):
                raise ParameterError(
                    f"the planar model does not support the protocol step {s.describe()!r}: "
                    "only load windows (AxialCondition); halts, cuts and parameter changes "
                    "run in the axisymmetric model", name="protocol", value=s.describe(),
                    valid="AxialCondition steps")
    out = []
    for sg in compile_protocol(params, protocol, until):
        out.append((sg.t0, sg.t1, Loads(sg.contraction[0], sg.contraction[1], sg.growth,
                                        sg.axial, sg.load)))
    return out


def simulate_planar(params: Parameters, wound: str | WoundShape = "circle:4",
                    protocol: Protocol | None = None, *, until: float = 25.0,
                    times: Any = None, mesh_size: float = DEFAULT_MESH_SIZE,
                    quarter: bool = True, tol: float = DEFAULT_TOL,
                    material: StrainEnergy | None = None, growth: GrowthLaw | None = None,
                    throw: bool = False, mesh: PlanarMesh | None = None,
                    wedge: int | None = None, volume_limit: float = 0.05,
                    closure: str = "join", tip_size: float | None = None) -> PlanarResult:
    """Heal a wound of any supported shape on a planar finite-element mesh.

    Parameters
    ----------
    params : Parameters
        From :func:`morphowound.parameters`; the residual tension, S0 and lambda_1 come
        from its circular calibration (A, a_R, B, L; Eqs 16-20).
    wound : str or WoundShape
        ``circle:R``, ``ellipse:A,B`` (semi-axes along x, y) or ``slash:L,W`` [mm] in the
        intact skin S1.
    protocol : Protocol, optional
        Load windows (:class:`~morphowound.protocols.AxialCondition`) only.
    until : float
        End time [day] (> 0).
    times : sequence of float, optional
        Output times [day] (default every day up to ``until``, and 0.5).
    mesh_size : float
        Element edge along the wound edge [mm] (default 0.5, the verified default).
    quarter : bool
        Solve on the quadrant with symmetry conditions (default; the shapes are
        symmetric about x and y), or on the whole disc.
    tol : float
        Local error tolerance of the time stepping at the wound edge [mm per step].
    material, growth : optional
        Replace the laws chosen by the parameters.
    throw : bool
        Raise :class:`~morphowound.errors.SolverError` on a failure instead of returning
        the partial result with status ``failed``.
    mesh : PlanarMesh, optional
        A prepared mesh (e.g. rotated, for tests) instead of building one.
    wedge : int, optional
        A circle only: solve on the wedge of angle 2 pi / ``wedge`` with symmetry
        conditions on both edges (no edge wrinkle below mode ``wedge``/2 can form: the
        axisymmetric problem on the planar discretisation, docs/planar.md).
    volume_limit : float
        Stop the run (status ``failed``) when det F departs from det G by more than this
        fraction at a quadrature point (default 0.05; docs/planar.md, the ends of elongated
        wounds).
    closure : str
        What happens where the sides of the wound meet on a mirror axis. ``"join"``
        (default): they join there, and the joined line grows as further edge points
        reach the axis (a node within 1e-3 mm of it is held on it from then on); the run
        ends with status ``closed`` once the whole edge lies on one axis, its message
        giving the time [day] and the length of the joined line [mm]
        (``PlanarResult.joined_length`` has it at every output). ``"stop"``: the run ends
        (status ``closed``) when the sides first touch. docs/planar.md, the closure rule.
    tip_size : float, optional
        An ellipse or a slash: the element edge [mm] at the ends of the major axis, the
        edge spacing growing from it by 1.15 per element up to ``mesh_size``
        (:func:`~morphowound.planar.geometry.build_mesh`). Default None: the edge
        equally spaced (docs/planar.md compares a fifth of ``mesh_size``).
    """
    t_wall = time.perf_counter()
    if params.start != "intact":
        raise ParameterError(f"start = {params.start!r} is not supported by the planar model",
                             name="start", value=params.start, valid="intact")
    if not params.q > 0.0:
        raise ParameterError(f"q = {params.q:g} MPa day/mm^2: the planar model needs a drag "
                             "q > 0 (it also fixes the rigid motions)", name="q",
                             value=params.q, valid="(0, inf) MPa day/mm^2")
    if not (isinstance(until, (int, float)) and math.isfinite(until) and until > 0):
        raise ParameterError(f"until = {until!r} day must be a number > 0", name="until",
                             value=until, valid="(0, inf) day")
    if not (math.isfinite(volume_limit) and volume_limit > 0):
        raise ParameterError(f"volume_limit = {volume_limit!r} must be > 0", name="volume_limit",
                             value=volume_limit, valid="(0, inf)")
    if not (math.isfinite(tol) and tol > 0):
        raise ParameterError(f"tol = {tol!r} mm must be > 0", name="tol", value=tol,
                             valid="(0, inf) mm")
    if closure not in ("join", "stop"):
        raise ParameterError(f"closure = {closure!r} is not a closure rule", name="closure",
                             value=closure, valid="'join' or 'stop'")
    ref = solve_reference_state(params)
    shape = parse_wound(wound, outer_radius=params.B)

    if times is None:
        outs = np.unique(np.concatenate([[0.0, 0.5], np.arange(1.0, until + 1e-9, 1.0),
                                         [until]]))
    else:
        outs = np.unique(np.asarray(times, dtype=float))
        if outs.size == 0 or not np.all(np.isfinite(outs)) or outs[0] < 0 or outs[-1] > until:
            raise ParameterError(f"times = {list(np.asarray(times))!r} must lie in "
                                 f"[0, until = {until:g}] day", name="times",
                                 value=list(np.asarray(times)), valid=f"[0, {until:g}] day")
    segs = _segments(params, protocol, until)
    law = material if material is not None else material_from_parameters(params)
    glaw = growth if growth is not None else growth_from_parameters(params, ref.T_res)
    pm = mesh if mesh is not None else build_mesh(shape, ref.B0, mesh_size, quarter=quarter,
                                                  stretch=ref.stretch, wedge=wedge,
                                                  tip_size=tip_size)
    fe = PlanarFE(pm, Constitutive(law), glaw, q=params.q, f=params.f, T_res=ref.T_res,
                  eta=params.eta, lambda_1=ref.lambda_1)
    start = fe.intact_state(ref.stretch)
    status, message = Status.SUCCESS, "healed to the end time"
    try:
        states, info = march(fe, start, segs, outs, tol=tol, volume_limit=volume_limit,
                             zip_gap=JOIN_GAP if closure == "join" else None)
    except SolverError as exc:
        if throw:
            raise
        status = Status.CLOSED if "closed" in str(exc) else Status.FAILED
        message = str(exc)
        states = list(getattr(exc, "states", []))
        info = {"steps": fe.stats.newton.__len__(),
                "newton_iterations": int(np.sum(fe.stats.newton)),
                "joins": list(fe.stats.joins)}
    ts = np.array([s.t for s in states])
    area = np.array([fe.wound_area(s.U) for s in states])
    outl = [fe.wound_points(s.U) for s in states]
    semi = np.array([_half_extents(o, pm.sectors) if pm.sectors > 4 or not s.zipped
                     else fe.open_half_extents(s) for o, s in zip(outl, states, strict=True)]
                    ).reshape(-1, 2)
    joined = np.array([s.joined for s in states])
    lam = np.array([s.lam for s in states])
    info.pop("step_sizes", None)
    return PlanarResult(
        times=ts, area=area, equivalent_radius=np.sqrt(np.maximum(area, 0) / math.pi),
        semi_axes=semi, joined_length=joined, axial_stretch=lam, thickness=lam * ref.L0,
        outlines=outl,
        status=status, message=message, wound=shape, elements=pm.elements,
        seconds=time.perf_counter() - t_wall, stats=info, params=params, reference=ref,
        fe=fe, states=states, segments=segs)


def _half_extents(points: Array, sectors: int) -> tuple[float, float]:
    if sectors > 4:  # a wedge of a circle: the edge radius
        r = float(np.max(np.hypot(points[0], points[1])))
        return r, r
    if sectors == 4:
        return float(np.max(points[0])), float(np.max(points[1]))
    return (0.5 * float(np.ptp(points[0])), 0.5 * float(np.ptp(points[1])))
