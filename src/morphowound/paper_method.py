r"""The paper's own numerical method (Sec 3.1), as an independent second solver.

Bowden et al. (2016) store every field as a function of the material radius
:math:`R_0` on a uniform mesh of spacing ``dx = 0.1`` mm, update the growth
(Eqs 29e-29g) by forward Euler with ``dt = 0.05`` days, and at every time
level solve the boundary value problem of Eqs 29a, 29b and 30a for
:math:`(r, T_{rr}, I)` with the wound radius :math:`a` and the axial stretch
:math:`\lambda` as unknown parameters (MATLAB ``bvp4c``; here
:func:`scipy.integrate.solve_bvp`, the same kind of collocation method).

**This solver is slow and only first order in ``dt``.** It exists to verify
the production solver and as the benchmark baseline, not for production runs.

Equations (docs/model.md §3), with :math:`g = \gamma_r\gamma_\theta\gamma_z`:

.. math::

   \partial_{R_0} r = \frac{g R_0}{\lambda r}, \qquad
   \partial_{R_0} T_{rr} = \frac{g R_0}{\lambda r}
       \Big[\frac{T_{\theta\theta}-T_{rr}}{r} + q\,\partial_t r\Big], \qquad
   \partial_{R_0} I = g\,T_{zz} R_0,

with :math:`r(A_0) = a`, :math:`T_{rr}(A_0) = f a \mathcal H(t)` (Eqs 27-28),
:math:`T_{rr}(B_0) = T_{res}`, :math:`I(A_0) = 0` and
:math:`I(B_0) = \lambda N_z/(2\pi)` (Eq 30b as corrected, docs/model.md §13;
``paper_eq30b=True`` uses the printed :math:`N_z/(2\pi)`).

Order of operations in one step :math:`t^n \to t^{n+1} = t^n + dt`:

1. the stress at :math:`t^n` is known on the mesh (from the BVP at
   :math:`t^n`, or the initial state);
2. forward Euler for the growth (Eq 24):
   :math:`\gamma_i^{n+1} = \gamma_i^n (1 + \Delta t_g\,\kappa_i(T^n))`, where
   :math:`\Delta t_g` is the part of :math:`[t^n, t^{n+1}]` after the growth
   onset (``dt`` once growth is on, 0 before);
3. the BVP at :math:`t^{n+1}` with :math:`\gamma^{n+1}`,
   :math:`\mathcal H(t^{n+1})`, and the drag by the backward difference
   :math:`\partial_t r \approx (r^{n+1}(R_0) - r^n(R_0))/dt`, with
   :math:`r^n` the previous BVP solution (its collocation interpolant)
   evaluated at the same :math:`R_0`. The drag is thus implicit (backward
   Euler) in :math:`(a, \lambda)` and the growth explicit.

Between mesh nodes the growth fields are interpolated by cubic splines so that
the BVP right-hand side is smooth; ``solve_bvp`` starts every step from the
uniform mesh (previous solution as initial guess) and inserts nodes until its
collocation residual is below ``bvp_tol``, far below the O(dt) error.

Accuracy at the defaults (k = 0.2, m = n = 0.1), a(25) [mm]: 1.51052 / 1.51020 /
1.51004 for dt = 0.1 / 0.05 / 0.025 (first order, ~1.6e-4 mm at dt = 0.05);
1.50781 / 1.51020 / 1.51052 for dx = 0.2 / 0.1 / 0.05 (the spline representation
of the growth between nodes, ~3e-4 mm at dx = 0.1); ``bvp_tol = 1e-10`` changes
it by < 1e-8. At the intact start the state S1 is not in axial equilibrium when
``axial = "spring"`` (docs/model.md §13); the first step relaxes it with the drag.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_bvp
from scipy.interpolate import CubicSpline

from .contraction import ContractionLaw, contraction_from_parameters
from .errors import ParameterError, SolverError
from .growth import GrowthLaw, growth_from_parameters
from .materials import StrainEnergy, material_from_parameters
from .parameters import Parameters
from .reference_state import solve_reference_state

__all__ = ["PaperSolution", "simulate_paper"]

Array = npt.NDArray[np.float64]
RadiusFunction = Callable[[Array], Array]

_MAX_NODES = 200_000
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class PaperSolution:
    """Output of :func:`simulate_paper`, sampled at the output times.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Output times [day].
    wound_radius : ndarray, shape (T,)
        Wound radius a(t) = r(A0, t) [mm] (Eq 29i).
    outer_radius : ndarray, shape (T,)
        Outer radius b(t) = r(B0, t) [mm].
    axial_stretch : ndarray, shape (T,)
        Axial stretch lambda(t) relative to the stress-free state S0 [-].
    R0 : ndarray, shape (N,)
        The fixed uniform material mesh on [A0, B0] [mm].
    gamma : ndarray, shape (T, 3, N)
        Growth stretches (gamma_r, gamma_theta, gamma_z) on the mesh [-].
    r : ndarray, shape (T, N)
        Current radius r(R0, t) [mm].
    T_rr, T_tt, T_zz : ndarray, shape (T, N)
        Cauchy stresses T_rr, T_thth, T_zz [MPa] (Eqs 29b-29d).
    axial_integral : ndarray, shape (T, N)
        I(R0, t) = int_{A0}^{R0} g T_zz R dR [MPa mm^2 = N] (Eq 30a).
    nsteps : int
        Number of time steps taken.
    nbvp_nodes_max : int
        Largest number of mesh nodes ``solve_bvp`` used in any step.
    paper_eq30b : bool
        Whether the printed Eq 30b, I(B0) = N_z/(2 pi), was used.
    """

    t: Array
    wound_radius: Array
    outer_radius: Array
    axial_stretch: Array
    R0: Array
    gamma: Array
    r: Array
    T_rr: Array
    T_tt: Array
    T_zz: Array
    axial_integral: Array
    nsteps: int
    nbvp_nodes_max: int
    paper_eq30b: bool


@dataclass(frozen=True)
class _Model:
    """Constants of one run, from the parameters and the reference state."""

    material: StrainEnergy
    growth: GrowthLaw
    T_res: float
    A0: float
    B0: float
    lambda_1: float
    lambda_2: float
    a_R: float
    stretch: float
    f: float
    contraction: ContractionLaw  # H(t) of Eq 27 (Eq 28 by default)
    q: float
    onset: float
    axial: str
    eta: float
    paper_eq30b: bool

    @classmethod
    def from_parameters(cls, p: Parameters, paper_eq30b: bool) -> _Model:
        ref = solve_reference_state(p)
        return cls(
            material=material_from_parameters(p), growth=growth_from_parameters(p, ref.T_res),
            T_res=ref.T_res, A0=ref.A0, B0=ref.B0,
            lambda_1=ref.lambda_1, lambda_2=ref.lambda_2, a_R=ref.a_R, stretch=ref.stretch,
            f=p.f, contraction=contraction_from_parameters(p), q=p.q,
            onset=p.growth_onset_time, axial=p.axial, eta=p.eta, paper_eq30b=paper_eq30b,
        )


@dataclass(frozen=True)
class _State:
    """The solution at one time level: growth on the mesh and the BVP solution."""

    t: float
    gamma: Array  # (3, N)
    a: float
    lam: float
    y: Array  # (3, N): r, T_rr, I on the mesh
    radius: RadiusFunction  # r(R0) between the nodes, for the drag difference


def _axial_load(model: _Model, lam: float) -> float:
    """Applied axial load N_z [N] for the option ``axial`` (Eq 29j, docs/model.md §8)."""
    if model.axial == "spring":
        return model.eta * (1.0 - lam)
    if model.axial == "spring_intact":
        return model.eta * (1.0 - lam / model.lambda_1)
    return 0.0


def _axial_target(model: _Model, lam: float) -> float:
    """I(B0) [N]: lambda N_z / (2 pi) (corrected Eq 30b) or N_z / (2 pi) (printed)."""
    nz = _axial_load(model, lam) / _TWO_PI
    return nz if model.paper_eq30b else lam * nz


def _stress_differences(
    model: _Model, gamma: Array, r: Array, R0: Array, lam: float
) -> tuple[Array, Array]:
    """(T_thth - T_rr, T_zz - T_rr) [MPa] from the elastic stretches (Eq 5, 29c-d)."""
    a_t = r / (gamma[1] * R0)
    a_z = lam / gamma[2]
    return model.material.stress_differences(1.0 / (a_t * a_z), a_t, a_z)


def _growth_rates(model: _Model, gamma: Array, t_rr: Array, t_tt: Array, t_zz: Array) -> Array:
    """d gamma / dt [day^-1] of the growth law (Eq 24 by default), shape (3, N)."""
    return gamma * model.growth.log_rates(t_rr, t_tt, t_zz, gamma)


def _growth_interval(model: _Model, t: float, dt: float) -> float:
    """The part of [t, t + dt] after the growth onset [day]."""
    return min(dt, max(0.0, t + dt - model.onset))


def _rhs(
    model: _Model, spline: CubicSpline, r_prev: RadiusFunction | None, dt: float
) -> Callable[[Array, Array, Array], Array]:
    """Right-hand side of Eqs 29a, 29b, 30a for ``solve_bvp``; no drag if r_prev is None."""

    def fun(x: Array, y: Array, p: Array) -> Array:
        gamma = spline(x)
        g = gamma[0] * gamma[1] * gamma[2]
        r, t_rr = y[0], y[1]
        lam = p[1]
        dr = g * x / (lam * r)
        d_t, d_z = _stress_differences(model, gamma, r, x, lam)
        force = d_t / r
        if r_prev is not None:
            force = force + model.q * (r - r_prev(x)) / dt
        return np.vstack([dr, dr * force, g * x * (t_rr + d_z)])

    return fun


def _bc(model: _Model, t: float) -> Callable[[Array, Array, Array], Array]:
    """Boundary residuals: Eq 29i, 29h (both edges), 30b (both edges)."""
    pull = model.f * model.contraction(t)

    def bc(ya: Array, yb: Array, p: Array) -> Array:
        a, lam = p
        return np.array([
            ya[0] - a,
            ya[1] - pull * a,
            yb[1] - model.T_res,
            ya[2],
            yb[2] - _axial_target(model, lam),
        ])

    return bc


def _solve(
    model: _Model,
    R0: Array,
    gamma: Array,
    t: float,
    guess: _State,
    drag: tuple[RadiusFunction, float] | None,
    tol: float,
) -> tuple[_State, int]:
    """One BVP solve at time t; returns the new state and the number of nodes used.

    Raises
    ------
    SolverError
        If ``solve_bvp`` fails or the wound closes (a <= 0).
    """
    spline = CubicSpline(R0, gamma, axis=1)
    r_prev, dt = drag if drag is not None else (None, 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        sol = solve_bvp(
            _rhs(model, spline, r_prev, dt), _bc(model, t), R0, guess.y,
            p=np.array([guess.a, guess.lam]), tol=tol, bc_tol=tol, max_nodes=_MAX_NODES,
        )
    a, lam = (float(v) for v in sol.p)
    y = sol.sol(R0)
    if not (sol.success and a > 0 and np.all(np.isfinite(y)) and np.all(y[0] > 0)):
        raise SolverError(
            f"paper method: solve_bvp failed at t = {t:g} day ({sol.message}); "
            f"a = {a:.6g} mm, lambda = {lam:.6g}, previous a = {guess.a:.6g} mm, "
            f"max gamma = {float(gamma.max()):.4g}"
        )
    state = _State(t, gamma, a, lam, y, lambda x: sol.sol(x)[0])
    return state, int(sol.x.size)


def _intact_state(model: _Model, R0: Array) -> _State:
    """The intact skin S1 at t = 0: gamma = 1, r = s R0, lambda = lambda_1, T_rr = T_res."""
    s = model.stretch
    y = np.vstack([s * R0, np.full_like(R0, model.T_res), np.zeros_like(R0)])
    return _State(0.0, np.ones((3, R0.size)), s * model.A0, model.lambda_1, y, lambda x: s * x)


def _recoiled_state(model: _Model, R0: Array, tol: float) -> tuple[_State, int]:
    """The drag-free equilibrium with gamma = 1 and a traction-free edge (S2-like)."""
    a, lam = model.a_R, model.lambda_2
    r = np.sqrt(a * a + (R0 * R0 - model.A0**2) / lam)
    t_rr = model.T_res * (R0 - model.A0) / (model.B0 - model.A0)
    y = np.vstack([r, t_rr, np.zeros_like(R0)])
    guess = _State(0.0, np.ones((3, R0.size)), a, lam, y, lambda x: x)  # radius unused: no drag
    # At t = 0, H = 0 (t_c >= 0): the edge is traction free; no drag in an equilibrium.
    return _solve(model, R0, guess.gamma, 0.0, guess, None, tol)


def _fields(model: _Model, R0: Array, state: _State) -> dict[str, Array]:
    """Stresses on the mesh at one time level [MPa]; I [N]."""
    r, t_rr, integral = state.y
    d_t, d_z = _stress_differences(model, state.gamma, r, R0, state.lam)
    return {"r": r, "T_rr": t_rr, "T_tt": t_rr + d_t, "T_zz": t_rr + d_z, "I": integral}


def _step_count(value: float, dt: float, what: str) -> int:
    """value / dt as an integer, or ParameterError if value is not a multiple of dt."""
    n = round(value / dt)
    if n < 0 or abs(n * dt - value) > 1e-9 * max(1.0, abs(value)):
        raise ParameterError(
            f"{what} = {value!r} day must be a non-negative multiple of dt = {dt!r} day"
        )
    return int(n)


def _output_steps(times: Sequence[float] | Array | None, nsteps: int, dt: float) -> set[int]:
    if times is None:
        return set(range(nsteps + 1))
    steps = {_step_count(float(t), dt, "output time") for t in np.atleast_1d(times)}
    if max(steps, default=0) > nsteps:
        raise ParameterError(f"output times must not exceed until = {nsteps * dt:g} day")
    return steps


def _check_inputs(until: float, dx: float, dt: float, bvp_tol: float) -> None:
    for name, value in (("until", until), ("dx", dx), ("dt", dt), ("bvp_tol", bvp_tol)):
        if not math.isfinite(value):
            raise ParameterError(f"{name} = {value!r} must be finite")
    if not (dx > 0 and dt > 0 and bvp_tol > 0):
        raise ParameterError(f"dx = {dx!r} mm, dt = {dt!r} day, bvp_tol = {bvp_tol!r} must be > 0")


class _Recorder:
    """Collects the output time levels."""

    def __init__(self, model: _Model, R0: Array, steps: set[int]) -> None:
        self.model, self.R0, self.steps = model, R0, steps
        self.rows: list[tuple[_State, dict[str, Array]]] = []

    def add(self, step: int, state: _State) -> None:
        if step in self.steps:
            self.rows.append((state, _fields(self.model, self.R0, state)))

    def solution(self, nsteps: int, nodes: int) -> PaperSolution:
        def stack(key: str) -> Array:
            return np.array([f[key] for _, f in self.rows]).reshape(-1, self.R0.size)

        r = stack("r")
        return PaperSolution(
            t=np.array([s.t for s, _ in self.rows]),
            wound_radius=np.array([s.a for s, _ in self.rows]),
            outer_radius=r[:, -1].copy(),
            axial_stretch=np.array([s.lam for s, _ in self.rows]),
            R0=self.R0,
            gamma=np.array([s.gamma for s, _ in self.rows]).reshape(-1, 3, self.R0.size),
            r=r, T_rr=stack("T_rr"), T_tt=stack("T_tt"), T_zz=stack("T_zz"),
            axial_integral=stack("I"), nsteps=nsteps, nbvp_nodes_max=nodes,
            paper_eq30b=self.model.paper_eq30b,
        )


def simulate_paper(
    params: Parameters,
    *,
    until: float = 25.0,
    dx: float = 0.1,
    dt: float = 0.05,
    times: Sequence[float] | Array | None = None,
    paper_eq30b: bool = False,
    bvp_tol: float = 1e-8,
) -> PaperSolution:
    """Run the healing model with the paper's method (Sec 3.1): solve_bvp + forward Euler.

    Slow and first order in ``dt``: meant for verification and as the
    benchmark baseline. See the module docstring for the scheme.

    Parameters
    ----------
    params : Parameters
        Model parameters and options (``material``, ``growth_onset``, ``axial``,
        ``start``, ``residual_stress``); the reference state comes from
        :func:`morphowound.solve_reference_state`.
    until : float
        Final time [day]; a multiple of ``dt``.
    dx : float
        Largest spacing of the uniform material mesh on [A0, B0] [mm]; the mesh
        has ceil((B0 - A0)/dx) intervals.
    dt : float
        Time step [day] (forward Euler for growth, backward difference for drag).
    times : sequence of float, optional
        Output times [day], multiples of ``dt`` in [0, until]; default every step.
    paper_eq30b : bool
        Use the printed Eq 30b, I(B0) = N_z/(2 pi), instead of the corrected
        I(B0) = lambda N_z/(2 pi) (docs/model.md §13).
    bvp_tol : float
        ``tol`` and ``bc_tol`` of :func:`scipy.integrate.solve_bvp` [-].

    Returns
    -------
    PaperSolution

    Raises
    ------
    ParameterError
        For a non-positive step, or ``until``/``times`` not multiples of ``dt``.
    SolverError
        If a BVP solve fails or the wound closes; ``result`` holds the output
        recorded up to the failure.
    """
    _check_inputs(until, dx, dt, bvp_tol)
    nsteps = _step_count(until, dt, "until")
    model = _Model.from_parameters(params, paper_eq30b)
    R0 = np.linspace(model.A0, model.B0, math.ceil((model.B0 - model.A0) / dx - 1e-9) + 1)
    recorder = _Recorder(model, R0, _output_steps(times, nsteps, dt))
    if params.start == "intact":
        state, nodes = _intact_state(model, R0), R0.size
    else:
        state, nodes = _recoiled_state(model, R0, bvp_tol)
    recorder.add(0, state)
    for step in range(1, nsteps + 1):
        try:
            state, used = _advance(model, R0, state, step * dt, dt, bvp_tol)
        except SolverError as err:
            raise SolverError(str(err), recorder.solution(step - 1, nodes)) from None
        nodes = max(nodes, used)
        recorder.add(step, state)
    return recorder.solution(nsteps, nodes)


def _advance(
    model: _Model, R0: Array, state: _State, t_new: float, dt: float, tol: float
) -> tuple[_State, int]:
    """One step t^n -> t^{n+1}: Euler growth from the stress at t^n, then the BVP at t^{n+1}."""
    dt_growth = _growth_interval(model, state.t, dt)
    gamma = state.gamma
    if dt_growth > 0.0:
        f = _fields(model, R0, state)
        gamma = gamma + dt_growth * _growth_rates(model, gamma, f["T_rr"], f["T_tt"], f["T_zz"])
    return _solve(model, R0, gamma, t_new, state, (state.radius, dt), tol)

