"""Experimental design of rewounding cuts: the Fisher information and its ranking.

The information is checked against independent calculations: a linear toy observable
(exact sensitivities; the covariance of many weighted least-squares fits to simulated
noise), an analytic nonlinear toy, and the covariance of the calibration's own fit to
the model's noise-free data (healing wounds, and a rewound wound in a second protocol).
The ranking is checked on hand-made matrices whose answer is known, and it must respond
to the sd of the post-cut radii. Infeasible candidates are reported, never raised.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import morphowound as mw
from morphowound import Cut, ParameterError, Protocol
from morphowound.inference.calibration import fit
from morphowound.inference.experiment_design import (
    PARTNER_Z,
    CandidateDesign,
    ExperimentDesign,
    d_gain,
    design_experiment,
    fisher_information,
    log_det,
    rank_by_information,
    ridge_partner,
    sensitivities,
)

TRUTH = {"k": 0.25, "f": 0.22}


# -- toys ------------------------------------------------------------------------------
def test_linear_toy_fisher_matches_monte_carlo_covariance():
    """y = M theta + c: the sensitivities are M exactly, F = M^T W M, and F^-1 is the
    covariance of the weighted least-squares estimate over many noisy data sets."""
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 1.0, 12)
    M = np.column_stack([np.ones_like(t), t, t**2])
    c = np.sin(t)
    sd = 0.05 + 0.1 * t
    theta = np.array([1.0, -0.5, 0.3])

    def predict_many(points):
        return [M @ p + c for p in points]

    y0, S = sensitivities(predict_many, theta, [1e-3, 1e-3, 1e-3])
    np.testing.assert_allclose(y0, M @ theta + c)
    np.testing.assert_allclose(S, M, rtol=1e-9, atol=1e-9)
    F = fisher_information(S, sd)
    explicit = sum(np.outer(M[i], M[i]) / sd[i] ** 2 for i in range(t.size))
    np.testing.assert_allclose(F, explicit, rtol=1e-9)
    # an independent check: the scatter of WLS estimates from simulated data
    Wh = M / sd[:, None]
    est = []
    for _ in range(4000):
        y = M @ theta + c + sd * rng.standard_normal(t.size)
        est.append(np.linalg.lstsq(Wh, (y - c) / sd, rcond=None)[0])
    empirical = np.cov(np.array(est).T)
    np.testing.assert_allclose(np.sqrt(np.diag(empirical)), np.sqrt(np.diag(np.linalg.inv(F))),
                               rtol=0.05)


def test_nonlinear_toy_sensitivities_central_and_one_sided():
    """y = A exp(-r t): central differences match the analytic derivatives to O(h^2);
    at a bound the difference is one-sided and still O(h)."""
    t = np.linspace(0.0, 3.0, 7)
    x = np.array([2.0, 0.7])

    def predict_many(points):
        return [p[0] * np.exp(-p[1] * t) for p in points]

    exact = np.column_stack([np.exp(-x[1] * t), -x[0] * t * np.exp(-x[1] * t)])
    _, S = sensitivities(predict_many, x, [1e-3, 1e-3])
    np.testing.assert_allclose(S, exact, rtol=1e-5, atol=1e-8)
    # r at its upper bound: a backward difference
    _, S1 = sensitivities(predict_many, x, [1e-3, 1e-3], upper=[np.inf, 0.7])
    np.testing.assert_allclose(S1, exact, rtol=3e-3, atol=1e-6)
    assert not np.allclose(S1[:, 1], S[:, 1], rtol=1e-7, atol=0)  # it really is one-sided
    with pytest.raises(ParameterError, match="both sides"):
        sensitivities(predict_many, x, [1e-3, 1e-3], lower=[0, 0.7], upper=[np.inf, 0.7])


def test_log_det_gain_is_unit_free_and_singular_is_minus_inf():
    rng = np.random.default_rng(3)
    S_h = rng.normal(size=(10, 3))
    S_c = rng.normal(size=(4, 3))
    F_h, F_c = S_h.T @ S_h, S_c.T @ S_c
    D = np.diag([10.0, 0.1, 3.0])  # other units of the parameters: F -> D F D
    assert d_gain(F_h, F_c) == pytest.approx(d_gain(D @ F_h @ D, D @ F_c @ D), rel=1e-10)
    assert d_gain(F_h, F_c) > 0
    assert log_det(np.outer([1.0, 2.0], [1.0, 2.0])) == -math.inf
    assert d_gain(np.zeros((2, 2)), np.eye(2)) == math.inf


def test_rank_by_information_handmade():
    """Healing only F_h = I; A adds 10 on theta_1, B 2 on each, C 0.1 on each: gains
    ln 11, ln 9, ln 1.21 - the candidate with the largest information first."""
    F_h = np.eye(2)
    ranked = rank_by_information(F_h, {"A": np.diag([10.0, 0.0]), "B": np.diag([2.0, 2.0]),
                                       "C": np.diag([0.1, 0.1])})
    assert [k for k, _ in ranked] == ["A", "B", "C"]
    np.testing.assert_allclose([g for _, g in ranked], np.log([11.0, 9.0, 1.21]))


def _toy_design(cut_sd: float) -> ExperimentDesign:
    """A design whose candidates have hand-made sensitivities (healing: F_h = I at sd 1)."""
    names = ("a", "b")
    x = CandidateDesign(cut_day=10.0, cut_radius=1.0, feasible=True,
                        times=np.array([10.1]), radius=np.array([1.0]),
                        sensitivities=np.array([[3.0, 0.0]]))  # strong, one direction
    y = CandidateDesign(cut_day=20.0, cut_radius=1.0, feasible=True,
                        times=np.array([20.1, 20.2]), radius=np.array([1.0, 1.0]),
                        sensitivities=np.eye(2))  # moderate, both directions
    z = CandidateDesign(cut_day=30.0, cut_radius=1.0, feasible=False, message="refused")
    empty = np.zeros((2, 2))
    design = ExperimentDesign(
        free=names, values={"a": 1.0, "b": 1.0}, base=mw.parameters(),
        healing_days=np.array([1.0, 2.0]), sd=1.0, after=(0.1,), cut_sd=1.0, until=40.0,
        reheal=None, healing_sensitivities=np.eye(2), healing_fisher=empty,
        healing_log_det=math.nan, healing_standard_errors={}, healing_correlation=empty,
        partner=None, candidates=(x, y, z), best=None, best_by_separation=None)
    return design.reranked(cut_sd=cut_sd)


def test_best_is_the_largest_information_and_the_ranking_responds_to_sd():
    """gain(X) = ln(1 + 9/s^2), gain(Y) = 2 ln(1 + 1/s^2): at s = 1, X (ln 10 > ln 4);
    at s = 0.1, Y (2 ln 101 > ln 901). The infeasible one is never chosen."""
    loose = _toy_design(1.0)
    assert loose.best is not None and loose.best.cut_day == 10.0
    gains = {c.cut_day: c.log_det_gain for c in loose.candidates if c.feasible}
    assert gains[10.0] == pytest.approx(math.log(10.0))
    assert gains[20.0] == pytest.approx(2 * math.log(2.0))
    tight = _toy_design(0.1)
    assert tight.best is not None and tight.best.cut_day == 20.0
    assert tight.best.log_det_gain == pytest.approx(2 * math.log(101.0))
    assert tight.best.volume_ratio == pytest.approx(1 / 101.0)
    assert [c.cut_day for c in tight.infeasible] == [30.0]
    assert tight.to_json()["best"]["cut_day"] == 20.0


# -- the model -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_design():
    """One feasible cut (1 mm at day 20, post-cut radii up to day 25) and three refused:
    a radius outside the tissue, a radius 0 and a day not before until."""
    return design_experiment(("k", "f"), base=mw.parameters(**TRUTH), cut_days=(20.0, 25.0),
                             cut_radii=(1.0, 25.0, 0.0), until=25.0, curves=False)


def test_infeasible_candidates_are_reported_not_raised(small_design):
    d = small_design
    by = {(c.cut_day, c.cut_radius): c for c in d.candidates}
    assert len(by) == 6
    assert by[(20.0, 1.0)].feasible
    assert "outside the tissue" in by[(20.0, 25.0)].message
    assert "must be > 0" in by[(20.0, 0.0)].message
    for R in (1.0, 25.0, 0.0):
        assert "not before until" in by[(25.0, R)].message
    assert d.best is by[(20.0, 1.0)] or d.best.label == by[(20.0, 1.0)].label
    good = by[(20.0, 1.0)]
    assert good.times.max() <= 25.0 and good.times.min() > 20.0
    # a(20) = 1.53 mm > 1 mm: this cut only frees the edge, and says so
    assert not good.removes_tissue and "frees the edge" in good.message
    js = d.to_json()
    assert js["best"]["cut_radius"] == 1.0 and len(js["infeasible"]) == 5
    assert "infeasible" in d.table() and "best (D-optimal)" in d.table()


def test_fisher_matches_the_covariance_of_the_fit(small_design):
    """F_h^-1 and (F_h + F_cut)^-1 against the covariance of calibration.fit on the
    model's noise-free data at the truth (healing wounds; and a second wound cut at day
    20 with radii at the post-cut days), sd 0.01 mm: two independent derivative paths
    (central differences here, the fit's forward-difference Jacobian there)."""
    d = small_design
    days = d.healing_days
    a = mw.simulate(mw.parameters(**TRUTH), until=float(days.max()),
                    times=days).series["wound_radius"]
    healing = {"day": days, "radius": a, "sd": np.full(days.size, 0.01)}
    r = fit(healing, ["k", "f"], starts=1, profile=False)
    np.testing.assert_allclose(np.linalg.inv(d.healing_fisher), r.covariance, rtol=0.03)
    c = next(c for c in d.candidates if c.feasible)
    cut = Protocol((Cut(radius=c.cut_radius, time=c.cut_day),))
    t_cut = np.r_[c.cut_day, c.times]
    a_cut = mw.simulate(mw.parameters(**TRUTH), cut, until=float(t_cut.max()),
                        times=t_cut).series["wound_radius"][1:]
    both = {"day": np.r_[days, c.times], "radius": np.r_[a, a_cut],
            "sd": np.full(days.size + c.times.size, 0.01),
            "wound": ["healing"] * days.size + ["rewound"] * c.times.size}
    r2 = fit(both, ["k", "f"], starts=1, profile=False, protocol={"rewound": cut})
    np.testing.assert_allclose(np.linalg.inv(c.fisher), r2.covariance, rtol=0.03)
    assert c.log_det_gain > 0.5  # the cut adds information


def test_reranked_sd_scales_the_information(small_design):
    """A larger post-cut sd lowers every gain; the healing part does not move."""
    d = small_design
    wide = d.reranked(cut_sd=0.1)
    assert wide.best.log_det_gain < d.best.log_det_gain
    assert wide.healing_log_det == pytest.approx(d.healing_log_det)
    both = d.reranked(sd=0.02, cut_sd=0.02)  # one sd for everything: gains unchanged
    assert both.best.log_det_gain == pytest.approx(d.best.log_det_gain, rel=1e-9)
    assert both.healing_log_det == pytest.approx(d.healing_log_det - 2 * math.log(4.0))


def test_partner_sits_on_the_ridge(small_design):
    """The default partner: k 1.96 healing-only se lower, f refitted; its healing curve
    about 1.96 sd from the set's (the edge of the 95 % region), its recoil further."""
    pt = small_design.partner
    assert pt is not None and pt.fitted == ("f",)
    se_k = small_design.healing_standard_errors["k"]
    assert pt.values["k"] == pytest.approx(TRUTH["k"] - PARTNER_Z * se_k, rel=1e-9)
    assert pt.values["f"] > TRUTH["f"]  # less growth, more contraction
    assert 1.5 < pt.separation < 2.5
    good = small_design.best
    assert good.separation > 2 * pt.separation


def test_ridge_partner_explicit_and_refusals():
    p = mw.parameters(**TRUTH)
    days = np.array([5.0, 10.0, 15.0, 20.0, 25.0])
    pt = ridge_partner(p, ["k", "f"], {"k": 0.2}, days=days, sd=0.01)
    assert pt.values["k"] == 0.2 and pt.values["f"] > 0.22
    with pytest.raises(ParameterError, match="not free"):
        ridge_partner(p, ["k", "f"], {"mu": 0.3}, days=days)
    with pytest.raises(ParameterError, match="sd"):
        design_experiment(("k", "f"), sd=0.0)
    with pytest.raises(ParameterError, match="option"):
        design_experiment(("k", "axial"))
    with pytest.raises(ParameterError, match="healing_days"):
        design_experiment(("k", "f"), healing_days=[5.0, 40.0], until=30.0)
    with pytest.raises(ParameterError, match="after"):
        design_experiment(("k", "f"), after=[0.0, 1.0])
    with pytest.raises(ParameterError, match="two free"):
        design_experiment(("k",), partner={"k": 0.1}, cut_days=[20.0], cut_radii=[1.0])
