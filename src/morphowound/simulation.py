r"""Time integration of the model through the segments of a protocol (Eqs 24-33).

State: :math:`u_i = \ln\gamma_i` at the grid nodes, the wound radius :math:`a`
[mm] and the axial stretch :math:`\lambda` [-]. A protocol compiles into segments
(:func:`morphowound.protocols.compile_protocol`); each runs on the one Radau IIA of
:mod:`morphowound.kernels`, compiled for the paper's laws and interpreted (the same
code) for user-defined ones. Between segments a transition may map the state: a
cut removes material and moves the inner edge onto a new grid clustered there.

The spatial resolution is adaptive per segment: while the Chebyshev tail of the
solution exceeds 10 rtol the segment is repeated from its start state moved onto a
finer, more clustered grid (docs/numerics.md); later segments go on from there.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import sys
import time as _time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from .contraction import contraction_from_parameters
from .errors import AccuracyWarning, ParameterError, RegimeWarning, SolverError
from .grid import Grid
from .growth import GrowthLaw, growth_from_parameters
from .lawgen import LawTraceError, LawWarning, kernel_laws, law_fields, law_values
from .materials import StrainEnergy, material_from_parameters
from .options import DEFAULT_CLUSTER, DEFAULT_TIME_LIMIT, MAX_NODES, SolverOptions, expand
from .parameters import Parameters, check_parameters
from .protocols import Protocol, Segment, compile_protocol
from .reference_state import ReferenceState, solve_reference_state
from .result import (
    DENSE_VARIABLE,
    FIELD_NAMES,
    SERIES_NAMES,
    Result,
    Status,
    read_result_dataset,
    run_from_dataset,
)
from .validation import check_times

__all__ = ["DEFAULT_CLUSTER", "DEFAULT_NODES", "DenseSolution", "SeriesRun", "check_options",
           "open_run", "simulate", "simulate_series"]

Array = npt.NDArray[np.float64]

DEFAULT_NODES = 20  # the starting grid at rtol >= 1e-6; finer for tighter rtol (starting_nodes)
TAIL_PER_RTOL = 10.0  # adaptive resolution: refine while the Chebyshev tail exceeds 10 rtol
CLOSED_FRACTION = 1e-3  # the wound counts as closed when a < 1e-3 * A0
MAX_STEPS = 50000  # per segment
STEP_CHUNK = 5  # with a progress callback the integrator reports back every 5 steps
DEADLINE_CHUNK = 500  # without one, it still checks the wall-clock limit this often
ST_TIMEOUT = -10  # the run took longer than its time_limit (a status of this module)
PROGRESS_CHUNKS = 100  # the integrator reports back this often per run (steps unchanged)
#: Wall-clock limit of one run [s]: 16,000 times the default run (3.6 ms), and far beyond
#: the slowest run of the paper's figures (a century of remodelling: about a second);
#: stiff extremes far outside the model (q = 1e3, k = 1e3) reach it instead of running on
_DEFAULTS = SolverOptions().as_dict()
DENSE_ROWS = 256  # the dense output's first record of steps (doubled when full)
MIN_SPAN = 1e-9  # day (86 us): a segment this short is not integrated (its state is kept)

ProgressCallback = Callable[[float, float], None]


@dataclass
class _Setup:
    """What a run needs besides the state: constants, laws, backend."""

    params: Parameters
    reference: ReferenceState
    ns: dict[str, Any]
    P: Array
    backend: str
    method: str
    rtol: float
    atol: float
    until: float
    progress: ProgressCallback | None
    material: StrainEnergy
    law: GrowthLaw
    hooks: Array  # the laws' compiled hooks and affinity (annulus.H_*): model[5]
    user_material: bool = False  # the laws were passed to simulate, not chosen by params
    user_law: bool = False
    compiling_since: float | None = None  # perf_counter() when its kernel's compile began
    deadline: float = math.inf  # time.perf_counter() by which the run must end [s]
    stats: dict[str, float] = field(default_factory=dict)
    dense: bool = True  # keep the accepted steps (the dense output, Result.sol)
    _P_by_values: dict[tuple[tuple[str, float], ...], Array] = field(default_factory=dict)

    def laws(self, seg: Segment) -> tuple[StrainEnergy, GrowthLaw]:
        """The laws on ``seg``: those of the start with the segment's parameter changes.

        A law chosen by the parameters is rebuilt from the changed parameters; a law
        passed to simulate has each field named like a changed parameter replaced (the
        reference state and its T_res stay those of the start).
        """
        if not seg.values:
            return self.material, self.law
        values = dict(seg.values)
        if self.user_material:
            material = _replace_fields(self.material, values)
        else:
            material = material_from_parameters(self.params.with_values(**values))
        if self.user_law:
            law = _replace_fields(self.law, values)
        else:
            law = growth_from_parameters(self.params.with_values(**values),
                                         self.reference.T_res)
        return material, law

    def model(self, seg: Segment, grid: Grid, P: Array | None = None) -> tuple[Any, ...]:
        """The annulus model's data on ``seg`` (``annulus``: P, seg, Q, wts, R0, hooks)."""
        return (self.constants(seg) if P is None else P, seg.vector(), grid.Q, grid.weights,
                grid.R0, self.hooks)

    def constants(self, seg: Segment) -> Array:
        """The kernel's constants on ``seg`` (see :meth:`laws`)."""
        if not seg.values:
            return self.P
        if seg.values not in self._P_by_values:
            material, law = self.laws(seg)
            self._P_by_values[seg.values] = _constants(
                self.params.with_values(**dict(seg.values)), self.reference, material, law)
        return self._P_by_values[seg.values]


def _replace_fields(law: Any, values: dict[str, float]) -> Any:
    """``law`` with its fields named in ``values`` replaced (a validated new object)."""
    own = {k: v for k, v in values.items() if k in law_fields(law)}
    return dataclasses.replace(law, **own) if own else law


@dataclass
class _SegmentRun:
    grid: Grid
    segment: Segment
    times: Array
    states: Array
    t_end: float
    y_end: Array
    status: int
    steady_time: float
    tail: float = math.inf
    fields: Array | None = None  # (rows, 4, N): T_rr, r, T_tt - T_rr, T_zz - T_rr
    steps: Array | None = None  # the accepted steps (radau's dense-output record)


def _kernels() -> Any:
    """The kernels module, imported on first use (numba adds about 0.5 s to an import)."""
    from . import kernels

    return kernels


def _K() -> Any:
    """The compiled kernel module (its constants: ``P_*``, ``ST_*``, ``M_*``, ...)."""
    return _kernels().module()


COMPILE_SECONDS = 40  # the kernel's cold compile on this project's 2-core machine (40 s measured)
_announced: set[str] = set()  # the kernels (by module name) announced in this process


def _kernels_cached(K: Any) -> bool:
    """Whether numba's on-disk cache holds the integrator compiled from this source for
    this machine (then the first call only loads it, in well under a second)."""
    dispatcher = K.radau
    cache = dispatcher._cache
    codegen = dispatcher.targetctx.codegen()
    index = cache._cache_file._load_index()  # {} when absent or stale
    return any(key[1] == codegen.magic_tuple() and key[2] == cache._index_key(key[0], codegen)[2]
               for key in index)


def _announce_compilation(K: Any) -> float | None:
    """Say once per kernel, on stderr, that its first run compiles it; the time it started
    (for :func:`_announce_compiled`), or None when nothing is compiled."""
    if K.__name__ in _announced:
        return None
    _announced.add(K.__name__)
    try:
        cached = _kernels_cached(K)
    except Exception:  # numba internals differ (or JIT disabled): say nothing
        return None
    if cached:
        return None
    print(f"morphowound: compiling the numerical kernel for this machine, about "
          f"{COMPILE_SECONDS} s (once for every law: numba caches it on disk)", file=sys.stderr,
          flush=True)
    return _time.perf_counter()


def _announce_compiled(since: float | None) -> None:
    if since is not None:
        print(f"morphowound: compiled in {_time.perf_counter() - since:.1f} s", file=sys.stderr,
              flush=True)


def _constants(params: Parameters, ref: ReferenceState, material: StrainEnergy,
               law: GrowthLaw) -> Array:
    """The kernel's constant vector: the model's slots (``kernels.P_*``), then the laws'
    numeric fields in the order of :attr:`lawgen.KernelLaws.fields`."""
    K = _K()
    values = law_values(material, law)
    P = np.zeros((1, K.P_LAW + values.size))
    row = P[0]
    row[K.P_Q], row[K.P_TRES], row[K.P_F] = params.q, ref.T_res, params.f
    row[K.P_ETA], row[K.P_LAM1] = params.eta, ref.lambda_1
    row[K.P_A_CLOSED] = CLOSED_FRACTION * ref.A0
    row[K.P_SS] = params.steady_state_threshold
    row[K.P_LAW:] = values
    return P


def describe_law(law: Any) -> dict[str, Any]:
    """A law as data: its class (module.qualname) and its numeric fields [their units]."""
    cls = type(law)
    return {"class": f"{cls.__module__}.{cls.__qualname__}",
            "fields": {f: float(getattr(law, f)) for f in law_fields(law)}}


