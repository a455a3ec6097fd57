"""Coverage of the posterior's 95 % intervals when the noise sd is estimated too (issue 22).

The repeats of test_bayes_coverage.py (the model at k = 0.25 MPa-1 day-1, f = 0.22 MPa
mm-1 on days 1-25, independent Gaussian noise of sd 0.01 mm, seeds default_rng([22, i])),
but the data are given without their sd: the posterior samples sigma [mm] with k and f
(the default log-uniform prior of sigma, uniform priors of k and f). We count how often
each 95 % interval (k, f and sigma) holds the truth. A calibrated interval does so in
Binomial(40, 0.95) of 40 repeats; the test accepts the two-sided 99.9 % band, 32 to 40.

It also checks that the intervals of k and f widen as theory says they should. For a
model linear in (k, f), a flat prior and the 1/sigma prior, the marginal posterior of
(k, f) is a Student t with n - p = 23 degrees of freedom and scale s (JᵀJ)⁻¹, s the
residual sd of the fit; the known-sd posterior is the Gaussian with sigma in place of s.
So a 95 % interval is wider than the known-sd one by (s / sigma) t_0.975,23 / z_0.975
= 1.0555 s / sigma. Averaged over the repeats, the mean width with sigma estimated must
be the known-sd study's mean width (as docs/bayes.md gives it) times 1.0555 times
the mean of s / sigma, within 5 %: each short posterior's interval width has a Monte Carlo
error of about 7 % (its two ends each 0.134 posterior sd / sqrt(ESS / 400) at the ESS of
about 300 of these runs), so the mean of 40 has 1.1 %, and the two studies' difference
1.6 %: 3 of those.

40 posteriors of about 3,900 runs: 21 min on the shared 2-core machine at load 2-5
(2026-12-21; k 38, f 38, sigma 37 of 40, mean widths 0.0283 and 0.00540): marked slow.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import binom, norm, t

# (the page's numbers: this folder is on sys.path under pytest's default import mode)
from test_bayes_coverage import DAYS, N_REPEATS, SD, TRUTH  # the same synthetic data
from test_bayes_docs import check_coverage_against_page, coverage_on_page

import morphowound as mw
from morphowound.inference.bayes import posterior


def coverage_study(n: int = N_REPEATS) -> dict[str, object]:
    """Per repeat: whether each 95 % interval holds the truth, its width, the fit's s."""
    run = mw.simulate(mw.parameters(**TRUTH), until=25.0, times=DAYS)
    clean = np.asarray(run.series["wound_radius"], dtype=float)
    truth = {**TRUTH, "sigma": SD}
    hits: dict[str, list[bool]] = {k: [] for k in truth}
    widths: dict[str, list[float]] = {k: [] for k in truth}
    s_fit, converged = [], []
    for i in range(n):
        y = clean + SD * np.random.default_rng([22, i]).standard_normal(DAYS.size)
        r = posterior({"day": DAYS, "radius": y}, ["k", "f"], draws=2000, tune=100,
                      profile=False, starts=1, seed=i, check=False)
        assert r.noise == "estimated"
        s = r.summary()
        for k, v in truth.items():
            lo, hi = s[k]["interval"]
            hits[k].append(lo <= v <= hi)
            widths[k].append(hi - lo)
        s_fit.append(float(r.fit.sd[0]))
        converged.append(r.converged)
    return {"hits": {k: int(np.sum(v)) for k, v in hits.items()},
            "mean_width": {k: float(np.mean(v)) for k, v in widths.items()},
            "mean_s_over_sigma": float(np.mean(s_fit)) / SD,
            "converged": int(np.sum(converged)), "n": n}


@pytest.mark.slow
def test_intervals_with_sigma_estimated_cover_the_truth_and_widen_as_student_t() -> None:
    out = coverage_study()
    print("coverage study, sigma estimated:", out)
    n = int(out["n"])  # type: ignore[call-overload]
    low, high = binom.ppf(0.0005, n, 0.95), binom.ppf(0.9995, n, 0.95)
    for k, count in out["hits"].items():  # type: ignore[attr-defined]
        assert low <= count <= high, (k, count, (low, high), out)
    widen = t.ppf(0.975, DAYS.size - 2) / norm.ppf(0.975)
    assert widen == pytest.approx(1.0555, abs=5e-5)
    ratio = float(out["mean_s_over_sigma"])  # type: ignore[arg-type]
    # the known-sd study's mean widths, as docs/bayes.md gives them (test_bayes_coverage.py)
    known_width = coverage_on_page("known")["mean_width"]
    for k, known in known_width.items():  # type: ignore[attr-defined]
        want = float(known) * widen * ratio
        got = out["mean_width"][k]  # type: ignore[index]
        assert math.isclose(got, want, rel_tol=0.05), (k, got, want, out)
    check_coverage_against_page(out, "estimated")  # the page says what this study gives
