"""The numbers docs/bayes.md quotes, computed again and compared with the page itself.

The page is read here: each number is taken from its table row or sentence, so neither the
page nor the code can drift without a test failing. A fast test checks that the page still
quotes every number these tests compare (a reworded sentence fails there, not silently in
the slow suite), and recomputes the cheap ones: the sampler study on a Gaussian and the
neo-Hookean/Fung curves. The posteriors and the comparison are slow.

Tolerances. A seeded posterior repeats bit for bit on one machine, but the tests allow for
what the page's run and this one may differ by when the sampler's inputs change (another
batch engine, another seed): the Monte Carlo error of each quantity, for two independent
runs (a factor sqrt 2), times 3. With sd the posterior sd and ESS its effective sample
size:

* a mean: sd / sqrt(ESS_bulk);
* an sd: relative 1 / sqrt(2 ESS_bulk);
* a 2.5 % or 97.5 % quantile: sqrt(p (1 - p)) / phi(z_0.975) sd / sqrt(ESS_tail)
  = 2.671 sd / sqrt(ESS_tail);
* a correlation rho: (1 - rho^2) / sqrt(ESS_bulk);
* p_loo and elpd_loo: p_loo is a sum of variances over the draws, relative error
  sqrt(2 / ESS_bulk), and elpd_loo shares that absolute error;
* R-hat: 0.03 (converged ensembles of this size scatter between 1.00 and 1.04: the page's
  Gaussian study reaches 1.018 at 500 steps, 1.041 at 250);
* an ESS: 30 % (the ESS estimate's own scatter over seeds: 4.5 % on the Gaussian of 500
  steps, about 7 % at 375; 3 sqrt 2 x 7 %);
* the acceptance fraction: 0.03 (a mean over 8,400 proposals, sd at most 0.0055, and the
  page's two digits).

Quantities of the least-squares fit (estimates, standard errors, chi2, AIC, BIC) are
deterministic: half a unit in the last digit quoted. A profile-likelihood end is found
where D = 3.84 to about 0.01 in D (calibration.PROFILE_TOL), which moves it by
0.01 / (2 x 1.96) se = 0.0026 se: the larger of that and half a unit.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2, norm, t

import morphowound as mw
from morphowound.errors import ConvergenceWarning
from morphowound.inference.bayes import RHAT_MAX, PosteriorResult, posterior

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "bayes.md"
HEALING = str(ROOT / "examples/data/identifiability/daily_radii_healing.csv")
FUNG = str(ROOT / "examples/data/bayes/daily_radii_fung.csv")
MODELS = ("label=neo-Hookean; free k f", "label=Fung; material=fung; free k f fung_b")
K = 3.0 * math.sqrt(2.0)  # 3 Monte Carlo errors of the difference of two runs
Q = math.sqrt(0.025 * 0.975) / norm.pdf(norm.ppf(0.975))  # 2.671
NUMBER = r"-?\d+(?:\.\d+)?"


# -- reading the page --------------------------------------------------------------------
def _text() -> str:
    return PAGE.read_text(encoding="utf-8").replace("\u2212", "-")


def section(title: str) -> str:
    """The text of the section ``## title`` (to the next ``## ``)."""
    text = _text()
    start = text.find(f"\n## {title}\n")
    assert start >= 0, f"docs/bayes.md has no section '## {title}'"
    end = text.find("\n## ", start + 1)
    return text[start:end if end > 0 else None]


def row(sec: str, label: str) -> list[list[str]]:
    """The numbers (as written) of each cell after the first of the table row starting
    ``| label |``."""
    for line in sec.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells and cells[0] == label:
            return [re.findall(NUMBER, c) for c in cells[1:]]
    raise AssertionError(f"docs/bayes.md: no table row '| {label} |' in its section")


def said(sec: str, pattern: str) -> list[str]:
    """The groups of ``pattern`` (whitespace-tolerant) in the section's prose."""
    flat = " ".join(sec.split())
    m = re.search(pattern, flat)
    assert m, f"docs/bayes.md no longer says /{pattern}/"
    return list(m.groups())


