r"""Time integration of the healing model (paper Eqs 24-30).

State: :math:`u_i = \ln\gamma_i` at the grid nodes, the wound radius :math:`a`
[mm] and the axial stretch :math:`\lambda` [-]. With drag (q > 0) all three are
differential variables; their rates come from one linear solve per
evaluation (:func:`morphowound.mechanics.rates_with_drag`): the drag is solved
exactly, not lagged. Without drag (q = 0) :math:`(a, \lambda)` are algebraic
and solved at each evaluation (:func:`morphowound.mechanics.solve_equilibrium`).

The run is integrated piece by piece between the protocol's breakpoints
(the kinks of the contraction switch, growth onset, load windows), each piece
with the batched Radau IIA of :mod:`morphowound.integrators`: the drag relaxes
the wound edge at up to tens per day while growth acts at a few hundredths
per day, and only the two fast variables (a, lambda) enter its Newton matrix.
The spatial resolution is adaptive (:func:`simulate`, docs/numerics.md).
"""

from __future__ import annotations

import importlib.util
import itertools
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import ModuleType

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

from .errors import ParameterError, SolverError
from .grid import Grid
from .growth import GrowthLaw, MechanosensitiveGrowth
from .integrators import radau_fast_columns
from .materials import MooneyRivlin, NeoHookean, StrainEnergy, material_from_parameters
from .mechanics import Stress, quasi_static_stress, rates_with_drag, solve_equilibrium
from .parameters import Parameters
from .protocols import (
    AxialCondition,
    Conditions,
    Contraction,
    GrowthOnset,
    Protocol,
    default_protocol,
)
from .reference_state import ReferenceState, solve_reference_state
from .result import Result, Status

__all__ = ["DEFAULT_CLUSTER", "DEFAULT_NODES", "Model", "build_model", "simulate"]

Array = npt.NDArray[np.float64]

DEFAULT_NODES = 32
DEFAULT_CLUSTER = 0.003  # mm; see docs/numerics.md for the convergence study
TAIL_TOLERANCE = 1e-9  # adaptive resolution: refine while the Chebyshev tail exceeds this
MAX_NODES = 160
CLOSED_FRACTION = 1e-3  # the wound counts as closed when a < 1e-3 * A0

ProgressCallback = Callable[[float, float], None]

NUMBA_AVAILABLE = importlib.util.find_spec("numba") is not None


def _compiled() -> ModuleType:
    """The compiled kernels, imported on first use (numba adds about 0.5 s to an import)."""
    from . import _kernels

    return _kernels