def _kernel_namespace(material: StrainEnergy, law: GrowthLaw, backend: str
                      ) -> tuple[dict[str, Any], str, float | None, Array]:
    """The kernel on ``backend`` with the two laws: its functions, the backend that runs
    it, the time its first compile began (None when it was cached) and the laws' hook
    vector (``model[5]``).

    Every law that can be traced into expressions runs compiled (``auto`` and
    ``compiled``); one that cannot runs interpreted with its own methods, and
    ``compiled`` is refused with the reason.
    """
    kernels = _kernels()
    try:
        laws = kernel_laws(material, law)
    except LawTraceError as exc:
        if backend == "compiled":
            raise ParameterError(f"backend = 'compiled' needs laws written as expressions: "
                                 f"{exc}; use backend = 'interpreted'") from None
        if backend == "auto":
            warnings.warn(f"the laws run on the interpreted backend (slower): {exc}",
                          LawWarning, stacklevel=4)
        return (kernels.namespace(True, material=material, growth=law), "interpreted", None,
                kernels.hook_vector(affine=bool(law.affine)))
    names = f"{type(material).__name__} and {type(law).__name__}"
    started = _time.perf_counter()
    hooks = kernels.hook_vector(laws)  # imports (on first use: compiles) the laws' hooks
    took = _time.perf_counter() - started
    if laws.compiled_now() and names not in _announced:
        _announced.add(names)
        print(f"morphowound: compiled the laws {names} in {took:.1f} s (once: numba caches "
              "them on disk)", file=sys.stderr, flush=True)
    if backend == "interpreted":
        return kernels.namespace(True, laws=laws), "interpreted", None, hooks
    K = kernels.module()
    since = _announce_compilation(K)
    return kernels.namespace(), "compiled", since, hooks


def _check_intact_in_domain(material: StrainEnergy, ref: ReferenceState) -> None:
    """Refuse a strain energy whose domain excludes the intact skin (stretch s, s, 1/s^2)."""
    s = np.array([ref.stretch])
    margin = material.domain(s, s, s**-2)
    if margin is not None and not float(np.asarray(margin, dtype=float).ravel()[0]) > 0:
        fields = ", ".join(f"{k} = {v:g}" for k, v in describe_law(material)["fields"].items())
        raise ParameterError(
            f"the intact skin (stretch s = {ref.stretch:.6g}) lies outside the domain of "
            f"{type(material).__name__} ({fields}): {type(material).domain.__doc__ or ''} "
            f"(margin {float(np.ravel(margin)[0]):.3g} <= 0)")


def _setup(params: Parameters, material: StrainEnergy | None, growth: GrowthLaw | None,
           backend: str, method: str, rtol: float, atol: float, until: float,
           progress: ProgressCallback | None) -> _Setup:
    if method == "bdf" and params.q == 0.0:
        raise ParameterError("method = 'bdf' needs drag q > 0 (with q = 0 (a, lambda) are "
                             "algebraic; use method = 'radau')")
    ref = solve_reference_state(params, material)
    chosen_material = material or material_from_parameters(params)
    _check_intact_in_domain(chosen_material, ref)
    law = growth if growth is not None else growth_from_parameters(params, ref.T_res)
    ns, chosen, since, hooks = _kernel_namespace(chosen_material, law, backend)
    P = _constants(params, ref, chosen_material, law)
    return _Setup(params, ref, ns, P, chosen, method, rtol, atol, until, progress,
                  chosen_material, law, hooks, material is not None, growth is not None,
                  compiling_since=since)


MEMORY_BUDGET = 2 * 1024**3  # bytes of output fields a run may hold


def simulate(
    params: Parameters,
    protocol: Protocol | None = None,
    *,
    until: float = 25.0,
    times: Sequence[float] | Array | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-8,
    nodes: int | None = None,
    cluster: float | None = DEFAULT_CLUSTER,
    growth: GrowthLaw | None = None,
    material: StrainEnergy | None = None,
    progress: ProgressCallback | None = None,
    throw: bool = True,
    method: str = "radau",
    backend: str = "auto",
    resolution: str = "adaptive",
    time_limit: float | None = DEFAULT_TIME_LIMIT,
    options: SolverOptions | None = None,
    warn: bool = True,
) -> Result:
    """Simulate healing and the experiments of ``protocol`` from t = 0 to ``until`` [day].

    Parameters
    ----------
    params : Parameters
        From :func:`morphowound.parameters`; its options choose the start state,
        growth onset, axial condition, remodelling mode and steady-state threshold.
    protocol : Protocol, optional
        Experiments (load windows, a halt, cuts); default none: healing only.
    until : float
        End time [day].
    times : sequence of float, optional
        Output times [day] (default: every 0.25 day up to 100 days, then 401 outputs
        until/400 apart). An output at a protocol switch is the left limit (the state
        and stress just before the switch).
    rtol, atol : float
        Error tolerances of the time integrator (atol in the units of the state:
        ln gamma [-], a [mm], lambda [-]; the error norm is the RMS over the
        components that evolve in a segment). rtol also sets the resolution (the
        Chebyshev tail accepted is 10 rtol, and the starting grid). The defaults
        keep the wound radius within 1e-6 mm of the converged value at every output
        time (measured 2.8e-7 mm at most; 0.3-0.65 rtol mm for rtol from 1e-9 to
        3e-6; docs/numerics.md).
    nodes, cluster : int, float
        Number of Chebyshev nodes in R0 (default: 20 at rtol >= 1e-6, 3.5 more per
        decade below; :func:`starting_nodes`) and the edge clustering epsilon [mm]
        of the map ln(R0 - A0 + epsilon) (``None``: a grid in ln R0): the starting
        grid with ``resolution="adaptive"``, the grid itself with ``"fixed"``.
    resolution : {"adaptive", "fixed"}
        ``"adaptive"`` (default) repeats a segment on a finer grid (1.5x the nodes,
        epsilon below a third of the edge-layer thickness), from its start state,
        while the Chebyshev tail exceeds 10 rtol (:func:`tail_tolerance`) or the
        segment failed, up to 160 nodes.
    growth : GrowthLaw, optional
        Replace the mechanosensitive law of Eq 24.
    material : StrainEnergy, optional
        Replace the strain energy chosen by the option ``material``; the reference
        state is then solved with it too.
    progress : callable(t, until), optional
        Called with the time reached [day] about 100 times per run, on every backend.
    throw : bool
        If True (default) a failure or the wound closing raises
        :class:`SolverError` (holding the partial result); otherwise the partial
        result is returned with its ``status`` and ``message``.
    method : {"radau", "bdf"}
        The Radau IIA of :mod:`morphowound.kernels` (default), or SciPy's BDF on the
        same right-hand side (an independent integrator for cross-checks; q > 0).
    backend : {"auto", "compiled", "interpreted"}
        ``auto``: compiled for the built-in laws, interpreted for user-defined ones.
        Both run the same code and take the same steps.
    time_limit : float or None
        Wall-clock limit of the run [s] (default :data:`DEFAULT_TIME_LIMIT`, 60 s; None:
        none). A run that takes
        longer ends with status ``failed`` and says how far it got, e.g. for stiff
        extremes far outside the model's regime.
    options : SolverOptions, optional
        All of rtol, atol, nodes, cluster, method, backend, resolution and time_limit in
        one validated object (:class:`morphowound.options.SolverOptions`), as the study
        commands pass it on; then none of them may be given as a keyword.
    warn : bool
        Also issue the run's warnings (``Result.warnings``) through Python's
        :mod:`warnings`, at the caller (default): a parameter outside the range the
        paper supports (:class:`~morphowound.errors.PlausibilityWarning`), the regime
        left at some step (:class:`~morphowound.errors.RegimeWarning`), a grid not
        resolved (:class:`~morphowound.errors.AccuracyWarning`). False: only in
        ``Result.warnings`` (for batches, whose results hold them).

    Returns
    -------
    Result
        The outputs, with the run's dense output (:meth:`Result.sol
        <morphowound.result.Result.sol>`: any time of the run) for ``method="radau"``.
    """
    drive = _drive(params, protocol, until=until, times=times, rtol=rtol, atol=atol,
                   nodes=nodes, cluster=cluster, growth=growth, material=material,
                   progress=progress, method=method, backend=backend, resolution=resolution,
                   time_limit=time_limit, options=options, warn=warn)
    setup, runs, segments = drive.setup, drive.runs, drive.segments
    result = _build_result(setup, runs, drive.initial, drive.status, drive.message,
                           drive.steady_time, drive.history, segments, protocol)
    end = runs[-1].t_end if runs else 0.0
    unphysical = _unphysical_output(result.times, result.series, result.fields)
    if unphysical is not None:  # never a success (nor a closure) with an impossible state
        result = replace(result, status=Status.FAILED, message=unphysical)
    result = replace(result, end_time=float(end))
    rtol = setup.rtol
    if drive.resolution == "adaptive" and any(h["tail"] > tail_tolerance(rtol)
                                              for h in drive.history if h["accepted"]):
        result.solver["warning"] = (f"Chebyshev tail above {tail_tolerance(rtol):g} at the finest "
                                    f"grid ({MAX_NODES} nodes) in some segment")
        result.warnings.append(f"not fully resolved: {result.solver['warning']}")
    regime = regime_warnings(result)
    result.warnings.extend(regime)
    if warn:
        _warn(result, regime)
    if throw and result.status is not Status.SUCCESS:
        raise SolverError(result.message, result=result)
    return result


