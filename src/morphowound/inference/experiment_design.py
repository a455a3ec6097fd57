r"""Experimental design: which rewounding cut tells growth from contraction best?

The healing curve a(t) alone hardly tells a growth-dominated wound from a
contraction-dominated one (Sec 3.6.1, Fig 15): k and f trade off along a ridge. A
rewounding cut (:class:`~morphowound.protocols.Cut`) releases the stress that the
tissue carries, and the recoil that follows depends on the balance. This module rates
candidate cuts (a day T and a cut radius R) by what their recoil would add to
healing data:

* **Fisher information.** The sensitivities :math:`S = \partial y/\partial\theta` of
  the observations to the free parameters, by central finite differences, give
  :math:`F = S^T W S` (:math:`W = \mathrm{diag}(1/s_i^2)`). The healing data (radii
  of healing wounds, daily by default) give :math:`F_h`; a candidate adds the radii of a
  wound cut at T, measured at T + ``after`` days: :math:`F = F_h + F_c`. The
  D-optimality gain :math:`\ln\det F - \ln\det F_h` is independent of the units of
  the parameters; :math:`e^{-\mathrm{gain}/2}` is the volume of the linearised
  confidence region with the cut relative to healing only.
* **Separation of ridge partners.** A second parameter set with (nearly) the same
  healing curve is found by fixing one free parameter at another value (by default
  1.96 healing-only standard errors away: a set the healing data cannot reject at 95 %)
  and fitting the others to the first set's noise-free healing curve
  (:func:`ridge_partner`). A candidate's separation is
  :math:`\sqrt{\sum_i ((a_A(t_i) - a_B(t_i))/s_i)^2}` over its post-cut samples [sd]:
  how many standard deviations apart the two recoils are (a chi-square statistic that
  a test would use to tell them apart).

The best candidate is the one with the largest :math:`\ln\det F` (D-optimal); the one
with the largest separation is named too. A candidate that cannot run (a cut radius
outside the tissue, a cut day not before ``until``, a wound closed before the cut, a run
that leaves the model's regime) is reported as infeasible with the reason: it never
stops the others. Runs go through :func:`morphowound.batch.simulate_many` (threads on
every core). See docs/identifiability.md.
"""

from __future__ import annotations

import math
import numbers
import time as _time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from ..batch import simulate_many
from ..designs import free_parameters
from ..errors import MorphowoundError, ParameterError
from ..parameters import Parameters, load_parameters, parameter_info, resolve_names
from ..protocols import Cut, Protocol
from ..result import Result
from ..validation import MAX_OUTPUTS, MAX_UNTIL, check_executor, check_positive

__all__ = [
    "DEFAULT_AFTER",
    "DEFAULT_CUT_DAYS",
    "DEFAULT_CUT_RADII",
    "DEFAULT_SD",
    "DEFAULT_UNTIL",
    "MAX_CANDIDATES",
    "REL_STEP",
    "CandidateDesign",
    "ExperimentDesign",
    "Partner",
    "d_gain",
    "design_experiment",
    "fisher_information",
    "log_det",
    "rank_by_information",
    "ridge_partner",
    "sensitivities",
]

Array = npt.NDArray[np.float64]
K = TypeVar("K")

#: Candidate cut days [day] and cut radii [mm] of ``morphowound design``.
DEFAULT_CUT_DAYS = (10.0, 15.0, 20.0, 25.0)
DEFAULT_CUT_RADII = (0.5, 1.0, 2.0)
#: The post-cut sampling: radii at the cut day + these [day] (the recoil is fast, on
#: the drag time scale, then growth goes on slowly).
DEFAULT_AFTER = (0.1, 0.25, 0.5, 1.0, 2.0, 3.0, 5.0)
#: sd of every radius [mm].
DEFAULT_SD = 0.01
#: End of the observations [day]: a cut must come before it.
DEFAULT_UNTIL = 30.0
#: The healing data: radii on days 1-25.
DEFAULT_HEALING_DAYS = tuple(float(d) for d in range(1, 26))
#: Relative step of the central differences: h = REL_STEP * max(|x|, 1 % of its range).
#: With sensitivities ~0.5 mm per unit and x ~ 0.2 it moves a by ~1e-3 mm, 1e4 times
#: the run-to-run noise (~1e-7 mm); the truncation error of a central difference is
#: ~1e-4 relative.
REL_STEP = 1e-2
#: The default ridge partner sets the first free parameter this many healing-only
#: standard errors below its value (above if that is invalid), the others fitted: the
#: edge of the 95 % region, a set the healing data cannot reject (chi2 ~ 3.84).
PARTNER_Z = 1.96
#: Candidate cuts (cut days x cut radii) at most: each runs the 2 p + 1 stencil runs of
#: the sensitivities (and the partner's), so 1000 candidates of two free parameters are
#: about 6000 runs, an hour or so on a few cores; beyond it a grid of cuts is refused
#: before any run.
MAX_CANDIDATES = 1000
#: Two candidates whose ln det F agree to this are ties (e.g. two cuts smaller than the
#: wound: both only free the edge).
TIE = 1e-6
_SERIES = "wound_radius"


