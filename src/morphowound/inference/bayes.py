r"""Posterior calibration: the distribution of the free parameters given wound data.

:func:`posterior` samples

.. math:: p(\theta \mid y) \propto p(\theta)\, \prod_i \frac{1}{\sqrt{2\pi}\, s_i}
          \exp\Big(-\tfrac12 \big((y_i^{model}(\theta) - y_i)/s_i\big)^2\Big)

for the free parameters :math:`\theta` (symbols of the parameter table, e.g. k [MPa⁻¹
day⁻¹] and f [MPa mm⁻¹]), the data :math:`y_i` (wound radius [mm] or area [mm²], as in
:mod:`~morphowound.inference.calibration`) with known standard deviations :math:`s_i`
(an ``sd`` column or ``sd``), and a prior :math:`p(\theta)` (:class:`Prior`; by default
uniform on the range a fit searches,
:func:`~morphowound.inference.calibration.fit_bounds`: the physical range of Table 1, an
open upper end capped at 10 times the base value). When the sd is unknown (``noise``), every
row has the same sd :math:`\sigma` [unit of the observable], sampled with
:math:`\theta` under its own prior (log-uniform by default, :data:`SIGMA_RANGE`): the
posterior is :math:`p(\theta, \sigma \mid y)`, and the summaries, files, predictions and
criteria carry :math:`\sigma` (named :data:`SIGMA`).

The sampler is emcee's ensemble (Foreman-Mackey et al. 2013) with the differential-evolution
move (ter Braak 2006; Nelson et al. 2014): it needs no gradients, which the model gives
only by finite differences (a run's output jumps by ~1e-7 mm between nearby parameters as
the step sequence changes, docs/calibration.md), and since each proposal moves a walker
along the difference of two others it is affine invariant: it samples the long, thin k-f
ridge of healing data (correlation -0.9) as easily as a round posterior. (On a Gaussian of
that shape, 16 walkers x 500 steps gave an ESS of about 1100 with this move and 220 with
emcee's default stretch move.) Each step moves half the walkers at once, and their
proposals are one batch of runs (:func:`morphowound.batch.run_batch`, threads over the
compiled kernels): every likelihood evaluation is batched.

The walkers start from the Laplace approximation (the least-squares estimate of
:func:`~morphowound.inference.calibration.fit` and its covariance), truncated to the
prior's support; the first ``tune`` steps are discarded. The chains are checked: the
rank-normalised split R-hat (Vehtari et al. 2021) of every parameter at most
:data:`RHAT_MAX`, the bulk and tail effective sample sizes at least :data:`ESS_MIN`, the
mean acceptance fraction within :data:`ACCEPTANCE_RANGE`; a failed check warns
(:class:`~morphowound.errors.ConvergenceWarning`). R-hat and ESS treat each walker as a
chain (as ArviZ's emcee converter does).

The result (:class:`PosteriorResult`) gives the posterior means, sds and equal-tailed
intervals, the posterior predictive band of the healing curve
(:meth:`PosteriorResult.predictive`), what a rewounding cut would add
(:meth:`PosteriorResult.cut_narrowing`), PSIS-LOO (:meth:`PosteriorResult.loo`) for model
comparison (:mod:`~morphowound.inference.comparison`), and the chains as an ArviZ
``InferenceData`` NetCDF file (:meth:`PosteriorResult.to_netcdf`).
See docs/bayes.md.
"""

from __future__ import annotations

import functools
import math
import os
import time as _time
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..batch import Sample, run_batch
from ..errors import ConvergenceWarning, ParameterError
from ..parameters import Parameters, load_parameters, parameter_info, resolve_names
from ..protocols import Cut, Protocol
from ..validation import check_integer, check_number, check_positive, check_threads
from .calibration import (
    OBSERVABLES,
    FitResult,
    ForwardModel,
    WoundData,
    fit,
    read_wound_data,
    wound_data_from_table,
)

if TYPE_CHECKING:
    import arviz as az
    from matplotlib.figure import Figure

__all__ = [
    "ACCEPTANCE_RANGE",
    "ESS_MIN",
    "NOISE_MODES",
    "PRIOR_KINDS",
    "RHAT_MAX",
    "SIGMA",
    "SIGMA_RANGE",
    "CutNarrowing",
    "PosteriorResult",
    "Predictive",
    "Prior",
    "parse_priors",
    "plot_posterior",
    "posterior",
]

Array = npt.NDArray[np.float64]

#: The largest rank-normalised split R-hat [-] that passes. Vehtari et al. (2021) ask for
#: 1.01 of independent chains; the walkers of an ensemble are not independent (each moves
#: along differences of the others), and on a Gaussian of the k-f posterior's shape
#: (correlation -0.88) 16 converged walkers of 500 DE steps reach R-hat up to 1.018 (five
#: seeds; 1.041 at 250 steps), so the limit lies between Vehtari's 1.01 and the older 1.1
#: (Gelman et al., Bayesian Data Analysis, 3rd ed., Sec 11.4).
RHAT_MAX = 1.05
#: The smallest bulk and tail effective sample size [-] that passes (Vehtari et al. 2021:
#: about 100 per chain for four chains; the walkers of an ensemble are not independent
#: chains, so the total is the test).
ESS_MIN = 400.0
#: The mean acceptance fraction [-] of a healthy ensemble (Foreman-Mackey et al. 2013,
#: Sec 4: 0.2-0.5 is typical; outside this wider range the walkers are stuck or the
#: posterior is too flat to sample).
ACCEPTANCE_RANGE = (0.1, 0.9)
#: The prior families and their two numbers (``NAME=KIND:A,B``).
PRIOR_KINDS = {
    "uniform": ("low", "high"),
    "loguniform": ("low", "high"),
    "normal": ("mean", "sd"),
    "lognormal": ("median", "sigma"),
}
#: Runs at most in one posterior (walkers x (tune + steps)): the model's values at every
#: evaluated point are kept (for the pointwise log-likelihood), 200,000 x 25 rows is 40 MB;
#: and at ~5 ms a run, 200,000 runs are about 10 min on two cores.
MAX_EVALUATIONS = 200_000
_SERIES = "wound_radius"
#: How the measurement sd enters (``noise=``): ``known`` (an ``sd`` column or ``sd``),
#: ``estimate`` (one unknown sd sigma for every row, sampled with the parameters) or
#: ``auto`` (known when the data give it, estimated otherwise).
NOISE_MODES = ("auto", "known", "estimate")
#: The name of the estimated noise sd in priors, chains, summaries and files: one
#: standard deviation sigma for every row [unit of the observable: mm for radii, mm2 for
#: areas].
SIGMA = "sigma"
#: The default prior of sigma: log-uniform (density ~ 1/sigma, Jeffreys' prior of a
#: scale, uniform in ln sigma) from ``SIGMA_RANGE[0]`` to ``SIGMA_RANGE[1]`` times the
#: largest absolute data value [-]: for radii up to 4.4 mm, [0.00044, 4.4] mm. The low
#: end (0.4 um on a 4 mm wound) is far finer than any wound measurement, yet still a
#: hundred times the model's accuracy at the data (~1e-6 mm); the high end, noise as large
#: as the values, would leave nothing to fit.
SIGMA_RANGE = (1e-4, 1.0)