@dataclass(frozen=True)
class Model:
    """Everything fixed during a run: parameters, reference state, laws, grid, protocol."""

    params: Parameters
    reference: ReferenceState
    material: StrainEnergy
    growth: GrowthLaw
    grid: Grid
    protocol: Protocol
    backend: str = "numpy"

    def unpack(self, y: Array) -> tuple[Array, Array, Array]:
        """(ln gamma (...,3,N), a [mm], lambda [-]) from a state vector."""
        n = self.grid.n
        return y[..., : 3 * n].reshape(*y.shape[:-1], 3, n), y[..., 3 * n], y[..., 3 * n + 1]

    def evaluate_batch(self, ts: Array, ys: Array, t_piece: float) -> Array:
        """dy/dt for states ys (B, n_state) at times ts (B,) inside one protocol piece.

        A state beyond closure (the deformation folds) gives a row of NaN.
        """
        if self.backend == "numba":
            return self._compiled_rates(ts, ys, t_piece)
        try:
            return self.stress_batch(ts, ys, t_piece)[0]
        except SolverError:
            return np.full_like(ys, np.nan)

    def _compiled_rates(self, ts: Array, ys: Array, t_piece: float) -> Array:
        conds = [self.protocol.conditions(float(t), self.reference, t_piece) for t in ts]
        cond = conds[0]
        u, a, lam = self.unpack(ys)
        mat = self.material
        c2 = float(getattr(mat, "c2", 0.0))
        c1 = 0.5 * float(mat.mu) - c2  # type: ignore[attr-defined]
        law = self.growth
        return _compiled().drag_rates(
            self.grid.Q, self.grid.weights, self.grid.R0, np.exp(u), np.ascontiguousarray(a),
            np.ascontiguousarray(lam), np.array([c.contraction for c in conds]),
            float(self.params.q), float(self.reference.T_res), float(cond.load[0]),
            float(cond.load[1]), c1, c2, bool(cond.growth), float(law.k),  # type: ignore[attr-defined]
            float(law.m), float(law.n), np.empty_like(ys),  # type: ignore[attr-defined]
        )

    def stress_batch(self, ts: Array, ys: Array, t_piece: float
                     ) -> tuple[Array, Stress, Array, Conditions]:
        """(dy/dt, Stress, edge traction coefficient c(t) [MPa mm-1], conditions) for a batch."""
        u, a, lam = self.unpack(ys)
        conds = [self.protocol.conditions(float(t), self.reference, t_piece) for t in ts]
        cond = conds[0]
        contraction = np.array([c.contraction for c in conds])
        gamma = np.exp(u)
        out = np.zeros_like(ys)
        n3 = 3 * self.grid.n
        law = self.growth
        if self.params.q > 0:
            a_dot, lam_dot, du, stress = rates_with_drag(
                self.grid, self.material, gamma, a, lam,
                contraction=contraction, q=self.params.q, T_res=self.reference.T_res,
                load=cond.load, growth_rates=law.log_rates if cond.growth else None,
                affine=law.affine, linearise=law.volumetric_linearisation,
            )
            out[:, n3] = a_dot
            out[:, n3 + 1] = lam_dot
        else:  # (a, lambda) algebraic: quasi-static stress, growth only
            stress = quasi_static_stress(self.grid, self.material, gamma, a, lam, contraction)
            du = (law.log_rates(stress.T_rr, stress.T_tt, stress.T_zz, gamma) if cond.growth
                  else np.zeros_like(gamma))
        out[:, :n3] = du.reshape(len(ys), n3)
        return out, stress, contraction, cond

    def piece_of(self, t: Array, until: float) -> Array:
        """A time inside the protocol piece that holds each t [day] (left limit at a switch)."""
        edges = np.array([0.0, *self.protocol.breakpoints(0.0, until), until])
        k = np.clip(np.searchsorted(edges, t, side="left") - 1, 0, edges.size - 2)
        return 0.5 * (edges[k] + edges[k + 1])

    def equilibrium(self, t: float, u: Array, guess: tuple[float, float],
                    t_piece: float | None = None) -> tuple[float, float]:
        """Drag-free (a [mm], lambda [-]) for growth ln gamma = u at time t [day]."""
        cond = self.protocol.conditions(t, self.reference, t_piece)
        return solve_equilibrium(
            self.grid, self.material, np.exp(u), contraction=cond.contraction,
            T_res=self.reference.T_res, load=cond.load, guess=guess,
        )


def build_model(
    params: Parameters,
    protocol: Protocol | None = None,
    *,
    nodes: int = DEFAULT_NODES,
    cluster: float | None = DEFAULT_CLUSTER,
    growth: GrowthLaw | None = None,
    backend: str = "auto",
    material: StrainEnergy | None = None,
) -> Model:
    """Assemble the model for ``params``: reference state, laws, grid and protocol.

    ``backend``: ``"numpy"`` (any law), ``"numba"`` (the compiled right-hand side
    of :mod:`morphowound._kernels`, for neo-Hookean/Mooney-Rivlin with the growth
    law of Eq 24, q > 0), or ``"auto"``: numba when it is installed and applies.
    """
    ref = solve_reference_state(params, material)
    grid = Grid(nodes, ref.A0, ref.B0, cluster)
    law = growth if growth is not None else MechanosensitiveGrowth(
        params.k, params.m, params.n, ref.T_res
    )
    material = material or material_from_parameters(params)
    compiled_ok = (NUMBA_AVAILABLE and params.q > 0
                   and type(law) is MechanosensitiveGrowth
                   and type(material) in (NeoHookean, MooneyRivlin))
    if backend not in ("auto", "numpy", "numba"):
        raise ParameterError(f"backend = {backend!r}; choose 'auto', 'numpy' or 'numba'")
    if backend == "numba" and not compiled_ok:
        raise ParameterError(
            "backend = 'numba' needs numba installed (pip install 'morphowound[fast]'), q > 0, "
            "a neo-Hookean or Mooney-Rivlin material and the growth law of Eq 24"
        )
    chosen = "numba" if (backend == "numba" or (backend == "auto" and compiled_ok)) else "numpy"
    return Model(
        params=params, reference=ref, material=material,
        growth=law, grid=grid, protocol=protocol or default_protocol(params), backend=chosen,
    )