# -- the information ---------------------------------------------------------------------
def _stencil(x: Array, steps: Array, lower: Array | None, upper: Array | None
             ) -> tuple[list[Array], list[tuple[int, int, float]]]:
    """The points of the finite differences: x, then per parameter its two (central) or
    one (one-sided, where x +- h leaves [lower, upper]) neighbours. Returns the points
    and, per parameter, (index of the + point, index of the - point, their distance);
    index 0 is x itself."""
    points = [np.array(x, dtype=float)]
    pairs: list[tuple[int, int, float]] = []
    for j in range(x.size):
        h = float(steps[j])
        if not h > 0:
            raise ParameterError(f"step {j} = {h!r} must be > 0")
        up_ok = upper is None or x[j] + h <= upper[j]
        down_ok = lower is None or x[j] - h >= lower[j]
        plus, minus = x.copy(), x.copy()
        plus[j] += h
        minus[j] -= h
        if up_ok and down_ok:
            points += [plus, minus]
            pairs.append((len(points) - 2, len(points) - 1, 2.0 * h))
        elif up_ok:
            points.append(plus)
            pairs.append((len(points) - 1, 0, h))
        elif down_ok:
            points.append(minus)
            pairs.append((0, len(points) - 1, h))
        else:
            raise ParameterError(f"parameter {j}: x = {x[j]:g} +- {h:g} leaves its range "
                                 "on both sides; give a smaller step")
    return points, pairs


def sensitivities(predict_many: Callable[[Sequence[Array]], Sequence[Array]], x: Any,
                  steps: Any, *, lower: Any = None, upper: Any = None
                  ) -> tuple[Array, Array]:
    """The observations y(x) and their sensitivities S[i, j] = d y_i / d x_j.

    ``predict_many(points)`` gives y at each point (one call with every point, so that
    the runs can go in parallel). Central differences with the steps ``steps`` (one per
    parameter, in its unit); one-sided where x +- step leaves [``lower``, ``upper``].
    Returns ``(y0, S)``; S has one row per observation, one column per parameter.
    """
    xv = np.atleast_1d(np.asarray(x, dtype=float))
    hv = np.broadcast_to(np.asarray(steps, dtype=float), xv.shape)
    lo = None if lower is None else np.broadcast_to(np.asarray(lower, dtype=float), xv.shape)
    hi = None if upper is None else np.broadcast_to(np.asarray(upper, dtype=float), xv.shape)
    points, pairs = _stencil(xv, hv, lo, hi)
    ys = [np.asarray(y, dtype=float) for y in predict_many(points)]
    if len(ys) != len(points):
        raise ParameterError(f"predict_many gave {len(ys)} results for {len(points)} points")
    return ys[0], _combine(ys, pairs)


def _combine(ys: Sequence[Array], pairs: Sequence[tuple[int, int, float]]) -> Array:
    return np.column_stack([(ys[p] - ys[m]) / h for p, m, h in pairs])


def fisher_information(S: Any, sd: Any) -> Array:
    """F = S^T diag(1/sd^2) S: the Fisher information of independent Gaussian
    observations with standard deviations ``sd`` (one, or one per row of S), in the
    units 1/(parameter unit)^2. Its inverse is the linearised covariance."""
    s = np.atleast_2d(np.asarray(S, dtype=float))
    if s.ndim != 2:
        raise ParameterError(f"S must be a matrix (observations x parameters), got {s.shape}")
    w = np.broadcast_to(np.asarray(sd, dtype=float), (s.shape[0],))
    if not np.all(np.isfinite(w) & (w > 0)):
        raise ParameterError("every sd must be a finite number > 0")
    sw = s / w[:, None]
    return np.asarray(sw.T @ sw, dtype=float)


def log_det(F: Any) -> float:
    """ln det F; -inf when F is not positive definite (some direction uninformed)."""
    m = np.asarray(F, dtype=float)
    if m.size == 0 or not np.all(np.isfinite(m)):
        return -math.inf
    sign, value = np.linalg.slogdet(0.5 * (m + m.T))
    return float(value) if sign > 0 else -math.inf


def d_gain(F_base: Any, F_added: Any) -> float:
    """The D-optimality gain ln det(F_base + F_added) - ln det F_base (inf when F_base is
    singular and the sum is not). Independent of the parameters' units."""
    total = log_det(np.asarray(F_base, dtype=float) + np.asarray(F_added, dtype=float))
    base = log_det(F_base)
    if base == -math.inf:
        return math.inf if total > -math.inf else math.nan
    return total - base


def rank_by_information(F_base: Any, added: Mapping[K, Any]) -> list[tuple[K, float]]:
    """The candidates ``{key: F_added}`` by their D-optimality gain over ``F_base``,
    largest first (the order of ``added`` breaks ties): ``[(key, gain), ...]``."""
    scored = [(key, log_det(np.asarray(F_base, dtype=float) + np.asarray(F, dtype=float)), i)
              for i, (key, F) in enumerate(added.items())]
    base = log_det(F_base)
    scored.sort(key=lambda s: (-s[1], s[2]))
    out = []
    for key, total, _ in scored:
        gain = (total - base if base > -math.inf
                else (math.inf if total > -math.inf else math.nan))
        out.append((key, gain))
    return out


def _standard_errors(F: Array) -> tuple[Array, Array]:
    """sqrt(diag F^-1) and the correlation matrix; inf / NaN where F is singular."""
    p = F.shape[0]
    if log_det(F) == -math.inf:
        return np.full(p, math.inf), np.full((p, p), math.nan)
    cov = np.linalg.inv(F)
    se = np.sqrt(np.diag(cov))
    corr = cov / np.outer(se, se)
    return se, corr