@dataclass(frozen=True)
class SeriesRun:
    """What :func:`simulate_series` returns: how a run ended and its series at the output
    times, as :func:`simulate` would give them (``status``: a :class:`Status` value;
    ``series``: name -> values at ``times`` [day], in the units of :class:`Result`'s)."""

    status: str
    message: str
    times: Array
    series: dict[str, Array]
    steady_state_time: float


def simulate_series(params: Parameters, protocol: Protocol | None = None, *,
                    outputs: Sequence[str], **kwargs: Any) -> SeriesRun:
    """:func:`simulate` reduced to the scalar series ``outputs`` at its output times, for
    batches (:func:`morphowound.batch.run_sample`): the same run (the same driver, steps and
    numbers, bit for bit; tested), its status and message (an unphysical output included),
    but none of what a batch drops: no :class:`Result`, fields, dense output (not even
    recorded), law descriptions or warnings (``warn`` is refused: nothing would be
    issued). ``kwargs``: the keywords of :func:`simulate` but ``throw`` (never raises for
    how the run ended) and ``warn``. A series name not in :class:`Result`'s is refused.
    """
    for bad in ("throw", "warn"):
        if bad in kwargs:
            raise ParameterError(f"simulate_series takes no {bad!r}: it never raises for how "
                                 "a run ended and issues no warnings", name=bad,
                                 value=kwargs[bad])
    unknown = [o for o in outputs if o not in SERIES_NAMES]
    if unknown or isinstance(outputs, str):
        raise ParameterError(f"outputs = {outputs!r}: choose series from "
                             f"{', '.join(SERIES_NAMES)}", name="outputs", value=outputs)
    drive = _drive(params, protocol, warn=False, dense=False, **kwargs)
    blocks = [(r.grid, r.segment, r.times, r.states, r.fields) for r in drive.runs
              if r.times.size]
    if drive.initial is not None:
        g0, s0, y0 = drive.initial
        blocks.insert(0, (g0, s0, np.zeros(1), y0[None], None))
    times, series, fields, _grids = _observables(drive.setup, blocks)
    status, message = drive.status, drive.message
    unphysical = _unphysical_output(times, series, fields)
    if unphysical is not None:
        status, message = Status.FAILED, unphysical
    return SeriesRun(status.value, message, times, {k: series[k] for k in outputs},
                     float(drive.steady_time))


@dataclass
class _Drive:
    """A run as the driver left it (:func:`_drive`): what :func:`simulate` builds its
    :class:`Result` from and :func:`simulate_series` its series."""

    setup: _Setup
    runs: list[_SegmentRun]
    initial: tuple[Grid, Segment, Array] | None
    status: Status
    message: str
    steady_time: float
    history: list[dict[str, Any]]
    segments: list[Segment]
    resolution: str


def _drive(params: Parameters, protocol: Protocol | None = None, *, until: float = 25.0,
           times: Sequence[float] | Array | None = None, rtol: float = 1e-6,
           atol: float = 1e-8, nodes: int | None = None,
           cluster: float | None = DEFAULT_CLUSTER, growth: GrowthLaw | None = None,
           material: StrainEnergy | None = None, progress: ProgressCallback | None = None,
           method: str = "radau", backend: str = "auto", resolution: str = "adaptive",
           time_limit: float | None = DEFAULT_TIME_LIMIT, options: SolverOptions | None = None,
           warn: bool = True, dense: bool = True) -> _Drive:
    """The run of :func:`simulate` (its arguments but ``throw``, checked here): the
    protocol's segments, each integrated with its events, grid refinement and retries;
    ``dense``: keep the accepted steps (the dense output; it changes no step)."""
    if options is not None:
        kw = expand({"options": options, **{
            k: v for k, v in (("rtol", rtol), ("atol", atol), ("nodes", nodes),
                              ("cluster", cluster), ("method", method), ("backend", backend),
                              ("resolution", resolution), ("time_limit", time_limit))
            if v != _DEFAULTS[k]}})
        rtol, atol, nodes, cluster = kw["rtol"], kw["atol"], kw["nodes"], kw["cluster"]
        method, backend, resolution = kw["method"], kw["backend"], kw["resolution"]
        time_limit = kw["time_limit"]
    t_out = check_times(times, until)
    check_options(params, protocol, rtol=rtol, atol=atol, nodes=nodes, cluster=cluster,
                  growth=growth, material=material, progress=progress, method=method,
                  backend=backend, resolution=resolution, time_limit=time_limit,
                  n_times=t_out.size, warn=warn)
    if nodes is None:
        nodes = starting_nodes(float(rtol))
    segments = compile_protocol(params, protocol, until)
    _check_supported(params, segments, material, growth)
    setup = _setup(params, material, growth, backend, method, rtol, atol, until, progress)
    setup.dense = dense
    if time_limit is not None:
        setup.deadline = _time.perf_counter() + float(time_limit)
    ref = setup.reference
    grid = Grid(nodes, ref.A0, ref.B0, cluster)
    wall = _time.perf_counter()
    setup.stats.update(nfev=0, ncalls=0, njev=0, nsteps=0, nrejected=0, nsegments=0)
    y = _initial_state(setup, grid, segments[0])
    runs: list[_SegmentRun] = []
    history: list[dict[str, Any]] = []
    status, message = Status.SUCCESS, "the run reached the end time"
    steady_time = math.nan
    # the output at t = 0 comes from the first run (with its fields), unless the first
    # segment maps the state first (a cut, or the projection of q = 0)
    first = segments[0]
    start_in_run = bool(t_out[0] == 0.0 and first.cut is None
                        and np.all(first.mass(setup.params.q) != 0.0))
    initial: tuple[Grid, Segment, Array] | None = None
    if t_out[0] == 0.0 and not start_in_run:
        initial = (grid, first, y.copy())
    for seg in segments:
        if seg.cut is not None:
            try:
                grid, y = _cut(setup, seg, grid, y)
            except SolverError as exc:
                status, message = Status.FAILED, str(exc)
                break
        if not math.isnan(steady_time):  # the event fires once per run
            seg = _without_steady_state(seg)
        run, grid = _run_resolved(setup, seg, grid, y, t_out, nodes, resolution, history,
                                  start_in_run and seg is first)
        runs.append(run)
        setup.stats["nsegments"] += 1
        if math.isnan(steady_time):
            steady_time = run.steady_time
        y = run.y_end
        if run.status == _K().ST_CLOSED:
            status = Status.CLOSED
            message = (f"the wound closed (a < {CLOSED_FRACTION * ref.A0:.3g} mm) at "
                       f"t = {run.t_end:.6g} day")
            break
        if run.status == _K().ST_STEADY:
            message = f"steady state reached at t = {run.t_end:.6g} day (the run stops there)"
            break
        if run.status < 0:
            status = Status.FAILED
            message = _failure_message(run, setup.laws(seg)[0])
            break
    setup.stats["wall_time_s"] = _time.perf_counter() - wall
    _announce_compiled(setup.compiling_since)
    return _Drive(setup, runs, initial, status, message, steady_time, history, segments,
                  resolution)


def _warn(result: Result, regime: list[str]) -> None:
    """The run's warnings through Python's ``warnings`` (at the caller of simulate): the
    implausible parameters, the regime left, an unresolved grid."""
    from .parameters import check_plausible

    check_plausible(result.params, T_res=result.reference.T_res, stacklevel=4)
    for text in regime:
        warnings.warn(text, RegimeWarning, stacklevel=3)
    if "warning" in result.solver:
        warnings.warn(f"not fully resolved: {result.solver['warning']}", AccuracyWarning,
                      stacklevel=3)


#: The regime the model was made for (docs/validity.md): elastic principal stretches of a
#: neo-Hookean dermis within [1/2, 2], growth stretches within [1/10, 10] (a tenfold
#: change of the tissue), the dermis no thinner than a quarter of its thickness L0, the
#: wound no wider than 1.5 times its recoiled radius a_R.
REGIME: dict[str, Any] = {"elastic_stretch": (0.5, 2.0), "growth": (0.1, 10.0),
                          "thickness_fraction": 0.25, "opening": 1.5}


def regime_warnings(result: Result) -> list[str]:
    """Where a run left :data:`REGIME`: one sentence per bound, with the extreme value and
    the first time [day] at which it was passed, looked for at every accepted step of the
    integrator (its dense output) and at every output, so that the warnings do not
    depend on the output times."""
    blocks = _regime_blocks(result)
    if not blocks:
        return []
    out: list[str] = []
    tests = [("elastic stretches", "elastic_stretch",
              ", where a neo-Hookean dermis is a fair model"), ("growth stretches", "growth", "")]
    for what, key, why in tests:
        lo, hi = REGIME[key]
        first, low, high = math.inf, math.inf, -math.inf
        for b in blocks:
            values = b[key]  # (3, rows, nodes)
            bad = np.any((values < lo) | (values > hi), axis=(0, 2))
            if np.any(bad):
                first = min(first, float(b["t"][np.argmax(bad)]))
            low, high = min(low, float(np.nanmin(values))), max(high, float(np.nanmax(values)))
        if math.isfinite(first):
            out.append(f"{what} reach {low:.3g}-{high:.3g} (from t = {first:g} day), beyond "
                       f"[{lo:g}, {hi:g}]{why}")
    a_R = result.reference.a_R
    for b in blocks:
        b["opened"] = b["a"] > REGIME["opening"] * a_R
        b["thin"] = b["lam"] < REGIME["thickness_fraction"]
    opened = [float(b["t"][np.argmax(b["opened"])]) for b in blocks if np.any(b["opened"])]
    if opened:
        widest = max(float(np.nanmax(b["a"])) for b in blocks)
        out.append(f"the wound opens to {widest:.3g} mm, more than {REGIME['opening']:g}x its "
                   f"recoiled radius a_R = {a_R:g} mm (from t = {min(opened):g} day): it does "
                   "not heal in this regime")
    thin = [float(b["t"][np.argmax(b["thin"])]) for b in blocks if np.any(b["thin"])]
    if thin:
        least = min(float(np.nanmin(b["lam"])) for b in blocks)
        out.append(f"the dermis thins to {least:.3g} of its thickness L0 (from t = "
                   f"{min(thin):g} day)")
    return out