# -- priors ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Prior:
    """The prior of one free parameter, truncated to ``[low, high]`` [its unit].

    ``kind`` is one of :data:`PRIOR_KINDS`: ``uniform`` (``a`` = low, ``b`` = high: the
    range itself), ``loguniform`` (density ~ 1/x on [a, b], a > 0), ``normal`` (mean
    ``a``, sd ``b``) or ``lognormal`` (median ``a`` > 0, ``b`` the sd of ln x). Outside
    ``[low, high]`` (the search range of the fit: its physical range by default) the
    density is zero; inside it is normalised to one over the range. ``unit`` is the
    value's unit when it is not a parameter of the table (the noise sd :data:`SIGMA`, in
    the observable's unit); None: the table's.
    """

    name: str
    kind: str
    a: float
    b: float
    low: float
    high: float
    unit: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in PRIOR_KINDS:
            raise ParameterError(
                f"prior of {self.name}: kind {self.kind!r} is not one of "
                f"{', '.join(PRIOR_KINDS)}", name=self.name, value=self.kind,
                valid=", ".join(PRIOR_KINDS))
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ParameterError(f"prior of {self.name}: range [{self.low}, {self.high}] must be "
                                 "finite with low < high", name=self.name,
                                 value=(self.low, self.high), valid="finite low < high")
        if self.kind in ("uniform", "loguniform") and not self.a < self.b:
            raise ParameterError(f"prior of {self.name}: {self.kind}:{self.a:g},{self.b:g} "
                                 "needs low < high", name=self.name, value=(self.a, self.b),
                                 valid="low < high")
        if self.kind == "loguniform" and not self.a > 0:
            raise ParameterError(f"prior of {self.name}: loguniform low = {self.a:g} must be "
                                 "> 0", name=self.name, value=self.a, valid="(0, inf)")
        if self.kind in ("normal", "lognormal") and not self.b > 0:
            what = "sd" if self.kind == "normal" else "sigma (the sd of ln x)"
            raise ParameterError(f"prior of {self.name}: {what} = {self.b:g} must be > 0",
                                 name=self.name, value=self.b, valid="(0, inf)")
        if self.kind == "lognormal" and not self.a > 0:
            raise ParameterError(f"prior of {self.name}: lognormal median = {self.a:g} must "
                                 "be > 0", name=self.name, value=self.a, valid="(0, inf)")
        if self._mass() <= 0.0:
            raise ParameterError(
                f"prior of {self.name}: {self.text()} puts no mass on the range "
                f"[{self.low:g}, {self.high:g}] {self.unit_text()}",
                name=self.name, value=self.text(), valid=f"[{self.low:g}, {self.high:g}]")

    def _dist(self) -> Any:
        return self._frozen

    @functools.cached_property
    def _frozen(self) -> Any:
        # made once: a scipy.stats distribution takes about 0.5 ms to build, and the
        # sampler asks for the prior density at every step (1 ms a call before)
        from scipy import stats

        if self.kind == "uniform":
            return stats.uniform(loc=self.a, scale=self.b - self.a)
        if self.kind == "loguniform":
            return stats.loguniform(self.a, self.b)
        if self.kind == "normal":
            return stats.norm(loc=self.a, scale=self.b)
        return stats.lognorm(self.b, scale=self.a)

    def _mass(self) -> float:
        return self._mass_on_range

    @functools.cached_property
    def _mass_on_range(self) -> float:
        d = self._dist()
        return float(d.cdf(self.high) - d.cdf(self.low))

    def logpdf(self, x: Array) -> Array:
        """ln p(x) [ln of 1/unit]; -inf outside the support."""
        x = np.asarray(x, dtype=float)
        with np.errstate(divide="ignore"):
            out = np.asarray(self._dist().logpdf(x), dtype=float) - math.log(self._mass())
        return np.where((x >= self.low) & (x <= self.high), out, -np.inf)

    def sample(self, rng: np.random.Generator, size: int) -> Array:
        """``size`` draws from the truncated prior (inverse CDF) [its unit]."""
        d = self._dist()
        lo, hi = float(d.cdf(self.low)), float(d.cdf(self.high))
        return np.clip(np.asarray(d.ppf(rng.uniform(lo, hi, size)), dtype=float),
                       self.low, self.high)

    def text(self) -> str:
        """``kind:a,b`` as given to ``--prior``."""
        return f"{self.kind}:{self.a:g},{self.b:g}"

    def unit_text(self) -> str:
        """The unit of the value: ``unit``, else the parameter table's."""
        return self.unit if self.unit is not None else parameter_info(self.name).unit

    def describe(self) -> str:
        """The prior in words, with its range and unit."""
        unit = self.unit_text()
        a, b = PRIOR_KINDS[self.kind]
        body = (f"uniform on [{self.low:g}, {self.high:g}]" if self.kind == "uniform"
                else f"{self.kind} ({a} {self.a:g}, {b} {self.b:g}) on [{self.low:g}, "
                     f"{self.high:g}]")
        return f"{self.name}: {body} {unit}".rstrip()


def parse_priors(texts: Sequence[str]) -> dict[str, tuple[str, float, float]]:
    """Parse ``NAME=KIND:A,B`` (as given to ``--prior``) into ``{name: (kind, a, b)}``.

    ``KIND`` is one of :data:`PRIOR_KINDS`: ``uniform:LOW,HIGH``,
    ``loguniform:LOW,HIGH``, ``normal:MEAN,SD``, ``lognormal:MEDIAN,SIGMA`` (SIGMA the sd
    of ln x), in the parameter's unit (SIGMA without unit).
    """
    out: dict[str, tuple[str, float, float]] = {}
    for text in texts:
        name, eq, rest = text.partition("=")
        kind, colon, numbers = rest.partition(":")
        parts = numbers.split(",")
        kind = kind.strip().lower()
        if not eq or not colon or len(parts) != 2 or not name.strip():
            raise ParameterError(f"--prior expects NAME=KIND:A,B (e.g. k=lognormal:0.2,0.5), "
                                 f"got {text!r}", name="--prior", value=text,
                                 valid="NAME=KIND:A,B")
        if kind not in PRIOR_KINDS:
            raise ParameterError(f"--prior {text!r}: kind {kind!r} is not one of "
                                 f"{', '.join(PRIOR_KINDS)}", name="--prior", value=kind,
                                 valid=", ".join(PRIOR_KINDS))
        try:
            a, b = float(parts[0]), float(parts[1])
        except ValueError:
            raise ParameterError(f"--prior {text!r}: A and B must be numbers",
                                 name="--prior", value=text, valid="NAME=KIND:A,B") from None
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ParameterError(f"--prior {text!r}: A and B must be finite", name="--prior",
                                 value=text, valid="finite numbers")
        key = name.strip()
        if key in out:
            raise ParameterError(f"--prior: {key} is given twice", name="--prior", value=text,
                                 valid="one prior per parameter")
        out[key] = (kind, a, b)
    return out


def _priors(names: tuple[str, ...], given: Mapping[str, Any] | None,
            box: Mapping[str, tuple[float, float]], check_only: bool = False
            ) -> dict[str, Prior]:
    """A :class:`Prior` per free name: the given ones (truncated to ``box``), uniform on
    ``box`` for the others. ``check_only``: check the names and the texts only."""
    spec: dict[str, Any] = {}
    if given:
        keys = resolve_names(list(given), "priors: ")
        for raw, key in zip(given, keys, strict=True):
            spec[key] = given[raw]
        extra = [k for k in spec if k not in names]
        if extra:
            raise ParameterError(f"priors for {', '.join(extra)}, which are not free "
                                 f"(free: {', '.join(names)})", name="priors", value=extra,
                                 valid=", ".join(names))
    out: dict[str, Prior] = {}
    if check_only:
        for k, s in spec.items():
            if isinstance(s, str):
                parse_priors([f"{k}={s}"])
        return out
    for k in names:
        lo, hi = box[k]
        s = spec.get(k)
        if s is None:
            out[k] = Prior(k, "uniform", lo, hi, lo, hi)
        elif isinstance(s, Prior):
            out[k] = Prior(k, s.kind, s.a, s.b, max(lo, s.low), min(hi, s.high))
        elif isinstance(s, str):
            kind, a, b = parse_priors([f"{k}={s}"])[k]
            out[k] = _truncated(k, kind, a, b, lo, hi)
        elif isinstance(s, Sequence) and len(s) == 3:
            kind, a, b = str(s[0]).lower(), float(s[1]), float(s[2])
            out[k] = _truncated(k, kind, a, b, lo, hi)
        else:
            raise ParameterError(f"prior of {k} = {s!r}: give 'KIND:A,B', (kind, a, b) or a "
                                 "Prior", name=k, value=s, valid="KIND:A,B")
    return out


def _truncated(name: str, kind: str, a: float, b: float, lo: float, hi: float) -> Prior:
    if kind in ("uniform", "loguniform"):  # its own range, inside the valid one
        low, high = max(lo, a), min(hi, b)
        if not low < high:
            raise ParameterError(f"prior of {name}: {kind}:{a:g},{b:g} does not overlap the "
                                 f"range [{lo:g}, {hi:g}] {parameter_info(name).unit}",
                                 name=name, value=(a, b), valid=f"[{lo:g}, {hi:g}]")
        return Prior(name, kind, a, b, low, high)
    return Prior(name, kind, a, b, lo, hi)


def _prior_bounds(names: tuple[str, ...], given: Mapping[str, Any] | None,
                  bounds: Mapping[str, Sequence[float]] | None
                  ) -> dict[str, tuple[float, float]] | None:
    """The search ranges of the fit: ``bounds``, widened to a uniform or log-uniform
    prior's own range where one is given (its range is the support)."""
    out = {k: (float(v[0]), float(v[1])) for k, v in dict(bounds or {}).items()}
    if given:
        for raw, key in zip(given, resolve_names(list(given), "priors: "), strict=True):
            s = given[raw]
            if isinstance(s, str):
                s = parse_priors([f"{key}={s}"])[key]
            if isinstance(s, Prior):
                s = (s.kind, s.a, s.b)
            if (isinstance(s, Sequence) and len(s) == 3 and str(s[0]) in
                    ("uniform", "loguniform") and key in names and key not in out):
                out[key] = (float(s[1]), float(s[2]))
    return out or None