# -- ridge partners ----------------------------------------------------------------------
@dataclass(frozen=True)
class Partner:
    """A parameter set B with (nearly) the healing curve of A.

    ``values``: B's free parameters; ``fixed``: those set to another value, ``fitted``:
    those fitted to A's noise-free healing curve (radii at ``days`` with sd ``sd``);
    ``separation`` [sd]: sqrt(chi^2) between the two healing curves (small: the healing
    data barely tell them apart); ``rms`` [sd] its root mean square per point;
    ``max_difference`` [mm] the largest |a_A - a_B| there.
    """

    values: dict[str, float]
    fixed: tuple[str, ...]
    fitted: tuple[str, ...]
    days: Array
    sd: float
    separation: float
    rms: float
    max_difference: float
    message: str = ""


def ridge_partner(params: Parameters, free: Sequence[str], fixed: Mapping[str, float], *,
                  days: Sequence[float] | Array = DEFAULT_HEALING_DAYS,
                  sd: float = DEFAULT_SD, starts: int = 1, workers: int | None = None,
                  **options: Any) -> Partner:
    """Parameters with (nearly) ``params``' healing curve but the values ``fixed``.

    The free parameters not in ``fixed`` are fitted (weighted least squares,
    :func:`morphowound.inference.calibration.fit`) to the noise-free radii of ``params``
    on ``days`` [day] with sd ``sd`` [mm]. E.g. ``ridge_partner(p, ["k", "f"], {"k":
    0.125})`` gives the f that with k = 0.125 heals like ``p``.
    """
    from .calibration import fit, wound_data_from_table

    names = resolve_names(list(free), "free: ")
    given = {n: float(v) for n, v in zip(resolve_names(list(fixed), "partner: "),
                                          fixed.values(), strict=True)}
    extra = [k for k in given if k not in names]
    if extra:
        raise ParameterError(f"partner sets {', '.join(extra)}, which are not free "
                             f"(free: {', '.join(names)})")
    t = np.unique(np.asarray(days, dtype=float))
    if t.size == 0 or not t[0] > 0:
        raise ParameterError("days: give healing days > 0")
    ref = simulate_many([params], until=float(t[-1]), times=t, workers=workers, **options)[0]
    a_ref = _radii(ref, t, "the reference set")
    b_base = params.with_values(**given)
    fitted = tuple(k for k in names if k not in given)
    message = ""
    if fitted:
        data = wound_data_from_table({"day": t, "radius": a_ref, "sd": np.full(t.size, sd)},
                                     source="noise-free healing curve")
        res = fit(data, list(fitted), base=b_base, starts=starts, profile=False,
                  workers=workers, **options)
        values = {k: float(getattr(params, k)) for k in names}
        values.update(given)
        values.update(res.estimates)
        message = res.message
        if res.status == "failed":
            raise ParameterError(f"ridge partner: the fit of {', '.join(fitted)} with "
                                 f"{_assign(given)} failed ({res.message})")
    else:
        values = {k: given.get(k, float(getattr(params, k))) for k in names}
    b = params.with_values(**values)
    run = simulate_many([b], until=float(t[-1]), times=t, workers=workers, **options)[0]
    a_b = _radii(run, t, "the partner")
    z = (a_b - a_ref) / sd
    return Partner(values=values, fixed=tuple(given), fitted=fitted, days=t, sd=float(sd),
                   separation=float(np.sqrt(z @ z)), rms=float(np.sqrt(np.mean(z * z))),
                   max_difference=float(np.max(np.abs(a_b - a_ref))), message=message)


def _assign(values: Mapping[str, float]) -> str:
    return ", ".join(f"{k} = {v:.6g}" for k, v in values.items())


def _radii(run: Result | MorphowoundError, t: Array, what: str) -> Array:
    """The wound radius at the times t [mm] of a healing run (0 after a closure)."""
    if isinstance(run, MorphowoundError):
        raise ParameterError(f"{what} was refused: {run}")
    if run.status.value == "failed":
        raise ParameterError(f"{what} failed: {run.message}")
    a = np.full(t.size, np.nan)
    a[np.searchsorted(t, run.times)] = run.series[_SERIES]
    if run.status.value == "closed":
        a[t > (run.times[-1] if run.times.size else 0.0)] = 0.0
    return a


# -- the design --------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CandidateDesign:
    """One candidate cut and what it would add.

    ``cut_day`` [day], ``cut_radius`` [mm]; ``feasible`` and, if not, ``message`` (why);
    ``times`` [day] the post-cut samples, ``radius`` [mm] a(t) of the set there,
    ``partner_radius`` [mm] the partner's; ``edge_radius`` [mm] a(T) just before the cut
    (a cut no larger than it removes no tissue: it only frees the edge,
    ``removes_tissue`` False); ``sensitivities`` [mm per parameter unit] of the post-cut
    radii; ``fisher`` F_h + F_c; ``log_det`` ln det of it; ``log_det_gain`` over
    healing only; ``volume_ratio`` exp(-gain/2), the linearised confidence region's
    volume relative to healing only; ``standard_errors``, ``correlation`` from F^-1;
    ``separation`` [sd] and ``max_difference`` [mm] between the two recoils.
    """

    cut_day: float
    cut_radius: float
    feasible: bool
    message: str = ""
    times: Array = field(default_factory=lambda: np.zeros(0))
    radius: Array = field(default_factory=lambda: np.zeros(0))
    partner_radius: Array | None = None
    edge_radius: float = math.nan
    removes_tissue: bool = False
    sensitivities: Array | None = None
    fisher: Array | None = None
    log_det: float = math.nan
    log_det_gain: float = math.nan
    volume_ratio: float = math.nan
    standard_errors: dict[str, float] = field(default_factory=dict)
    correlation: Array | None = None
    separation: float = math.nan
    max_difference: float = math.nan
    ties: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        """``R = 1 mm at day 25``."""
        return f"R = {self.cut_radius:g} mm at day {self.cut_day:g}"

    def to_json(self, names: Sequence[str]) -> dict[str, Any]:
        out: dict[str, Any] = {"cut_day": self.cut_day, "cut_radius": self.cut_radius,
                               "feasible": self.feasible, "message": self.message}
        if self.feasible:
            out.update({
                "edge_radius": _num(self.edge_radius),
                "removes_tissue": self.removes_tissue,
                "times": [float(t) for t in self.times],
                "radius": [_num(a) for a in self.radius],
                "partner_radius": (None if self.partner_radius is None
                                   else [_num(a) for a in self.partner_radius]),
                "log_det": _num(self.log_det),
                "log_det_gain": _num(self.log_det_gain),
                "volume_ratio": _num(self.volume_ratio),
                "standard_errors": {k: _num(v) for k, v in self.standard_errors.items()},
                "correlation": _corr_json(self.correlation, names),
                "separation": _num(self.separation),
                "max_difference": _num(self.max_difference),
                "ties": list(self.ties),
            })
        return out