def _regime_blocks(result: Result) -> list[dict[str, Array]]:
    """What :func:`regime_warnings` looks at, by block: the times [day], the elastic and
    growth stretches (3, rows, nodes), the wound radius a [mm] and the thickness fraction
    l / L0 = lambda (rows): of the outputs, and of every accepted step of the dense output."""
    blocks = []
    if result.times.size:
        f = result.fields
        blocks.append(_stretches(result.times, np.stack([f["gamma_r"], f["gamma_theta"],
                                                          f["gamma_z"]]), f["r"], f["R0"],
                                 result.series["axial_stretch"], result.series["wound_radius"]))
    if result.dense is not None:
        for piece, (ts, Y) in zip(result.dense.pieces, result.dense.states(), strict=True):
            n = piece.grid.n
            gamma = np.exp(Y[:, :3 * n].reshape(len(Y), 3, n)).transpose(1, 0, 2)
            with np.errstate(invalid="ignore"):
                r = np.sqrt(_current_radius_squared(piece.grid, Y))
            blocks.append(_stretches(ts, gamma, r, np.broadcast_to(piece.grid.R0, r.shape),
                                     Y[:, 3 * n + 1], Y[:, 3 * n]))
    return blocks


def _stretches(t: Array, gamma: Array, r: Array, R0: Array, lam: Array, a: Array
               ) -> dict[str, Array]:
    """A block of :func:`_regime_blocks`: the elastic stretches of F = A G (Eq 4: the
    hoop stretch r / (gamma_theta R0), the axial lambda / gamma_z, the radial one by
    incompressibility)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        a_t = r / (gamma[1] * R0)
        a_z = lam[:, None] / gamma[2]
        a_r = 1.0 / (a_t * a_z)
    return {"t": t, "elastic_stretch": np.stack([a_r, a_t, a_z]), "growth": gamma, "a": a,
            "lam": lam}


def _check_arguments(params: Any, protocol: Any, growth: Any, material: Any) -> None:
    """Types of simulate's model arguments, before any work (each refusal names it)."""
    check_parameters(params)
    if protocol is not None and not isinstance(protocol, Protocol):
        raise ParameterError(f"protocol = {protocol!r} must be a Protocol or None")
    if growth is not None and not isinstance(growth, GrowthLaw):
        raise ParameterError(f"growth = {growth!r} must be a GrowthLaw object or None")
    if material is not None and not isinstance(material, StrainEnergy):
        raise ParameterError(f"material = {material!r} must be a StrainEnergy object or None")


def check_options(params: Any, protocol: Any = None, *, rtol: Any = 1e-6, atol: Any = 1e-8,
                  nodes: Any = None, cluster: Any = DEFAULT_CLUSTER, growth: Any = None,
                  material: Any = None, progress: Any = None, method: Any = "radau",
                  backend: Any = "auto", resolution: Any = "adaptive",
                  time_limit: Any = DEFAULT_TIME_LIMIT, n_times: int = 0,
                  warn: Any = True) -> None:
    """Every check of :func:`simulate`'s options that needs no run, in one place (simulate
    and the batches of :mod:`morphowound.batch` call it before any work): types and ranges,
    the choices of method, backend and resolution, and the memory of ``n_times`` outputs.
    Raises :class:`~morphowound.ParameterError` naming the option."""
    _check_arguments(params, protocol, growth, material)
    if not isinstance(warn, bool):
        raise ParameterError(f"warn = {warn!r} must be True or False", name="warn", value=warn,
                             valid="True or False")
    SolverOptions(rtol=rtol, atol=atol, nodes=nodes, cluster=cluster, method=method,
                  backend=backend, resolution=resolution, time_limit=time_limit)
    if progress is not None and not _takes_two(progress):
        raise ParameterError(f"progress = {progress!r} must be None or a function "
                             "progress(t, until) of two floats [day]")
    _check_memory(int(n_times), starting_nodes(float(rtol)) if nodes is None else int(nodes),
                  str(resolution))


def _takes_two(fn: Any) -> bool:
    """Whether fn can be called with two positional arguments (as far as Python can tell)."""
    import inspect

    if not callable(fn):
        return False
    try:
        inspect.signature(fn).bind(0.0, 0.0)
    except TypeError:
        return False
    except ValueError:  # no signature (some builtins): trust it
        pass
    return True


def _check_memory(n_times: int, nodes: int, resolution: str) -> None:
    """Refuse a run whose output fields would exceed :data:`MEMORY_BUDGET`."""
    width = MAX_NODES if resolution == "adaptive" else nodes
    need = n_times * width * 9 * 8 * 2  # 9 fields, float64, and the states they come from
    if need > MEMORY_BUDGET:
        raise ParameterError(
            f"{n_times} output times would need about {need / 1024**3:.1f} GB of fields (the "
            f"budget is {MEMORY_BUDGET / 1024**3:g} GB); ask for fewer times")


def _check_supported(params: Parameters, segments: list[Segment],
                     material: StrainEnergy | None, growth: GrowthLaw | None) -> None:
    # a change of a parameter that only the parameters' own law reads cannot act on a law
    # passed to simulate unless that law has a field of the name
    own_m = set(law_fields(material_from_parameters(params)))
    own_g = set(law_fields(growth_from_parameters(params, 0.0))) - {"T_res"}
    for s in segments:
        names = {k for k, _ in s.values}
        for law, own, what in ((material, own_m, "material"), (growth, own_g, "growth law")):
            lost = (names & own) - set(law_fields(law)) if law is not None else set()
            if lost:
                raise ParameterError(
                    f"a ParameterChange of {', '.join(sorted(lost))} cannot act on the "
                    f"{what} {type(law).__name__} passed to simulate: it has no field of that "
                    f"name (its fields: {', '.join(law_fields(law)) or 'none'})")
        if (params.q == 0.0 and s.mechanics == "balance" and s.outer == "fixed"
                and (s.inner == "traction" or s.axial != "stretch")):
            raise ParameterError(
                "with q = 0 a held outer edge needs the wound edge and lambda held too "
                f"(segment [{s.t0:g}, {s.t1:g}] day)")


def _without_steady_state(seg: Segment) -> Segment:
    return replace(seg, steady_state=False, stop_at_steady_state=False)


def _failure_message(run: _SegmentRun, material: StrainEnergy) -> str:
    K = _K()
    n = run.grid.n
    u = run.y_end[: 3 * n]
    if run.status == K.ST_UNPHYSICAL:
        return _domain_message(run)
    edge = _law_domain_edge(run, material)
    if run.status == K.ST_LAW_DOMAIN and not edge:  # (the event's margin is LAW_EDGE)
        edge = (f"the elastic state reached the edge of the {type(material).__name__} law's "
                f"domain (margin {K.LAW_EDGE:g})")
    if edge:
        return f"the run failed at t = {run.t_end:.6g} day: {edge}"
    why = {K.ST_NONFINITE: "the right-hand side is not finite or Newton did not converge",
           K.ST_UNDERFLOW: "step size underflow",
           K.ST_MAXSTEPS: f"more than {MAX_STEPS} steps in one segment",
           K.ST_INCONSISTENT: "no consistent (a, lambda) for q = 0",
           ST_TIMEOUT: "it took longer than its time limit (time_limit, heal --time-limit)"
           }.get(run.status, "failed")
    return (f"the time integrator failed after t = {run.t_end:.6g} day ({why}; last state: "
            f"a = {run.y_end[3 * n]:.6g} mm, lambda = {run.y_end[3 * n + 1]:.6g}, max gamma_r = "
            f"{np.exp(u[:n]).max():.4g}); a finer grid (nodes, cluster) may resolve the growth "
            "layer at the wound edge")