def _initial_state(model: Model) -> Array:
    n = model.grid.n
    ref = model.reference
    u0 = np.zeros(3 * n)
    if model.protocol.start == "intact":
        a0, lam0 = ref.A, ref.lambda_1
    else:
        a0, lam0 = model.equilibrium(0.0, u0.reshape(3, n), (ref.a_R, ref.lambda_2), 1e-9)
    return np.concatenate([u0, [a0, lam0]])


def _check_times(times: Sequence[float] | None, until: float) -> Array:
    if not np.isfinite(until) or until <= 0:
        raise ParameterError(f"until = {until!r} day must be a finite time > 0")
    if times is None:
        return np.linspace(0.0, until, max(round(until * 4), 1) + 1)
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)):
        raise ParameterError("times must be a non-empty list of finite times [day]")
    if np.any(np.diff(t) <= 0) or t[0] < 0 or t[-1] > until:
        raise ParameterError(
            f"times must increase strictly within [0, until = {until}] day; got {t.tolist()}"
        )
    return t


def simulate(
    params: Parameters,
    protocol: Protocol | None = None,
    *,
    until: float = 25.0,
    times: Sequence[float] | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    nodes: int = DEFAULT_NODES,
    cluster: float | None = DEFAULT_CLUSTER,
    growth: GrowthLaw | None = None,
    material: StrainEnergy | None = None,
    progress: ProgressCallback | None = None,
    throw: bool = True,
    method: str = "radau",
    backend: str = "auto",
    resolution: str = "adaptive",
) -> Result:
    """Simulate healing from t = 0 to ``until`` [day] (Eqs 24-30).

    Parameters
    ----------
    params : Parameters
        From :func:`morphowound.parameters`.
    protocol : Protocol, optional
        What happens when; default :func:`morphowound.protocols.default_protocol`.
    until : float
        End time [day].
    times : sequence of float, optional
        Output times [day] (default: every 0.25 day).
    rtol, atol : float
        Error tolerances of the time integrator (atol in the units of the state:
        ln gamma [-], a [mm], lambda [-]). The defaults keep the wound radius
        within 1e-6 mm of the converged value (docs/numerics.md).
    nodes, cluster : int, float
        Number of Chebyshev nodes in R0 and the edge clustering epsilon [mm] of
        the map ln(R0 - A0 + epsilon) (``None``: a grid in ln R0): the starting
        grid with ``resolution="adaptive"``, the grid itself with ``"fixed"``.
    resolution : {"adaptive", "fixed"}
        With ``"adaptive"`` (default) the run is repeated on a finer grid (1.5x
        the nodes, epsilon below a third of the edge-layer thickness) while the
        Chebyshev tail of the solution exceeds 1e-9 or the run failed, up to 160
        nodes; the grids tried are in ``result.solver["resolution"]``.
    growth : GrowthLaw, optional
        Replace the mechanosensitive law of Eq 24.
    material : StrainEnergy, optional
        Replace the strain energy chosen by the option ``material``; the
        reference state is then solved with it too.
    progress : callable(t, until), optional
        Called with the time reached [day] after each solver step.
    throw : bool
        If True (default) a failure or the wound closing raises
        :class:`SolverError` (holding the partial result); otherwise the partial
        result is returned with its ``status`` and ``message``.
    method : {"radau", "bdf"}
        Time integrator with drag: the batched Radau IIA of
        :mod:`morphowound.integrators` (default), or SciPy's BDF with the same
        fast-column Jacobian (a second integrator, for cross-checks). Without
        drag (q = 0) LSODA integrates the growth with (a, lambda) algebraic.
    backend : {"auto", "numpy", "numba"}
        How the right-hand side is evaluated (see :func:`build_model`); both give
        the same numbers to round-off.
    """
    if method not in ("radau", "bdf"):
        raise ParameterError(f"method = {method!r} is not valid; choose 'radau' or 'bdf'")
    t_out = _check_times(times, until)
    if not (0 < rtol < 1 and atol > 0):
        raise ParameterError(f"need 0 < rtol < 1 and atol > 0; got rtol = {rtol}, atol = {atol}")
    if resolution not in ("adaptive", "fixed"):
        raise ParameterError(f"resolution = {resolution!r}; choose 'adaptive' or 'fixed'")
    history: list[dict[str, float | str]] = []
    while True:
        model = build_model(params, protocol, nodes=nodes, cluster=cluster, growth=growth,
                            backend=backend, material=material)
        result = _run(model, t_out, until, rtol, atol, progress, method)
        tail = resolution_tail(result)
        history.append({"nodes": nodes, "cluster_mm": model.grid.cluster or model.grid.A0,
                        "tail": tail, "status": result.status.value})
        resolved = tail <= TAIL_TOLERANCE and result.status is not Status.FAILED
        if resolution == "fixed" or resolved or nodes >= MAX_NODES:
            break
        # growth concentrates at the edge: cluster below the layer thickness, add nodes
        nodes = min(MAX_NODES, 2 * int(np.ceil(0.75 * nodes)))
        layer = edge_layer_thickness(result)
        eps = model.grid.cluster if model.grid.cluster is not None else model.grid.A0
        cluster = min(eps, layer / 3.0) if np.isfinite(layer) else eps / 3.0
    result.solver["resolution"] = history
    if resolution == "adaptive" and tail > TAIL_TOLERANCE:
        result.solver["warning"] = (f"Chebyshev tail {tail:.1e} above "
                                    f"{TAIL_TOLERANCE:g} at the finest grid ({nodes} nodes)")
    if throw and result.status is not Status.SUCCESS:
        raise SolverError(result.message, result=result)
    return result