def _num(v: Any) -> float | None:
    if v is None:
        return None
    x = float(v)
    return x if math.isfinite(x) else None


def _corr_json(corr: Array | None, names: Sequence[str]) -> dict[str, dict[str, float | None]]:
    if corr is None:
        return {}
    return {a: {b: _num(corr[i, j]) for j, b in enumerate(names)} for i, a in enumerate(names)}


@dataclass(frozen=True, eq=False)
class ExperimentDesign:
    """What :func:`design_experiment` found (see the module docstring).

    ``free`` and ``values`` (the parameter set A the information is computed at);
    ``healing_days`` [day], ``sd`` [mm]; ``after`` [day] the post-cut offsets, ``cut_sd``
    [mm]; ``until`` [day]; ``healing_sensitivities`` [mm per unit], ``healing_fisher``,
    ``healing_log_det``, ``healing_standard_errors``, ``healing_correlation``;
    ``partner`` (None with one free parameter); ``candidates`` in the order given (days
    outer, radii inner); ``best`` the feasible candidate with the largest ln det F, or
    None; ``best_by_separation``; ``curves``: dense post-cut curves of A and B for the
    best candidate, ``{"times", "radius", "partner_radius"}``.
    """

    free: tuple[str, ...]
    values: dict[str, float]
    base: Parameters
    healing_days: Array
    sd: float
    after: tuple[float, ...]
    cut_sd: float
    until: float
    reheal: bool | None
    healing_sensitivities: Array
    healing_fisher: Array
    healing_log_det: float
    healing_standard_errors: dict[str, float]
    healing_correlation: Array
    partner: Partner | None
    candidates: tuple[CandidateDesign, ...]
    best: CandidateDesign | None
    best_by_separation: CandidateDesign | None
    curves: dict[str, Array] = field(default_factory=dict)
    steps: dict[str, float] = field(default_factory=dict)
    runs: int = 0
    seconds: float = 0.0

    @property
    def feasible(self) -> tuple[CandidateDesign, ...]:
        return tuple(c for c in self.candidates if c.feasible)

    @property
    def infeasible(self) -> tuple[CandidateDesign, ...]:
        return tuple(c for c in self.candidates if not c.feasible)

    def reranked(self, *, sd: float | None = None, cut_sd: float | None = None
                 ) -> ExperimentDesign:
        """The same candidates rated for other sds [mm] of the healing radii (``sd``)
        and of the post-cut radii (``cut_sd``), from the stored sensitivities (no runs)."""
        new_sd = self.sd if sd is None else _positive("sd", sd)
        new_cut = self.cut_sd if cut_sd is None else _positive("cut_sd", cut_sd)
        return _rate(replace(self, sd=new_sd, cut_sd=new_cut), self.candidates)

    def table(self) -> str:
        """A readable report: the baseline, every candidate, the best named."""
        from ..parameters import describe_set

        names = self.free
        d = self.healing_days
        lines = [f"experimental design: which rewounding cut adds most about "
                 f"{', '.join(names)}",
                 f"at {_assign(self.values)} (set {describe_set(self.base)})",
                 f"healing data: radii on {d.size} days ({_days(d)}), sd {self.sd:g} mm",
                 f"a cut at day T: one more wound's radii at T + "
                 f"{', '.join(f'{x:g}' for x in self.after)} day (up to day {self.until:g}), "
                 f"sd {self.cut_sd:g} mm; after the cut contraction "
                 f"{_reheal_text(self.reheal)}", ""]
        se = ", ".join(f"{k} {v:.3g}" for k, v in self.healing_standard_errors.items())
        lines.append(f"healing only: ln det F = {self.healing_log_det:.4g}; standard errors "
                     f"{se}")
        if len(names) >= 2:
            lines[-1] += f"; correlation {names[0]}-{names[1]} " \
                         f"{self.healing_correlation[0, 1]:.3f}"
        pt = self.partner
        if pt is not None:
            lines.append(f"partner with the same healing curve: {_assign(pt.values)} "
                         f"({', '.join(pt.fitted) or 'nothing'} fitted); its healing curve "
                         f"is {pt.separation:.3g} sd from the set's (rms {pt.rms:.3g} sd per "
                         f"point, at most {pt.max_difference:.3g} mm)")
        lines += ["", f"{'cut day':>8} {'R [mm]':>7} {'a(T) [mm]':>10} {'cut':>11} "
                      f"{'ln det gain':>12} {'volume':>8} "
                      + "".join(f"{'se ' + k:>10}" for k in names)
                      + (f" {'corr':>7}" if len(names) >= 2 else "")
                      + f" {'separation':>11} {'max |da|':>9}",
                  f"{'[day]':>8} {'':>7} {'':>10} {'':>11} {'':>12} {'ratio':>8} "
                  + "".join(f"{'':>10}" for _ in names)
                  + (f" {'':>7}" if len(names) >= 2 else "") + f" {'[sd]':>11} {'[mm]':>9}"]
        for c in self.candidates:
            if not c.feasible:
                lines.append(f"{c.cut_day:>8g} {c.cut_radius:>7g}   infeasible: {c.message}")
                continue
            kind = "removes" if c.removes_tissue else "frees edge"
            row = (f"{c.cut_day:>8g} {c.cut_radius:>7g} {c.edge_radius:>10.4f} {kind:>11} "
                   f"{c.log_det_gain:>12.4g} {c.volume_ratio:>8.3g} "
                   + "".join(f"{c.standard_errors[k]:>10.3g}" for k in names))
            if len(names) >= 2 and c.correlation is not None:
                row += f" {c.correlation[0, 1]:>7.3f}"
            sep = "-" if not math.isfinite(c.separation) else f"{c.separation:.4g}"
            mx = "-" if not math.isfinite(c.max_difference) else f"{c.max_difference:.4g}"
            row += f" {sep:>11} {mx:>9}"
            if c is self.best:
                row += "  <- best"
            lines.append(row)
        lines.append("")
        lines.append("ln det gain: ln det(F_h + F_cut) - ln det F_h (D-optimality); volume "
                     "ratio exp(-gain/2): the linearised confidence region with the cut "
                     "relative to healing only; separation: sqrt(chi2) between the recoils "
                     "of the set and its partner")
        if self.best is None:
            lines.append("no feasible candidate")
        else:
            b = self.best
            tie = f" (tied with {', '.join(b.ties)})" if b.ties else ""
            lines.append(f"best (D-optimal): cut {b.label}{tie}: ln det gain "
                         f"{b.log_det_gain:.4g}, confidence region {b.volume_ratio:.3g} x "
                         "that of healing only")
            s = self.best_by_separation
            if s is not None:
                lines.append(f"largest separation of the partners: cut {s.label}: "
                             f"{s.separation:.4g} sd ({s.max_difference:.3g} mm at most)")
        lines.append(f"{self.runs} runs in {self.seconds:.1f} s")
        return "\n".join(lines)

    def to_json(self) -> dict[str, Any]:
        """Plain JSON values (NaN and infinities become None); ``best`` names the
        D-optimal candidate."""
        names = self.free

        def brief(c: CandidateDesign | None) -> dict[str, Any] | None:
            if c is None:
                return None
            return {"cut_day": c.cut_day, "cut_radius": c.cut_radius,
                    "log_det_gain": _num(c.log_det_gain), "volume_ratio": _num(c.volume_ratio),
                    "separation": _num(c.separation), "ties": list(c.ties),
                    "label": c.label}

        pt = self.partner
        return {
            "free": list(names),
            "values": dict(self.values),
            "healing_days": [float(d) for d in self.healing_days],
            "sd": self.sd,
            "after": list(self.after),
            "cut_sd": self.cut_sd,
            "until": self.until,
            "reheal": self.reheal,
            "healing": {"log_det": _num(self.healing_log_det),
                        "standard_errors": {k: _num(v)
                                            for k, v in self.healing_standard_errors.items()},
                        "correlation": _corr_json(self.healing_correlation, names)},
            "partner": None if pt is None else {
                "values": dict(pt.values), "fixed": list(pt.fixed), "fitted": list(pt.fitted),
                "healing_separation": _num(pt.separation), "healing_rms": _num(pt.rms),
                "healing_max_difference": _num(pt.max_difference)},
            "best": brief(self.best),
            "best_by_separation": brief(self.best_by_separation),
            "candidates": [c.to_json(names) for c in self.candidates],
            "infeasible": [{"cut_day": c.cut_day, "cut_radius": c.cut_radius,
                            "message": c.message} for c in self.infeasible],
            "steps": dict(self.steps),
            "runs": self.runs,
            "seconds": _num(self.seconds),
        }