def _law_domain_edge(run: _SegmentRun, material: StrainEnergy) -> str:
    """Why a run failed if the strain energy's domain did it (''otherwise): the margin
    ``material.domain`` > 0 at the last state, within 2 % of its value in the reference."""
    n, y, R0 = run.grid.n, run.y_end, run.grid.R0
    ln = y[: 3 * n].reshape(3, n)
    a, lam = y[3 * n], y[3 * n + 1]
    J = run.grid.Q @ (np.exp(ln.sum(axis=0)) * R0)
    with np.errstate(all="ignore"):
        at = np.sqrt(a * a + 2.0 * J / lam) / (np.exp(ln[1]) * R0)
        az = lam / np.exp(ln[2])
        margin = material.domain(1.0 / (at * az), at, az)
    if margin is None:
        return ""
    margin = np.broadcast_to(np.asarray(margin, dtype=float), R0.shape)
    i = int(np.nanargmin(margin)) if np.isfinite(margin).any() else 0
    if not (margin[i] < 0.02 or not np.isfinite(margin[i])):
        return ""
    return (f"the elastic state reached the edge of the {type(material).__name__} law's domain "
            f"at R0 = {R0[i]:.4g} mm (domain margin {margin[i]:.2g}; "
            f"{type(material).domain.__doc__ or 'see the law'}) and its stress is not defined "
            "beyond it")


def _domain_message(run: _SegmentRun) -> str:
    """Which stretch left the physical domain (kernels.STRETCH_LIMIT), where and when."""
    K = _K()
    n, y, limit = run.grid.n, run.y_end, K.STRETCH_LIMIT
    lam = y[3 * n + 1]
    state = f"a = {y[3 * n]:.6g} mm, lambda = {lam:.6g}"
    # the component nearest its bound (at the event: on it), by the kernels' margin
    j = int(np.argmin([K.margin(v, c, y.size, run.grid.A0) for c, v in enumerate(y)]))
    if j == 3 * n:
        what = (f"the wound opened to {limit:g} times its radius in the reference state "
                f"(a = {y[3 * n]:.4g} mm, A0 = {run.grid.A0:.4g} mm)")
    elif j == 3 * n + 1:
        what = (f"the dermis thinned to 1/{limit:g} of its thickness L0 (lambda = {lam:.3g})"
                if lam < 1.0 else
                f"the dermis thickened to {limit:g} times its thickness L0 (lambda = {lam:.3g})")
    else:
        k, i = divmod(j, n)
        ln_gamma = y[: 3 * n].reshape(3, n)
        name = ("gamma_r", "gamma_theta", "gamma_z")[k]
        what = (f"the growth stretch {name} = {math.exp(ln_gamma[k, i]):.3g} at R0 = "
                f"{run.grid.R0[i]:.4g} mm is beyond [1/{limit:g}, {limit:g}]")
    return (f"the state left the model's physical domain at t = {run.t_end:.6g} day: {what} "
            f"(state: {state}); the run stops there (docs/validity.md)")


def _unphysical_output(times: Array, s: dict[str, Array], f: dict[str, Array]) -> str | None:
    """The first output (of the ``times`` [day], series ``s`` and fields ``f`` of a run)
    that is not a physical state (non-finite, a <= 0, b <= a, l <= 0, det G <= 0), as a
    sentence; None if every output is physical.

    The kernels' events stop a run before any of these (kernels.STRETCH_LIMIT, the
    closure event); this check of the result itself holds for every backend and method.
    """
    if times.size == 0:
        return None
    a, b, thick = s["wound_radius"], s["outer_radius"], s["thickness"]
    det_g = f["gamma_r"] * f["gamma_theta"] * f["gamma_z"]
    with np.errstate(invalid="ignore"):
        finite = np.all([np.all(np.isfinite(v.reshape(len(a), -1)), axis=1) for v in (
            a, b, thick, f["r"], f["T_rr"], f["T_tt"], f["T_zz"], det_g)], axis=0)
        bad = ~finite | ~(a > 0) | ~(b > a) | ~(thick > 0) | ~np.all(det_g > 0, axis=1)
    if not np.any(bad):
        return None
    i = int(np.argmax(bad))
    why = ("a value is not finite" if not finite[i] else
           f"the annulus is inverted or vanishing (a = {a[i]:.6g} mm, b = {b[i]:.6g} mm)"
           if not (a[i] > 0 and b[i] > a[i]) else
           f"the thickness is {thick[i]:.6g} mm" if not thick[i] > 0 else "det G <= 0")
    return f"the output at t = {times[i]:.6g} day is not a physical state: {why}"


def _initial_state(setup: _Setup, grid: Grid, first: Segment) -> Array:
    """S1 (intact, then the cut recoils) or the recoiled equilibrium S2 (option ``start``)."""
    K = _K()
    ref = setup.reference
    n = grid.n
    y = np.zeros(3 * n + 2)
    if setup.params.start == "intact":
        y[3 * n], y[3 * n + 1] = ref.A, ref.lambda_1
        return y
    # the drag-free equilibrium with no growth or contraction (q = 0: both algebraic)
    y[3 * n], y[3 * n + 1] = ref.a_R, ref.lambda_2
    P = setup.P.copy()
    P[0, K.P_Q] = 0.0
    seg = Segment(0.0, 0.0, axial=first.axial, load=first.load)
    if not setup.ns["project_algebraic"](0.0, y, setup.model(seg, grid, P), np.zeros(2),
                                         np.zeros(K.N_COUNTERS, dtype=np.int64)):
        raise SolverError("no recoiled equilibrium (start = 'recoiled') found near "
                          f"a_R = {ref.a_R:g} mm, lambda_2 = {ref.lambda_2:g}")
    return y


def _evaluate(setup: _Setup, seg: Segment, grid: Grid, ts: Array, Y: Array
              ) -> tuple[Array, Array]:
    """Rates (B, 3N+2) and fields (B, 4, N): T_rr, r, T_tt - T_rr, T_zz - T_rr."""
    out = np.empty_like(Y)
    flds = np.empty((len(Y), 4, grid.n))
    setup.ns["evaluate"](np.ascontiguousarray(ts, dtype=float), np.ascontiguousarray(Y),
                         setup.model(seg, grid), out, flds)
    return out, flds


def _run_resolved(setup: _Setup, seg: Segment, grid: Grid, y0: Array, t_out: Array,
                  nodes: int, resolution: str, history: list[dict[str, Any]],
                  include_start: bool = False) -> tuple[_SegmentRun, Grid]:
    """Run a segment; refine from its start state while unresolved (adaptive)."""
    while True:
        run = _integrate(setup, seg, grid, y0, t_out, include_start)
        run.tail = _tail(setup, run)
        resolved = run.tail <= tail_tolerance(setup.rtol) and run.status >= 0
        # a state beyond the physical domain (or at the edge of the strain energy's) on a
        # resolved grid is final (a finer grid would say the same); on an unresolved one it
        # may be an artefact of the grid (a coarse edge layer overshoots), so the grid is
        # refined as for any failure
        left_resolved = (run.status in (_K().ST_UNPHYSICAL, _K().ST_LAW_DOMAIN)
                         and run.tail <= tail_tolerance(setup.rtol))
        late = _time.perf_counter() > setup.deadline
        if late and not (resolved or left_resolved or resolution == "fixed"
                         or grid.n >= MAX_NODES) and run.status >= 0:
            # out of time before the segment was resolved: the run fails by its time limit
            # (accepting the unresolved grid would report a success that depends on the
            # machine's speed)
            run.status = ST_TIMEOUT
        final = (resolution == "fixed" or resolved or left_resolved or grid.n >= MAX_NODES
                 or run.status == ST_TIMEOUT or late)
        history.append({"t0": seg.t0, "t1": seg.t1, "nodes": grid.n,
                        "cluster_mm": grid.cluster or grid.A0, "tail": run.tail,
                        "status": int(run.status), "accepted": final})
        if final:
            return run, grid
        layer = _edge_layer(run)
        eps = grid.cluster if grid.cluster is not None else grid.A0
        new = Grid(min(MAX_NODES, 2 * int(np.ceil(0.75 * grid.n))), grid.A0, grid.B0,
                   min(eps, layer / 3.0) if np.isfinite(layer) else eps / 3.0)
        y0 = _move(grid, new, y0)
        grid = new


def starting_nodes(rtol: float) -> int:
    """The default starting grid: 20 nodes at rtol >= 1e-6, 3.5 more per decade below.

    The tail falls by about a decade per 3.3 nodes (docs/numerics.md), so the grid
    then usually meets :func:`tail_tolerance` without a repeated segment.
    """
    extra = max(0, math.ceil(3.5 * math.log10(1e-6 / rtol) - 1e-9))
    return int(min(MAX_NODES, DEFAULT_NODES + extra))


def tail_tolerance(rtol: float) -> float:
    """The Chebyshev tail the adaptive resolution accepts: 10 rtol [-].

    The error in a from the grid is about 1e-2 of the tail on a grid clustered below
    the edge layer (docs/numerics.md), so the grid then adds about rtol / 10 mm to
    the time-integration error (0.3-0.65 rtol mm): space follows the tolerance.
    """
    return TAIL_PER_RTOL * rtol


def _move(old: Grid, new: Grid, y: Array) -> Array:
    """The state on another grid of the same or a smaller domain (spectral interpolation)."""
    u = y[: 3 * old.n].reshape(3, old.n)
    return np.concatenate([old.interpolate(u, new.R0).ravel(), y[3 * old.n:]])


def _tail(setup: _Setup, run: _SegmentRun) -> float:
    """Largest relative Chebyshev tail of ln gamma_r, ln gamma_theta and r [-]."""
    Y = np.vstack([run.states, run.y_end[None]])
    Y = Y[np.all(np.isfinite(Y), axis=1)]  # a failed run's end state may not be a state
    if Y.size == 0:
        return math.inf
    grid = run.grid
    n = grid.n
    r2 = _current_radius_squared(grid, Y)
    if not (np.all(np.isfinite(r2)) and np.all(r2 > 0.0)):
        return math.inf
    return grid.coefficient_tail(np.concatenate([Y[:, :2 * n].reshape(-1, n), np.sqrt(r2)]))


