r"""Identifiability of growth (k) against contraction (f): a study on synthetic data.

The paper's central point (Sec 3.6.1, Sec 4): healing curves alone hardly tell a
growth-dominated wound from a contraction-dominated one, and the recoil after a
rewounding cut could. :func:`identifiability_study` tests it on **synthetic** data:

1. :func:`synthetic_data` runs the model with known parameters (``truth``, default
   k = 0.25 MPa⁻¹ day⁻¹, f = 0.22 MPa mm⁻¹ on ``bowden2016``) and a rewounding cut
   (default Fig 15's: 1 mm at day 25), samples it as a :class:`Sampling` states (days,
   observable, noise) and adds seeded Gaussian noise. Every file written says SYNTHETIC,
   the truth, the noise and the seed.
2. For each sampling it fits the free parameters twice
   (:func:`morphowound.inference.calibration.fit`, profile-likelihood intervals): to the
   healing data alone (``case = "healing"``), and to the healing data with the post-cut
   observations of the rewound wound added (``case = "rewound"``; the wound's protocol
   holds the cut).
3. It computes the joint profile of the first two free parameters on a grid
   (:class:`JointProfile`): D(k, f) = chi2(k, f) - chi2_min for both cases, the other
   free parameters (if any) re-optimised at every point.
4. It illustrates "same healing curve, different recoil": Fig 15's two cases and the
   truth against its ridge partner (:func:`~.experiment_design.ridge_partner`).

:func:`morphowound.figures.identifiability.write_study` writes the datasets (CSV with a
SYNTHETIC header, a README, the cut's protocol file), the numbers (JSON and a Markdown
table) and the plots; ``morphowound identifiability --out DIR`` does all of it. See
docs/identifiability.md.
"""

from __future__ import annotations

import math
import numbers
import time as _time
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from ..batch import Sample, run_batch, simulate_many
from ..errors import MorphowoundError, ParameterError
from ..parameters import (
    Parameters,
    describe_set,
    load_parameters,
    parameter_info,
    resolve_names,
)
from ..protocols import Cut, Protocol
from ..result import Result
from ..validation import check_executor, check_integer, check_number
from .calibration import (
    MAX_STARTS,
    OBSERVABLES,
    FitResult,
    WoundData,
    fit,
    wound_data_from_table,
)

__all__ = [
    "CASES",
    "DAILY_RADII",
    "DEFAULT_CUT",
    "DEFAULT_SEED",
    "DEFAULT_TRUTH",
    "FIG15_CASES",
    "MAX_GRID",
    "SAMPLINGS",
    "WEEKLY_AREAS",
    "IdentifiabilityStudy",
    "JointProfile",
    "Sampling",
    "SyntheticData",
    "datasets_readme",
    "identifiability_study",
    "joint_profile",
    "synthetic_data",
]

Array = npt.NDArray[np.float64]

#: The parameters the synthetic data are made with (on ``bowden2016``).
DEFAULT_TRUTH: dict[str, float] = {"k": 0.25, "f": 0.22}
#: The seed of the noise.
DEFAULT_SEED = 2016
#: The rewounding cut of the rewound wound: Fig 15's, 1 mm at day 25.
DEFAULT_CUT = Cut(radius=1.0, time=25.0)
#: Fig 15's two cases on bowden2016: (a) high growth, low contraction; (b) the reverse.
FIG15_CASES: dict[str, dict[str, float]] = {"(a) k = 0.8, f = 0.3": {"k": 0.8, "f": 0.3},
                                            "(b) k = 0.1, f = 0.5": {"k": 0.1, "f": 0.5}}
#: Points per axis of a joint profile at most: a profile is grid**2 runs (one fit each
#: when other parameters are re-optimised), for every sampling and case; 200 is 40,000
#: runs per profile, 160,000 for the default study (about an hour on a few cores), and a
#: resolution far finer than the regions it draws. Refused beyond it before any work.
MAX_GRID = 200
#: The two fits of every sampling: healing data alone, and with the post-cut data.
CASES = ("healing", "rewound")
_SERIES = "wound_radius"
_SYNTHETIC = "SYNTHETIC DATA (not measurements)"


@dataclass(frozen=True)
class Sampling:
    """How a synthetic experiment is observed.

    ``name`` (file stem, e.g. ``daily_radii``); ``observable`` (``radius`` [mm] or
    ``area`` [mm2]); ``healing_days`` [day] of the healing observations;
    ``post_cut_days`` [day] (absolute) of the observations after the cut; the noise:
    ``sd`` (absolute, in the observable's unit) or ``relative_sd`` (a fraction of the
    true value, e.g. 0.1 for 10 %); ``decimals`` of the values written.
    """

    name: str
    observable: str
    healing_days: tuple[float, ...]
    post_cut_days: tuple[float, ...]
    sd: float | None = None
    relative_sd: float | None = None
    decimals: int = 5

    def __post_init__(self) -> None:
        if self.observable not in OBSERVABLES:
            raise ParameterError(f"Sampling {self.name!r}: observable {self.observable!r} is "
                                 f"not one of {', '.join(OBSERVABLES)}")
        if (self.sd is None) == (self.relative_sd is None):
            raise ParameterError(f"Sampling {self.name!r}: give sd or relative_sd (one)")
        noise = self.sd if self.sd is not None else self.relative_sd
        if noise is None or not (math.isfinite(noise) and noise > 0):
            raise ParameterError(f"Sampling {self.name!r}: the noise must be > 0")
        days = (*self.healing_days, *self.post_cut_days)
        if not self.healing_days or any(not (math.isfinite(d) and d > 0) for d in days):
            raise ParameterError(f"Sampling {self.name!r}: give healing days, every day > 0")
        object.__setattr__(self, "healing_days", tuple(sorted(map(float, self.healing_days))))
        object.__setattr__(self, "post_cut_days",
                           tuple(sorted(map(float, self.post_cut_days))))

    @property
    def unit(self) -> str:
        return OBSERVABLES[self.observable].unit

    def noise_text(self) -> str:
        """``sd 0.01 mm`` or ``sd 10 % of the true area``."""
        if self.sd is not None:
            return f"sd {self.sd:g} {self.unit}"
        return f"sd {100 * float(self.relative_sd or 0):g} % of the true {self.observable}"

    def describe(self, cut: Cut | None = None) -> str:
        """One line: what is measured when, and the noise."""
        h = _days_text(self.healing_days)
        text = f"{self.observable} on days {h} ({self.noise_text()})"
        if self.post_cut_days:
            at = f" after a cut of {cut.radius:g} mm at day {cut.time:g}" if cut else ""
            text += (f"; rewound: also on days {_days_text(self.post_cut_days)}{at}")
        return text