def _sigma_prior(spec: Any, data: WoundData) -> Prior:
    """The prior of the noise sd :data:`SIGMA` [unit of the data's observable].

    Default: log-uniform on :data:`SIGMA_RANGE` times the largest absolute data value. A
    given ``uniform`` or ``loguniform`` prior has its own range as support (its low end
    must be > 0: the walkers move ln sigma); ``normal`` (``normal:0,S`` is a half-normal
    of scale S) and ``lognormal`` are truncated to the default range.
    """
    unit = OBSERVABLES[data.observables[0]].unit
    top = float(np.max(np.abs(data.value)))
    if not (math.isfinite(top) and top > 0):
        raise ParameterError(f"{data.source}: every value is 0; the noise sd cannot be "
                             "estimated from such data (give sd)", name="sd", value=None,
                             valid="(0, inf)")
    lo, hi = SIGMA_RANGE[0] * top, SIGMA_RANGE[1] * top
    if spec is None:
        return Prior(SIGMA, "loguniform", lo, hi, lo, hi, unit)
    if isinstance(spec, Prior):
        kind, a, b = spec.kind, spec.a, spec.b
    elif isinstance(spec, str):
        kind, a, b = parse_priors([f"{SIGMA}={spec}"])[SIGMA]
    elif isinstance(spec, Sequence) and len(spec) == 3:
        kind, a, b = str(spec[0]).lower(), float(spec[1]), float(spec[2])
    else:
        raise ParameterError(f"prior of {SIGMA} = {spec!r}: give 'KIND:A,B', (kind, a, b) or "
                             "a Prior", name=SIGMA, value=spec, valid="KIND:A,B")
    if kind in ("uniform", "loguniform"):
        if not a > 0:
            raise ParameterError(f"prior of {SIGMA}: {kind}:{a:g},{b:g} needs a low end > 0 "
                                 f"{unit} (the walkers move ln {SIGMA})", name=SIGMA,
                                 value=(a, b), valid=f"0 < low < high [{unit}]")
        return Prior(SIGMA, kind, a, b, a, b, unit)
    return Prior(SIGMA, kind, a, b, lo, hi, unit)


def _noise_mode(noise: str, wd: WoundData, sd: float | None) -> bool:
    """Whether the noise sd is estimated (True) or known, by ``noise`` and the data."""
    if not isinstance(noise, str) or noise not in NOISE_MODES:
        raise ParameterError(f"noise = {noise!r}; choose one of {', '.join(NOISE_MODES)}",
                             name="noise", value=noise, valid=", ".join(NOISE_MODES))
    known = sd is not None or wd.has_sd
    if noise == "known" and not known:
        raise ParameterError(
            f"{wd.source}: noise = 'known' needs the measurement sd: give an sd column or "
            "sd= (--sd) [unit of the observable], or noise='estimate' (--noise estimate) to "
            f"sample it as {SIGMA}", name="sd", value=None, valid="(0, inf)")
    if noise == "estimate" and sd is not None:
        raise ParameterError(f"sd = {sd!r} is given and noise = 'estimate' asks to estimate "
                             "it: give one of them", name="sd", value=sd,
                             valid="sd with noise='known' or 'auto'; no sd with 'estimate'")
    estimate = noise == "estimate" or (noise == "auto" and not known)
    if estimate and len(wd.observables) > 1:
        raise ParameterError(
            f"{wd.source}: the data hold {' and '.join(wd.observables)} rows; one noise sd "
            f"cannot serve both units: choose one with observable= (--observable) or give "
            "their sd", name="observable", value=None, valid=", ".join(wd.observables))
    return estimate


# -- the posterior -----------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Predictive:
    """A posterior predictive band of one observable over time.

    ``times`` [day]; ``curves`` the model's values for ``draws`` posterior draws (draw,
    time) [unit of the observable]; ``lower``/``median``/``upper`` their pointwise
    quantiles at ``level`` (equal-tailed): the band of the curve itself. ``noise_lower``/
    ``noise_upper`` widen it by the measurement noise (a Gaussian of sd ``sd`` added to each
    curve: where a new measurement would fall; with the noise estimated, each draw's own
    sigma, and ``sd`` their median). ``protocol`` is the experiment of the runs.
    """

    times: Array
    curves: Array
    lower: Array
    median: Array
    upper: Array
    noise_lower: Array
    noise_upper: Array
    level: float
    observable: str
    sd: float
    protocol: Protocol | None
    failed: int = 0

    @property
    def width(self) -> Array:
        """The width of the band of the curve, upper - lower [unit of the observable]."""
        return self.upper - self.lower


@dataclass(frozen=True, eq=False)
class CutNarrowing:
    """How much the radii after a rewounding cut would narrow the posterior.

    Preposterior analysis by importance reweighting: ``draws`` posterior draws are run
    with the cut (``cut``: its day [day] and radius [mm]); the observations the cut would
    give are taken to be the median prediction at the days ``after`` the cut [day] with
    noise sd ``sd`` [mm], and each draw is weighted by their likelihood. ``sd_before`` and
    ``sd_after`` are each parameter's posterior sd without and with those data [its unit],
    ``ratio`` their quotient [-] (below 1: the cut narrows the posterior); ``weight_ess``
    the effective sample size of the weights [-] (a few dozen or fewer: the cut is so
    informative that the healing posterior's draws cannot say by how much, and the ratio is
    an upper bound of the narrowing's quality). ``spread`` is the width of the 95 % band
    of the post-cut radii [mm] at each day of ``after``.
    """

    cut: Cut
    after: Array
    sd: float
    sd_before: dict[str, float]
    sd_after: dict[str, float]
    weight_ess: float
    spread: Array
    draws: int

    @property
    def ratio(self) -> dict[str, float]:
        """``sd_after / sd_before`` per parameter [-]."""
        return {k: self.sd_after[k] / self.sd_before[k] if self.sd_before[k] > 0 else math.nan
                for k in self.sd_before}

    def to_json(self) -> dict[str, Any]:
        """Plain JSON values."""
        return {"cut": {"day": self.cut.time, "radius": self.cut.radius},
                "after": [float(x) for x in self.after], "sd": self.sd,
                "sd_before": self.sd_before, "sd_after": self.sd_after, "ratio": self.ratio,
                "weight_ess": self.weight_ess, "band_width": [float(x) for x in self.spread],
                "draws": self.draws}