def _current_radius_squared(grid: Grid, Y: Array) -> Array:
    """r^2 [mm^2] at the nodes of states Y (rows) from the kinematics alone (Eq 4):
    r^2 = a^2 + (2 / lambda) int_A0^R0 det G R dR."""
    n = grid.n
    g = np.exp(Y[:, :n] + Y[:, n:2 * n] + Y[:, 2 * n:3 * n])
    with np.errstate(invalid="ignore", over="ignore"):
        return Y[:, 3 * n, None] ** 2 + 2.0 * grid.cumulative(g * grid.R0) / Y[:, 3 * n + 1,
                                                                                 None]


def _edge_layer(run: _SegmentRun) -> float:
    """Distance in R0 of the fields' nearest singularity from the edge [mm] (model §17).

    delta = a^2 lambda / (2 A0 det G(A0)), minimised over the segment's states.
    """
    n = run.grid.n
    Y = np.vstack([run.states, run.y_end[None]])
    det_g = np.exp(Y[:, 0] + Y[:, n] + Y[:, 2 * n])
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return float(np.nanmin(Y[:, 3 * n] ** 2 * Y[:, 3 * n + 1] / (2 * run.grid.A0 * det_g)))


def _integrate(setup: _Setup, seg: Segment, grid: Grid, y0: Array, t_out: Array,
               include_start: bool = False) -> _SegmentRun:
    """The segment from y0 at seg.t0; outputs at the t_out in (t0, t1] ([t0, t1] with
    ``include_start``) with their fields."""
    if setup.method == "bdf":
        return _integrate_bdf(setup, seg, grid, y0, t_out, include_start)
    K = _K()
    after = (t_out >= seg.t0) if include_start else (t_out > seg.t0)
    sel = np.ascontiguousarray(t_out[after & (t_out <= seg.t1)])
    n = y0.size
    outs = np.empty((sel.size, n))
    fields = np.empty((sel.size, 4, grid.n))
    mem = np.zeros(K.N_MEM)
    mem[K.M_MONITOR_T] = np.nan
    mem[K.M_H] = min(1e-3, seg.t1 - seg.t0)
    Jf, Zp, f = np.zeros((n, 2)), np.zeros((3, n)), np.zeros(n)
    counters = np.zeros(K.N_COUNTERS, dtype=np.int64)
    mass = seg.mass(setup.params.q)
    chunk = setup.until / PROGRESS_CHUNKS
    t, y, iw = float(seg.t0), y0.astype(float).copy(), 0
    radau = setup.ns["radau"]
    model = setup.model(seg, grid)
    status = K.ST_CHUNK
    tol = _tolerances(setup, n, seg)
    steps = np.empty((DENSE_ROWS if setup.dense else 0, 2 + 4 * n))  # the dense output
    # (non-finite values fail a step; on the interpreted backend NumPy would also warn)
    with np.errstate(all="ignore"):
        if np.any(mass == 0.0) and not setup.ns["project_algebraic"](
                t, y, model, mass, counters):
            status = K.ST_INCONSISTENT  # no consistent (a, lambda) for q = 0
    if status == K.ST_CHUNK and seg.t1 - seg.t0 <= MIN_SPAN:
        # a sliver of a segment (e.g. until = 1e-300): the state cannot change measurably
        # (|dy/dt| MIN_SPAN < atol), and a Radau step that short would divide by ~0
        return _SegmentRun(grid, seg, sel.copy(), np.repeat(y[None], sel.size, axis=0),
                           float(seg.t1), y.copy(), K.ST_END, math.nan,
                           steps=_constant_step(float(seg.t0), float(seg.t1), y)
                           if setup.dense else None)
    while status == K.ST_CHUNK:
        # chunks only to report progress (every 1/100 of the run, and every STEP_CHUNK
        # steps, so that a long piece reports in wall-clock time and Ctrl-C acts at once):
        # they change no step (kernels.radau resumes exactly where it stopped)
        chunked = setup.progress is not None
        t_stop = float(seg.t1 if not chunked else min(
            seg.t1, (math.floor(t / chunk + 1e-9) + 1) * chunk))
        done = int(counters[K.C_NSTEPS] + counters[K.C_NREJECTED])
        # (the deadline's chunk shrinks with the cost of a step, ~ n^2, to stay ~ 0.1 s)
        step = STEP_CHUNK if chunked else max(STEP_CHUNK, int(
            DEADLINE_CHUNK * (DEFAULT_NODES / grid.n) ** 2))  # both resume exactly
        budget = min(MAX_STEPS, done + step) if math.isfinite(setup.deadline) or chunked \
            else MAX_STEPS
        with np.errstate(all="ignore"):
            t, y, status, iw = radau(model, y, (t, float(seg.t1), t_stop),
                                     (mass, setup.rtol, tol, budget),
                                     (mem, Jf, Zp, f, counters),
                                     (sel, outs, fields, iw, steps))
        if status == K.ST_MAXSTEPS and budget < MAX_STEPS:
            status = K.ST_CHUNK
        if setup.dense and counters[K.C_NSTEPS] >= steps.shape[0]:  # the record is full
            steps = np.concatenate([steps, np.empty_like(steps)])
        if status == K.ST_CHUNK and _time.perf_counter() > setup.deadline:
            status = ST_TIMEOUT
        if setup.progress is not None:
            setup.progress(float(t), setup.until)
        if status != K.ST_CHUNK:
            break
    for key, value in zip(("nfev", "ncalls", "njev", "nsteps", "nrejected"), counters,
                          strict=True):
        setup.stats[key] += int(value)
    return _SegmentRun(grid, seg, sel[:iw].copy(), outs[:iw].copy(), float(t), y.copy(),
                       int(status), float(mem[K.M_MONITOR_T]), fields=fields[:iw].copy(),
                       steps=steps[:counters[K.C_NSTEPS]].copy() if setup.dense else None)


def _constant_step(t0: float, t1: float, y: Array) -> Array:
    """A record of one step on which the state is ``y`` throughout (a sliver of a segment)."""
    row = np.zeros((1, 2 + 4 * y.size))
    row[0, :2] = t0, max(t1 - t0, MIN_SPAN)
    row[0, 2:2 + y.size] = y
    return row


def _tolerances(setup: _Setup, n: int, seg: Segment) -> Array:
    """Rows atol_i, rtol_i and the weights of the error norm of the n state components.

    The norm is the RMS over the components that evolve in the segment: ln gamma
    where growth acts, a where the edge moves, lambda where the axial stretch is free.
    Components held constant have no error; counting them (e.g. the 3N ln gamma
    before growth starts) would only dilute the error of the others.
    """
    tol = np.empty((3, n))
    tol[0] = setup.atol
    tol[1] = setup.rtol
    active = np.ones(n, dtype=bool)
    active[: n - 2] = seg.growth
    active[n - 2] = seg.mechanics == "balance" and seg.inner != "fixed"
    active[n - 1] = seg.mechanics == "balance" and seg.axial != "stretch"
    if not np.any(active):
        active[:] = True
    tol[2] = active / np.count_nonzero(active)
    return tol