def _days_text(days: Sequence[float]) -> str:
    d = np.asarray(days, dtype=float)
    if d.size > 3 and np.allclose(np.diff(d), d[1] - d[0]):
        return f"{d[0]:g}-{d[-1]:g} (every {d[1] - d[0]:g})"
    return ", ".join(f"{x:g}" for x in d)


#: Daily radii at 0.01 mm on days 1-25, and seven radii on the five days after the cut.
DAILY_RADII = Sampling("daily_radii", "radius", tuple(float(d) for d in range(1, 26)),
                       (25.1, 25.25, 25.5, 26.0, 27.0, 28.0, 30.0), sd=0.01, decimals=5)
#: Weekly areas at 10 % (days 7, 14, 21 and the cut day 25), three areas after the cut.
WEEKLY_AREAS = Sampling("weekly_areas", "area", (7.0, 14.0, 21.0, 25.0),
                        (25.1, 26.0, 28.0), relative_sd=0.10, decimals=4)
#: The samplings of the study (the seed of sampling i is ``[seed, i]``).
SAMPLINGS = (DAILY_RADII, WEEKLY_AREAS)


# -- synthetic data ----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SyntheticData:
    """One synthetic experiment: the rows of a healing wound that is rewounded.

    ``day`` [day], ``true_value`` (the model at the truth), ``value`` (with noise, as
    written) and ``sd`` per row, in the sampling's unit; ``post_cut`` marks the rows
    after the cut. :meth:`healing` and :meth:`rewound` are the data of the two cases;
    :meth:`csv` the file text.
    """

    sampling: Sampling
    truth: dict[str, float]
    params: Parameters
    cut: Cut
    seed: int
    index: int
    day: Array
    true_value: Array
    value: Array
    sd: Array
    post_cut: npt.NDArray[np.bool_]

    @property
    def protocol(self) -> Protocol:
        """The rewound wound's protocol: the cut."""
        return Protocol((self.cut,))

    def _table(self, rows: npt.NDArray[np.bool_], source: str) -> WoundData:
        obs = self.sampling.observable
        return wound_data_from_table({"day": self.day[rows], obs: self.value[rows],
                                      "sd": self.sd[rows]}, source=source)

    def healing(self) -> WoundData:
        """The healing observations (before the cut)."""
        return self._table(~self.post_cut, f"{self.sampling.name}_healing (synthetic)")

    def rewound(self) -> WoundData:
        """The healing observations and those after the cut."""
        return self._table(np.ones(self.day.size, dtype=bool),
                           f"{self.sampling.name}_rewound (synthetic)")

    def header(self, case: str) -> list[str]:
        """The comment lines of a file: SYNTHETIC, the truth, sampling, noise, seed."""
        s = self.sampling
        truth = ", ".join(f"{k} = {v:g} {parameter_info(k).unit}" for k, v in self.truth.items())
        lines = [
            f"# {_SYNTHETIC}: the output of the morphowound model itself plus noise.",
            f"# truth: {truth} (the run's parameter set: {describe_set(self.params)})",
            f"# observable: {s.observable} [{s.unit}] on days {_days_text(s.healing_days)}",
        ]
        if case == "rewound":
            lines += [f"# rewound: a cut of radius {self.cut.radius:g} mm at day "
                      f"{self.cut.time:g} (contraction {_after_cut(self.cut, self.params)} "
                      "after it; protocol file cut.toml); after it the "
                      f"{s.observable} on days {_days_text(s.post_cut_days)}",
                      "# a row on the day of the cut is the wound before the cut"]
        else:
            lines.append("# healing only (no cut within these days)")
        lines += [f"# noise: independent Gaussian, {s.noise_text()} (the sd column); seed "
                  f"{self.seed}: numpy.random.default_rng([{self.seed}, {self.index}])"
                  ".standard_normal over the rows of the rewound file in order",
                  "# made by morphowound.analyses.identifiability.synthetic_data "
                  "(morphowound identifiability --out DIR)"]
        return lines

    def csv(self, case: str = "rewound") -> str:
        """The CSV text of one case (``healing`` or ``rewound``), with its header."""
        if case not in CASES:
            raise ParameterError(f"case = {case!r}; choose one of {', '.join(CASES)}")
        rows = np.ones(self.day.size, dtype=bool) if case == "rewound" else ~self.post_cut
        obs = self.sampling.observable
        lines = [*self.header(case), f"day,{obs},sd"]
        for d, v, s in zip(self.day[rows], self.value[rows], self.sd[rows], strict=True):
            lines.append(f"{d:g},{v:.{self.sampling.decimals}f},{s:.6g}")
        return "\n".join(lines) + "\n"

    def file_name(self, case: str) -> str:
        return f"{self.sampling.name}_{case}.csv"


def _after_cut(cut: Cut, params: Parameters) -> str:
    reheal = cut.reheal if cut.reheal is not None else params.rewound == "reheal"
    return "restarts" if reheal else "stays off"


