r"""The Chebyshev grid in x = ln(R0 - A0 + eps): cumulative quadrature, convergence, interpolation.

Exact antiderivatives are used throughout, so every tolerance below is an accuracy claim
about the quadrature, not a self-consistency check.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from morphowound import ParameterError
from morphowound.grid import Grid

# Stress-free annulus of the default parameters (docs/model.md §17): the model's own domain [mm].
A0_MODEL, B0_MODEL = 3.8763779791997917, 19.38188989599896
CLUSTER = 1e-3  # mm: the edge clustering suggested by docs/model.md §17

CASES = {
    "R^2": (lambda R: R**2, lambda R, a: (R**3 - a**3) / 3),
    "exp(R)": (np.exp, lambda R, a: np.exp(R) - np.exp(a)),
    "1/R": (lambda R: 1 / R, lambda R, a: np.log(R / a)),
    "sin(R)": (np.sin, lambda R, a: np.cos(a) - np.cos(R)),
}


def _rel_error(grid: Grid, f, F) -> float:
    exact = F(grid.R0, grid.A0)
    return float(np.max(np.abs(grid.cumulative(f(grid.R0)) - exact)) / np.max(np.abs(exact)))


@pytest.mark.parametrize("cluster", [None, CLUSTER], ids=["lnR", "clustered"])
@pytest.mark.parametrize("case", CASES)
def test_cumulative_integral_spectral_on_unit_annulus(case: str, cluster) -> None:
    # A0 = 1, B0 = 2: every integrand is entire in the mapped coordinate except 1/R, whose
    # pole sits at distance pi (imaginary) in x; at n = 32 the interpolation error is far
    # below round-off, so 1e-12 (relative to the largest value) bounds accumulated
    # round-off of a 32x32 matrix product (~ n * eps * cond ~ 1e-14) with 100x margin.
    f, F = CASES[case]
    grid = Grid(32, 1.0, 2.0, cluster)
    assert _rel_error(grid, f, F) <= 1e-12


@pytest.mark.parametrize("case", ["R^2", "1/R"])
def test_cumulative_integral_spectral_on_model_annulus(case: str) -> None:
    # The default ln R0 grid on the model's own annulus (B0/A0 = 5): 1e-12 as above.
    f, F = CASES[case]
    assert _rel_error(Grid(32, A0_MODEL, B0_MODEL), f, F) <= 1e-12


@pytest.mark.parametrize("case", ["R^2", "1/R"])
def test_clustered_grid_on_model_annulus(case: str) -> None:
    # Clustering spends nodes at the edge: over x in [ln 1e-3, ln 15.5] (length 9.7) the
    # clustered map resolves the far field less well, so n = 32 gives only ~1e-11 for 1/R
    # (measured 1.0e-11) and n = 48 is needed for 1e-12 (measured 1.7e-15). Both bounds
    # are asserted so that a degradation of either is seen.
    f, F = CASES[case]
    assert _rel_error(Grid(32, A0_MODEL, B0_MODEL, CLUSTER), f, F) <= 1e-10
    assert _rel_error(Grid(48, A0_MODEL, B0_MODEL, CLUSTER), f, F) <= 1e-12


def test_integral_and_weights() -> None:
    for cluster in (None, CLUSTER):
        grid = Grid(24, A0_MODEL, B0_MODEL, cluster)
        values = np.cos(grid.R0 / 3)
        # integral == last entry of the cumulative integral (same quadrature), round-off only.
        assert grid.integral(values) == pytest.approx(grid.cumulative(values)[-1], rel=1e-14)
        # The weights integrate 1 to the annulus width: 1e-13 relative (round-off).
        assert grid.weights.sum() == pytest.approx(B0_MODEL - A0_MODEL, rel=1e-13)
        # The cumulative integral starts at zero at the wound edge, exactly.
        assert grid.cumulative(values)[0] == pytest.approx(0.0, abs=1e-15)


def test_cumulative_on_leading_axes(rng) -> None:
    grid = Grid(16, 1.0, 3.0)
    values = rng.normal(size=(2, 3, 16))
    out = grid.cumulative(values)
    assert out.shape == (2, 3, 16)
    np.testing.assert_allclose(out[1, 2], grid.cumulative(values[1, 2]), rtol=1e-15, atol=0)


# -- convergence near an edge singularity (docs/model.md §17, "Spatial resolution") ---------


def _bernstein_rate(grid: Grid, pole_R0: float) -> float:
    """ln(rho) of the Bernstein ellipse through a pole at R0 = pole_R0 (predicted rate per node).

    The integrand is analytic in xi inside that ellipse, so the interpolation (and hence the
    quadrature) error falls like rho**(-n).
    """
    eps = grid.A0 if grid.cluster is None else grid.cluster
    x0, x1 = math.log(eps), math.log(grid.B0 - grid.A0 + eps)
    x = np.log(complex(pole_R0 - grid.A0 + eps))  # principal branch: +i*pi when negative
    z = -1 + 2 * (x - x0) / (x1 - x0)
    rho = abs(z + np.sqrt(z - 1) * np.sqrt(z + 1))
    return math.log(max(rho, 1 / rho))


def _edge_errors(cluster, ns, delta: float = 0.01) -> np.ndarray:
    errs = []
    for n in ns:
        grid = Grid(n, A0_MODEL, B0_MODEL, cluster)
        R = grid.R0
        exact = np.log((R - A0_MODEL + delta) / delta)
        errs.append(np.max(np.abs(grid.cumulative(1 / (R - A0_MODEL + delta)) - exact)))
    return np.array(errs)


def test_clustering_restores_exponential_convergence_near_edge_pole() -> None:
    # Integrand 1/(R - A0 + delta), delta = 0.01 mm: a pole just outside the wound edge, the
    # shape the growth fields take when the wound is nearly closed (docs/model.md §17).
    delta = 0.01
    ns = np.array([8, 16, 24, 32])
    clustered = _edge_errors(CLUSTER, ns, delta)
    plain = _edge_errors(None, ns, delta)

    # Observed rate per node: least-squares slope of ln(n * error) against n. For a simple
    # pole the Chebyshev coefficients fall like rho**(-k); integrating divides the k-th by
    # ~k, hence the factor n.
    ns_p = np.array([32, 64, 96, 128])
    rate_c = -np.polyfit(ns, np.log(ns * clustered), 1)[0]
    rate_p = -np.polyfit(ns_p, np.log(ns_p * _edge_errors(None, ns_p, delta)), 1)[0]

    # Predicted rate ln(rho): the Bernstein ellipse through the pole R0 = A0 - delta, which
    # in the clustered map lies at x = ln(delta - eps) + i*pi. Measured: clustered 0.677
    # (predicted 0.673), ln R0 grid 0.081 (predicted 0.080). A 10 % band allows for the
    # fit over four points and still separates the two grids (they differ by a factor 8).
    pred_c = _bernstein_rate(Grid(8, A0_MODEL, B0_MODEL, CLUSTER), A0_MODEL - delta)
    pred_p = _bernstein_rate(Grid(8, A0_MODEL, B0_MODEL), A0_MODEL - delta)
    assert rate_c == pytest.approx(pred_c, rel=0.10)
    assert rate_p == pytest.approx(pred_p, rel=0.10)
    assert rate_c > 5 * rate_p

    # Every refinement of the clustered grid gains at least a factor 100 (measured 300-400).
    assert np.all(clustered[1:] < clustered[:-1] / 100)
    # At n = 32: clustered reaches 1e-9 (measured 1.1e-10), the ln R0 grid is still O(0.1).
    assert clustered[-1] < 1e-9
    assert plain[-1] > 1e-2


def test_clustered_nodes_resolve_the_edge_scale() -> None:
    grid = Grid(32, A0_MODEL, B0_MODEL, CLUSTER)
    # First gap well below the clustering scale (measured 2.5e-5 mm) vs ~0.016 mm unclustered.
    assert grid.R0[1] - grid.R0[0] < 0.1 * CLUSTER
    assert Grid(32, A0_MODEL, B0_MODEL).R0[1] - A0_MODEL > 10 * CLUSTER


@pytest.mark.parametrize("cluster", [None, CLUSTER, 1.0])
def test_nodes_span_the_annulus_monotonically(cluster) -> None:
    grid = Grid(20, 2.0, 7.0, cluster)
    assert grid.R0.shape == (20,)
    assert grid.R0[0] == 2.0 and grid.R0[-1] == 7.0  # end points are set exactly
    assert np.all(np.diff(grid.R0) > 0)
    np.testing.assert_allclose(grid.xi_of(grid.R0), -np.cos(np.pi * np.arange(20) / 19),
                               atol=1e-14)


# -- interpolation ------------------------------------------------------------------


@pytest.mark.parametrize("cluster", [None, CLUSTER])
def test_interpolation_reproduces_polynomials_in_xi(cluster, rng) -> None:
    # The interpolant is the degree n-1 polynomial in xi through the nodes: a polynomial of
    # degree <= n-1 in xi is reproduced up to round-off of the barycentric formula (~1e-14
    # for coefficients O(1)), 1e-12 leaves margin.
    n = 16
    grid = Grid(n, 1.5, 9.0, cluster)
    coef = rng.normal(size=n)
    poly = np.polynomial.Chebyshev(coef)
    R = rng.uniform(1.5, 9.0, size=50)
    got = grid.interpolate(poly(grid.xi_of(grid.R0)), R)
    np.testing.assert_allclose(got, poly(grid.xi_of(R)), rtol=0, atol=1e-12 * np.abs(coef).sum())


def test_interpolation_reproduces_polynomials_in_R(rng) -> None:
    # A cubic in R is entire in x = ln R0, so the degree-31 interpolant reproduces it to
    # round-off: 1e-12 relative to its size on [2, 7].
    grid = Grid(32, 2.0, 7.0)
    p = np.polynomial.Polynomial([0.3, -1.0, 0.25, 0.05])
    R = np.concatenate([rng.uniform(2.0, 7.0, size=40), [2.0, 7.0]])
    np.testing.assert_allclose(grid.interpolate(p(grid.R0), R), p(R), rtol=0,
                               atol=1e-12 * np.max(np.abs(p(grid.R0))))


def test_interpolation_at_nodes_is_exact_and_broadcasts(rng) -> None:
    grid = Grid(12, 1.0, 4.0, CLUSTER)
    values = rng.normal(size=(3, 12))
    got = grid.interpolate(values, grid.R0)
    # Not bit-exact: xi_of(R0) recomputes ln(R0 - A0 + eps), which near the clustered edge
    # loses ~eps_mach / 1e-3 ~ 1e-13 relative in xi; times the derivative of a degree-11
    # interpolant of random data (~n^2 = 100) gives ~1e-11 at most (measured 3.4e-13).
    np.testing.assert_allclose(got, values, rtol=0, atol=1e-11)
    mid = grid.interpolate(values, np.array([2.5]))
    assert mid.shape == (3, 1)
    np.testing.assert_array_equal(mid[1], grid.interpolate(values[1], np.array([2.5])))


# -- input validation ---------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        ({"n": 3, "A0": 1.0, "B0": 2.0}, "n = 3"),
        ({"n": 0, "A0": 1.0, "B0": 2.0}, "n = 0"),
        ({"n": 8, "A0": 0.0, "B0": 2.0}, "A0"),
        ({"n": 8, "A0": -1.0, "B0": 2.0}, "A0"),
        ({"n": 8, "A0": 2.0, "B0": 2.0}, "B0"),
        ({"n": 8, "A0": 3.0, "B0": 2.0}, "B0"),
        ({"n": 8, "A0": math.nan, "B0": 2.0}, "A0"),
        ({"n": 8, "A0": 1.0, "B0": math.nan}, "B0"),
        ({"n": 8, "A0": 1.0, "B0": 2.0, "cluster": 0.0}, "cluster"),
        ({"n": 8, "A0": 1.0, "B0": 2.0, "cluster": -1e-3}, "cluster"),
        ({"n": 8, "A0": 1.0, "B0": 2.0, "cluster": math.nan}, "cluster"),
    ],
)
def test_grid_refuses_bad_input(kwargs, fragment: str) -> None:
    with pytest.raises(ParameterError, match=fragment.replace("(", r"\(")):
        Grid(**kwargs)


def test_grid_refuses_non_integer_size() -> None:
    with pytest.raises(ParameterError, match="integer"):
        Grid(4.5, 1.0, 2.0)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs", [{"B0": math.inf}, {"cluster": math.inf}], ids=["B0=inf", "cluster=inf"]
)
def test_grid_refuses_infinite_input(kwargs) -> None:
    with np.errstate(all="ignore"), pytest.raises(ParameterError):
        Grid(**{"n": 8, "A0": 1.0, "B0": 2.0, **kwargs})


def test_grid_is_frozen() -> None:
    import dataclasses

    grid = Grid(8, 1.0, 2.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        grid.n = 16  # type: ignore[misc]