def _integrate_bdf(setup: _Setup, seg: Segment, grid: Grid, y0: Array, t_out: Array,
                   include_start: bool = False) -> _SegmentRun:
    """The segment with SciPy's BDF on the same right-hand side (an independent check)."""
    from scipy.integrate import solve_ivp  # imported here: the CLI starts without SciPy

    K = _K()
    n = y0.size
    after = (t_out >= seg.t0) if include_start else (t_out > seg.t0)
    sel = t_out[after & (t_out <= seg.t1)]
    counters = np.zeros(K.N_COUNTERS, dtype=np.int64)
    reached = [seg.t0]
    model = setup.model(seg, grid)
    P = model[0]

    def fun(t: float, y: Array) -> Array:
        if setup.progress is not None and t > reached[0]:
            reached[0] = t
            setup.progress(float(t), setup.until)
        return setup.ns["call"](np.array([t]), y[None].copy(), model, counters)[0]

    def jac(t: float, y: Array) -> Array:
        jm = np.zeros((n, n))
        Jf = np.zeros((n, 2))
        setup.ns["fast_jacobian"](t, y.copy(), model, Jf, counters)
        jm[:, -2:] = Jf
        return jm

    def closed(t: float, y: Array) -> float:
        return float(y[n - 2] - P[0, K.P_A_CLOSED])

    def steady(t: float, y: Array) -> float:
        return float(K.growth_speed(y, fun(t, y)) - P[0, K.P_SS])

    def domain(t: float, y: Array) -> float:  # the kernels' physical domain: > 0 inside
        return float(K.domain_margin(np.ascontiguousarray(y, dtype=float), grid.A0))

    for event in (closed, domain):
        event.terminal = True  # type: ignore[attr-defined]
        event.direction = -1  # type: ignore[attr-defined]
    steady.terminal = seg.stop_at_steady_state  # type: ignore[attr-defined]
    steady.direction = -1  # type: ignore[attr-defined]
    events = [closed, domain, steady] if seg.steady_state else [closed, domain]
    # SciPy's BDF starts from D = np.empty(...) and computes D[order + 2] = d - D[order + 1]
    # before that row is written: a NaN in the garbage warns (and nothing else; see e.g.
    # open-atmos/PySDM#293), depending on what the memory held before. Folded states are
    # caught below from the solution itself.
    try:
        with np.errstate(invalid="ignore"):
            sol = solve_ivp(fun, (seg.t0, seg.t1), y0, method="BDF",
                            t_eval=np.union1d(sel, [seg.t1]), rtol=setup.rtol, atol=setup.atol,
                            jac=jac, events=events, first_step=min(1e-3, seg.t1 - seg.t0))
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):
        # SciPy's BDF factors a Jacobian with non-finite entries (a state far outside the
        # model) with lu_factor's finiteness check: that is a failed step, not a crash.
        # solve_ivp keeps no partial solution, so the segment fails from its start.
        return _SegmentRun(grid, seg, sel[:0].copy(), np.zeros((0, n)), float(seg.t0),
                           y0.astype(float).copy(), K.ST_NONFINITE, math.nan)
    setup.stats["nfev"] += sol.nfev
    setup.stats["njev"] += sol.njev
    # (when the integration fails, solve_ivp leaves its outputs as lists of pieces)
    t_sol, y_sol = sol.t, sol.y
    if not isinstance(y_sol, np.ndarray):
        t_sol = np.hstack(t_sol) if len(t_sol) else np.zeros(0)
        y_sol = np.hstack(y_sol) if len(y_sol) else np.zeros((n, 0))
    good = np.all(np.isfinite(y_sol), axis=0)
    keep = np.isin(t_sol, sel) & good
    steady_time = math.nan
    # (solve_ivp leaves t_events as lists when the integration fails: len, not .size)
    if seg.steady_state and len(sol.t_events[2]):
        steady_time = float(sol.t_events[2][0])
    elif seg.steady_state and steady(seg.t0, y0) < 0:
        steady_time = seg.t0
    status, t_end, y_end = K.ST_END, seg.t1, y_sol[:, -1] if y_sol.size else y0
    if sol.status == -1 or not np.all(good):
        status = K.ST_NONFINITE
        t_end = float(t_sol[good][-1]) if np.any(good) else seg.t0
        y_end = y_sol[:, good][:, -1] if np.any(good) else y0
    elif sol.status == 1 and len(sol.t_events[0]):
        status, t_end, y_end = K.ST_CLOSED, float(sol.t_events[0][0]), sol.y_events[0][0]
    elif sol.status == 1 and len(sol.t_events[1]):
        status, t_end, y_end = K.ST_UNPHYSICAL, float(sol.t_events[1][0]), sol.y_events[1][0]
    elif sol.status == 1:
        status, t_end, y_end = K.ST_STEADY, steady_time, sol.y_events[2][0]
    return _SegmentRun(grid, seg, t_sol[keep].copy(), y_sol.T[keep].copy(), t_end,
                       np.array(y_end, dtype=float), status, steady_time)


def _cut(setup: _Setup, seg: Segment, grid: Grid, y: Array) -> tuple[Grid, Array]:
    """Rewounding at t = seg.t0 (docs/model.md §10-§11, option rewound): remove the
    material with current radius below the cut radius; the new edge is where the cut is.
    Returns the new grid and state."""
    radius = float(seg.cut)  # type: ignore[arg-type]
    n = grid.n
    a = float(y[3 * n])
    _, flds = _evaluate(setup, seg, grid, np.array([seg.t0]), y[None])
    r = flds[0, 1]
    b = float(r[-1])
    if not radius < b:
        raise ParameterError(
            f"Cut radius = {radius:g} mm at t = {seg.t0:g} day lies outside the tissue: "
            f"its current radii are {a:.6g} to {b:.6g} mm", name="Cut.radius", value=radius,
            valid=f"below the outer radius {b:.6g} mm at t = {seg.t0:g} day")
    if a >= radius:  # no dermis inside the cut: the cut frees the edge only
        return grid, y
    from scipy.optimize import brentq

    R_cut = brentq(lambda s: float(grid.interpolate(r, np.array([s]))[0]) - radius,
                   grid.A0, grid.B0, xtol=1e-14, rtol=1e-15)
    new = Grid(grid.n, R_cut, grid.B0, grid.cluster)
    y_new = _move(grid, new, y)
    y_new[3 * n] = radius
    return new, y_new


def _build_result(setup: _Setup, runs: list[_SegmentRun],
                  initial: tuple[Grid, Segment, Array] | None, status: Status, message: str,
                  steady_time: float, history: list[dict[str, Any]], segments: list[Segment],
                  protocol: Protocol | None) -> Result:
    """Every output variable, evaluated from the states at the output times."""
    blocks = [(r.grid, r.segment, r.times, r.states, r.fields) for r in runs if r.times.size]
    if initial is not None:
        g0, s0, y0 = initial
        blocks.insert(0, (g0, s0, np.zeros(1), y0[None], None))
    times, series, fields, grids = _observables(setup, blocks)
    solver = {"method": setup.method, "backend": setup.backend, "rtol": setup.rtol,
              "atol": setup.atol, "nodes": max((r.grid.n for r in runs), default=0),
              "resolution": history, "grids": grids,
              "laws": {"material": dict(describe_law(setup.material),
                                        chosen_by="simulate(material=...)"
                                        if setup.user_material else "parameters"),
                       "growth": dict(describe_law(setup.law),
                                      chosen_by="simulate(growth=...)"
                                      if setup.user_law else "parameters"),
                       "contraction": dict(describe_law(
                           contraction_from_parameters(setup.params)), chosen_by="parameters"),
                       "by_segment": [{"t0": s.t0, **{k: describe_law(v) for k, v in zip(
                           ("material", "growth"), setup.laws(s), strict=True)}}
                           for s in segments if s.values]}}
    dense = None
    if setup.dense and runs and all(r.steps is not None for r in runs):
        # (runs[i] ran segments[i]: the loop of simulate stops at the first that ends)
        pieces = [_Piece(r.grid, r.segment, r.steps, float(r.segment.t0), float(r.t_end), i)
                  for i, r in enumerate(runs) if r.steps is not None and r.steps.size]
        if initial is not None:  # the state at t = 0 before the first segment maps it
            g0, s0, y0 = initial
            pieces.insert(0, _Piece(g0, s0, _constant_step(0.0, 0.0, y0), 0.0, 0.0, 0))
        dense = DenseSolution(setup, pieces) if pieces else None
    return Result(times=times, series=series, fields=fields, status=status, message=message,
                  params=setup.params, reference=setup.reference,
                  protocol=(protocol or Protocol()).resolved(setup.params),
                  stats=dict(setup.stats), solver=solver,
                  segments=[_describe(s) for s in segments], steady_state_time=steady_time,
                  dense=dense)


Block = tuple[Grid, Segment, Array, Array, "Array | None"]


def _observables(setup: _Setup, blocks: list[Block]
                 ) -> tuple[Array, dict[str, Array], dict[str, Array], list[dict[str, Any]]]:
    """The times, series, fields (on one node axis: the finest grid's) and the grids'
    rows of blocks of states (grid, segment, times, states, fields or None)."""
    K = _K()
    width = max((b[0].n for b in blocks), default=1)
    fld: dict[str, list[Array]] = {k: [] for k in FIELD_NAMES}
    ser: dict[str, list[Array]] = {k: [] for k in SERIES_NAMES}
    ref = setup.reference
    L0 = ref.L0
    v0 = np.pi * L0 * (ref.B0**2 - ref.A0**2)  # G = I at t = 0
    grids: list[dict[str, Any]] = []
    row = 0
    # the fields of every block (on its segment), then the series of consecutive blocks on
    # one grid together
    groups: list[tuple[Grid, list[Array], list[Array], list[Array]]] = []
    for grid, seg, ts, Y, f4 in blocks:
        if grid.n < width:  # one node axis for the run: earlier, coarser outputs move up
            finer = Grid(width, grid.A0, grid.B0, grid.cluster)
            Y = np.array([_move(grid, finer, y) for y in Y])
            grid = finer
            f4 = None
        grids.append({"rows": [row, row + len(ts)], "nodes": grid.n, "A0": grid.A0,
                      "B0": grid.B0, "cluster_mm": grid.cluster})
        row += len(ts)
        if f4 is None:  # the integrator did not evaluate them (BDF, moved, initial state)
            _, f4 = _evaluate(setup, seg, grid, ts, Y)
        a = Y[:, 3 * grid.n]
        f = setup.constants(seg)[0, K.P_F]
        h = seg.contraction[0] + seg.contraction[1] * ts
        contraction = f * h * a if seg.inner == "traction" else np.full(len(ts), np.nan)
        if not groups or groups[-1][0] != grid:
            groups.append((grid, [], [], []))
        groups[-1][1].append(Y)
        groups[-1][2].append(f4)
        groups[-1][3].append(contraction)
    for grid, Ys, f4s, contractions in groups:
        Y = np.concatenate(Ys) if len(Ys) > 1 else Ys[0]
        f4 = np.concatenate(f4s) if len(f4s) > 1 else f4s[0]
        rows, n = len(Y), grid.n
        gamma = np.exp(Y[:, : 3 * n].reshape(rows, 3, n))
        a, lam = Y[:, 3 * n], Y[:, 3 * n + 1]
        t_rr = f4[:, 0]

        def put(name: str, v: Array) -> None:
            fld[name].append(np.ascontiguousarray(v))

        put("R0", np.broadcast_to(grid.R0, (rows, n)))
        put("r", f4[:, 1])
        put("gamma_r", gamma[:, 0])
        put("gamma_theta", gamma[:, 1])
        put("gamma_z", gamma[:, 2])
        put("T_rr", t_rr)
        put("T_tt", t_rr + f4[:, 2])
        put("T_zz", t_rr + f4[:, 3])
        gR = gamma[:, 0] * gamma[:, 1] * gamma[:, 2] * grid.R0
        area = 0.5 * (grid.B0**2 - grid.A0**2)
        ser["wound_radius"].append(a)
        ser["outer_radius"].append(f4[:, 1, -1])
        ser["axial_stretch"].append(lam)
        ser["thickness"].append(lam * L0)
        ser["contraction_stress"].append(np.concatenate(contractions))
        ser["inner_traction"].append(t_rr[:, 0])
        ser["outer_traction"].append(t_rr[:, -1])
        ser["axial_load"].append(2 * np.pi / lam * grid.integral(gR * (t_rr + f4[:, 3])))
        volume = 2 * np.pi * L0 * grid.integral(gR)
        ser["tissue_volume"].append(volume)
        ser["net_volume_change"].append(volume - v0)
        means = grid.integral(gamma * grid.R0) / area  # (rows, 3)
        for i, name in enumerate(("mean_gamma_r", "mean_gamma_theta", "mean_gamma_z")):
            ser[name].append(means[:, i])
    times = (np.concatenate([b[2] for b in blocks]) if blocks else np.zeros(0))
    fields = {k: np.concatenate(v) if v else np.zeros((0, 0)) for k, v in fld.items()}
    series = {k: np.concatenate(v) if v else np.zeros(0) for k, v in ser.items()}
    return times, series, fields, grids