def synthetic_data(sampling: Sampling = DAILY_RADII, *, truth: Mapping[str, float] | None = None,
                   base: Parameters | None = None, cut: Cut = DEFAULT_CUT,
                   seed: int = DEFAULT_SEED, index: int = 0, **options: Any) -> SyntheticData:
    """Synthetic observations of a wound healing with ``truth`` and rewounded by ``cut``.

    The model (``base``, default ``bowden2016``, with the values ``truth``) runs with the
    cut to the last day; its radius (or area) at the sampling's days is the true value;
    the noise is ``sd * z`` with z from ``numpy.random.default_rng([seed,
    index]).standard_normal`` (one per row, healing rows first), rounded as written.
    The same seed gives the same bytes.

    Raises
    ------
    ParameterError
        A post-cut day not after the cut, a healing day after it, a run that fails.
    """
    truth = dict(DEFAULT_TRUTH if truth is None else truth)
    base = base if base is not None else load_parameters()
    params = base.with_values(**truth)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed = {seed!r} must be an integer >= 0")
    if any(d > cut.time for d in sampling.healing_days):
        raise ParameterError(f"sampling {sampling.name!r}: healing days after the cut at day "
                             f"{cut.time:g}")
    if any(d <= cut.time for d in sampling.post_cut_days):
        raise ParameterError(f"sampling {sampling.name!r}: post-cut days must come after the "
                             f"cut at day {cut.time:g}")
    day = np.array([*sampling.healing_days, *sampling.post_cut_days])
    post = np.array([False] * len(sampling.healing_days) + [True] * len(sampling.post_cut_days))
    end = float(day.max())
    run = simulate_many([params], Protocol((cut,)) if post.any() else None, until=end,
                        times=day, workers=1, **options)[0]
    a = _radii_at(run, day, "the synthetic data's run")
    true_value = OBSERVABLES[sampling.observable].predict(a)
    if sampling.sd is not None:
        sd = np.full(day.size, float(sampling.sd))
    else:
        sd = float(sampling.relative_sd or 0) * true_value
    sd = np.array([float(f"{s:.6g}") for s in sd])
    z = np.random.default_rng([int(seed), int(index)]).standard_normal(day.size)
    noisy = true_value + sd * z
    value = np.array([float(f"{v:.{sampling.decimals}f}") for v in noisy])
    if np.any(value < 0):
        raise ParameterError(f"sampling {sampling.name!r}: the noise makes a value negative; "
                             "lower the noise")
    return SyntheticData(sampling=sampling, truth=truth, params=params, cut=cut, seed=int(seed),
                         index=int(index), day=day, true_value=true_value, value=value, sd=sd,
                         post_cut=post)


def _radii_at(run: Result | MorphowoundError, t: Array, what: str) -> Array:
    """a(t) [mm] of a run at the times t; 0 after a closure, NaN after a failure."""
    if isinstance(run, MorphowoundError):
        raise ParameterError(f"{what} was refused: {run}")
    if run.status.value == "failed":
        raise ParameterError(f"{what} failed: {run.message}")
    return _radii_or_nan(run, t)


def _radii_or_nan(run: Result | MorphowoundError, t: Array) -> Array:
    a = np.full(t.size, np.nan)
    if isinstance(run, MorphowoundError):
        return a
    idx = np.searchsorted(t, run.times)
    ok = (idx < t.size)
    a[idx[ok]] = run.series[_SERIES][ok]
    if run.status.value == "closed":
        a[t > (run.times[-1] if run.times.size else 0.0)] = 0.0
    return a


# -- the joint profile -------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class JointProfile:
    """D(x, y) = chi2 - chi2_min of two free parameters on a grid, for one data set.

    ``names`` (x, y); ``x``, ``y`` the grid [their units]; ``statistic`` an array
    (len(y), len(x)) of D (NaN where a run failed); ``threshold`` the chi-square(2)
    quantile at the level (the joint region is D < threshold); ``chi2_min``;
    ``reoptimised`` the other free parameters, re-optimised at every point (none when
    only the two are free).
    """

    names: tuple[str, str]
    x: Array
    y: Array
    statistic: Array
    threshold: float
    chi2_min: float
    reoptimised: tuple[str, ...] = ()

    def inside(self) -> npt.NDArray[np.bool_]:
        """The grid points inside the joint region."""
        return np.nan_to_num(self.statistic, nan=np.inf) < self.threshold

    def region_area(self) -> float:
        """The area of the joint region [x unit * y unit], counted in grid cells (about
        one cell per boundary point uncertain)."""
        dx = (self.x[-1] - self.x[0]) / max(self.x.size - 1, 1)
        dy = (self.y[-1] - self.y[0]) / max(self.y.size - 1, 1)
        return float(np.sum(self.inside()) * dx * dy)

    def touches_edge(self) -> bool:
        """Whether the region reaches the grid's edge (it may extend beyond the box)."""
        m = self.inside()
        return bool(m[0].any() or m[-1].any() or m[:, 0].any() or m[:, -1].any())


def joint_profile(data: WoundData, names: Sequence[str], x: Sequence[float] | Array,
                  y: Sequence[float] | Array, *, base: Parameters,
                  protocol: Protocol | None = None, chi2_min: float | None = None,
                  free: Sequence[str] = (), level: float = 0.95, workers: int | None = None,
                  **options: Any) -> JointProfile:
    """D(x, y) of the parameters ``names`` (two) on the grid ``x`` x ``y`` for the data
    ``data`` (an sd per row) of wounds with ``protocol``.

    Without ``free`` (other parameters), every other parameter keeps its value in
    ``base``: one :func:`~morphowound.batch.run_batch` batch of len(x) * len(y) runs.
    With it, those are re-optimised at every grid point by
    :func:`~morphowound.inference.calibration.fit` (one fit per point: slow).
    ``chi2_min`` (default: the grid's minimum; a lower grid point lowers it).
    """
    from scipy.stats import chi2 as chi2_dist

    pair = resolve_names(list(names), "names: ")
    if len(pair) != 2:
        raise ParameterError(f"names: give two parameters for the joint profile, got {pair}")
    others = tuple(k for k in resolve_names(list(free), "free: ") if k not in pair)
    if not data.has_sd:
        raise ParameterError(f"joint profile: {data.source} needs an sd per row")
    xs, ys = _axis(x, f"x ({pair[0]})"), _axis(y, f"y ({pair[1]})")
    if xs.size * ys.size > MAX_GRID**2:
        raise ParameterError(f"joint profile of {xs.size} x {ys.size} points; at most "
                             f"{MAX_GRID**2:,} (MAX_GRID = {MAX_GRID} per axis)")
    if not isinstance(base, Parameters):
        raise ParameterError(f"base = {base!r} is not a Parameters object")
    if isinstance(level, bool) or not isinstance(level, numbers.Real) or not 0 < level < 1:
        raise ParameterError(f"level = {level!r} must lie in (0, 1), e.g. 0.95")
    if chi2_min is not None and (isinstance(chi2_min, bool) or not isinstance(
            chi2_min, numbers.Real) or not math.isfinite(chi2_min)):
        raise ParameterError(f"chi2_min = {chi2_min!r} must be None or a finite number")
    grid = [(float(b), float(a)) for a in ys for b in xs]  # row-major: y outer
    chi = np.full(len(grid), math.nan)
    if not others:
        days = np.unique(data.day)
        samples = [Sample(base.with_values(**{pair[0]: xv, pair[1]: yv}), protocol)
                   for xv, yv in grid]
        # the grid's runs reduced to their radii (the batch's series path: no Result each)
        outs = run_batch(samples, until=float(days.max()), times=days, outputs=(_SERIES,),
                         workers=workers, **options)
        idx = np.searchsorted(days, data.day)
        obs = np.array(data.observable)
        for g, o in enumerate(outs):
            a = np.array(o.series[_SERIES], dtype=float)
            if o.status == "closed":  # closed: a = 0 from the closure on
                a = np.where(np.isnan(a), 0.0, a)
            a = a[idx]
            model = np.empty(len(data))
            for name in data.observables:
                mask = obs == name
                model[mask] = OBSERVABLES[name].predict(a[mask])
            r = (model - data.value) / data.sd
            if np.all(np.isfinite(r)):
                chi[g] = float(r @ r)
    else:
        for g, (xv, yv) in enumerate(grid):
            try:
                res = fit(data, list(others), base=base.with_values(**{pair[0]: xv,
                                                                        pair[1]: yv}),
                          protocol=protocol, starts=1, profile=False, workers=workers,
                          **options)
            except ParameterError:
                continue
            if res.status != "failed":
                chi[g] = res.chi2
    finite = chi[np.isfinite(chi)]
    lowest = float(finite.min()) if finite.size else math.nan
    m = lowest if chi2_min is None else min(float(chi2_min), lowest)
    return JointProfile(names=(pair[0], pair[1]), x=xs, y=ys,
                        statistic=(chi - m).reshape(ys.size, xs.size),
                        threshold=float(chi2_dist.ppf(level, 2)), chi2_min=m,
                        reoptimised=others)