@dataclass(frozen=True, eq=False)
class PosteriorResult:
    """What :func:`posterior` sampled. Values are in the units of the parameter table.

    ``chains`` is ``{name: array (walker, draw)}`` after tuning; ``log_likelihood`` the
    pointwise ln p(y_i | theta) (walker, draw, row) [-]; ``predicted`` the model at the rows
    for each draw (walker, draw, row) [unit of each row]; ``fit`` the least-squares fit the
    walkers started from (its estimates, profile-likelihood intervals when profiled, AIC,
    BIC, goodness of fit). ``rhat``, ``ess_bulk`` and ``ess_tail`` are per parameter;
    ``acceptance`` the mean acceptance fraction; ``converged`` whether every check passed,
    ``problems`` the failed checks in words. ``evaluations`` counts the likelihood
    evaluations (runs of the model, each wound protocol one run), ``seconds`` the wall
    time of the sampling [s].

    With the noise estimated (``noise == "estimated"``), ``chains["sigma"]`` holds the
    sampled noise sd [unit of the observable] beside the free parameters, with its prior
    ``sigma_prior``; the summary, the diagnostics, the files, the predictive noise and
    ``log_likelihood`` (hence LOO and WAIC) use each draw's sigma.
    """

    names: tuple[str, ...]
    chains: dict[str, Array]
    log_likelihood: Array
    predicted: Array
    log_prior: Array
    priors: dict[str, Prior]
    fit: FitResult
    rhat: dict[str, float]
    ess_bulk: dict[str, float]
    ess_tail: dict[str, float]
    acceptance: float
    problems: tuple[str, ...]
    walkers: int
    tune: int
    steps: int
    evaluations: int
    failed_evaluations: int
    seconds: float
    seed: int
    level: float = 0.95
    executor: Executor | None = field(default=None, repr=False)
    sigma_prior: Prior | None = None

    @property
    def noise(self) -> str:
        """``known`` (the data's sd) or ``estimated`` (sigma sampled)."""
        return "known" if self.sigma_prior is None else "estimated"

    @property
    def sampled(self) -> tuple[str, ...]:
        """The free names, and :data:`SIGMA` when the noise is estimated."""
        return self.names + (() if self.sigma_prior is None else (SIGMA,))

    def unit(self, name: str) -> str:
        """The unit of a sampled quantity (the observable's for :data:`SIGMA`)."""
        if name == SIGMA and self.sigma_prior is not None:
            return self.sigma_prior.unit_text()
        return parameter_info(name).unit

    def noise_sd(self) -> Array:
        """The measurement sd of each row [its unit]: the known one, or the posterior
        median of sigma."""
        if self.sigma_prior is None:
            return np.asarray(self.fit.sd, dtype=float)
        return np.full(len(self.data), float(np.median(self.chains[SIGMA])))

    @property
    def converged(self) -> bool:
        """Whether R-hat, the ESS and the acceptance passed their checks."""
        return not self.problems

    @property
    def data(self) -> WoundData:
        """The data the posterior conditions on."""
        return self.fit.data

    def draws(self) -> Array:
        """Every draw, flattened: an array (sample, parameter) in the order of ``names``."""
        return np.stack([self.chains[k].reshape(-1) for k in self.names], axis=1)

    def summary(self, level: float | None = None) -> dict[str, dict[str, Any]]:
        """``{name: {"mean", "sd", "median", "interval": [lo, hi]}}``: the posterior mean,
        sd, median and equal-tailed interval at ``level`` (default: the result's, 0.95)
        [the parameter's unit]; with the noise estimated also ``"sigma"`` [unit of the
        observable]."""
        lev = self.level if level is None else check_number(
            level, "level", low=0.0, high=1.0, low_open=True, high_open=True)
        q = (0.5 * (1 - lev), 0.5 * (1 + lev))
        out: dict[str, dict[str, Any]] = {}
        for k in self.sampled:
            x = self.chains[k].reshape(-1)
            lo, hi = np.quantile(x, q)
            out[k] = {"mean": float(x.mean()), "sd": float(x.std(ddof=1)),
                      "median": float(np.median(x)), "interval": [float(lo), float(hi)]}
        return out

    def correlation(self) -> Array:
        """The posterior correlation matrix of the free parameters [-] (order of ``names``)."""
        d = self.draws()
        return np.atleast_2d(np.corrcoef(d, rowvar=False))

    # -- criteria
    def _loo(self) -> Any:
        az = _arviz()
        # a high Pareto k is reported by loo(); a row whose log-likelihood is the same for
        # every draw makes ArviZ's Pareto fit overflow (its elpd is exact all the same)
        with warnings.catch_warnings(), np.errstate(over="ignore", divide="ignore",
                                                     invalid="ignore"):
            warnings.simplefilter("ignore", UserWarning)
            return az.loo(self.inference_data(), pointwise=True)

    def loo(self) -> dict[str, float]:
        """PSIS-LOO (Vehtari, Gelman & Gabry 2017) with ArviZ: ``elpd_loo`` (the expected
        log predictive density of a left-out data point, summed) [-], its standard error
        ``se``, the effective number of parameters ``p_loo``, ``looic`` = -2 elpd_loo and
        the largest Pareto shape ``pareto_k_max`` (above 0.7 the estimate is unreliable for
        that point). A row whose log-likelihood is the same for every draw (a day before
        contraction starts, which the free parameters do not move) leaves exactly its
        log-likelihood and is left out of ``pareto_k_max`` (its Pareto fit is undefined)."""
        res = self._loo()
        k = np.asarray(res.pareto_k, dtype=float)
        ll = self.log_likelihood.reshape(-1, self.log_likelihood.shape[-1])
        moves = np.ptp(ll, axis=0) > 1e-9 * max(1.0, float(np.abs(ll).max()))
        k = k[moves]
        return {"elpd_loo": float(res.elpd_loo), "se": float(res.se),
                "p_loo": float(res.p_loo), "looic": -2.0 * float(res.elpd_loo),
                "pareto_k_max": float(np.max(k)) if k.size else 0.0}

    def loo_pointwise(self) -> Array:
        """The PSIS-LOO elpd of each data row [-] (they sum to ``loo()["elpd_loo"]``)."""
        return np.asarray(self._loo().loo_i, dtype=float)

    def waic(self) -> dict[str, float]:
        """WAIC with ArviZ: ``elpd_waic`` [-], its standard error ``se``, ``p_waic``."""
        az = _arviz()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            res = az.waic(self.inference_data())
        return {"elpd_waic": float(res.elpd_waic), "se": float(res.se),
                "p_waic": float(res.p_waic)}

    # -- ArviZ and files
    def inference_data(self) -> az.InferenceData:
        """The chains as an ArviZ ``InferenceData``: groups ``posterior`` (one variable per
        free parameter, and ``sigma`` when the noise is estimated; dims chain = walker,
        draw), ``log_likelihood`` (``y``: chain, draw, row; with each draw's sigma),
        ``posterior_predictive`` (``y``: the model plus its noise), ``sample_stats``
        (``lp``: the log density the walkers sampled; ``log_prior``, in the walkers'
        coordinates: ln p(theta), plus ln p(sigma) + ln sigma with the noise estimated),
        ``observed_data`` (``y``) and ``constant_data`` (``day`` [day], the observable of
        each row, and its ``sd`` when known), units in the attributes, ``noise`` (known
        or estimated) in the file's."""
        az = _arviz()
        wd = self.data
        rng = np.random.default_rng([self.seed, 1])
        scale = (self.fit.sd if self.sigma_prior is None
                 else self.chains[SIGMA][..., None])
        noise = rng.standard_normal(self.predicted.shape) * scale
        coords = {"row": np.arange(len(wd))}
        dims = {"y": ["row"], "day": ["row"], "sd": ["row"], "observable": ["row"]}
        units = {k: self.unit(k) for k in self.sampled}
        constant = {"day": np.asarray(wd.day, dtype=float),
                    "observable": np.array(wd.observable, dtype=str)}
        if self.sigma_prior is None:  # estimated: sigma is in the posterior group
            constant["sd"] = np.asarray(self.fit.sd, dtype=float)
        idata = az.from_dict(
            posterior={k: self.chains[k] for k in self.sampled},
            log_likelihood={"y": self.log_likelihood},
            posterior_predictive={"y": self.predicted + noise},
            sample_stats={"lp": self.log_likelihood.sum(axis=-1) + self.log_prior,
                          "log_prior": self.log_prior},
            observed_data={"y": np.asarray(wd.value, dtype=float)},
            constant_data=constant,
            coords=coords, dims=dims,
            attrs={"inference_library": "emcee", "source": wd.source,
                   "free": ",".join(self.names), "walkers": self.walkers,
                   "tune": self.tune, "steps": self.steps, "seed": self.seed,
                   "noise": self.noise,
                   "priors": "; ".join(p.describe() for p in self._all_priors()),
                   "units": "; ".join(f"{k} [{u}]" for k, u in units.items())})
        for k in self.sampled:
            idata.posterior[k].attrs["units"] = units[k]
        idata.constant_data["day"].attrs["units"] = "day"
        return idata

    def _all_priors(self) -> list[Prior]:
        return [self.priors[k] for k in self.names] + (
            [] if self.sigma_prior is None else [self.sigma_prior])

    def to_netcdf(self, path: str | os.PathLike[str]) -> Path:
        """Write :meth:`inference_data` to ``path`` (NetCDF 4, atomically: a failure
        leaves no file). ``arviz.from_netcdf(path)`` reads it back."""
        from .._io import atomic_write

        idata = self.inference_data()

        def write(tmp: str) -> None:
            idata.to_netcdf(tmp, engine="h5netcdf")

        return atomic_write(path, write)

    # -- predictions
    def predictive(self, times: Sequence[float] | Array | None = None, *, draws: int = 200,
                   protocol: Protocol | None = None, observable: str | None = None,
                   level: float | None = None, seed: int = 0, workers: int | None = None
                   ) -> Predictive:
        """The posterior predictive band of the healing curve.

        ``draws`` posterior draws (chosen at random, seeded by ``seed``) are run to the
        last of ``times`` [day] (default: 0 to the data's end every 0.25 day) with
        ``protocol`` (default: the first wound's), giving the band of ``observable``
        (default: the data's first) at ``level`` (default: the result's).
        """
        check_integer(draws, "draws", low=1, high=100_000)
        lev = self.level if level is None else check_number(
            level, "level", low=0.0, high=1.0, low_open=True, high_open=True)
        obs = self.data.observables[0] if observable is None else observable
        if obs not in OBSERVABLES:
            raise ParameterError(f"observable = {obs!r}; choose one of "
                                 f"{', '.join(OBSERVABLES)}", name="observable", value=obs,
                                 valid=", ".join(OBSERVABLES))
        proto = protocol if protocol is not None else self.fit.protocols.get(
            self.data.wounds[0])
        t = (np.linspace(0.0, self.fit.until, round(self.fit.until * 4) + 1) if times is None
             else np.unique(np.asarray(times, dtype=float)))
        if t.size == 0 or not np.all(np.isfinite(t)) or t[0] < 0:
            raise ParameterError(f"times = {times!r}: give finite days >= 0", name="times",
                                 value=times, valid="finite days >= 0")
        if self.sigma_prior is not None and obs != self.data.observables[0]:
            raise ParameterError(
                f"observable = {obs!r}: the noise sd was estimated for "
                f"{self.data.observables[0]} [{self.sigma_prior.unit_text()}] only",
                name="observable", value=obs, valid=self.data.observables[0])
        idx = self._thinned_index(draws, seed)
        theta = self.draws()[idx]
        curves, failed = self._run(theta, proto, t, workers)
        curves = OBSERVABLES[obs].predict(curves)
        rows = [i for i, o in enumerate(self.data.observable) if o == obs]
        good = np.all(np.isfinite(curves), axis=1)
        if self.sigma_prior is None:
            sd = float(np.median(self.fit.sd[rows])) if rows else float(
                np.median(self.fit.sd))
            scale = np.full(int(good.sum()), sd)
        else:  # each draw's curve with its own sigma
            scale = self.chains[SIGMA].reshape(-1)[idx][good]
            sd = float(np.median(self.chains[SIGMA]))
        q = (0.5 * (1 - lev), 0.5, 0.5 * (1 + lev))
        ok = curves[good]
        if ok.shape[0] == 0:
            raise ParameterError("every posterior draw failed to run with this protocol",
                                 name="protocol", value=proto, valid="a protocol that runs")
        lo, med, hi = np.quantile(ok, q, axis=0)
        rng = np.random.default_rng([seed, 2])
        noisy = ok + scale[:, None] * rng.standard_normal(ok.shape)
        nlo, nhi = np.quantile(noisy, (q[0], q[2]), axis=0)
        return Predictive(t, curves, lo, med, hi, nlo, nhi, float(lev), obs, sd, proto,
                          failed)

    def cut_narrowing(self, cut: Cut, after: Sequence[float] = (0.1, 0.25, 0.5, 1, 2, 3, 5),
                      *, sd: float | None = None, draws: int = 400, seed: int = 0,
                      workers: int | None = None) -> CutNarrowing:
        """How much the radii after the rewounding ``cut`` would narrow the posterior
        (:class:`CutNarrowing`): ``draws`` posterior draws run with the cut, the radii at
        ``cut.time + after`` [day] measured with sd ``sd`` [mm] (default: the data's
        median sd when it is a radius, or the posterior median of sigma when the noise
        of radii was estimated; else 0.01 mm)."""
        if not isinstance(cut, Cut):
            raise ParameterError(f"cut = {cut!r} is not a Cut", name="cut", value=cut,
                                 valid="a morphowound.Cut")
        check_integer(draws, "draws", low=10, high=100_000)
        dt = np.asarray([check_positive(x, "after", unit="day") for x in after], dtype=float)
        if dt.size == 0:
            raise ParameterError("after is empty: give the days after the cut to measure",
                                 name="after", value=after, valid="days > 0")
        if sd is None:
            radius_rows = [i for i, o in enumerate(self.data.observable) if o == "radius"]
            sd = (float(np.median(self.noise_sd()[radius_rows])) if radius_rows
                  else 0.01)
        sd = check_positive(sd, "sd", unit="mm")
        base_proto = self.fit.protocols.get(self.data.wounds[0])
        steps = (*(base_proto.steps if base_proto is not None else ()), cut)
        t = cut.time + dt
        theta = self._thinned(draws, seed)
        a, _ = self._run(theta, Protocol(steps), t, workers)
        ok = np.all(np.isfinite(a), axis=1)
        theta, a = theta[ok], a[ok]
        y_obs = np.median(a, axis=0)
        logw = -0.5 * np.sum(((a - y_obs) / sd) ** 2, axis=1)
        w = np.exp(logw - logw.max())
        w /= w.sum()
        ess = float(1.0 / np.sum(w**2))
        before, after_sd = {}, {}
        for j, k in enumerate(self.names):
            x = theta[:, j]
            before[k] = float(x.std(ddof=1))
            mean = float(np.sum(w * x))
            after_sd[k] = float(math.sqrt(max(np.sum(w * (x - mean) ** 2), 0.0)))
        lo, hi = np.quantile(a, (0.025, 0.975), axis=0)
        return CutNarrowing(cut, dt, float(sd), before, after_sd, ess, hi - lo, int(ok.sum()))

    def _thinned_index(self, draws: int, seed: int) -> npt.NDArray[np.intp]:
        """``draws`` indices into the flattened draws, at random (seeded), sorted."""
        n = self.walkers * self.steps
        rng = np.random.default_rng([seed, 3])
        return np.sort(rng.choice(n, size=min(int(draws), n), replace=False))

    def _thinned(self, draws: int, seed: int) -> Array:
        return self.draws()[self._thinned_index(draws, seed)]

    def _run(self, theta: Array, protocol: Protocol | None, t: Array,
             workers: int | None) -> tuple[Array, int]:
        """The wound radius [mm] at ``t`` for each row of ``theta`` (NaN: a failed run; 0
        after a closure)."""
        base = self.fit.base
        samples = []
        for x in theta:
            try:
                p = base.with_values(**dict(zip(self.names, map(float, x), strict=True)))
                samples.append(Sample(p, protocol))
            except ParameterError as exc:
                samples.append(Sample(None, invalid=str(exc)))
        kw = dict(until=float(t[-1]), times=t, outputs=(_SERIES,),
                  workers=check_threads(workers), **self.fit.options)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                outs = run_batch(samples, executor=self.executor, **kw)
            except RuntimeError as exc:  # the sampler's pool was shut down since: the
                if "after shutdown" not in str(exc):  # same runs here (a run does not
                    raise  # depend on where it runs)
                outs = run_batch(samples, **kw)
        _summarise(caught, len(samples))
        out = np.full((len(samples), t.size), np.nan)
        failed = 0
        for i, o in enumerate(outs):
            a = np.array(o.series[_SERIES], dtype=float)
            if o.status == "closed":
                a = np.where(np.isnan(a), 0.0, a)
            elif o.status in ("failed", "invalid"):
                failed += 1
            out[i] = a
        return out, failed

    # -- reports
    def to_json(self) -> dict[str, Any]:
        """The fit's JSON
        (:meth:`~morphowound.inference.calibration.FitResult.to_json`) with ``posterior``
        (``{name: {"mean", "sd", "median", "interval"}}``, with ``sigma`` [unit of the
        observable] when the noise is estimated), ``rhat``, ``ess`` (bulk), ``ess_tail``,
        ``acceptance``, ``converged``, ``problems``, ``priors``, ``noise`` (``mode``:
        known or estimated, ``unit``, sigma's ``prior``), ``loo``, ``sampler``; NaN and
        infinities become None."""
        def num(v: Any) -> float | None:
            x = float(v)
            return x if math.isfinite(x) else None

        out = self.fit.to_json()
        loo = self.loo()
        out.update({
            "posterior": self.summary(),
            "posterior_level": self.level,
            "posterior_correlation": {a: {b: num(self.correlation()[i, j])
                                          for j, b in enumerate(self.names)}
                                      for i, a in enumerate(self.names)},
            "rhat": {k: num(v) for k, v in self.rhat.items()},
            "ess": {k: num(v) for k, v in self.ess_bulk.items()},
            "ess_tail": {k: num(v) for k, v in self.ess_tail.items()},
            "acceptance": num(self.acceptance),
            "converged": self.converged,
            "problems": list(self.problems),
            "priors": {p.name: p.describe() for p in self._all_priors()},
            "noise": {"mode": self.noise,
                      "unit": (OBSERVABLES[self.data.observables[0]].unit
                               if len(self.data.observables) == 1 else None),
                      "prior": None if self.sigma_prior is None
                      else self.sigma_prior.describe()},
            "loo": {k: num(v) for k, v in loo.items()},
            "sampler": {"name": "emcee", "walkers": self.walkers, "tune": self.tune,
                        "steps": self.steps, "draws": self.walkers * self.steps,
                        "evaluations": self.evaluations,
                        "failed_evaluations": self.failed_evaluations,
                        "seconds": num(self.seconds), "seed": self.seed},
        })
        return out

    def table(self) -> str:
        """A readable summary: posterior means, sds and intervals beside the fit's
        estimates and profile intervals, the diagnostics."""
        pct = f"{100 * self.level:g} %"
        s = self.summary()

        def end(v: float | None) -> str:
            return "open" if v is None else f"{v:.5g}"

        lines = [f"posterior of {', '.join(self.names)} given {self.fit.n_data} "
                 f"{' and '.join(self.data.observables)} values ({self.walkers} walkers x "
                 f"{self.steps} steps after {self.tune} tuning steps; {self.evaluations} "
                 f"runs in {self.seconds:.1f} s)", "",
                 f"{'parameter':<10}{'mean':>11}{'sd':>11}   {pct + ' interval':<24}"
                 f"{'fit':>10}   {'profile interval':<24}{'R-hat':>7}{'ESS':>8}   unit"]
        for k in self.sampled:
            lo, hi = s[k]["interval"]
            if k in self.names:
                plo, phi = self.fit.intervals[k]
                prof = f"[{end(plo)}, {end(phi)}]" if self.fit.profiles else "(not profiled)"
                estimate = self.fit.estimates[k]
            else:  # sigma: the fit's sqrt(2 cost / (n - p))
                prof, estimate = "(noise sd)", float(self.fit.sd[0])
            lines.append(f"{k:<10}{s[k]['mean']:>11.5g}{s[k]['sd']:>11.4g}   "
                         f"{f'[{lo:.5g}, {hi:.5g}]':<24}{estimate:>10.5g}   "
                         f"{prof:<24}{self.rhat[k]:>7.3f}{self.ess_bulk[k]:>8.0f}   "
                         f"{self.unit(k)}")
        if len(self.names) > 1:
            c = self.correlation()
            pairs = [f"{a}-{b} {c[i, j]:.3f}" for i, a in enumerate(self.names)
                     for j, b in enumerate(self.names) if j > i]
            lines += ["", "posterior correlation: " + ", ".join(pairs)]
        loo = self.loo()
        noise = ("noise: known sd" if self.sigma_prior is None else
                 f"noise: one sd {SIGMA} for every row, estimated with the parameters")
        lines += ["", noise,
                  "priors: " + "; ".join(p.describe() for p in self._all_priors()),
                  f"acceptance {self.acceptance:.3f}; PSIS-LOO elpd {loo['elpd_loo']:.2f} "
                  f"(se {loo['se']:.2f}, p_loo {loo['p_loo']:.2f}); fit: "
                  f"{self.fit.goodness_text()}, AIC {self.fit.aic:.2f}, BIC {self.fit.bic:.2f}",
                  "diagnostics: " + ("converged (R-hat <= "
                                     f"{RHAT_MAX:g}, ESS >= {ESS_MIN:g})" if self.converged
                                     else "NOT converged: " + "; ".join(self.problems))]
        return "\n".join(lines)