def open_run(path: str | os.PathLike[str]) -> Result:
    """Reopen a saved run (:meth:`Result.to_netcdf`, ``morphowound heal --out``) as the
    :class:`~morphowound.result.Result` that was saved: its times [day], series and
    fields, status, message, parameters, reference state, protocol, statistics, solver
    record (with the grids :meth:`~morphowound.result.Result.fields_at` interpolates on),
    segments, warnings, steady-state and end times [day], history, and its dense output
    (:meth:`~morphowound.result.Result.sol` at any time of the run) when the file holds
    it (every run of the built-in laws saved by this version).

    The file is checked first (:func:`~morphowound.result.read_result_dataset`); a
    ParameterError names the file and what is wrong with it.
    """
    ds = read_result_dataset(path)
    result = run_from_dataset(ds, path)
    if DENSE_VARIABLE not in ds.variables or "dense" not in ds.attrs:
        return result
    try:
        meta = json.loads(ds.attrs["dense"])
        rows = np.asarray(ds[DENSE_VARIABLE].values, dtype=float)
        dense = DenseSolution.from_record(result, rows, meta)
    except (ParameterError, KeyError, TypeError, ValueError, IndexError) as exc:
        raise ParameterError(f"{path}: the run's dense output does not read back "
                             f"({type(exc).__name__}: {exc})") from None
    return replace(result, dense=dense)


def radau_dense_states(steps: Array, ts: Array) -> Array:
    """:func:`morphowound.radau.dense_states` (imported on use: it imports numba)."""
    from .radau import dense_states

    return dense_states(steps, ts)


@dataclass(frozen=True)
class _Piece:
    """A stretch of a run on one grid and segment, from t0 to t1 [day], with its steps."""

    grid: Grid
    segment: Segment
    steps: Array  # radau's record of the accepted steps (radau.dense_states)
    t0: float
    t1: float
    index: int  # of the segment in the run's compiled protocol


class DenseSolution:
    """A run's solution at any time within it, from the integrator's own interpolant.

    Every accepted Radau IIA step of the run is kept with its collocation polynomial
    (degree 3, the method's continuous extension, of the step's order 3 in time between
    the nodes); a state at time t is that of the step holding t, on the step's grid and
    segment, and the series and fields are evaluated from it exactly as an output at t
    would be (the same kernel and code). At a protocol switch the state is the left
    limit, as an output there is. Made by :func:`simulate` (``Result.dense``) and used by
    :meth:`Result.sol` and :meth:`Result.fields_at`; not made for ``method="bdf"``.
    """

    def __init__(self, setup: _Setup, pieces: list[_Piece]) -> None:
        self._setup: _Setup | None = setup
        self._rebuild: tuple[Any, ...] = ()
        self.pieces = pieces

    @property
    def span(self) -> tuple[float, float]:
        """The times the solution covers: from the first step to the run's end [day]."""
        return self.pieces[0].t0, self.pieces[-1].t1

    def states(self) -> list[tuple[Array, Array]]:
        """The accepted states of every piece: (times [day], states), the step starts and
        the piece's end (what the regime check looks at)."""
        out = []
        for p in self.pieces:
            n = (p.steps.shape[1] - 2) // 4
            end = radau_dense_states(p.steps[-1:], np.array([p.t1]))
            out.append((np.append(p.steps[:, 0], p.t1),
                        np.vstack([p.steps[:, 2:2 + n], end])))
        return out

    def __call__(self, times: Array) -> tuple[Array, dict[str, Array], dict[str, Array],
                                               list[dict[str, Any]]]:
        """(times, series, fields, grids) at increasing ``times`` [day] inside :attr:`span`
        (as a run's outputs: see ``_observables``)."""
        ends = np.array([p.t1 for p in self.pieces])
        which = np.searchsorted(ends, times, side="left").clip(0, len(self.pieces) - 1)
        blocks: list[Block] = []
        for i in np.unique(which):
            p = self.pieces[int(i)]
            ts = np.ascontiguousarray(times[which == i])
            blocks.append((p.grid, p.segment, ts, radau_dense_states(p.steps, ts), None))
        return _observables(self.setup, blocks)

    @property
    def setup(self) -> _Setup:
        if self._setup is None:  # unpickled: the kernels are bound again in this process
            self._setup = _setup(*self._rebuild)
        return self._setup

    def record(self) -> tuple[Array, dict[str, Any]] | None:
        """The steps of every piece as one array (rows; NaN-padded to the widest state)
        and what :meth:`from_record` needs besides (JSON values); None when the laws were
        passed to simulate (a file cannot rebuild them)."""
        s = self.setup
        if s.user_material or s.user_law:
            return None
        width = max(p.steps.shape[1] for p in self.pieces)
        rows = np.full((sum(len(p.steps) for p in self.pieces), width), np.nan)
        meta: dict[str, Any] = {"until": s.until, "backend": s.backend, "rtol": s.rtol,
                                "atol": s.atol, "pieces": []}
        at = 0
        for p in self.pieces:
            rows[at:at + len(p.steps), :p.steps.shape[1]] = p.steps
            meta["pieces"].append({"rows": [at, at + len(p.steps)], "columns": p.steps.shape[1],
                                   "t0": p.t0, "t1": p.t1, "segment": p.index,
                                   "grid": {"nodes": p.grid.n, "A0": p.grid.A0,
                                            "B0": p.grid.B0, "cluster_mm": p.grid.cluster}})
            at += len(p.steps)
        return rows, meta

    @classmethod
    def from_record(cls, result: Result, rows: Array, meta: dict[str, Any]) -> DenseSolution:
        """The dense output of a reopened run from :meth:`record`'s array and values (the
        segments compiled again from the run's parameters and protocol)."""
        segments = compile_protocol(result.params, result.protocol, float(meta["until"]))
        pieces = []
        for d in meta["pieces"]:
            g = d["grid"]
            steps = np.ascontiguousarray(rows[d["rows"][0]:d["rows"][1], :d["columns"]])
            pieces.append(_Piece(Grid(int(g["nodes"]), g["A0"], g["B0"], g["cluster_mm"]),
                                 segments[int(d["segment"])], steps, float(d["t0"]),
                                 float(d["t1"]), int(d["segment"])))
        dense = cls.__new__(cls)
        dense.__setstate__({"pieces": pieces, "_setup": None, "_rebuild": (
            result.params, None, None, meta["backend"], "radau", float(meta["rtol"]),
            float(meta["atol"]), float(meta["until"]), None)})
        return dense

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def __getstate__(self) -> dict[str, Any]:
        s = self.setup
        rebuild = (s.params, s.material if s.user_material else None,
                   s.law if s.user_law else None, s.backend, s.method, s.rtol, s.atol,
                   s.until, None)
        return {"pieces": self.pieces, "_rebuild": rebuild, "_setup": None}


@lru_cache(maxsize=256)
def _description(seg: Segment) -> dict[str, Any]:
    return seg.describe()  # dataclasses.asdict: ~70 us a segment


def _describe(seg: Segment) -> dict[str, Any]:
    """seg.describe(), memoised (segments are frozen); a fresh copy for every result."""
    try:
        d = _description(seg)
    except TypeError:  # a value that does not hash
        return seg.describe()
    return {k: (list(v) if isinstance(v, list) else dict(v) if isinstance(v, dict) else v)
            for k, v in d.items()}