def _axis(values: Any, what: str) -> Array:
    """A grid axis: a non-empty 1-D list of finite numbers, at most MAX_GRID of them."""
    if isinstance(values, (str, bytes)):
        raise ParameterError(f"{what} = {values!r} must be a list of numbers")
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{what} = {values!r} must be a list of numbers") from None
    if a.ndim != 1 or a.size == 0:
        raise ParameterError(f"{what}: give a non-empty 1-D list of values, got shape {a.shape}")
    if a.size > MAX_GRID:
        raise ParameterError(f"{what} has {a.size:,} points; at most {MAX_GRID} (MAX_GRID)")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{what}: every value must be finite")
    return a


# -- the study ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PairCurves:
    """Two parameter sets that heal alike, rewounded: dense curves a(t) [mm].

    ``labels`` of the two sets, ``values`` their parameters, ``times`` [day], ``radius``
    per set; ``cut``; ``healing_max_difference`` [mm] (max |a_1 - a_2| up to the cut);
    ``recoil_1day`` [mm] a(T + 1) - a(T) per set; ``separations[sampling]``
    ``{"healing": .., "post_cut": ..}`` [sd]: sqrt(chi2) between the two sets at the
    sampling's healing and post-cut days, with its noise (a relative sd taken of the
    first set's values): how many sds apart the data would put them.
    """

    labels: tuple[str, str]
    values: tuple[dict[str, float], dict[str, float]]
    times: Array
    radius: tuple[Array, Array]
    cut: Cut
    healing_max_difference: float
    recoil_1day: tuple[float, float]
    separations: dict[str, dict[str, float]] = field(default_factory=dict)
    note: str = ""