def _days(d: Array) -> str:
    if d.size > 2 and np.allclose(np.diff(d), d[1] - d[0]):
        return f"{d[0]:g} to {d[-1]:g} every {d[1] - d[0]:g} day"
    return ", ".join(f"{x:g}" for x in d)


def _reheal_text(reheal: bool | None) -> str:
    return {True: "restarts (reheal)", False: "stays off",
            None: "follows the option rewound"}[reheal]


def _positive(what: str, value: Any) -> float:
    return check_positive(value, what, unit="day" if what == "until" else "mm")


def _numbers(what: str, values: Any, unit: str) -> tuple[float, ...]:
    if isinstance(values, numbers.Real):
        values = (values,)
    if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Iterable):
        raise ParameterError(f"{what} = {values!r} must be a number or a list of numbers "
                             f"[{unit}]")
    values = list(values)
    if len(values) > MAX_OUTPUTS:
        raise ParameterError(f"{what} has {len(values):,} values; at most {MAX_OUTPUTS:,} "
                             "(validation.MAX_OUTPUTS)")
    out: list[float] = []
    seen: set[float] = set()
    for v in values:
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ParameterError(f"{what}: {v!r} is not a finite number [{unit}]")
        if float(v) not in seen:
            seen.add(float(v))
            out.append(float(v))
    if not out:
        raise ParameterError(f"{what}: give at least one value [{unit}]")
    return tuple(out)