def resolution_tail(result: Result) -> float:
    """Largest relative tail of the Chebyshev coefficients of ln gamma_r, ln gamma_theta, r."""
    if result.times.size == 0:
        return float("inf")
    grid = result.model.grid
    return max(grid.coefficient_tail(np.log(result.fields["gamma_r"])),
               grid.coefficient_tail(np.log(result.fields["gamma_theta"])),
               grid.coefficient_tail(result.fields["r"]))


def edge_layer_thickness(result: Result) -> float:
    """Distance in R0 of the fields' nearest singularity from the edge [mm] (VALIDATION.md).

    delta = a^2 lambda / (2 A0 det G(A0)), minimised over the output times.
    """
    if result.times.size == 0:
        return float("nan")
    f = result.fields
    det_g = f["gamma_r"][:, 0] * f["gamma_theta"][:, 0] * f["gamma_z"][:, 0]
    a, lam = result.series["wound_radius"], result.series["axial_stretch"]
    return float(np.min(a**2 * lam / (2.0 * result.model.reference.A0 * det_g)))


def _run(model: Model, t_out: Array, until: float, rtol: float, atol: float,
         progress: ProgressCallback | None, method: str) -> Result:
    quasi_static = model.params.q == 0.0
    y = _initial_state(model)
    t_now = 0.0
    ts: list[float] = []
    ys: list[Array] = []
    stats: dict[str, float] = {"nfev": 0, "ncalls": 0, "njev": 0, "nsteps": 0, "nrejected": 0,
                              "npieces": 0}
    wall = _time.perf_counter()
    status, message = Status.SUCCESS, "the run reached the end time"
    if t_out[0] == 0.0:
        ts.append(0.0)
        ys.append(y.copy())
    edges = [0.0, *model.protocol.breakpoints(0.0, until), until]
    a_closed = CLOSED_FRACTION * model.reference.A0
    on_step = None if progress is None else (lambda t: progress(t, until))
    for t0, t1 in itertools.pairwise(edges):
        t_piece = 0.5 * (t0 + t1)
        sel = t_out[(t_out > t0) & (t_out <= t1)]
        stats["npieces"] += 1
        try:
            if quasi_static:
                sol = _piece_quasi_static(model, y, t0, t1, sel, t_piece, rtol, atol, stats)
            else:
                sol = _piece_drag(model, y, t0, t1, sel, t_piece, rtol, atol, stats, a_closed,
                                  method, on_step)
        except SolverError as exc:
            status, message = Status.FAILED, f"{exc} (at t = {t_now:.6g} day)"
            break
        for t, yy in zip(sol.t_events_out, sol.y_events_out, strict=True):
            ts.append(float(t))
            ys.append(yy)
        y = sol.y_end
        t_now = sol.t_end
        if sol.status == 1:
            status = Status.CLOSED
            message = (f"the wound closed (a < {a_closed:.3g} mm) at t = {t_now:.6g} day")
            break
        if sol.status < 0:
            u, a, lam = model.unpack(y)
            status = Status.FAILED
            message = (f"the time integrator failed after t = {t_now:.6g} day (last state: "
                       f"a = {a:.6g} mm, lambda = {lam:.6g}, max gamma_r = "
                       f"{np.exp(u[0]).max():.4g}): {sol.message}; a finer grid (nodes, "
                       "cluster) may resolve the growth layer at the wound edge")
            break
    stats["wall_time_s"] = _time.perf_counter() - wall
    states = np.array(ys, dtype=float).reshape(len(ts), y.size)
    return Result.from_states(model, np.array(ts, dtype=float), states, status=status,
                              message=message, stats=stats, rtol=rtol, atol=atol, until=until,
                              method=method)