@dataclass(frozen=True, eq=False)
class IdentifiabilityStudy:
    """What :func:`identifiability_study` found.

    ``truth``, ``free``, ``seed``, ``cut``, ``base`` (the fits' starting set), ``level``;
    ``data[sampling]`` the :class:`SyntheticData`; ``fits[sampling][case]`` the
    :class:`~morphowound.inference.calibration.FitResult` of each case (``healing``,
    ``rewound``); ``joint[sampling][case]`` the :class:`JointProfile` of each case (on
    its own grid; empty without a grid);
    ``curves[sampling]`` dense a(t) with the cut: ``{"times", "truth", "healing",
    "rewound"}`` (the last two at each case's estimates); ``pairs``: ``fig15`` and
    ``partner`` (:class:`PairCurves`).
    """

    truth: dict[str, float]
    free: tuple[str, ...]
    seed: int
    cut: Cut
    base: Parameters
    level: float
    samplings: tuple[Sampling, ...]
    data: dict[str, SyntheticData]
    fits: dict[str, dict[str, FitResult]]
    joint: dict[str, dict[str, JointProfile]]
    curves: dict[str, dict[str, Array]]
    pairs: dict[str, PairCurves] = field(default_factory=dict)
    seconds: float = 0.0

    def rows(self) -> list[dict[str, Any]]:
        """One summary row per sampling and case: estimates, intervals, widths,
        correlation, chi2, status, and the narrowing of the rewound case."""
        out = []
        for s in self.samplings:
            for case in CASES:
                r = self.fits[s.name][case]
                row: dict[str, Any] = {"sampling": s.name, "case": case, "n_data": r.n_data,
                                       "chi2": r.chi2, "dof": r.n_data - len(r.names),
                                       "status": r.status, "profiled": bool(r.profiles)}
                for k in self.free:
                    lo, hi = r.intervals[k]
                    width = (hi - lo) if (lo is not None and hi is not None) else None
                    row[k] = {"truth": self.truth.get(k, float(getattr(self.base, k))),
                              "estimate": r.estimates[k], "se": r.standard_errors[k],
                              "interval": [lo, hi], "width": width,
                              "covers_truth": _covers(lo, hi, self.truth.get(k))}
                if len(self.free) >= 2:
                    row["correlation"] = float(r.correlation[0, 1])
                    row["ridge_elasticity"] = _elasticity(r, self.free[0], self.free[1])
                jp = self.joint.get(s.name, {}).get(case)
                if jp is not None:
                    row["joint_area"] = jp.region_area()
                    row["joint_area_linearised"] = _linear_area(r, self.free[:2],
                                                                jp.threshold)
                    row["joint_touches_edge"] = jp.touches_edge()
                out.append(row)
        for i in range(0, len(out), 2):
            heal, rew = out[i], out[i + 1]
            narrowing = {}
            for k in self.free:
                wh, wr = heal[k]["width"], rew[k]["width"]
                narrowing[k] = (wh / wr if wh is not None and wr else None)
            rew["narrowing"] = narrowing
            if "joint_area" in heal and rew.get("joint_area"):
                rew["joint_area_ratio"] = heal["joint_area"] / rew["joint_area"]
        return out

    def table(self) -> str:
        """The numbers, readable (the same as :meth:`markdown` in plain text)."""
        pct = f"{100 * self.level:g} %"
        truth = ", ".join(f"{k} = {v:g}" for k, v in self.truth.items())
        lines = [f"identifiability of {', '.join(self.free)} on SYNTHETIC data (truth {truth}; "
                 f"seed {self.seed}; cut {self.cut.radius:g} mm at day {self.cut.time:g})", ""]
        for s in self.samplings:
            lines.append(f"{s.name}: {s.describe(self.cut)}")
        lines.append("")
        head = f"{'sampling':<14}{'case':<9}{'n':>4}"
        for k in self.free:
            head += f"  {k + ' ' + pct + ' interval':<30}{'width':>10}"
        head += f"{'corr':>8}{'chi2/dof':>12}"
        lines.append(head)
        for row in self.rows():
            line = f"{row['sampling']:<14}{row['case']:<9}{row['n_data']:>4}"
            for k in self.free:
                lo, hi = row[k]["interval"]
                text = f"[{_end(lo)}, {_end(hi)}]" if row["profiled"] else "(not profiled)"
                w = row[k]["width"]
                line += f"  {text:<30}{'open' if w is None else f'{w:.4g}':>10}"
            corr = row.get("correlation", math.nan)
            line += f"{corr:>8.3f}{row['chi2']:>7.2f}/{row['dof']:<4d}"
            lines.append(line)
            if "narrowing" in row:
                parts = [f"{k} {'-' if v is None else f'{v:.3g}x'}"
                         for k, v in row["narrowing"].items()]
                if row.get("joint_area_ratio"):
                    parts.append(f"joint region {row['joint_area_ratio']:.3g}x smaller")
                lines.append(f"{'':<14}{'narrower':<9}    " + ", ".join(parts))
        for key, p in self.pairs.items():
            lines.append("")
            lines.append(f"{key}: {p.labels[0]} against {p.labels[1]}: healing curves at most "
                         f"{p.healing_max_difference:.3g} mm apart up to day {p.cut.time:g}; "
                         f"recoil 1 day after the cut {p.recoil_1day[0]:.3g} against "
                         f"{p.recoil_1day[1]:.3g} mm" + (f"; {p.note}" if p.note else ""))
        lines.append(f"\n{self.seconds:.1f} s")
        return "\n".join(lines)

    def markdown(self) -> str:
        """The numbers as Markdown tables (results.md, quoted in docs/identifiability.md)."""
        pct = f"{100 * self.level:g} %"
        out = [f"<!-- written by morphowound identifiability (seed {self.seed}) -->",
               "**SYNTHETIC data**: truth " + ", ".join(f"{k} = {v:g}" for k, v
                                                      in self.truth.items())
               + f" on {describe_set(self.base)}; seed {self.seed}; rewounding cut "
               f"{self.cut.radius:g} mm at day {self.cut.time:g}.", ""]
        for s in self.samplings:
            out.append(f"- `{s.name}`: {s.describe(self.cut)}")
        out.append("")
        cols = ["sampling", "data", "n"]
        for k in self.free:
            cols += [f"{k} estimate", f"{k} {pct} interval", f"{k} width"]
        cols += ["corr", "χ²/dof", "joint region"]
        out += ["| " + " | ".join(cols) + " |", "|" + " --- |" * len(cols)]
        for row in self.rows():
            cells = [f"`{row['sampling']}`",
                     "healing only" if row["case"] == "healing" else "healing + post-cut",
                     str(row["n_data"])]
            for k in self.free:
                lo, hi = row[k]["interval"]
                w = row[k]["width"]
                interval = f"[{_end(lo)}, {_end(hi)}]" if row["profiled"] else "not profiled"
                cells += [f"{row[k]['estimate']:.4g}", interval,
                          ("open" if row["profiled"] else "-") if w is None else f"{w:.3g}"]
            area = row.get("joint_area")
            edge = "≥ " if row.get("joint_touches_edge") else ""
            cells += [f"{row.get('correlation', math.nan):.3f}",
                      f"{row['chi2']:.1f}/{row['dof']}",
                      "-" if area is None else f"{edge}{area:.3g}"]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
        for row in self.rows():
            if "narrowing" in row:
                parts = [f"{k} {'(healing-only interval open)' if v is None else f'{v:.3g}×'}"
                         for k, v in row["narrowing"].items()]
                if row.get("joint_area_ratio"):
                    parts.append(f"joint region {row['joint_area_ratio']:.3g}× smaller")
                out.append(f"- `{row['sampling']}`: the post-cut data narrow the intervals: "
                           + ", ".join(parts) + ".")
        if len(self.free) >= 2:
            a, b = self.free[:2]
            for row in self.rows():
                e = row.get("ridge_elasticity")
                if e is not None and math.isfinite(e):
                    out.append(f"- `{row['sampling']}`, {_case_text(row['case'])}: along the "
                               f"profile of {a}, d ln {b} / d ln {a} = {e:.3g} (a 10 % "
                               f"higher {a} is absorbed by a {abs(10 * e):.2g} % "
                               f"{'lower' if e < 0 else 'higher'} {b}).")
        if any(row.get("joint_touches_edge") for row in self.rows()):
            out.append("- ≥: the joint region reaches the edge of its grid; its area is a "
                       "lower bound.")
        for key, p in self.pairs.items():
            out.append(f"- {key}: {p.labels[0]} against {p.labels[1]}: a(t) at most "
                       f"{p.healing_max_difference:.3g} mm apart up to the cut; recoil one day "
                       f"after it {p.recoil_1day[0]:.3g} against {p.recoil_1day[1]:.3g} mm; "
                       f"{p.note}.")
        return "\n".join(out) + "\n"

    def to_json(self) -> dict[str, Any]:
        """The numbers as plain JSON (NaN and infinities become None)."""
        return _clean({
            "synthetic": True,
            "truth": self.truth, "free": list(self.free), "seed": self.seed,
            "cut": {"radius": self.cut.radius, "time": self.cut.time,
                    "reheal": self.cut.reheal},
            "base": describe_set(self.base), "level": self.level,
            "samplings": {s.name: {"observable": s.observable,
                                   "healing_days": list(s.healing_days),
                                   "post_cut_days": list(s.post_cut_days), "sd": s.sd,
                                   "relative_sd": s.relative_sd,
                                   "description": s.describe(self.cut)}
                          for s in self.samplings},
            "rows": self.rows(),
            "fits": {name: {case: r.to_json() for case, r in cases.items()}
                     for name, cases in self.fits.items()},
            "joint": {name: {case: {
                "names": list(jp.names), "x": jp.x.tolist(), "y": jp.y.tolist(),
                "statistic": jp.statistic.tolist(), "threshold": jp.threshold,
                "chi2_min": jp.chi2_min, "reoptimised": list(jp.reoptimised),
                "region_area": jp.region_area(), "touches_edge": jp.touches_edge()}
                for case, jp in cases.items()} for name, cases in self.joint.items()},
            "pairs": {key: {"labels": list(p.labels), "values": list(p.values),
                            "healing_max_difference": p.healing_max_difference,
                            "recoil_1day": list(p.recoil_1day),
                            "separations": p.separations, "note": p.note}
                      for key, p in self.pairs.items()},
            "seconds": self.seconds,
        })


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, float | np.floating):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _case_text(case: str) -> str:
    return "healing only" if case == "healing" else "healing + post-cut"