def _rate(design: ExperimentDesign, candidates: Sequence[CandidateDesign]) -> ExperimentDesign:
    """F, ln det, gains, standard errors, separations and the best, for the sds of
    ``design``, from the candidates' sensitivities."""
    names = design.free
    F_h = fisher_information(design.healing_sensitivities, design.sd)
    base_ld = log_det(F_h)
    se_h, corr_h = _standard_errors(F_h)
    rated: list[CandidateDesign] = []
    for c in candidates:
        if not c.feasible or c.sensitivities is None:
            rated.append(c)
            continue
        F = F_h + fisher_information(c.sensitivities, design.cut_sd)
        ld = log_det(F)
        gain = d_gain(F_h, F - F_h)
        se, corr = _standard_errors(F)
        sep = mx = math.nan
        if c.partner_radius is not None:
            z = (c.radius - c.partner_radius) / design.cut_sd
            sep = float(np.sqrt(z @ z))
            mx = float(np.max(np.abs(c.radius - c.partner_radius)))
        rated.append(replace(c, fisher=F, log_det=ld, log_det_gain=gain,
                             volume_ratio=math.exp(-0.5 * gain) if math.isfinite(gain)
                             else (0.0 if gain == math.inf else math.nan),
                             standard_errors=dict(zip(names, map(float, se), strict=True)),
                             correlation=corr, separation=sep, max_difference=mx,
                             ties=()))
    ok = [c for c in rated if c.feasible and c.log_det > -math.inf]
    best = max(ok, key=lambda c: c.log_det, default=None)
    if best is not None:
        ties = tuple(c.label for c in ok if c is not best
                     and abs(c.log_det - best.log_det) <= TIE * max(1.0, abs(best.log_det)))
        i = rated.index(best)
        best = replace(best, ties=ties)
        rated[i] = best
    seps = [c for c in rated if c.feasible and math.isfinite(c.separation)]
    by_sep = max(seps, key=lambda c: c.separation, default=None)
    return replace(design, healing_fisher=F_h, healing_log_det=base_ld,
                   healing_standard_errors=dict(zip(names, map(float, se_h), strict=True)),
                   healing_correlation=corr_h, candidates=tuple(rated), best=best,
                   best_by_separation=by_sep)


