"""Coverage of the posterior's 95 % intervals over repeated noise draws (issue 22, item 4).

Synthetic data: the model at k = 0.25 MPa-1 day-1, f = 0.22 MPa mm-1 (bowden2016
otherwise) on days 1-25, plus independent Gaussian noise of sd 0.01 mm, one seed per
repeat. For each repeat the posterior of (k, f) is sampled with the default priors
(uniform on the physical range) and we count how often the 95 % equal-tailed interval of
each parameter holds the truth.

The share a calibrated interval reaches is 0.95, exactly for a linear-Gaussian model with a
flat prior and approximately here (the model is nearly linear over the posterior's width:
the posterior and profile intervals agree, test_bayes_posterior.py). With N repeats the
count X of intervals that hold the truth is Binomial(N, 0.95) for a calibrated interval;
the test accepts X inside the two-sided 99.9 % band of that binomial (N = 40: 32 to 40),
so a calibrated posterior fails one run in a thousand, while an interval half as wide as it
should be (coverage ~0.67, 27 of 40 expected) fails almost always.

About 15 min on two cores (40 posteriors of ~4,000 runs): marked slow.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binom

# (the page's numbers: this folder is on sys.path under pytest's default import mode)
from test_bayes_docs import check_coverage_against_page

import morphowound as mw
from morphowound.inference.bayes import posterior

TRUTH = {"k": 0.25, "f": 0.22}
SD = 0.01  # mm
DAYS = np.arange(1.0, 26.0)
N_REPEATS = 40


def coverage_study(n: int = N_REPEATS) -> dict[str, object]:
    """Run the study: per repeat, whether each 95 % interval holds the truth."""
    run = mw.simulate(mw.parameters(**TRUTH), until=25.0, times=DAYS)
    clean = np.asarray(run.series["wound_radius"], dtype=float)
    hits = {k: [] for k in TRUTH}
    widths = {k: [] for k in TRUTH}
    converged = []
    for i in range(n):
        y = clean + SD * np.random.default_rng([22, i]).standard_normal(DAYS.size)
        r = posterior({"day": DAYS, "radius": y, "sd": np.full(DAYS.size, SD)}, ["k", "f"],
                      draws=2000, tune=100, profile=False, starts=1, seed=i, check=False)
        s = r.summary()
        for k, v in TRUTH.items():
            lo, hi = s[k]["interval"]
            hits[k].append(lo <= v <= hi)
            widths[k].append(hi - lo)
        converged.append(r.converged)
    return {"hits": {k: int(np.sum(v)) for k, v in hits.items()},
            "mean_width": {k: float(np.mean(v)) for k, v in widths.items()},
            "converged": int(np.sum(converged)), "n": n}


@pytest.mark.slow
def test_posterior_intervals_cover_the_truth_at_their_level() -> None:
    out = coverage_study()
    n = int(out["n"])  # type: ignore[call-overload]
    low, high = binom.ppf(0.0005, n, 0.95), binom.ppf(0.9995, n, 0.95)
    print("coverage study:", out)
    for k, count in out["hits"].items():  # type: ignore[attr-defined]
        assert low <= count <= high, (k, count, (low, high), out)
    check_coverage_against_page(out, "known")  # docs/bayes.md says what this study gives