@dataclass
class _PieceSolution:
    t_events_out: list[float]
    y_events_out: list[Array]
    y_end: Array
    t_end: float
    status: int
    message: str


def _piece_drag(model: Model, y0: Array, t0: float, t1: float, t_eval: Array, t_piece: float,
                rtol: float, atol: float, stats: dict[str, float], a_closed: float,
                method: str, on_step: Callable[[float], None] | None) -> _PieceSolution:
    n = model.grid.n
    ia, il = 3 * n, 3 * n + 1
    h0 = min(1e-3, t1 - t0)
    if method == "radau" and model.backend == "numba" and _compiled_protocol(model.protocol):
        return _piece_compiled(model, y0, t0, t1, t_eval, t_piece, rtol, atol, stats, a_closed,
                               h0, on_step)
    if method == "radau":
        res = radau_fast_columns(
            lambda ts, ys: model.evaluate_batch(ts, ys, t_piece), t0, t1, y0,
            fast=(ia, il), rtol=rtol, atol=atol, t_eval=t_eval, h0=h0,
            event=lambda y: float(y[ia] - a_closed), on_step=on_step,
        )
        stats["nfev"] += res.nfev
        stats["ncalls"] += res.ncalls
        stats["njev"] += res.njev
        stats["nsteps"] += res.nsteps
        stats["nrejected"] += res.nrejected
        return _PieceSolution(res.t, res.y, res.y_end if res.y_end is not None else y0,
                              res.t_end, res.status, res.message)
    return _piece_drag_bdf(model, y0, t0, t1, t_eval, t_piece, rtol, atol, stats, a_closed)


def _compiled_protocol(protocol: Protocol) -> bool:
    """Whether every step is one whose edge traction is affine in t inside a piece."""
    return all(type(step) in (Contraction, GrowthOnset, AxialCondition) for step in protocol.steps)


def _piece_compiled(model: Model, y0: Array, t0: float, t1: float, t_eval: Array,
                    t_piece: float, rtol: float, atol: float, stats: dict[str, float],
                    a_closed: float, h0: float, on_step: Callable[[float], None] | None
                    ) -> _PieceSolution:
    """One piece with the compiled Radau of :mod:`morphowound._kernels` (same algorithm)."""
    ref = model.reference
    c0 = model.protocol.conditions(t0, ref, t_piece)
    c1 = model.protocol.conditions(t1, ref, t_piece).contraction
    slope = (c1 - c0.contraction) / (t1 - t0)
    cond = np.array([c0.contraction - slope * t0, slope, c0.load[0], c0.load[1]])
    mat, law = model.material, model.growth
    c2 = float(getattr(mat, "c2", 0.0))
    consts = np.array([model.params.q, ref.T_res, 0.5 * float(mat.mu) - c2, c2,  # type: ignore[attr-defined]
                       law.k, law.m, law.n])  # type: ignore[attr-defined]
    mdl = (model.grid.Q, model.grid.weights, model.grid.R0, consts)
    wanted = np.ascontiguousarray(t_eval[(t_eval > t0) & (t_eval <= t1)], dtype=float)
    outs, t_end, y_end, status, counters = _compiled().radau_piece(
        y0.astype(float), float(t0), float(t1), float(h0), float(rtol), float(atol), wanted,
        float(a_closed), mdl, cond, bool(c0.growth), 50000)
    for key, value in zip(("nfev", "ncalls", "njev", "nsteps", "nrejected"), counters,
                          strict=True):
        stats[key] += int(value)
    if on_step is not None:
        on_step(float(t_end))
    messages = {0: "reached the end of the piece", 1: f"event at t = {t_end:.6g}",
                -1: f"the right-hand side is not finite or no convergence at t = {t_end:.6g}",
                -2: f"step size underflow at t = {t_end:.6g}"}
    return _PieceSolution(list(wanted[: len(outs)]), list(outs), y_end, float(t_end),
                          int(status) if status >= 0 else -1, messages[int(status)])