def design_experiment(
    free: Sequence[str] = ("k", "f"),
    *,
    base: Parameters | None = None,
    cut_days: Sequence[float] = DEFAULT_CUT_DAYS,
    cut_radii: Sequence[float] = DEFAULT_CUT_RADII,
    sd: float = DEFAULT_SD,
    cut_sd: float | None = None,
    healing_days: Sequence[float] | Array = DEFAULT_HEALING_DAYS,
    after: Sequence[float] = DEFAULT_AFTER,
    until: float = DEFAULT_UNTIL,
    partner: Mapping[str, float] | None = None,
    reheal: bool | None = None,
    rel_step: float = REL_STEP,
    curves: bool = True,
    workers: int | None = None,
    executor: Executor | None = None,
    **options: Any,
) -> ExperimentDesign:
    """Rate candidate rewounding cuts by the information their recoil adds.

    Parameters
    ----------
    free : sequence of str
        The parameters to learn (e.g. ``("k", "f")``); the information is computed at
        their values in ``base``.
    base : Parameters, optional
        The parameter set A (default ``bowden2016``).
    cut_days, cut_radii
        The candidates: every day T [day] with every radius R [mm] (duplicates dropped).
    sd : float
        sd of the healing radii [mm].
    cut_sd : float, optional
        sd of the post-cut radii [mm] (default ``sd``).
    healing_days : sequence of float
        Days of the healing radii (default 1-25): wounds that heal without a cut.
    after : sequence of float
        The post-cut samples: the radii of a wound cut at T, at T + ``after`` [day]
        (those after ``until`` dropped).
    until : float
        The last observation day [day]: a cut must come before it.
    partner : mapping, optional
        ``{name: value}`` for the ridge partner B (default: the first free parameter
        :data:`PARTNER_Z` = 1.96 healing-only standard errors below its value: the edge
        of the healing-only 95 % region); the other free parameters are fitted to A's
        healing curve. Not used with one free parameter.
    reheal : bool, optional
        After the cut contraction restarts (True) or stays off (False); default the
        option ``rewound``.
    rel_step : float
        Relative step of the central differences (:data:`REL_STEP`).
    curves : bool
        Also compute the dense post-cut curves of A and B for the best candidate (for
        the plot).
    workers : int, optional
        Threads of the runs (default: every core).
    executor : concurrent.futures.Executor, optional
        Where the runs go (a process pool, Dask's ``Client.get_executor()``): every batch
        of runs (the stencils of the sensitivities, the partner's fit, the dense curves)
        is sent there, in chunks (:func:`morphowound.batch.simulate_many`).
    **options
        Keywords of :func:`morphowound.simulate` (rtol, nodes, ...).

    Returns
    -------
    ExperimentDesign

    Raises
    ------
    ParameterError
        Bad arguments (an unknown or repeated free name, an sd <= 0, no healing day, a
        healing day after ``until``). A candidate that cannot run is not an error: it is
        reported as infeasible, with the reason.
    """
    started = _time.perf_counter()
    base = base if base is not None else load_parameters()
    if not isinstance(base, Parameters):
        raise ParameterError(f"base = {base!r} is not a Parameters object")
    names = free_parameters(free)
    sd = _positive("sd", sd)
    cut_sd = sd if cut_sd is None else _positive("cut_sd", cut_sd)
    until = _positive("until", until)
    if until > MAX_UNTIL:
        raise ParameterError(f"until = {until!r} day is beyond the {MAX_UNTIL:g}-day limit of "
                             "a run (validation.MAX_UNTIL)")
    if isinstance(rel_step, bool) or not (isinstance(rel_step, numbers.Real)
                                          and 0 < rel_step <= 0.1):
        raise ParameterError(f"rel_step = {rel_step!r} must lie in (0, 0.1]")
    if isinstance(healing_days, np.ndarray):
        healing_days = healing_days.tolist()
    days_h = np.unique(np.asarray(_numbers("healing_days", healing_days, "day"), dtype=float))
    if days_h[0] <= 0 or days_h[-1] > until:
        raise ParameterError(f"healing_days must lie in (0, until = {until:g}] day; got "
                             f"{days_h[0]:g} to {days_h[-1]:g}")
    offsets = _numbers("after", after, "day")
    if min(offsets) <= 0:
        raise ParameterError("after: the post-cut samples must come after the cut (> 0 day)")
    offsets = tuple(sorted(offsets))
    days_c = _numbers("cut_days", cut_days, "day")
    radii_c = _numbers("cut_radii", cut_radii, "mm")
    if len(days_c) * len(radii_c) > MAX_CANDIDATES:
        raise ParameterError(f"{len(days_c)} cut days x {len(radii_c)} cut radii = "
                             f"{len(days_c) * len(radii_c):,} candidates; at most "
                             f"{MAX_CANDIDATES:,} (MAX_CANDIDATES: each runs the stencil of "
                             "the sensitivities)")
    if reheal is not None and not isinstance(reheal, bool):
        raise ParameterError(f"reheal = {reheal!r} must be true, false or None")
    if not isinstance(curves, bool):
        raise ParameterError(f"curves = {curves!r} must be true or false")
    if partner is not None and not isinstance(partner, Mapping):
        raise ParameterError(f"partner = {partner!r} must be a mapping {{name: value}}")
    check_executor(executor)
    if executor is not None:  # every batch below takes it: simulate_many and fit
        options = {**options, "executor": executor}
    x0 = np.array([float(getattr(base, k)) for k in names])
    steps = _steps(names, base, x0, float(rel_step))
    lo = np.array([parameter_info(k).low for k in names])
    hi = np.array([parameter_info(k).high for k in names])
    lo = np.where([parameter_info(k).low_open for k in names], lo + 1e-12 * np.abs(lo) + 1e-300, lo)
    points, pairs = _stencil(x0, steps, lo, hi)
    samples = [base.with_values(**dict(zip(names, map(float, x), strict=True)))
               for x in points]
    runs = 0

    # -- healing only
    outs = simulate_many(samples, until=float(days_h[-1]), times=days_h, workers=workers,
                         **options)
    runs += len(outs)
    ys = [_radii(o, days_h, "a healing run of the sensitivities") for o in outs]
    S_h = _combine(ys, pairs)

    # -- the partner
    pt: Partner | None = None
    b_params: Parameters | None = None
    if len(names) >= 2:
        if partner:
            fixed = dict(partner)
        else:  # the edge of the healing-only 95 % region along the ridge
            se0 = float(np.sqrt(np.linalg.inv(fisher_information(S_h, sd))[0, 0])) \
                if log_det(fisher_information(S_h, sd)) > -math.inf else math.nan
            if not math.isfinite(se0) or se0 <= 0:
                raise ParameterError(f"the healing data do not inform {names[0]}: give the "
                                     "partner's value (partner = {name: value})")
            v = float(x0[0]) - PARTNER_Z * se0
            if not _valid(names[0], v):
                v = float(x0[0]) + PARTNER_Z * se0
            fixed = {names[0]: v}
        pt = ridge_partner(base, names, fixed, days=days_h, sd=sd, workers=workers,
                           **options)
        b_params = base.with_values(**pt.values)
    elif partner:
        raise ParameterError("partner: a ridge partner needs two free parameters or more "
                             "(one set to another value, the others fitted)")

    # -- the candidates
    cands: list[CandidateDesign] = []
    for T in days_c:
        for R in radii_c:
            c, n_runs = _candidate(T, R, samples, pairs, b_params, offsets, until, reheal,
                                   workers, options)
            runs += n_runs
            cands.append(c)
    empty = np.zeros((len(names), len(names)))
    design = ExperimentDesign(
        free=names, values=dict(zip(names, map(float, x0), strict=True)), base=base,
        healing_days=days_h, sd=sd, after=offsets, cut_sd=cut_sd, until=until,
        reheal=reheal, healing_sensitivities=S_h, healing_fisher=empty,
        healing_log_det=math.nan, healing_standard_errors={}, healing_correlation=empty,
        partner=pt, candidates=(), best=None, best_by_separation=None,
        steps=dict(zip(names, map(float, steps), strict=True)))
    design = _rate(design, cands)
    dense: dict[str, Array] = {}
    if curves and design.best is not None:
        dense = _dense_curves(design.best, base, b_params, until, reheal, workers, options)
        runs += 1 if b_params is None else 2
    return replace(design, curves=dense, runs=runs, seconds=_time.perf_counter() - started)