def _arviz() -> Any:
    """ArviZ, imported on first use (it takes seconds); its notice of a coming refactor
    (a FutureWarning, once a day) is not ours to show."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        import arviz as az
    return az


def _wound_data(data: Any, observable: str | None) -> WoundData:
    if isinstance(data, str | os.PathLike):
        return read_wound_data(data, observable=observable)
    return wound_data_from_table(data, observable=observable)


class _Target:
    """The vectorised log posterior emcee calls: one batch of runs per call; the model's
    values at every evaluated point kept for the pointwise log-likelihood.

    A walker's coordinates are the free parameters, and with ``sigma_prior`` ln sigma
    last (sigma the noise sd [unit of the data]); its density in ln sigma is p(sigma)
    sigma (the Jacobian). The model runs depend on the parameters only: a proposal that
    moved ln sigma alone is not run again."""

    def __init__(self, model: ForwardModel, priors: Sequence[Prior], workers: int,
                 sigma_prior: Prior | None = None) -> None:
        self.model, self.priors, self.workers = model, list(priors), workers
        self.sigma_prior = sigma_prior
        self.p = len(self.priors)
        self.y = np.asarray(model.data.value, dtype=float)
        self.sd = np.asarray(model.sd, dtype=float)
        self.seen: dict[bytes, tuple[Array, float]] = {}
        self.evaluations = 0
        self.failed = 0
        self.interrupted = False

    def pointwise(self, predicted: Array, sigma: Array | None = None) -> Array:
        """ln p(y_i | theta) per row [-]: with the known sd per row, or with ``sigma``
        (one per draw, the shape of ``predicted`` without its last axis) for every row."""
        s = self.sd if sigma is None else np.asarray(sigma, dtype=float)[..., None]
        return -0.5 * ((predicted - self.y) / s) ** 2 - np.log(math.sqrt(2.0 * math.pi) * s)

    def sigma_log_prior(self, log_sigma: Array) -> Array:
        """ln p(ln sigma) = ln p(sigma) + ln sigma [-] (-inf outside the support)."""
        assert self.sigma_prior is not None
        u = np.asarray(log_sigma, dtype=float)
        with np.errstate(over="ignore"):
            return self.sigma_prior.logpdf(np.exp(u)) + u

    def __call__(self, X: Array) -> Array:
        # emcee prints the traceback of anything the log density raises before it passes
        # it on; a Ctrl-C is kept instead and raised by the sampling loop after this step
        try:
            return self._log_density(X)
        except KeyboardInterrupt:
            self.interrupted = True
            return np.full(np.atleast_2d(X).shape[0], -np.inf)

    def _log_density(self, X: Array) -> Array:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        theta = np.ascontiguousarray(X[:, :self.p])
        lp = np.zeros(X.shape[0])
        for j, prior in enumerate(self.priors):
            lp += prior.logpdf(theta[:, j])
        lp_sigma = (self.sigma_log_prior(X[:, self.p]) if self.sigma_prior is not None
                    else np.zeros(X.shape[0]))
        keys = [theta[i].tobytes() for i in range(X.shape[0])]
        todo: list[int] = []
        queued: set[bytes] = set()
        for i, key in enumerate(keys):  # one run per parameter vector not yet run
            if np.isfinite(lp[i] + lp_sigma[i]) and key not in self.seen and key not in queued:
                todo.append(i)
                queued.add(key)
        if todo:
            preds = self.model.predict_many([theta[i] for i in todo], self.workers)
            self.evaluations += len(todo) * len(self.model.groups)
            for i, pred in zip(todo, preds, strict=True):
                self.failed += int(not np.all(np.isfinite(pred)))
                self.seen[keys[i]] = (pred, float(lp[i]))
        out = np.full(X.shape[0], -np.inf)
        for i in range(X.shape[0]):
            if not np.isfinite(lp[i] + lp_sigma[i]):
                continue
            pred, _ = self.seen[keys[i]]
            sigma = None if self.sigma_prior is None else np.exp(X[i, self.p])
            total = float(self.pointwise(pred, sigma).sum())
            out[i] = lp[i] + lp_sigma[i] + total if math.isfinite(total) else -np.inf
        return out


def _initial(fitted: FitResult, priors: Sequence[Prior], walkers: int,
             rng: np.random.Generator) -> Array:
    """Walker starts: draws of the Laplace approximation N(estimate, covariance) inside the
    prior's support; from the prior where the covariance is unusable."""
    names = fitted.names
    xhat = np.array([fitted.estimates[k] for k in names])
    lo = np.array([p.low for p in priors])
    hi = np.array([p.high for p in priors])
    cov = np.asarray(fitted.covariance, dtype=float)
    out: list[Array] = []
    usable = fitted.status != "failed" and bool(np.all(np.isfinite(cov)))
    if usable:
        try:
            chol = np.linalg.cholesky(cov + 1e-300 * np.eye(len(names)))
        except np.linalg.LinAlgError:
            usable = False
    if usable:
        for _ in range(100):
            z = xhat + rng.standard_normal((walkers, len(names))) @ chol.T
            inside = np.all((z > lo) & (z < hi), axis=1)
            out += list(z[inside])
            if len(out) >= walkers:
                break
    if len(out) < walkers:  # from the prior
        extra = walkers - len(out)
        z = np.column_stack([p.sample(rng, extra) for p in priors])
        out += list(z)
    return np.array(out[:walkers])