def _end(v: float | None) -> str:
    return "open" if v is None else f"{v:.4g}"


def _covers(lo: float | None, hi: float | None, truth: float | None) -> bool | None:
    if truth is None:
        return None
    return (lo is None or lo <= truth) and (hi is None or truth <= hi)


def _linear_area(r: FitResult, names: Sequence[str], threshold: float) -> float:
    """The area of the linearised joint region pi * threshold * sqrt(det cov)."""
    i, j = r.names.index(names[0]), r.names.index(names[1])
    cov = r.covariance[np.ix_([i, j], [i, j])]
    if not np.all(np.isfinite(cov)):
        return math.nan
    det = float(np.linalg.det(cov))
    return math.pi * threshold * math.sqrt(det) if det > 0 else math.nan


def _elasticity(r: FitResult, a: str, b: str) -> float:
    """d ln b / d ln a along the profile of a (b re-optimised): how much b moves per
    relative change of a on the ridge; from the covariance without profiles."""
    prof = r.profiles.get(a)
    xa, xb = r.estimates[a], r.estimates[b]
    if prof is not None and b in prof.others and prof.values.size >= 3:
        inside = prof.statistic <= prof.threshold
        if inside.sum() >= 3:
            slope = float(np.polyfit(prof.values[inside], prof.others[b][inside], 1)[0])
            return slope * xa / xb if xb else math.nan
    cov = r.covariance
    i, j = r.names.index(a), r.names.index(b)
    if not (np.isfinite(cov[i, i]) and cov[i, i] > 0):
        return math.nan
    return float(cov[j, i] / cov[i, i]) * xa / xb if xb else math.nan