def _valid(name: str, value: float) -> bool:
    try:
        parameter_info(name).check(value)
    except ParameterError:
        return False
    return True


def _steps(names: Sequence[str], base: Parameters, x0: Array, rel: float) -> Array:
    """h = rel * max(|x|, 1 % of the search range of calibration.fit_bounds)."""
    from .calibration import fit_bounds

    out = []
    for name, x in zip(names, x0, strict=True):
        try:
            lo, hi = fit_bounds([name], base)[name]
            floor = 0.01 * (hi - lo)
        except ParameterError:
            floor = 1e-3
        out.append(rel * max(abs(float(x)), floor))
    return np.array(out)


def _candidate(T: float, R: float, samples: Sequence[Parameters],
               pairs: Sequence[tuple[int, int, float]], partner: Parameters | None,
               offsets: Sequence[float], until: float, reheal: bool | None,
               workers: int | None, options: Mapping[str, Any]
               ) -> tuple[CandidateDesign, int]:
    """One candidate: its runs (the stencil and the partner, with the cut) and their
    post-cut radii and sensitivities; infeasible with the reason if it cannot run."""
    def refuse(why: str) -> tuple[CandidateDesign, int]:
        return CandidateDesign(cut_day=T, cut_radius=R, feasible=False, message=why), 0

    if not T > 0:
        return refuse(f"cut day {T:g} must be > 0 (after the wounding)")
    if until <= T:
        return refuse(f"cut day {T:g} is not before until = {until:g} day: no recoil to "
                      "observe")
    if not R > 0:
        return refuse(f"cut radius {R:g} mm must be > 0")
    times = np.array([T + d for d in offsets if T + d <= until + 1e-9])
    if times.size == 0:
        return refuse(f"no post-cut sample at day {T:g} + {min(offsets):g} or later is "
                      f"before until = {until:g} day")
    try:
        protocol = Protocol((Cut(radius=R, time=T, reheal=reheal),))
    except ParameterError as exc:
        return refuse(str(exc))
    t_out = np.r_[T, times]
    batch = [*samples, *([partner] if partner is not None else [])]
    outs = simulate_many(batch, protocol, until=float(times[-1]), times=t_out,
                         workers=workers, **dict(options))
    first = outs[0]
    if isinstance(first, MorphowoundError):
        return CandidateDesign(cut_day=T, cut_radius=R, feasible=False,
                               message=str(first)), len(outs)
    if first.status.value == "closed":
        return CandidateDesign(cut_day=T, cut_radius=R, feasible=False,
                               message=f"the wound closes before the cut ({first.message})"
                               ), len(outs)
    if first.status.value == "failed":
        return CandidateDesign(cut_day=T, cut_radius=R, feasible=False,
                               message=f"the run failed: {first.message}"), len(outs)
    if first.warnings:
        return CandidateDesign(cut_day=T, cut_radius=R, feasible=False,
                               message="the run leaves the model's regime: "
                               + "; ".join(first.warnings)), len(outs)
    def radii(o: Result | MorphowoundError) -> Array | str:
        if isinstance(o, MorphowoundError):
            return str(o)
        if o.status.value != "success":
            return o.message
        a = np.full(t_out.size, np.nan)
        a[np.searchsorted(t_out, o.times)] = o.series[_SERIES]
        return a

    ys: list[Array] = []
    for o in outs[:len(samples)]:
        a = radii(o)
        if isinstance(a, str):
            return CandidateDesign(cut_day=T, cut_radius=R, feasible=False,
                                   message=f"a run of the sensitivities failed: {a}"), len(outs)
        ys.append(a)
    notes = []
    b_radius: Array | None = None
    if partner is not None:
        b = radii(outs[-1])
        if isinstance(b, str):
            notes.append(f"the partner's run failed ({b}): no separation")
        else:
            b_radius = b[1:]
    edge = float(ys[0][0])
    if not edge < R:
        notes.insert(0, f"a(T) = {edge:.4g} mm >= R: the cut removes no tissue, it only "
                        "frees the edge")
    S = _combine([y[1:] for y in ys], pairs)
    return CandidateDesign(
        cut_day=T, cut_radius=R, feasible=True, times=times, radius=ys[0][1:],
        partner_radius=b_radius, edge_radius=edge, removes_tissue=bool(edge < R),
        sensitivities=S, message="; ".join(notes)), len(outs)


def _dense_curves(best: CandidateDesign, base: Parameters, partner: Parameters | None,
                  until: float, reheal: bool | None, workers: int | None,
                  options: Mapping[str, Any]) -> dict[str, Array]:
    T = best.cut_day
    end = float(best.times[-1])
    t = np.unique(np.r_[np.linspace(max(0.0, T - 5.0), T, 11),
                        T + np.geomspace(1e-3, end - T, 60)])
    t = t[t > 0]
    protocol = Protocol((Cut(radius=best.cut_radius, time=T, reheal=reheal),))
    batch = [base, *([partner] if partner is not None else [])]
    outs = simulate_many(batch, protocol, until=end, times=t, workers=workers,
                         **dict(options))
    curves: dict[str, Array] = {"times": t}
    for key, o in zip(("radius", "partner_radius"), outs, strict=False):
        a = np.full(t.size, np.nan)
        if isinstance(o, Result):
            a[np.searchsorted(t, o.times)] = o.series[_SERIES]
        curves[key] = a
    return curves