def _piece_drag_bdf(model: Model, y0: Array, t0: float, t1: float, t_eval: Array,
                    t_piece: float, rtol: float, atol: float, stats: dict[str, float],
                    a_closed: float) -> _PieceSolution:
    """The same piece with SciPy's BDF (a second integrator, for cross-checks)."""
    n = model.grid.n
    ia, il = 3 * n, 3 * n + 1

    def fun(t: float, y: Array) -> Array:
        return model.evaluate_batch(np.array([t]), y[None], t_piece)[0]

    def jac(t: float, y: Array) -> Array:
        jm = np.zeros((y.size, y.size))
        dz = 1e-7 * np.maximum(1.0, np.abs(y[[ia, il]]))
        probe = np.repeat(y[None], 3, axis=0)
        probe[[1, 2], [ia, il]] += dz
        fp = model.evaluate_batch(np.full(3, t), probe, t_piece)
        jm[:, [ia, il]] = ((fp[1:] - fp[0]) / dz[:, None]).T
        return jm

    def closed(t: float, y: Array) -> float:
        return float(y[ia] - a_closed)

    closed.terminal = True  # type: ignore[attr-defined]
    closed.direction = -1  # type: ignore[attr-defined]
    grid_t = np.union1d(t_eval, [t1])
    sol = solve_ivp(fun, (t0, t1), y0, method="BDF", t_eval=grid_t, rtol=rtol,
                    atol=np.full(y0.size, atol), jac=jac, events=closed,
                    first_step=min(1e-3, t1 - t0))
    stats["nfev"] += sol.nfev
    stats["njev"] += sol.njev
    good = np.all(np.isfinite(sol.y), axis=0)
    keep = np.isin(sol.t, t_eval) & good
    out_t, out_y = list(sol.t[keep]), list(sol.y.T[keep])
    if sol.status == -1 or not np.all(good):
        reached = float(sol.t[good][-1]) if np.any(good) else t0
        y_last = sol.y[:, good][:, -1] if np.any(good) else y0
        return _PieceSolution(out_t, out_y, y_last, reached, -1, sol.message)
    if sol.status == 1:
        return _PieceSolution(out_t, out_y, sol.y_events[0][0], float(sol.t_events[0][0]), 1,
                              sol.message)
    return _PieceSolution(out_t, out_y, sol.y[:, -1], t1, 0, sol.message)


def _piece_quasi_static(model: Model, y0: Array, t0: float, t1: float, t_eval: Array,
                        t_piece: float, rtol: float, atol: float, stats: dict[str, float]
                        ) -> _PieceSolution:
    n = model.grid.n
    last = [float(y0[3 * n]), float(y0[3 * n + 1])]

    def algebraic(t: float, u: Array) -> tuple[float, float]:
        a, lam = model.equilibrium(t, u.reshape(3, n), (last[0], last[1]), t_piece)
        last[0], last[1] = a, lam
        return a, lam

    def fun(t: float, u: Array) -> Array:
        a, lam = algebraic(t, u)
        y = np.concatenate([u, [a, lam]])[None]
        return model.stress_batch(np.array([t]), y, t_piece)[0][0, : 3 * n]

    u0 = y0[: 3 * n]
    grid_t = np.union1d(t_eval, [t1])
    sol = solve_ivp(fun, (t0, t1), u0, method="LSODA", t_eval=grid_t, rtol=rtol, atol=atol)
    stats["nfev"] += sol.nfev
    if sol.status < 0:
        return _PieceSolution([], [], y0, t0, -1, sol.message)
    ys = []
    for t, u in zip(sol.t, sol.y.T, strict=True):
        a, lam = algebraic(float(t), u)
        ys.append(np.concatenate([u, [a, lam]]))
    keep = np.isin(sol.t, t_eval)
    kept = [y for y, k in zip(ys, keep, strict=True) if k]
    return _PieceSolution(list(sol.t[keep]), kept, ys[-1], t1, 0, sol.message)