def identifiability_study(
    *,
    truth: Mapping[str, float] | None = None,
    free: Sequence[str] = ("k", "f"),
    base: Parameters | None = None,
    samplings: Sequence[Sampling] = SAMPLINGS,
    cut: Cut = DEFAULT_CUT,
    seed: int = DEFAULT_SEED,
    grid: int = 25,
    profile: bool = True,
    starts: int = 4,
    level: float = 0.95,
    pairs: bool = True,
    curves: bool = True,
    workers: int | None = None,
    executor: Executor | None = None,
    progress: Any = None,
    **options: Any,
) -> IdentifiabilityStudy:
    """Run the identifiability study (see the module docstring).

    Parameters
    ----------
    truth : mapping, optional
        The parameters of the synthetic data (default :data:`DEFAULT_TRUTH`).
    free : sequence of str
        The parameters fitted (the first two get the joint profile).
    base : Parameters, optional
        The set of every other parameter, and the fits' first start (default
        ``bowden2016``: k = 0.2, f = 0.2, not the truth).
    samplings : sequence of Sampling
        The synthetic experiments (default :data:`SAMPLINGS`: daily radii at 0.01 mm,
        weekly areas at 10 %).
    cut : Cut
        The rewounding cut (default 1 mm at day 25).
    seed : int
        The noise seed (sampling i uses ``default_rng([seed, i])``).
    grid : int
        Points per axis of the joint profiles (0: none; at most :data:`MAX_GRID`). Each
        case has its own grid: the box of its profile intervals (an open end: the search
        bound) with 30 % margins.
    profile, starts, level
        Passed to :func:`~morphowound.inference.calibration.fit`.
    pairs : bool
        Compute the Fig 15 pair and the truth's ridge partner (with their dense curves).
    curves : bool
        Dense a(t) with the cut at the truth and at each case's estimates (for the plots).
    workers : int, optional
        Threads (default: every core).
    executor : concurrent.futures.Executor, optional
        Where the runs go (a process pool, Dask's ``Client.get_executor()``): the synthetic
        data, every fit (:func:`~morphowound.inference.calibration.fit`), the joint
        profiles and the dense curves send their batches of runs there.
    progress : callable, optional
        ``progress(message)`` at each stage.
    **options
        Keywords of :func:`morphowound.simulate`.
    """
    started = _time.perf_counter()
    base = base if base is not None else load_parameters()
    truth = dict(DEFAULT_TRUTH if truth is None else truth)
    names = resolve_names(list(free), "free: ")
    if isinstance(grid, bool) or not isinstance(grid, numbers.Integral) or grid < 0 \
            or grid == 1:
        raise ParameterError(f"grid = {grid!r} must be 0 (no joint profile) or >= 2")
    if grid > MAX_GRID:
        raise ParameterError(f"grid = {grid!r} points per axis is beyond the limit of "
                             f"{MAX_GRID} (MAX_GRID: a joint profile is grid x grid runs, "
                             f"{int(grid) ** 2:,} here, for every sampling and case)")
    grid = int(grid)
    check_integer(starts, "starts", low=1, high=MAX_STARTS,
                  limit="calibration.MAX_STARTS: each start is a fit")
    check_integer(seed, "seed", low=0)
    check_number(level, "level", low=0.0, high=1.0, low_open=True, high_open=True)
    if not isinstance(base, Parameters):
        raise ParameterError(f"base = {base!r} is not a Parameters object")
    if not isinstance(cut, Cut):
        raise ParameterError(f"cut = {cut!r} must be a Cut")
    if isinstance(samplings, (str, bytes)) or not isinstance(samplings, Sequence) or not all(
            isinstance(s, Sampling) for s in samplings):
        raise ParameterError(f"samplings = {samplings!r} must be a list of Sampling objects")
    if grid and len(names) < 2:
        raise ParameterError("the joint profile needs two free parameters (or grid = 0)")
    seen = [s.name for s in samplings]
    if len(set(seen)) != len(seen) or not seen:
        raise ParameterError(f"samplings: give one or more, with distinct names ({seen})")

    check_executor(executor)
    if executor is not None:  # every batch below takes it: simulate_many and fit
        options = {**options, "executor": executor}

    def say(msg: str) -> None:
        if progress is not None:
            progress(msg)

    # the fits know every parameter that is not free (the truth's), and start the free
    # ones from base's values (not the truth)
    fit_base = base.with_values(**{k: v for k, v in truth.items() if k not in names})
    data: dict[str, SyntheticData] = {}
    fits: dict[str, dict[str, FitResult]] = {}
    joint: dict[str, dict[str, JointProfile]] = {}
    dense: dict[str, dict[str, Array]] = {}
    for i, s in enumerate(samplings):
        say(f"{s.name}: synthetic data")
        sd = synthetic_data(s, truth=truth, base=base, cut=cut, seed=seed, index=i, **options)
        data[s.name] = sd
        cases: dict[str, tuple[WoundData, Protocol | None]] = {
            "healing": (sd.healing(), None), "rewound": (sd.rewound(), sd.protocol)}
        if not s.post_cut_days:
            cases.pop("rewound")
        fits[s.name] = {}
        for case, (wd, proto) in cases.items():
            say(f"{s.name}: fit of {', '.join(names)} to the {case} data ({len(wd)} values)")
            fits[s.name][case] = fit(wd, list(names), base=fit_base, protocol=proto,
                                     starts=starts, seed=seed, level=level, profile=profile,
                                     workers=workers, **options)
        joint[s.name] = {}
        for case, (wd, proto) in (cases.items() if grid else ()):
            say(f"{s.name}: joint profile of {names[0]}, {names[1]} for the {case} data on "
                f"{grid} x {grid} points")
            r = fits[s.name][case]
            xs, ys = _grid_box(r, names[:2], grid)
            joint[s.name][case] = joint_profile(
                wd, names[:2], xs, ys, base=fit_base, protocol=proto, chi2_min=r.chi2,
                free=names[2:], level=level, workers=workers, **options)
        if curves:
            dense[s.name] = _study_curves(sd, fits[s.name], cut, workers, options)
    pair_curves: dict[str, PairCurves] = {}
    if pairs:
        say("pairs: Fig 15's cases and the truth's ridge partner")
        pair_curves["fig15"] = _fig15(base, cut, samplings, workers, options)
        if len(names) >= 2 and samplings:
            first = samplings[0]
            pair_curves["partner"] = _partner(data[first.name], fits[first.name]["healing"],
                                              names, cut, samplings, workers, options)
    return IdentifiabilityStudy(truth=truth, free=names, seed=int(seed), cut=cut, base=fit_base,
                                level=float(level), samplings=tuple(samplings), data=data,
                                fits=fits, joint=joint, curves=dense, pairs=pair_curves,
                                seconds=_time.perf_counter() - started)


def _grid_box(r: FitResult, names: Sequence[str], n: int) -> tuple[Array, Array]:
    """The grid of a joint profile: the fit's profile intervals (open ends: the search
    bounds; no profile: +- 3 standard errors) with 30 % margins, within the bounds."""
    axes = []
    for k in names:
        lo_b, hi_b = r.bounds[k]
        lo, hi = r.intervals[k] if r.profiles else (None, None)
        est, se = r.estimates[k], r.standard_errors[k]
        if not r.profiles and math.isfinite(se):
            lo, hi = est - 3 * se, est + 3 * se
        lo = lo_b if lo is None else lo
        hi = hi_b if hi is None else hi
        pad = 0.3 * (hi - lo)
        axes.append(np.linspace(max(lo_b, lo - pad), min(hi_b, hi + pad), n))
    return axes[0], axes[1]


def _dense_times(until: float, cut: Cut) -> Array:
    t = np.r_[np.linspace(0.0, until, round(until * 4) + 1),
              cut.time + np.geomspace(1e-3, max(until - cut.time, 1e-3), 40)]
    return np.unique(t[(t > 0) & (t <= until)])


def _study_curves(sd: SyntheticData, fits: Mapping[str, FitResult], cut: Cut,
                  workers: int | None, options: Mapping[str, Any]) -> dict[str, Array]:
    until = float(sd.day.max())
    t = _dense_times(until, cut)
    sets = [sd.params, *(r.params for r in fits.values())]
    outs = simulate_many(sets, Protocol((cut,)), until=until, times=t, workers=workers,
                         **dict(options))
    out: dict[str, Array] = {"times": t}
    for key, o in zip(("truth", *fits), outs, strict=True):
        out[key] = OBSERVABLES[sd.sampling.observable].predict(_radii_or_nan(o, t))
    return out


