"""The posterior against the profile likelihood where the model is nearly linear (issue 22,
item 4), and the model comparison's choice of the generating law.

Daily radii (days 1-25, sd 0.01 mm) are nearly linear in (k, f) over the posterior's width:
the profile statistic D of each is within a few per cent of a parabola there
(docs/identifiability.md), so with a flat prior the 95 % equal-tailed posterior interval
and the 95 % profile-likelihood interval estimate the same thing. They are compared within
the Monte Carlo error of a 2.5 % quantile: sd(q) ~ sqrt(p (1 - p) / ESS) / phi(1.96) sigma
= 0.134 sigma at ESS 400 (sigma the posterior sd), so 3 of those, 0.4 sigma.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from morphowound.errors import ConvergenceWarning
from morphowound.inference.bayes import posterior
from morphowound.inference.comparison import ModelSpec, compare

ROOT = str(Path(__file__).resolve().parents[2])
HEALING = ROOT + "/examples/data/identifiability/daily_radii_healing.csv"  # neo-Hookean
FUNG = ROOT + "/examples/data/bayes/daily_radii_fung.csv"  # Fung b = 1.5, k .25, f .22
MODELS = ("label=neo-Hookean; free k f", "label=Fung; material=fung; free k f fung_b")


@pytest.mark.slow
def test_posterior_intervals_agree_with_the_profile_likelihood() -> None:
    r = posterior(HEALING, ["k", "f"])  # the defaults: 16 walkers x 375 steps after 150
    assert r.converged, r.problems
    s = r.summary()
    for k in ("k", "f"):
        lo, hi = s[k]["interval"]
        plo, phi = r.fit.intervals[k]
        sigma = s[k]["sd"]
        assert plo is not None and phi is not None
        assert abs(lo - plo) < 0.4 * sigma, (k, lo, plo, sigma)
        assert abs(hi - phi) < 0.4 * sigma, (k, hi, phi, sigma)
        assert abs(s[k]["mean"] - r.fit.estimates[k]) < 0.2 * sigma
    # the ridge: the posterior correlation as the linearised one (-0.88 here) within 0.05
    c = float(r.correlation()[0, 1])
    lin = float(r.fit.correlation.sel(parameter="k", other="f"))
    assert c < -0.8 and abs(c - lin) < 0.05, (c, lin)


@pytest.mark.slow
@pytest.mark.parametrize("data,chosen", [(HEALING, "neo-Hookean"), (FUNG, "Fung")])
def test_comparison_picks_the_generating_law(data: str, chosen: str) -> None:
    """On neo-Hookean data the Fung law (one parameter more, neo-Hookean as b -> 0) must not
    be chosen; on Fung data (b = 1.5) it must, by a clear elpd difference."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        out = compare(data, [ModelSpec.parse(m) for m in MODELS], draws=3000, tune=150)
    assert out.models[out.choice].label == chosen, out.table()
    if chosen == "Fung":
        nh = next(i for i, m in enumerate(out.models) if m.label == "neo-Hookean")
        assert out.elpd_diff[nh] > max(4.0, 2.0 * out.diff_se[nh]), out.table()
        assert out.posteriors[nh].fit.status == "poor_fit"