def _initial_log_sigma(fitted: FitResult, prior: Prior, walkers: int,
                       rng: np.random.Generator) -> Array:
    """Walker starts of ln sigma: around the fit's estimate s = sqrt(2 cost / (n - p)),
    with the sd 1/sqrt(2 (n - p)) of ln s for Gaussian residuals, inside the prior's
    support; from the prior where that fails."""
    s_hat = float(fitted.sd[0]) if len(fitted.sd) else math.nan
    dof = max(fitted.dof, 1)
    lo, hi = math.log(prior.low), math.log(prior.high)
    out = np.log(prior.sample(rng, walkers))
    if math.isfinite(s_hat) and s_hat > 0:
        z = math.log(s_hat) + rng.standard_normal(walkers) / math.sqrt(2.0 * dof)
        inside = (z > lo) & (z < hi)
        out[inside] = z[inside]
    return out


def posterior(
    data: Any,
    free: Sequence[str],
    *,
    priors: Mapping[str, Any] | None = None,
    draws: int = 6000,
    tune: int = 150,
    walkers: int | None = None,
    seed: int = 0,
    base: Parameters | None = None,
    observable: str | None = None,
    sd: float | None = None,
    bounds: Mapping[str, Sequence[float]] | None = None,
    protocol: Protocol | Mapping[str, Protocol | None] | None = None,
    until: float | None = None,
    starts: int = 4,
    profile: bool = True,
    level: float = 0.95,
    workers: int | None = None,
    executor: Executor | None = None,
    check: bool = True,
    noise: str = "auto",
    **options: Any,
) -> PosteriorResult:
    """Sample the posterior of the parameters ``free`` given wound radii or areas.

    Parameters
    ----------
    data : path, WoundData, DataFrame, Dataset or mapping
        The measurements, as for :func:`~morphowound.inference.calibration.fit`: with
        their sd (an ``sd`` column, or ``sd``) or, by ``noise``, without.
    free : sequence of str
        The parameters to sample (symbols or names, e.g. ``["k", "f"]``).
    priors : mapping, optional
        ``{name: prior}``, each ``"KIND:A,B"`` (:func:`parse_priors`), ``(kind, a, b)`` or a
        :class:`Prior`, truncated to the search range. Default for each parameter: uniform
        on its search range (``bounds``, else
        :func:`~morphowound.inference.calibration.fit_bounds`: the physical range of Table
        1, an open upper end capped at 10 x the base value). A
        uniform or log-uniform prior's own range is that parameter's range. With the
        noise estimated, ``priors["sigma"]`` is the prior of the noise sd [unit of the
        observable] (default: log-uniform on :data:`SIGMA_RANGE` times the largest
        absolute data value; a uniform or log-uniform one needs a low end > 0, a normal
        or lognormal one is truncated to the default range: ``"normal:0,0.05"`` is a
        half-normal of scale 0.05 mm).
    draws : int
        Posterior draws to keep in all [-]: ``walkers`` x ``ceil(draws / walkers)`` steps.
    tune : int
        Steps of every walker discarded first (burn-in) [-].
    walkers : int, optional
        Walkers of the ensemble (even, at least 2 x the sampled coordinates + 2; default
        max(16, 4 x the sampled coordinates), rounded up to even). The coordinates are
        the free parameters, and ln sigma when the noise is estimated.
    seed : int
        Seed of the walkers' starts and of the sampler.
    base, observable, sd, bounds, protocol, until, starts
        As for :func:`~morphowound.inference.calibration.fit` (the least-squares fit the
        walkers start from).
    profile : bool
        Profile the fit too (its profile-likelihood intervals sit beside the posterior's
        in the report; False saves their runs).
    level : float
        The level of the equal-tailed posterior intervals (0.95).
    workers : int, optional
        Threads of each batch (default: every core).
    executor : concurrent.futures.Executor, optional
        Where the runs go instead (batches of half the walkers).
    check : bool
        Warn (:class:`~morphowound.errors.ConvergenceWarning`) when a convergence check
        fails.
    noise : {"auto", "known", "estimate"}
        How the measurement sd enters. ``known``: the data's ``sd`` column or ``sd``
        (refused without either). ``estimate``: one unknown sd sigma for every row [unit
        of the observable], sampled with the parameters (the walkers move ln sigma) under
        ``priors["sigma"]``; an ``sd`` column is then not used, and ``sd`` is refused, as
        are data with both radius and area rows. ``auto`` (default): ``known`` when the
        data give the sd, ``estimate`` otherwise. The least-squares fit the walkers start
        from estimates the sd from its residuals then (sqrt(2 cost / (n - p))).
    **options
        Keywords of :func:`morphowound.simulate` (rtol, nodes, ...).

    Returns
    -------
    PosteriorResult

    Raises
    ------
    ParameterError
        Bad data or options (as :func:`~morphowound.inference.calibration.fit`), no sd
        with ``noise="known"``, an sd with ``noise="estimate"``, a bad prior, walkers or
        draws out of range.

    Warns
    -----
    ConvergenceWarning
        A convergence check failed (with ``check``).
    Warning
        The runs' own warnings (a draw beyond the model's regime, say), once per category
        with their count.
    """
    import emcee

    wd = _wound_data(data, observable)
    estimate = _noise_mode(noise, wd, sd)
    if SIGMA in [str(k).strip() for k in free]:
        raise ParameterError(f"free: {SIGMA} is the noise sd, not a parameter: it is sampled "
                             "when noise = 'estimate' (or 'auto' on data without an sd)",
                             name="free", value=SIGMA, valid="parameter names")
    names = resolve_names(list(free), "free: ")
    p = len(names)
    if p == 0:
        raise ParameterError("free is empty: name at least one parameter", name="free",
                             value=list(free), valid="parameter names")
    given = dict(priors or {})
    sigma_spec = given.pop(SIGMA, None)
    if sigma_spec is not None and not estimate:
        raise ParameterError(f"a prior of {SIGMA} (the noise sd) needs noise = 'estimate' "
                             "(or 'auto' on data without an sd); here the sd is known",
                             name="priors", value=sigma_spec, valid="no sigma prior")
    sigma_prior = _sigma_prior(sigma_spec, wd) if estimate else None
    if estimate:  # one unknown sd for every row: the data's sd column is not used
        wd = replace(wd, sd=np.full(len(wd), np.nan))
    priors = given or None
    dim = p + int(estimate)
    check_integer(draws, "draws", low=1, high=MAX_EVALUATIONS)
    check_integer(tune, "tune", low=0, high=MAX_EVALUATIONS)
    check_integer(seed, "seed", low=0, high=2**32 - 1)
    check_number(level, "level", low=0.0, high=1.0, low_open=True, high_open=True)
    n_walk = max(16, 4 * dim) if walkers is None else check_integer(
        walkers, "walkers", low=2 * dim + 2, high=10_000)
    n_walk += n_walk % 2
    steps = -(-int(draws) // n_walk)
    if n_walk * (steps + int(tune)) > MAX_EVALUATIONS:
        raise ParameterError(f"walkers x (tune + steps) = {n_walk * (steps + int(tune))} runs "
                             f"is above the limit {MAX_EVALUATIONS}", name="draws",
                             value=draws, valid=f"walkers x (tune + steps) <= {MAX_EVALUATIONS}")
    n_workers = check_threads(workers)
    base = base if base is not None else load_parameters()
    if priors:  # the priors' names and texts, before any run
        _priors(names, priors, {k: (-math.inf, math.inf) for k in names}, check_only=True)
    # the runs' own warnings (a draw beyond the model's regime, an implausible value): one
    # summary per kind, not one per run of thousands
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fitted = fit(wd, names, base=base, observable=observable, sd=sd,
                     bounds=_prior_bounds(names, priors, bounds), protocol=protocol, until=until,
                     starts=starts, seed=seed, level=level, profile=profile, workers=n_workers,
                     executor=executor, **options)
        prior = _priors(names, priors, fitted.bounds)
        model = ForwardModel.of_fit(fitted, executor)
        target = _Target(model, [prior[k] for k in names], n_workers, sigma_prior)
        rng = np.random.default_rng([seed, 0])
        x0 = _initial(fitted, [prior[k] for k in names], n_walk, rng)
        if sigma_prior is not None:
            x0 = np.column_stack([x0, _initial_log_sigma(fitted, sigma_prior, n_walk, rng)])
        sampler = emcee.EnsembleSampler(n_walk, dim, target, vectorize=True,
                                        moves=emcee.moves.DEMove())
        sampler.random_state = np.random.RandomState(seed).get_state()
        t0 = _time.perf_counter()
        try:
            for _ in sampler.sample(x0, iterations=int(tune) + steps, progress=False):
                if target.interrupted:
                    break
        except Exception:  # (emcee refuses a start of -inf log density: an interrupt's)
            if not target.interrupted:
                raise
        if target.interrupted:  # Ctrl-C in a batch, raised here, outside emcee
            raise KeyboardInterrupt
    seconds = _time.perf_counter() - t0
    chain = np.asarray(sampler.get_chain(discard=int(tune)), dtype=float)  # (step, walker, p)
    chain = np.transpose(chain, (1, 0, 2))  # (walker, step, dim)
    n = len(wd)
    predicted = np.empty((n_walk, steps, n))
    log_prior = np.empty((n_walk, steps))
    for w in range(n_walk):
        for s in range(steps):
            pred, lp = target.seen[np.ascontiguousarray(chain[w, s, :p]).tobytes()]
            predicted[w, s] = pred
            log_prior[w, s] = lp
    chains = {k: chain[:, :, j].copy() for j, k in enumerate(names)}
    if sigma_prior is not None:
        log_prior += target.sigma_log_prior(chain[:, :, p])
        chains[SIGMA] = np.exp(chain[:, :, p])
        loglik = target.pointwise(predicted, chains[SIGMA])
    else:
        loglik = target.pointwise(predicted)
    rhat, ess_b, ess_t = _diagnostics(chains)
    acceptance = float(np.mean(sampler.acceptance_fraction))
    problems = _problems(rhat, ess_b, ess_t, acceptance)
    result = PosteriorResult(
        names=names, chains=chains, log_likelihood=loglik, predicted=predicted,
        log_prior=log_prior, priors=prior, fit=fitted, rhat=rhat, ess_bulk=ess_b,
        ess_tail=ess_t, acceptance=acceptance, problems=problems, walkers=n_walk,
        tune=int(tune), steps=steps, evaluations=target.evaluations,
        failed_evaluations=target.failed, seconds=seconds, seed=int(seed), level=float(level),
        executor=executor, sigma_prior=sigma_prior)
    _summarise(caught, target.evaluations + fitted.runs)
    if check and problems:
        warnings.warn(f"the posterior of {', '.join(result.sampled)} did not converge: "
                      f"{'; '.join(problems)}; run longer (more draws or tune)",
                      ConvergenceWarning, stacklevel=2)
    return result


def _summarise(caught: Sequence[warnings.WarningMessage], runs: int) -> None:
    """Warn once per category of the warnings the runs gave, with their count and the
    first message."""
    kinds: dict[type[Warning], list[str]] = {}
    for w in caught:
        kinds.setdefault(w.category, []).append(str(w.message))
    for category, messages in kinds.items():
        more = (f" (and {len(messages) - 1} more such warnings in {runs} runs)"
                if len(messages) > 1 else "")
        warnings.warn(f"{messages[0]}{more}", category, stacklevel=3)


def _diagnostics(chains: Mapping[str, Array]
                 ) -> tuple[dict[str, float], dict[str, float], dict[str, float]]:
    """Rank-normalised split R-hat, bulk and tail ESS per parameter (ArviZ), each walker
    one chain."""
    az = _arviz()
    rhat, bulk, tail = {}, {}, {}
    for k, x in chains.items():
        rhat[k] = float(az.rhat(x, method="rank"))
        bulk[k] = float(az.ess(x, method="bulk"))
        tail[k] = float(az.ess(x, method="tail"))
    return rhat, bulk, tail


def _problems(rhat: Mapping[str, float], ess_b: Mapping[str, float],
              ess_t: Mapping[str, float], acceptance: float) -> tuple[str, ...]:
    out = []
    for k in rhat:
        if not rhat[k] <= RHAT_MAX:
            out.append(f"R-hat of {k} = {rhat[k]:.4g} > {RHAT_MAX:g}")
        low = min(ess_b[k], ess_t[k])
        if not low >= ESS_MIN:
            out.append(f"ESS of {k} = {low:.0f} < {ESS_MIN:g} (bulk {ess_b[k]:.0f}, tail "
                       f"{ess_t[k]:.0f})")
    lo, hi = ACCEPTANCE_RANGE
    if not lo <= acceptance <= hi:
        out.append(f"acceptance fraction {acceptance:.3f} outside [{lo:g}, {hi:g}]")
    return tuple(out)


# -- plot --------------------------------------------------------------------------------
def plot_posterior(result: PosteriorResult, predictive: Predictive | None = None) -> Figure:
    """The posterior in three panels: (a) the data with the posterior median curve and
    its 95 % bands; (b) the same relative to the posterior median (data - median, the
    band of the curve and the predictive band with noise), where bands a few hundredths
    of a millimetre wide show; (c) the joint draws of the first two free parameters with
    the fit's estimate, profile-likelihood and posterior intervals (one free parameter:
    against the noise sd sigma when it was estimated, else its marginal histogram)."""
    from matplotlib.figure import Figure

    pred = predictive if predictive is not None else result.predictive()
    fig = Figure(figsize=(14.0, 4.2), layout="constrained")
    ax, rx, bx = fig.subplots(1, 3)
    wd = result.data
    rows = [i for i, o in enumerate(wd.observable) if o == pred.observable]
    pct = f"{100 * pred.level:g} %"
    unit = OBSERVABLES[pred.observable].unit
    ax.fill_between(pred.times, pred.noise_lower, pred.noise_upper, color="C0", alpha=0.15,
                    label=f"{pct} predictive (with noise)")
    ax.fill_between(pred.times, pred.lower, pred.upper, color="C0", alpha=0.4,
                    label=f"{pct} band of the curve")
    ax.plot(pred.times, pred.median, color="C0", lw=1.5, label="posterior median")
    err = result.noise_sd()[rows]
    ax.errorbar(wd.day[rows], wd.value[rows], yerr=err, fmt="o", ms=3,
                color="k", lw=0.8, label="data")
    ax.set_xlabel("time $t$ [day]")
    ax.set_ylabel(OBSERVABLES[pred.observable].label)
    ax.legend(fontsize=8)
    ax.set_title("(a) posterior predictive", fontsize=10)
    med_at = np.interp(wd.day[rows], pred.times, pred.median)
    rx.fill_between(pred.times, pred.noise_lower - pred.median,
                    pred.noise_upper - pred.median, color="C0", alpha=0.15)
    rx.fill_between(pred.times, pred.lower - pred.median, pred.upper - pred.median,
                    color="C0", alpha=0.4)
    rx.axhline(0.0, color="C0", lw=1)
    rx.errorbar(wd.day[rows], wd.value[rows] - med_at, yerr=err, fmt="o",
                ms=3, color="k", lw=0.8)
    rx.set_xlabel("time $t$ [day]")
    rx.set_ylabel(f"relative to the posterior median [{unit}]")
    rx.set_title("(b) the bands and the data, minus the median", fontsize=10)
    names = result.sampled  # with sigma last: one free parameter is drawn against sigma
    if len(names) >= 2:
        a, b = names[0], names[1]
        xa, xb = result.chains[a].reshape(-1), result.chains[b].reshape(-1)
        bx.hexbin(xa, xb, gridsize=40, cmap="Blues", mincnt=1)
        estimate = {**result.fit.estimates, SIGMA: float(result.fit.sd[0])}
        bx.plot(estimate[a], estimate[b], "r+", ms=10, label="least-squares estimate")
        for name, line in ((a, bx.axvline), (b, bx.axhline)):
            for v in result.fit.intervals.get(name, ()):
                if v is not None:
                    line(v, color="r", ls=":", lw=1)
        s = result.summary()
        for v in s[a]["interval"]:
            bx.axvline(v, color="C1", ls="--", lw=1)
        for v in s[b]["interval"]:
            bx.axhline(v, color="C1", ls="--", lw=1)
        bx.set_xlabel(f"{a} [{result.unit(a)}]")
        bx.set_ylabel(f"{b} [{result.unit(b)}]")
        bx.set_title(f"(c) joint posterior (red: profile {pct}, orange: posterior {pct})",
                     fontsize=10)
        bx.legend(fontsize=8)
    else:
        a = names[0]
        bx.hist(result.chains[a].reshape(-1), bins=50, color="C0", alpha=0.7, density=True)
        bx.set_xlabel(f"{a} [{parameter_info(a).unit}]")
        bx.set_title("(c) marginal posterior", fontsize=10)
    return fig