def _pair(labels: tuple[str, str], values: tuple[dict[str, float], dict[str, float]],
          base: Parameters, cut: Cut, until: float, samplings: Sequence[Sampling],
          workers: int | None, options: Mapping[str, Any]) -> PairCurves:
    days = [d for s in samplings for d in (*s.healing_days, *s.post_cut_days) if d <= until]
    t = np.unique(np.r_[_dense_times(until, cut), cut.time + 1.0, days])
    outs = simulate_many([base.with_values(**v) for v in values], Protocol((cut,)),
                         until=until, times=t, workers=workers, **dict(options))
    radii = [_radii_at(o, t, f"the run of {lab}") for o, lab in zip(outs, labels, strict=True)]
    before = t <= cut.time
    i_cut = int(np.searchsorted(t, cut.time))
    i_1 = int(np.searchsorted(t, cut.time + 1.0))
    separations: dict[str, dict[str, float]] = {}
    for s in samplings:
        sep: dict[str, float] = {}
        for part, dd in (("healing", s.healing_days), ("post_cut", s.post_cut_days)):
            d = np.array([x for x in dd if x <= until])
            if d.size == 0:
                continue
            idx = np.searchsorted(t, d)
            y1, y2 = (OBSERVABLES[s.observable].predict(r[idx]) for r in radii)
            sd = (np.full(d.size, float(s.sd)) if s.sd is not None
                  else float(s.relative_sd or 0) * y1)
            z = (y1 - y2) / sd
            sep[part] = float(np.sqrt(z @ z))
        separations[s.name] = sep
    return PairCurves(labels=labels, values=values, times=t, radius=(radii[0], radii[1]),
                      cut=cut,
                      healing_max_difference=float(np.max(np.abs(radii[0][before]
                                                                  - radii[1][before]))),
                      recoil_1day=(float(radii[0][i_1] - radii[0][i_cut]),
                                   float(radii[1][i_1] - radii[1][i_cut])),
                      separations=separations)


def _separation_text(p: PairCurves) -> str:
    parts = []
    for name, sep in p.separations.items():
        h, c = sep.get("healing"), sep.get("post_cut")
        text = f"{name}: healing data {h:.3g} sd apart" if h is not None else name
        if c is not None:
            text += f", post-cut data {c:.3g} sd"
        parts.append(text)
    return "; ".join(parts)


def _fig15(base: Parameters, cut: Cut, samplings: Sequence[Sampling], workers: int | None,
           options: Mapping[str, Any]) -> PairCurves:
    labels = tuple(FIG15_CASES)
    values = tuple(FIG15_CASES.values())
    until = max([cut.time + 5.0, *(d for s in samplings for d in s.post_cut_days)])
    p = _pair((labels[0], labels[1]), (values[0], values[1]), base, cut, until, samplings,
              workers, options)
    return replace(p, note=_separation_text(p))


def _partner(sd: SyntheticData, healing: FitResult, names: Sequence[str], cut: Cut,
             samplings: Sequence[Sampling], workers: int | None,
             options: Mapping[str, Any]) -> PairCurves:
    """The truth against the set with the first free parameter 1.96 healing-only
    standard errors lower and the others fitted to the truth's healing curve."""
    from .experiment_design import PARTNER_Z, ridge_partner

    s = sd.sampling
    k0 = names[0]
    x0 = float(getattr(sd.params, k0))
    se = healing.standard_errors[k0]
    v = x0 - PARTNER_Z * se if math.isfinite(se) else 0.5 * x0
    if v <= parameter_info(k0).low:
        v = x0 + PARTNER_Z * se
    radius_sd = s.sd if (s.observable == "radius" and s.sd is not None) else 0.01
    pt = ridge_partner(sd.params, names, {k0: v}, days=s.healing_days, sd=radius_sd,
                       workers=workers, **options)
    truth_values = {k: float(getattr(sd.params, k)) for k in names}
    until = max([float(sd.day.max()), cut.time + 1.0,
                 *(d for q in samplings for d in (*q.healing_days, *q.post_cut_days))])
    p = _pair(("truth", f"partner ({k0} {PARTNER_Z:g} se lower)"), (truth_values, pt.values),
              sd.params, cut, until, samplings, workers, options)
    fitted = ", ".join(f"{k} = {x:.4g}" for k, x in pt.values.items())
    return replace(p, note=f"partner {fitted} (fitted to the truth's {s.name} healing "
                           f"curve): {_separation_text(p)}")


# -- the datasets in words ---------------------------------------------------------------
def datasets_readme(study: IdentifiabilityStudy) -> str:
    """The README of the synthetic datasets: what they are (SYNTHETIC), the truth, the
    cut, the seed, each file and how to refit and remake them (Markdown)."""
    truth = ", ".join(f"{k} = {v:g} {parameter_info(k).unit}" for k, v in study.truth.items())
    lines = [
        "# Synthetic wound-healing data (identifiability study)",
        "",
        f"**{_SYNTHETIC}.** Every file here is the output of the morphowound model itself "
        "with seeded noise added. None of it was measured.",
        "",
        f"- truth: parameter set `{describe_set(study.data[study.samplings[0].name].params)}` "
        f"({truth}; every other parameter as in bowden2016)",
        f"- rewounding: a cut of radius {study.cut.radius:g} mm at day {study.cut.time:g} "
        "(`cut.toml`); a row on the day of the cut is the wound before the cut",
        f"- seed {study.seed}: sampling i draws its noise from "
        f"`numpy.random.default_rng([{study.seed}, i])`",
        "",
        "| file | what | noise |",
        "| --- | --- | --- |",
    ]
    for s in study.samplings:
        lines.append(f"| `{s.name}_healing.csv` | {s.observable} on days "
                     f"{_days_text(s.healing_days)} | {s.noise_text()} |")
        if s.post_cut_days:
            lines.append(f"| `{s.name}_rewound.csv` | the same rows, and the {s.observable} "
                         f"on days {_days_text(s.post_cut_days)} after the cut | "
                         f"{s.noise_text()} |")
    lines += [
        "",
        "Each file has the columns `day` [day], the observable (`radius` [mm] or `area` "
        "[mm²]) and `sd` (its standard deviation, same unit). Refit them with",
        "",
        "```bash",
        f"morphowound fit {study.samplings[0].name}_healing.csv --free "
        f"{' '.join(study.free)}",
        f"morphowound fit {study.samplings[0].name}_rewound.csv --free "
        f"{' '.join(study.free)} --protocol cut.toml",
        "```",
        "",
        "and remake them, byte for byte, with `morphowound identifiability --out DIR "
        f"--seed {study.seed}` (DIR/data/). See docs/identifiability.md.",
    ]
    return "\n".join(lines) + "\n"
