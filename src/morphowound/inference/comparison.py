r"""Model comparison: which strain energy or growth law do the data support?

:func:`compare` fits and samples each candidate model (:class:`ModelSpec`: the laws and
values that make it, :mod:`morphowound.parameters` options such as ``material=fung``, and
its free parameters) on the same data, and reports per model

* the least-squares cost, :math:`\chi^2`, the goodness-of-fit p-value, AIC and BIC of the
  best fit (:class:`~morphowound.inference.calibration.FitResult`);
* the posterior criterion PSIS-LOO (Vehtari, Gelman & Gabry 2017): the expected log
  predictive density of a left-out point, :math:`\widehat{\mathrm{elpd}}_{loo}`, with its
  standard error, from the posterior of :func:`~morphowound.inference.bayes.posterior`.

The models are ranked by elpd_loo (higher is better). The difference of each to the best,
with the standard error of that difference (the pointwise differences' sd times
:math:`\sqrt n`, as ArviZ's ``compare``), is stated in words (Sivula, Magnusson & Vehtari
2022): a difference below :data:`SMALL_ELPD` or within :data:`SE_FACTOR` standard errors
does not distinguish the models. The *choice* is the simplest model (fewest free
parameters, then the best elpd) among those the best does not beat: a law with an extra
parameter is chosen only when the data ask for it. BIC's evidence is given in the words of
Kass & Raftery (1995) too. See docs/bayes.md.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..parameters import Parameters, load_parameters, parse_assignment, resolve_names
from .bayes import PosteriorResult, parse_priors, posterior

__all__ = ["SE_FACTOR", "SMALL_ELPD", "Comparison", "ModelSpec", "compare"]

#: An elpd difference below this [-] is small whatever its standard error (Sivula et al.
#: 2022, Sec 5: below 4 the normal approximation of the difference's error is poor and
#: the models predict alike).
SMALL_ELPD = 4.0
#: A difference within this many of its standard errors does not distinguish two models.
SE_FACTOR = 2.0


@dataclass(frozen=True)
class ModelSpec:
    """One candidate model: ``base`` parameters (laws and values), the ``free`` ones, and
    their ``priors`` (``{name: "KIND:A,B"}``,
    :func:`~morphowound.inference.bayes.parse_priors`); ``label`` names it in the
    reports."""

    label: str
    base: Parameters
    free: tuple[str, ...]
    priors: dict[str, str] | None = None

    @classmethod
    def parse(cls, text: str, base: Parameters | None = None) -> ModelSpec:
        """A model from text: ``;``-separated parts, each ``NAME=VALUE`` (a parameter or
        an option, as ``--set``), ``free NAME NAME ...`` (or commas) or ``prior
        NAME=KIND:A,B``; an optional ``label=TEXT`` names it (default: the text).

        Example: ``"material=fung; free k f fung_b; prior fung_b=uniform:0.001,5"``.
        """
        if not isinstance(text, str) or not text.strip():
            raise ParameterError(f"--model {text!r} is empty: give e.g. 'material=fung; free "
                                 "k f fung_b'", name="--model", value=text,
                                 valid="NAME=VALUE; free NAME ...")
        base = base if base is not None else load_parameters()
        sets: dict[str, Any] = {}
        free: list[str] = []
        priors: dict[str, str] = {}
        label = ""
        for raw in text.split(";"):
            part = raw.strip()
            if not part:
                continue
            head, _, rest = part.partition(" ")
            if head == "free":
                free += [n for n in re.split(r"[\s,]+", rest.strip()) if n]
            elif head == "prior":
                for item in re.split(r"\s+", rest.strip()):
                    kind, a, b = parse_priors([item])[item.partition("=")[0].strip()]
                    priors[item.partition("=")[0].strip()] = f"{kind}:{a!r},{b!r}"
            elif part.startswith("label="):
                label = part.partition("=")[2].strip()
            elif "=" in part:
                key, value = parse_assignment(part)
                sets[key] = value
            else:
                raise ParameterError(
                    f"--model {text!r}: part {part!r} is not NAME=VALUE, 'free NAME ...' or "
                    "'prior NAME=KIND:A,B'", name="--model", value=part,
                    valid="NAME=VALUE; free NAME ...; prior NAME=KIND:A,B")
        if not free:
            raise ParameterError(f"--model {text!r} names no free parameter: add 'free k f'",
                                 name="--model", value=text, valid="free NAME ...")
        return cls(label or " ".join(text.split()), base.with_values(**sets),
                   resolve_names(free, "free: "), priors or None)

    @property
    def n_free(self) -> int:
        """The number of free parameters [-]."""
        return len(self.free)


@dataclass(frozen=True, eq=False)
class Comparison:
    """What :func:`compare` found: ``models`` and their ``posteriors`` in the order
    given; ``ranking`` their indices from the best elpd_loo down; ``elpd_diff`` and
    ``diff_se`` the difference of each model's elpd_loo to the best and its standard
    error [-] (0 for the best); ``choice`` the index of the chosen model (the simplest
    the best does not beat); ``verdict`` the evidence in words."""

    models: tuple[ModelSpec, ...]
    posteriors: tuple[PosteriorResult, ...]
    loo: tuple[dict[str, float], ...]
    ranking: tuple[int, ...]
    elpd_diff: tuple[float, ...]
    diff_se: tuple[float, ...]
    choice: int
    verdict: str

    def row(self, i: int) -> dict[str, Any]:
        """The numbers of model ``i``: label, free names, cost, chi2, reduced chi2,
        p-value, AIC, BIC, elpd_loo, its se, p_loo, the largest Pareto k, the difference
        to the best and its se, rank (1 = best), converged."""
        def num(v: Any) -> float | None:
            x = float(v)
            return x if math.isfinite(x) else None

        post, fitted = self.posteriors[i], self.posteriors[i].fit
        return {"label": self.models[i].label, "free": list(self.models[i].free),
                "cost": num(fitted.cost), "chi2": num(fitted.chi2),
                "reduced_chi2": num(fitted.reduced_chi2), "p_value": num(fitted.p_value),
                "status": fitted.status, "aic": num(fitted.aic), "bic": num(fitted.bic),
                "elpd_loo": num(self.loo[i]["elpd_loo"]), "se": num(self.loo[i]["se"]),
                "p_loo": num(self.loo[i]["p_loo"]),
                "pareto_k_max": num(self.loo[i]["pareto_k_max"]),
                "elpd_diff": num(self.elpd_diff[i]), "diff_se": num(self.diff_se[i]),
                "rank": self.ranking.index(i) + 1, "converged": post.converged,
                "estimates": {k: num(v) for k, v in fitted.estimates.items()},
                "posterior": post.summary()}

    def to_json(self) -> dict[str, Any]:
        """``{"models": [row, ...] (ranked), "choice": label, "verdict": text}``."""
        return {"models": [self.row(i) for i in self.ranking],
                "choice": self.models[self.choice].label, "verdict": self.verdict,
                "n_data": len(self.posteriors[0].data)}

    def table(self) -> str:
        """The ranked models in a table, and the verdict."""
        head = (f"{'rank':<5}{'model':<44}{'cost':>10}{'AIC':>10}{'BIC':>10}"
                f"{'elpd_loo':>10}{'se':>7}{'diff':>8}{'dse':>7}{'p_loo':>7}")
        lines = [f"model comparison on {len(self.posteriors[0].data)} data points "
                 "(ranked by PSIS-LOO elpd, higher is better)", "", head]
        for r, i in enumerate(self.ranking):
            row = self.row(i)
            label = row["label"] if len(row["label"]) <= 42 else row["label"][:41] + "~"
            lines.append(f"{r + 1:<5}{label:<44}{row['cost']:>10.4g}{row['aic']:>10.2f}"
                         f"{row['bic']:>10.2f}{row['elpd_loo']:>10.2f}{row['se']:>7.2f}"
                         f"{self.elpd_diff[i]:>8.2f}{self.diff_se[i]:>7.2f}"
                         f"{row['p_loo']:>7.2f}")
        lines += ["", self.verdict]
        return "\n".join(lines)


def _bic_words(delta: float) -> str:
    """Kass & Raftery (1995), Sec 3.2, for 2 ln B ~ delta BIC."""
    if delta < 2:
        return "not worth more than a bare mention"
    if delta < 6:
        return "positive"
    if delta < 10:
        return "strong"
    return "very strong"


def compare(
    data: Any,
    models: Sequence[ModelSpec | str],
    *,
    base: Parameters | None = None,
    observable: str | None = None,
    sd: float | None = None,
    protocol: Any = None,
    until: float | None = None,
    draws: int = 6000,
    tune: int = 150,
    walkers: int | None = None,
    seed: int = 0,
    starts: int = 4,
    workers: int | None = None,
    executor: Executor | None = None,
    check: bool = True,
    noise: str = "auto",
    **options: Any,
) -> Comparison:
    """Compare models on the same data by least squares (cost, AIC, BIC) and PSIS-LOO.

    Parameters
    ----------
    data : path, WoundData, DataFrame, Dataset or mapping
        The measurements (as :func:`~morphowound.inference.bayes.posterior`), with their sd
        or, by ``noise``, without: then each model's posterior samples its own noise sd
        ``sigma``, and its LOO uses it.
    models : sequence of ModelSpec or str
        At least two candidates; a string is read by :meth:`ModelSpec.parse` on ``base``.
    base : Parameters, optional
        The parameters the model texts modify (default ``bowden2016``).
    observable, sd, noise, protocol, until, draws, tune, walkers, seed, starts, workers
        As for :func:`~morphowound.inference.bayes.posterior`, the same for every model
        (and ``executor``, ``check``).
    **options
        Keywords of :func:`morphowound.simulate`.

    Returns
    -------
    Comparison

    Raises
    ------
    ParameterError
        Fewer than two models, two with the same label, a bad model text, bad data.
    """
    specs = [m if isinstance(m, ModelSpec) else ModelSpec.parse(m, base) for m in models]
    if len(specs) < 2:
        raise ParameterError(f"compare needs at least two models, got {len(specs)}",
                             name="models", value=len(specs), valid="2 or more models")
    labels = [m.label for m in specs]
    if len(set(labels)) != len(labels):
        raise ParameterError(f"two models have the same label: {labels}", name="models",
                             value=labels, valid="distinct labels")
    posts = []
    for spec in specs:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            posts.append(posterior(data, spec.free, priors=spec.priors, base=spec.base,
                                   observable=observable, sd=sd, noise=noise,
                                   protocol=protocol,
                                   until=until, draws=draws, tune=tune, walkers=walkers,
                                   seed=seed, starts=starts, profile=False, workers=workers,
                                   executor=executor, check=check, **options))
        for w in caught:  # each warning says which model gave it
            warnings.warn(f"model {spec.label!r}: {w.message}", w.category, stacklevel=2)
    loos = [p.loo() for p in posts]
    pointwise = [p.loo_pointwise() for p in posts]
    elpd = np.array([x["elpd_loo"] for x in loos])
    order = tuple(int(i) for i in np.argsort(-elpd, kind="stable"))
    best = order[0]
    n = pointwise[best].size
    diff, dse = [], []
    for i in range(len(specs)):
        d = pointwise[best] - pointwise[i]
        diff.append(float(d.sum()))
        dse.append(float(math.sqrt(n) * d.std(ddof=1)) if i != best else 0.0)
    distinct = [i for i in range(len(specs))
                if i != best and diff[i] > max(SMALL_ELPD, SE_FACTOR * dse[i])]
    alike = [i for i in range(len(specs)) if i not in distinct]
    choice = min(alike, key=lambda i: (specs[i].n_free, -elpd[i]))
    verdict = _verdict(specs, posts, order, diff, dse, distinct, choice)
    return Comparison(tuple(specs), tuple(posts), tuple(loos), order, tuple(diff),
                      tuple(dse), choice, verdict)


def _verdict(specs: Sequence[ModelSpec], posts: Sequence[PosteriorResult],
             order: Sequence[int], diff: Sequence[float], dse: Sequence[float],
             distinct: Sequence[int], choice: int) -> str:
    best = order[0]
    words = [f"PSIS-LOO ranks {specs[best].label!r} first."]
    for i in order[1:]:
        how = ("the data favour the first clearly" if i in distinct else
               "the data do not distinguish them")
        words.append(f"{specs[i].label!r}: elpd {diff[i]:.2f} lower (se {dse[i]:.2f}): {how}.")
    if choice != best:
        words.append(f"Choice: {specs[choice].label!r}, the simplest model the best does not "
                     f"beat ({specs[choice].n_free} free parameters against "
                     f"{specs[best].n_free}): the data do not ask for the extra parameter.")
    else:
        words.append(f"Choice: {specs[choice].label!r}.")
    bic = np.array([p.fit.bic for p in posts])
    b = int(np.argmin(bic))
    others = [i for i in range(len(specs)) if i != b]
    gap = float(min(bic[i] for i in others) - bic[b])
    words.append(f"BIC prefers {specs[b].label!r} by {gap:.2f} over the next: evidence "
                 f"{_bic_words(gap)} (Kass & Raftery 1995).")
    bad = [specs[i].label for i in range(len(specs)) if posts[i].fit.status == "poor_fit"]
    if bad:
        words.append("Rejected by the goodness-of-fit test (p < 0.001): "
                     f"{', '.join(map(repr, bad))}.")
    shaky = [specs[i].label for i in range(len(specs)) if not posts[i].converged]
    if shaky:
        words.append(f"Not converged (see their diagnostics): {', '.join(map(repr, shaky))}.")
    return " ".join(words)