def half_unit(text: str) -> float:
    """Half a unit in the last digit of a number as written."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0 ** -decimals


def close(got: float, quoted: str, tol: float, what: str) -> None:
    want = float(quoted)
    assert abs(got - want) <= tol + 1e-12, (
        f"{what}: the code gives {got:.6g}, docs/bayes.md says {quoted} (tolerance {tol:.3g})")


def close_exact(got: float, quoted: str, what: str) -> None:
    close(got, quoted, half_unit(quoted), what)


# -- what the page quotes ----------------------------------------------------------------
KF = "The k–f posterior of daily radii"
UNKNOWN = "When the sd is unknown"
PREDICT = "Posterior predictive, and what a cut would add"
COMPARE = "Model comparison"

KF_PROSE = {
    "evaluations": r"It made ([\d,]+) likelihood evaluations",
    "acceptance": r"The acceptance fraction was (\d\.\d+) and every check passed",
    "correlation": r"posterior correlation of k and f is (-\d\.\d+); the linearised one at the "
                   r"estimate is (-\d\.\d+)",
    "fit": r"reduced χ² (\d\.\d+), p = (\d\.\d+), AIC (-?\d+\.\d+), BIC (-?\d+\.\d+)",
    "loo": r"elpd_loo = (\d+\.\d+) ± (\d\.\d+)",
    "p_loo": r"p_loo = (\d\.\d+), fewer than",
    "pareto": r"largest Pareto k is (\d\.\d+), so the estimate is reliable",
}
UNKNOWN_PROSE = {
    "acceptance": r"Every check passed, with acceptance (\d\.\d+)",
    "s": r"residual sd is s = (\d\.\d+) mm",
    "ratios": r"k interval is (\d\.\d+) times as wide as with the sd known, and f's (\d\.\d+) "
              r"times; theory gives (\d\.\d+) × (\d\.\d+) = (\d\.\d+) for both",
    "sigma_theory": r"\[(\d\.\d+), (\d\.\d+)\] mm, against \[(\d\.\d+), (\d\.\d+)\] mm from χ²₂₃",
    "correlation": r"k–f correlation is (-\d\.\d+), against (-\d\.\d+) with the sd known",
    "criteria": r"AIC and BIC count σ as a parameter \((-\d+\.\d+) and (-\d+\.\d+)\)",
    "loo": r"elpd_loo = (\d+\.\d+) ± (\d\.\d+), with p_loo = (\d\.\d+) for the three sampled "
           r"quantities and the largest Pareto k (\d\.\d+)",
}
CUT_PROSE = {
    "band": r"band of the post-cut radii is (\d\.\d+)–(\d\.\d+) mm wide",
    "ratios": r"sd of k by a factor of (\d\.\d+) and that of f by (\d\.\d+), with a weights' "
              r"ESS of (\d+) of (\d+) draws",
}
GAUSS_PROSE = {
    "ess": r"16 walkers × 500 steps gave an effective sample size of about (\d+) with the "
           r"stretch move and about (\d+) with the DE move \(5 seeds each",
    "rhat": r"16 converged walkers of 500 DE steps reach R-hat values up to (\d\.\d+) \(5 seeds\)",
}
CURVES_PROSE = {
    "wider": r"\(b = 1.5\) is (\d\.\d+) mm wider at day 5 and (\d\.\d+) mm wider at day 10 than "
             r"neo-Hookean tissue, while the recoil at day 1 differs by only (\d\.\d+) mm",
}
COMPARE_ROWS = (("neo-Hookean", "neo-Hookean"), ("neo-Hookean", "Fung"), ("Fung", "Fung"),
                ("Fung", "neo-Hookean"))


def test_the_page_still_quotes_every_number_these_tests_check() -> None:
    """Fast: every row and sentence the slow tests compare is on the page."""
    for label in ("posterior mean ± sd", "95 % posterior interval",
                  "least-squares estimate ± se", "95 % profile-likelihood interval",
                  "R-hat, bulk ESS, tail ESS"):
        assert all(len(c) >= 2 for c in row(section(KF), label))
    for label in ("posterior mean ± sd", "95 % posterior interval", "R-hat, bulk ESS, tail ESS"):
        assert len(row(section(UNKNOWN), label)) == 3
    for prose, text in ((KF_PROSE, section(KF)), (UNKNOWN_PROSE, section(UNKNOWN)),
                        (CUT_PROSE, section(PREDICT)), (GAUSS_PROSE, _text()),
                        (CURVES_PROSE, section(COMPARE))):
        for pattern in prose.values():
            said(text, pattern)
    rows = _compare_rows()
    assert len(rows) == 4


# -- fast: the sampler study on a Gaussian, the Fung and neo-Hookean curves --------------
def test_the_gaussian_sampler_study_as_the_page_quotes_it() -> None:
    """A 2-D Gaussian with the k-f posterior's correlation (-0.88), 16 walkers started
    from it (converged), 500 steps, seeds 0-4: the bulk ESS of each move, and the largest
    R-hat of the DE move. The ESS, quoted as 'about', is compared with the mean over the
    5 seeds and both parameters within 3 standard errors of that mean (from the 10
    values' own scatter) plus the page's rounding (10 and 100). The R-hat is a maximum of
    seeded runs, repeated bit for bit: half a unit."""
    import emcee

    from morphowound.inference.bayes import _arviz

    az = _arviz()
    cov = np.array([[1.0, -0.88], [-0.88, 1.0]])
    prec, chol = np.linalg.inv(cov), np.linalg.cholesky(cov)

    def logp(x: np.ndarray) -> np.ndarray:
        return -0.5 * np.einsum("ij,jk,ik->i", x, prec, x)

    ess: dict[str, list[float]] = {"stretch": [], "de": []}
    rhat_de = []
    for move in ess:
        for seed in range(5):
            x0 = np.random.default_rng(seed).standard_normal((16, 2)) @ chol.T
            s = emcee.EnsembleSampler(16, 2, logp, vectorize=True,
                                      moves=None if move == "stretch" else emcee.moves.DEMove())
            s.random_state = np.random.RandomState(seed).get_state()
            s.run_mcmc(x0, 500, progress=False)
            chain = np.transpose(s.get_chain(), (1, 0, 2))
            for j in range(2):
                ess[move].append(float(az.ess(chain[:, :, j], method="bulk")))
                if move == "de":
                    rhat_de.append(float(az.rhat(chain[:, :, j], method="rank")))
    quoted_stretch, quoted_de = said(_text(), GAUSS_PROSE["ess"])
    for move, quoted, rounding in (("stretch", quoted_stretch, 10.0),
                                   ("de", quoted_de, 100.0)):
        x = np.array(ess[move])
        se = x.std(ddof=1) / math.sqrt(x.size)
        close(float(x.mean()), quoted, 3 * se + rounding / 2, f"Gaussian ESS, {move} move")
    assert np.mean(ess["de"]) > 3 * np.mean(ess["stretch"])  # the reason for the DE move
    (quoted_rhat,) = said(_text(), GAUSS_PROSE["rhat"])
    close_exact(max(rhat_de), quoted_rhat, "Gaussian, largest R-hat of converged DE walkers")
    assert 1.01 < max(rhat_de) < RHAT_MAX  # why the limit is not Vehtari's 1.01


def test_fung_tissue_is_wider_than_neo_hookean_as_the_page_says() -> None:
    """Two runs at k = 0.25, f = 0.22: Fung b = 1.5 against neo-Hookean (deterministic)."""
    days = np.array([1.0, 5.0, 10.0])
    nh = mw.simulate(mw.parameters(k=0.25, f=0.22), until=10.0, times=days)
    fung = mw.simulate(mw.parameters(k=0.25, f=0.22, material="fung", fung_b=1.5),
                       until=10.0, times=days)
    gap = (np.asarray(fung.series["wound_radius"], dtype=float)
           - np.asarray(nh.series["wound_radius"], dtype=float))
    d5, d10, d1 = said(section(COMPARE), CURVES_PROSE["wider"])
    close_exact(float(gap[1]), d5, "Fung - neo-Hookean radius at day 5 [mm]")
    close_exact(float(gap[2]), d10, "Fung - neo-Hookean radius at day 10 [mm]")
    close_exact(abs(float(gap[0])), d1, "|Fung - neo-Hookean| radius at day 1 [mm]")


# -- slow: the posteriors ------------------------------------------------------------------
@pytest.fixture(scope="module")
def known() -> PosteriorResult:
    """`fit DAILY --free k f --posterior` with the defaults."""
    return posterior(HEALING, ["k", "f"])


@pytest.fixture(scope="module")
def unknown() -> PosteriorResult:
    """The same with the sd column not used: sigma sampled."""
    return posterior(HEALING, ["k", "f"], noise="estimate")


def _check_posterior_rows(r: PosteriorResult, sec: str, names: tuple[str, ...]) -> None:
    s = r.summary()
    means = row(sec, "posterior mean ± sd")
    intervals = row(sec, "95 % posterior interval")
    diag = row(sec, "R-hat, bulk ESS, tail ESS")
    for j, k in enumerate(names):
        sd, ess_b, ess_t = s[k]["sd"], r.ess_bulk[k], r.ess_tail[k]
        close(s[k]["mean"], means[j][0], K * sd / math.sqrt(ess_b) + half_unit(means[j][0]),
              f"posterior mean of {k}")
        close(sd, means[j][1], K * sd / math.sqrt(2 * ess_b) + half_unit(means[j][1]),
              f"posterior sd of {k}")
        for end, quoted in zip(s[k]["interval"], intervals[j], strict=True):
            close(end, quoted, K * Q * sd / math.sqrt(ess_t) + half_unit(quoted),
                  f"95 % posterior interval of {k}")
        close(r.rhat[k], diag[j][0], 0.03, f"R-hat of {k}")
        for got, quoted, what in ((ess_b, diag[j][1], "bulk"), (ess_t, diag[j][2], "tail")):
            assert abs(math.log(got / float(quoted))) <= 0.3, (
                f"{what} ESS of {k}: the code gives {got:.0f}, the page says {quoted}")


def _loo_tolerance(r: PosteriorResult, p_loo: float) -> float:
    return K * math.sqrt(2.0 / min(r.ess_bulk.values())) * p_loo


@pytest.mark.slow
def test_the_kf_posterior_of_daily_radii_as_the_page_quotes_it(known: PosteriorResult) -> None:
    sec = section(KF)
    _check_posterior_rows(known, sec, ("k", "f"))
    fit = known.fit
    est = row(sec, "least-squares estimate ± se")
    prof = row(sec, "95 % profile-likelihood interval")
    for j, k in enumerate(("k", "f")):
        close_exact(fit.estimates[k], est[j][0], f"least-squares estimate of {k}")
        close_exact(fit.standard_errors[k], est[j][1], f"standard error of {k}")
        for end, quoted in zip(fit.intervals[k], prof[j], strict=True):
            assert end is not None
            close(end, quoted, max(half_unit(quoted), 0.0026 * fit.standard_errors[k]),
                  f"profile-likelihood interval of {k}")
    assert known.converged, known.problems
    (n_eval,) = said(sec, KF_PROSE["evaluations"])
    assert known.evaluations == int(n_eval.replace(",", ""))
    (acc,) = said(sec, KF_PROSE["acceptance"])
    close(known.acceptance, acc, 0.03, "acceptance")
    c_post, c_lin = said(sec, KF_PROSE["correlation"])
    rho = float(known.correlation()[0, 1])
    close(rho, c_post, K * (1 - rho**2) / math.sqrt(min(known.ess_bulk.values())),
          "posterior correlation")
    close_exact(float(fit.correlation.sel(parameter="k", other="f")), c_lin,
                "linearised correlation")
    rchi2, p, aic, bic = said(sec, KF_PROSE["fit"])
    for got, quoted, what in ((fit.reduced_chi2, rchi2, "reduced chi2"), (fit.p_value, p, "p"),
                              (fit.aic, aic, "AIC"), (fit.bic, bic, "BIC")):
        close_exact(got, quoted, what)
    loo = known.loo()
    elpd, se = said(sec, KF_PROSE["loo"])
    (p_loo,) = said(sec, KF_PROSE["p_loo"])
    tol = _loo_tolerance(known, loo["p_loo"])
    close(loo["elpd_loo"], elpd, tol, "elpd_loo")
    close(loo["se"], se, tol, "se of elpd_loo")
    close(loo["p_loo"], p_loo, tol, "p_loo")
    (k_max,) = said(sec, KF_PROSE["pareto"])
    assert loo["pareto_k_max"] < 0.7
    close(loo["pareto_k_max"], k_max, 0.3, "largest Pareto k")


@pytest.mark.slow
def test_what_a_cut_would_add_as_the_page_quotes_it(known: PosteriorResult) -> None:
    """The importance-weighted sd ratios have a relative Monte Carlo error of about
    1 / sqrt(2 ESS_w) (ESS_w the weights' effective sample size), and the weights' ESS is
    taken to have the same; the band's width (two quantiles of 400 draws) 4.8 %."""
    c = known.cut_narrowing(mw.Cut(radius=1.0, time=25.0))
    sec = section(PREDICT)
    rk, rf, ess_w, draws = said(sec, CUT_PROSE["ratios"])
    assert c.draws == int(draws)
    rel = K / math.sqrt(2.0 * c.weight_ess)
    close(c.ratio["k"], rk, rel * c.ratio["k"] + half_unit(rk), "cut: sd ratio of k")
    close(c.ratio["f"], rf, rel * c.ratio["f"] + half_unit(rf), "cut: sd ratio of f")
    assert abs(math.log(c.weight_ess / float(ess_w))) <= rel, (c.weight_ess, ess_w)
    lo, hi = said(sec, CUT_PROSE["band"])
    close(float(c.spread.min()), lo, K * 0.048 * c.spread.min() + half_unit(lo), "cut band")
    close(float(c.spread.max()), hi, K * 0.048 * c.spread.max() + half_unit(hi), "cut band")


@pytest.mark.slow
def test_the_posterior_with_sigma_estimated_as_the_page_quotes_it(
        unknown: PosteriorResult, known: PosteriorResult) -> None:
    sec = section(UNKNOWN)
    assert unknown.noise == "estimated" and unknown.converged, unknown.problems
    _check_posterior_rows(unknown, sec, ("k", "f", "sigma"))
    (acc,) = said(sec, UNKNOWN_PROSE["acceptance"])
    close(unknown.acceptance, acc, 0.03, "acceptance")
    s_fit = float(unknown.fit.sd[0])
    (s_quoted,) = said(sec, UNKNOWN_PROSE["s"])
    close_exact(s_fit, s_quoted, "the fit's residual sd s [mm]")
    su, sk = unknown.summary(), known.summary()
    ratio = {k: (su[k]["interval"][1] - su[k]["interval"][0])
             / (sk[k]["interval"][1] - sk[k]["interval"][0]) for k in ("k", "f")}
    rk, rf, widen, s_over, theory = said(sec, UNKNOWN_PROSE["ratios"])
    # each width: both ends' quantile errors, Q sd / sqrt(ESS_tail) each, over the width
    # 2 x 1.96 sd; the two posteriors' in quadrature; 3 of those (not sqrt 2: the page's
    # ratio is of the same two kinds of run)
    for k, quoted in (("k", rk), ("f", rf)):
        rel = math.hypot(*(math.sqrt(2.0) * Q / math.sqrt(p.ess_tail[k]) / (2 * 1.96)
                           for p in (unknown, known)))
        close(ratio[k], quoted, K * rel * ratio[k] + half_unit(quoted), f"width ratio of {k}")
    t_over_z = t.ppf(0.975, unknown.fit.dof) / norm.ppf(0.975)
    close_exact(t_over_z, widen, "t_0.975,23 / z_0.975")
    close_exact(s_fit / 0.01, s_over, "s / sigma")
    close_exact(t_over_z * s_fit / 0.01, theory, "Student-t width ratio")
    lo, hi, tlo, thi = said(sec, UNKNOWN_PROSE["sigma_theory"])
    e = K * Q * su["sigma"]["sd"] / math.sqrt(unknown.ess_tail["sigma"])
    close(su["sigma"]["interval"][0], lo, e + half_unit(lo), "sigma interval, low end")
    close(su["sigma"]["interval"][1], hi, e + half_unit(hi), "sigma interval, high end")
    rss = unknown.fit.dof * s_fit**2
    close_exact(math.sqrt(rss / chi2.ppf(0.975, unknown.fit.dof)), tlo, "sigma: chi2 low end")
    close_exact(math.sqrt(rss / chi2.ppf(0.025, unknown.fit.dof)), thi, "sigma: chi2 high end")
    c_est, c_known = said(sec, UNKNOWN_PROSE["correlation"])
    rho = float(unknown.correlation()[0, 1])
    close(rho, c_est, K * (1 - rho**2) / math.sqrt(min(unknown.ess_bulk.values())),
          "correlation, sigma estimated")
    close(float(known.correlation()[0, 1]), c_known, K * (1 - rho**2) / math.sqrt(
        min(known.ess_bulk.values())), "correlation, sd known")
    aic, bic = said(sec, UNKNOWN_PROSE["criteria"])
    close_exact(unknown.fit.aic, aic, "AIC, sigma estimated")
    close_exact(unknown.fit.bic, bic, "BIC, sigma estimated")
    loo = unknown.loo()
    elpd, se, p_loo, k_max = said(sec, UNKNOWN_PROSE["loo"])
    tol = _loo_tolerance(unknown, loo["p_loo"])
    close(loo["elpd_loo"], elpd, tol, "elpd_loo, sigma estimated")
    close(loo["se"], se, tol, "se of elpd_loo, sigma estimated")
    close(loo["p_loo"], p_loo, tol, "p_loo, sigma estimated")
    assert loo["pareto_k_max"] < 0.7
    close(loo["pareto_k_max"], k_max, 0.3, "largest Pareto k, sigma estimated")


@pytest.mark.slow
def test_sigma_estimated_against_the_linear_gaussian_theory(
        unknown: PosteriorResult, known: PosteriorResult) -> None:
    """Independently of the page: the posterior of sigma against sigma^2 ~ RSS / chi2_23
    (quantiles within 3 Monte Carlo errors, Q sd / sqrt(ESS_tail), plus 2 % for the
    model's curvature, which makes the known-sd posterior 3 % wider than its Laplace
    approximation), the truth (0.01 mm) inside the interval, and the interval widths of
    k and f in the ratio (s / sigma) t / z within the Monte Carlo error of two widths."""
    s = unknown.summary()
    dof, s_fit = unknown.fit.dof, float(unknown.fit.sd[0])
    rss = dof * s_fit**2
    sd, ess_t = s["sigma"]["sd"], unknown.ess_tail["sigma"]
    for got, q in zip(s["sigma"]["interval"], (0.975, 0.025), strict=True):
        want = math.sqrt(rss / chi2.ppf(q, dof))
        assert abs(got - want) <= 3 * Q * sd / math.sqrt(ess_t) + 0.02 * want, (got, want)
    med = math.sqrt(rss / chi2.ppf(0.5, dof))
    assert abs(s["sigma"]["median"] - med) <= 3 * 1.25 * sd / math.sqrt(
        unknown.ess_bulk["sigma"]) + 0.02 * med
    lo, hi = s["sigma"]["interval"]
    assert lo < 0.01 < hi
    widen = t.ppf(0.975, dof) / norm.ppf(0.975) * s_fit / 0.01
    sk = known.summary()
    for k in ("k", "f"):
        ratio = (s[k]["interval"][1] - s[k]["interval"][0]) / (
            sk[k]["interval"][1] - sk[k]["interval"][0])
        rel = math.hypot(*(math.sqrt(2.0) * Q / math.sqrt(p.ess_tail[k]) / (2 * 1.96)
                           for p in (unknown, known)))
        assert abs(ratio / widen - 1) <= 3 * rel, (k, ratio, widen, rel)


# -- slow: the comparison ------------------------------------------------------------------
def _compare_rows() -> dict[tuple[str, str], list[str]]:
    out = {}
    for line in section(COMPARE).splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 9 and (cells[0], cells[1]) in COMPARE_ROWS:
            out[(cells[0], cells[1])] = cells[2:]
    return out


@pytest.mark.slow
@pytest.mark.parametrize("data,label", [(HEALING, "neo-Hookean"), (FUNG, "Fung")])
def test_the_comparison_table_as_the_page_quotes_it(data: str, label: str) -> None:
    from morphowound.inference.comparison import compare

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)  # the page says Fung's warned
        c = compare(data, list(MODELS))
    rows = _compare_rows()
    for i, spec in enumerate(c.models):
        cost, goodness, aic, bic, elpd, diff, rank = rows[(label, spec.label)]
        fit, post = c.posteriors[i].fit, c.posteriors[i]
        (cost_q,) = re.findall(NUMBER, cost)
        close(fit.cost, cost_q, max(half_unit(cost_q), 5e-4 * abs(float(cost_q))),
              f"{label} data, {spec.label}: cost")  # (quoted to 4 significant digits)
        rchi2, p = re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", goodness)
        close_exact(fit.reduced_chi2, rchi2, f"{label} data, {spec.label}: reduced chi2")
        if "e" in p:  # an order of magnitude: the same power of ten
            assert round(math.log10(fit.p_value)) == round(math.log10(float(p))), fit.p_value
        else:
            close_exact(fit.p_value, p, f"{label} data, {spec.label}: p")
        close_exact(fit.aic, re.findall(NUMBER, aic)[0], f"{label} data, {spec.label}: AIC")
        close_exact(fit.bic, re.findall(NUMBER, bic)[0], f"{label} data, {spec.label}: BIC")
        elpd_q, se_q = re.findall(NUMBER, elpd)
        loo = c.loo[i]
        if loo["pareto_k_max"] > 0.7:  # PSIS-LOO unreliable (the page says so): 20 %
            tol = 0.2 * abs(float(elpd_q))
        else:
            tol = _loo_tolerance(post, loo["p_loo"])
        close(loo["elpd_loo"], elpd_q, tol, f"{label} data, {spec.label}: elpd_loo")
        close(loo["se"], se_q, max(tol, 0.2 * float(se_q) if loo["pareto_k_max"] > 0.7 else 0),
              f"{label} data, {spec.label}: se")
        diffs = re.findall(NUMBER, diff)
        close(c.elpd_diff[i], diffs[0], math.sqrt(2) * tol + half_unit(diffs[0]),
              f"{label} data, {spec.label}: elpd difference")
        assert c.ranking.index(i) + 1 == int(re.findall(r"\d+", rank)[0])
        assert ("chosen" in rank) == (c.choice == i), (label, spec.label, c.table())


# -- slow: where the model is not nearly linear ---------------------------------------------
WEEKLY = str(ROOT / "examples/data/identifiability/weekly_areas_healing.csv")
WEEKLY_PROSE = {
    "profile": r"Its profile interval of k is \[(\d\.\d+), (\d\.\d+)\]: a long ridge, with the "
               r"linearised correlation (-\d\.\d+)",
    "rhat": r"R-hat was (\d\.\d+), the ESS of k (\d+) \(tail\)",
    "interval": r"The 95 % posterior interval of k, \[(\d\.\d+), (\d\.\d+)\], reaches much "
                r"further up the ridge than the profile does",
    "median": r"posterior median of (\d\.\d+) lies above the estimate of (\d\.\d+)",
}


def test_the_page_still_quotes_the_weekly_areas() -> None:
    for pattern in WEEKLY_PROSE.values():
        said(section(KF), pattern)


@pytest.mark.slow
def test_the_weekly_areas_as_the_page_quotes_them() -> None:
    """The fit's numbers are deterministic (the profile's ends as above). The posterior
    did not converge, and the page says its numbers show the direction, not the last
    digit: so the direction is what is checked (no convergence, an interval reaching
    beyond the profile's upper end, a median above the estimate), and R-hat and the tail
    ESS on the side the page puts them."""
    sec = section(KF)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = posterior(WEEKLY, ["k", "f"])
    assert any(issubclass(w.category, ConvergenceWarning) for w in caught)
    fit = r.fit
    plo, phi, rho = said(sec, WEEKLY_PROSE["profile"])
    se = fit.standard_errors["k"]
    for end, quoted in zip(fit.intervals["k"], (plo, phi), strict=True):
        assert end is not None
        close(end, quoted, max(half_unit(quoted), 0.0026 * se), "weekly areas: profile of k")
    close_exact(float(fit.correlation.sel(parameter="k", other="f")), rho,
                "weekly areas: linearised correlation")
    rhat_q, ess_q = said(sec, WEEKLY_PROSE["rhat"])
    assert r.rhat["k"] > RHAT_MAX and float(rhat_q) > RHAT_MAX
    assert r.ess_tail["k"] < 400 and float(ess_q) < 400
    lo_q, hi_q = said(sec, WEEKLY_PROSE["interval"])
    lo, hi = r.summary()["k"]["interval"]
    upper = fit.intervals["k"][1]
    assert upper is not None and hi > upper
    assert float(hi_q) > float(phi)
    med_q, est_q = said(sec, WEEKLY_PROSE["median"])
    close_exact(fit.estimates["k"], est_q, "weekly areas: estimate of k")
    assert r.summary()["k"]["median"] > fit.estimates["k"] and float(med_q) > float(est_q)
    assert lo < fit.estimates["k"] and float(lo_q) < float(est_q)


# -- the coverage studies' numbers (their runs are the slow coverage tests) ----------------
VERIFY = "Verification"
COVERAGE_PROSE = {
    "known": r"The 95 % interval held the truth in \*\*(\d+) of (\d+)\*\* draws for k and in "
             r"\*\*(\d+) of \d+\*\* for f\..*? The mean interval widths were (\d\.\d+) MPa⁻¹ "
             r"day⁻¹ for k and (\d\.\d+) MPa mm⁻¹ for f",
    "estimated": r"The 95 % intervals held the truth in \*\*(\d+) of (\d+)\*\* draws for k, "
                 r"\*\*(\d+) of \d+\*\* for f and \*\*(\d+) of \d+\*\* for σ .*? The mean "
                 r"widths were (\d\.\d+) MPa⁻¹ day⁻¹ for k and (\d\.\d+) MPa mm⁻¹ for f",
}
#: What the study with sigma estimated gave (test_bayes_noise_coverage.py, 2026-12-21).
MEASURED_SIGMA_STUDY = {"hits": {"k": 38, "f": 38, "sigma": 37}, "n": 40,
                        "mean_width": {"k": 0.028310573073590826, "f": 0.00539511830336498}}


def coverage_on_page(which: str) -> dict[str, object]:
    """The counts and mean widths docs/bayes.md gives for a coverage study: ``known``
    (the sd known) or ``estimated`` (sigma sampled)."""
    got = said(section(VERIFY), COVERAGE_PROSE[which])
    if which == "known":
        hk, n, hf, wk, wf = got
        hits = {"k": int(hk), "f": int(hf)}
    else:
        hk, n, hf, hs, wk, wf = got
        hits = {"k": int(hk), "f": int(hf), "sigma": int(hs)}
    return {"hits": hits, "n": int(n), "mean_width": {"k": wk, "f": wf}}


def check_coverage_against_page(out: dict[str, object], which: str) -> None:
    """A coverage study's result against the page. Counts: the same noise draws give the
    same count unless an interval end moves across the truth; an end's Monte Carlo error
    is about 2.671 sd / sqrt(300) = 0.15 sd, so about 2 x 0.15 x phi(1.96) x 40 = 0.7 of
    the 40 intervals per run lie that close; two runs' counts then differ by at most 3
    (3 sd of a Poisson count of mean 1.4). Mean widths: each short run's width has a
    Monte Carlo error of about 7 %, the mean of 40 1.1 %, two runs' difference 1.6 %:
    3 of those, 5 %, plus the page's rounding."""
    page = coverage_on_page(which)
    assert out["n"] == page["n"]
    for k, count in page["hits"].items():  # type: ignore[attr-defined]
        assert abs(out["hits"][k] - count) <= 3, (which, k, out["hits"], count)  # type: ignore[index]
    for k, quoted in page["mean_width"].items():  # type: ignore[attr-defined]
        got = float(out["mean_width"][k])  # type: ignore[index]
        close(got, quoted, 0.05 * got + half_unit(quoted), f"{which} coverage: mean width of {k}")


def test_the_coverage_numbers_on_the_page_and_their_check() -> None:
    """Fast: the page gives both studies' numbers, and the check accepts the study as
    measured and refuses one that drifted (widths 10 % wider, or 4 fewer hits)."""
    known = coverage_on_page("known")
    assert known["n"] == 40 and set(known["hits"]) == {"k", "f"}  # type: ignore[arg-type]
    check_coverage_against_page(MEASURED_SIGMA_STUDY, "estimated")
    wider = {**MEASURED_SIGMA_STUDY, "mean_width": {
        k: 1.1 * v for k, v in MEASURED_SIGMA_STUDY["mean_width"].items()}}  # type: ignore[attr-defined]
    with pytest.raises(AssertionError, match="mean width"):
        check_coverage_against_page(wider, "estimated")
    fewer = {**MEASURED_SIGMA_STUDY, "hits": {"k": 34, "f": 38, "sigma": 37}}
    with pytest.raises(AssertionError):
        check_coverage_against_page(fewer, "estimated")
