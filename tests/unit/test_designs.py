"""Sample designs of a sweep: lists, grids, seeded random / Latin-hypercube / Sobol' designs.

The properties are checked from the rows themselves (stratification, balance, ordering,
bounds), not from the implementation; the physical ranges are typed in from Table 1
of Bowden et al. (2016).
"""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import morphowound as mw
from morphowound import ParameterError, Parameters
from morphowound.designs import Design, read_design

RANGES = {"mu": (0.1, 0.3), "f": (0.05, 0.45), "k": (0.1, 0.8)}
SAMPLED = ("random", "latin_hypercube", "sobol")


def _make(method: str, n: int = 16, ranges=None, seed: int = 0) -> Design:
    return getattr(Design, method)(n, RANGES if ranges is None else ranges, seed=seed)


def _bins(column: np.ndarray, lo: float, hi: float, n: int) -> np.ndarray:
    """Index of the equal bin (of n in [lo, hi]) holding each value."""
    return np.minimum(np.floor((column - lo) / (hi - lo) * n).astype(int), n - 1)


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"))
    return path


# -- reproducibility -------------------------------------------------------------
@pytest.mark.parametrize("method", SAMPLED)
def test_same_seed_same_rows_other_seed_other_rows(method: str) -> None:
    a, b = _make(method, seed=11), _make(method, seed=11)
    assert np.array_equal(a.rows, b.rows)
    assert a.fingerprint() == b.fingerprint()
    assert a == b
    c = _make(method, seed=12)
    assert not np.any(np.all(a.rows == c.rows, axis=1))  # no row in common, not just one
    assert a.fingerprint() != c.fingerprint()
    assert (a.method, a.seed, c.seed) == (method, 11, 12)


def test_methods_differ_for_the_same_seed() -> None:
    rows = [_make(m, seed=3).rows for m in SAMPLED]
    for x, y in itertools.combinations(rows, 2):
        assert not np.array_equal(x, y)


def test_sampled_design_is_reproducible_in_another_process() -> None:
    """Same rows (bit for bit, via the fingerprint) from a fresh interpreter."""
    code = (
        "from morphowound.designs import Design\n"
        "r = {'mu': (0.1, 0.3), 'f': (0.05, 0.45), 'k': (0.1, 0.8)}\n"
        "for m in ('random', 'latin_hypercube', 'sobol'):\n"
        "    print(getattr(Design, m)(16, r, seed=5).fingerprint())\n"
        "print(Design.from_list([{'mu': 0.1, 'axial': 'free'}, {'mu': 0.2, 'axial': 'spring'}])"
        ".fingerprint())\n"
    )
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, check=True, timeout=120)
    here = [_make(m, seed=5).fingerprint() for m in SAMPLED]
    here.append(Design.from_list([{"mu": 0.1, "axial": "free"},
                                  {"mu": 0.2, "axial": "spring"}]).fingerprint())
    assert out.stdout.split() == here


def test_fingerprint_of_a_list_design_is_pinned() -> None:
    """The digest format is what sweep stores hold: a change must be deliberate."""
    d = Design.from_list([{"mu": 0.1, "a_R": 4.5}, {"mu": 0.25, "a_R": 4.4}])
    fp = d.fingerprint()
    assert len(fp) == 64 and int(fp, 16) >= 0
    assert fp == PINNED_LIST_FINGERPRINT


PINNED_LIST_FINGERPRINT = "cb21df1ea1d0003968d0ed1d701bf423e3012b81e0fa027ffb4c3dac95b62ec5"


# -- Latin hypercube -------------------------------------------------------------
@pytest.mark.parametrize("n", [1, 7, 13, 50])
@pytest.mark.parametrize("seed", [0, 1, 2016])
def test_latin_hypercube_has_one_sample_in_each_bin(n: int, seed: int) -> None:
    d = Design.latin_hypercube(n, RANGES, seed=seed)
    assert d.rows.shape == (n, 3)
    for j, name in enumerate(d.names):
        lo, hi = RANGES[name]
        assert sorted(_bins(d.rows[:, j], lo, hi, n)) == list(range(n)), name


def test_latin_hypercube_columns_are_not_sorted_together() -> None:
    """The columns are permuted independently (not the diagonal of the cube)."""
    d = Design.latin_hypercube(20, RANGES, seed=0)
    b = [_bins(d.rows[:, j], *RANGES[name], 20) for j, name in enumerate(d.names)]
    assert not np.array_equal(b[0], b[1]) and not np.array_equal(b[1], b[2])


def test_random_design_is_not_stratified_but_spans_the_range() -> None:
    d = Design.random(400, RANGES, seed=0)
    for j, name in enumerate(d.names):
        lo, hi = RANGES[name]
        col = d.rows[:, j]
        assert col.min() < lo + 0.02 * (hi - lo) and col.max() > hi - 0.02 * (hi - lo)
        assert abs(col.mean() - 0.5 * (lo + hi)) < 0.05 * (hi - lo)
    bins = _bins(d.rows[:, 0], *RANGES["mu"], 400)
    assert len(set(bins)) < 400  # independent draws collide; stratified ones would not


# -- Sobol' ----------------------------------------------------------------------
@pytest.mark.parametrize("m", [0, 3, 5])
def test_sobol_points_are_balanced(m: int) -> None:
    """The first 2^m points: one in each of the 2^m bins of each range, and the first
    two dimensions form a (0, m, 2)-net (one point in every 2^a x 2^(m-a) box)."""
    n = 2**m
    d = Design.sobol(n, RANGES, seed=4)
    units = np.column_stack([(d.rows[:, j] - RANGES[nm][0]) / (RANGES[nm][1] - RANGES[nm][0])
                             for j, nm in enumerate(d.names)])
    for j in range(3):
        assert sorted(_bins(units[:, j], 0.0, 1.0, n)) == list(range(n))
    for a in range(m + 1):
        bx = np.floor(units[:, 0] * 2**a).astype(int)
        by = np.floor(units[:, 1] * 2 ** (m - a)).astype(int)
        assert len(set(zip(bx.tolist(), by.tolist(), strict=True))) == n


def test_sobol_points_are_scipys_scrambled_sequence() -> None:
    from scipy.stats import qmc

    d = Design.sobol(8, {"mu": (0.1, 0.3), "f": (0.0, 1.0)}, seed=9)
    try:
        engine = qmc.Sobol(2, scramble=True, rng=np.random.default_rng(9))
    except TypeError:  # scipy < 1.15
        engine = qmc.Sobol(2, scramble=True, seed=np.random.default_rng(9))
    unit = engine.random_base2(3)
    np.testing.assert_allclose(d.rows[:, 0], 0.1 + 0.2 * unit[:, 0], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(d.rows[:, 1], unit[:, 1])


@pytest.mark.parametrize("n", [3, 10, 100])
def test_sobol_refuses_a_number_that_is_not_a_power_of_two(n: int) -> None:
    lower = 2 ** (n.bit_length() - 1)
    with pytest.raises(ParameterError, match=rf"power of two.*got {n}; use {lower} or {2 * lower}"):
        Design.sobol(n, RANGES)


# -- ranges ----------------------------------------------------------------------
@pytest.mark.parametrize("method", SAMPLED)
def test_samples_lie_in_their_ranges(method: str) -> None:
    d = _make(method, n=64, seed=1)
    assert d.names == ("mu", "f", "k")
    assert d.ranges == RANGES
    for j, name in enumerate(d.names):
        lo, hi = RANGES[name]
        assert np.all((d.rows[:, j] >= lo) & (d.rows[:, j] <= hi)), name
        assert np.ptp(d.rows[:, j]) > 0.8 * (hi - lo)


@pytest.mark.parametrize("method", SAMPLED)
def test_names_alone_take_the_physical_ranges_of_table1(method: str) -> None:
    # Table 1: 0 < f < 1.325, t_c 2-5 d, t_m 5-14 d, 0.02 < mu < 0.52 MPa
    expected = {"f": (0.0, 1.325), "t_c": (2.0, 5.0), "t_m": (5.0, 14.0), "mu": (0.02, 0.52)}
    d = getattr(Design, method)(32, ["contraction_coefficient", "t_c", "t_m", "shear_modulus"])
    assert d.names == ("f", "t_c", "t_m", "mu")
    assert d.ranges == expected
    for j, name in enumerate(d.names):
        lo, hi = expected[name]
        assert lo <= d.rows[:, j].min() and d.rows[:, j].max() <= hi


def test_descriptive_names_in_ranges_resolve_to_symbols() -> None:
    d = Design.random(4, {"shear_modulus": (0.1, 0.2), "a_R": (4.1, 4.9)})
    assert d.names == ("mu", "a_R")
    assert d.ranges == {"mu": (0.1, 0.2), "a_R": (4.1, 4.9)}


@pytest.mark.parametrize("symbol", ["k", "m", "n", "q", "eta", "A", "a_R", "B", "L", "c2"])
def test_no_default_range_where_the_paper_gives_none(symbol: str) -> None:
    with pytest.raises(ParameterError, match=rf"^{symbol} \(.*no default range.*"
                                             rf"give an explicit range \{{'{symbol}'"):
        Design.latin_hypercube(4, ["mu", symbol])


@pytest.mark.parametrize(("ranges", "pattern"), [
    ({"mu": (0.3, 0.1)}, r"mu \(shear_modulus\) = \(0\.3, 0\.1\) MPa: low must be below high"),
    ({"mu": (0.2, 0.2)}, r"mu \(shear_modulus\) = \(0\.2, 0\.2\) MPa: low must be below high"),
    ({"mu": (0.1, math.inf)}, r"high end of the range of mu \(shear_modulus\) = inf is not finite"),
    ({"f": (math.nan, 1.0)}, r"low end of the range of f \(contraction_coefficient\) = nan"),
    ({"mu": (0.0, 0.5)}, r"mu \(shear_modulus\) = 0\.0 MPa is outside its valid range \(0, inf\)"),
    ({"k": (-0.1, 0.5)}, r"low end is not a valid value: k .* = -0\.1 .*valid range \[0, inf\)"),
    ({"t_m": (0.0, 5.0)}, r"t_m \(contraction_maximum\) = 0\.0 day is outside .*\(0, inf\)"),
    ({"xyz": (0.0, 1.0)}, r"unknown parameter 'xyz'; valid names are"),
    ({"mu": (0.1, 0.2), "shear_modulus": (0.1, 0.2)}, r"'mu' and 'shear_modulus' both name mu"),
    ({"axial": (0.0, 1.0)}, r"option axial cannot be sampled"),
    ({"mu": (0.1,)}, r"range of mu \(shear_modulus\) must be a pair \(low, high\).*\(0\.1,\)"),
    ({"mu": "0.1, 0.2"}, r"range of mu \(shear_modulus\) must be a pair"),
    ({"mu": ("a", 0.2)}, r"low end of the range of mu .* must be a finite number, got 'a'"),
    ({}, r"ranges are empty"),
    ("mu", r"ranges must be a mapping .* or a list of parameter names.*got 'mu'"),
    (["mu", "mu"], r"'mu' repeats mu"),
])
@pytest.mark.parametrize("method", SAMPLED)
def test_bad_ranges_are_refused_with_what_is_wrong(method: str, ranges, pattern: str) -> None:
    with pytest.raises(ParameterError, match=pattern):
        getattr(Design, method)(4, ranges)


@pytest.mark.parametrize(("kwargs", "pattern"), [
    ({"n": 0}, r"number of samples of a \w+ design must be an integer >= 1, got 0"),
    ({"n": True}, r"number of samples .* got True"),
    ({"n": 4.0}, r"number of samples .* got 4\.0"),
    ({"seed": -1}, r"seed of a \w+ design must be an integer >= 0, got -1"),
    ({"seed": 1.5}, r"seed .* got 1\.5"),
    ({"seed": None}, r"seed .* got None"),
])
@pytest.mark.parametrize("method", SAMPLED)
def test_bad_number_or_seed_refused(method: str, kwargs, pattern: str) -> None:
    args = {"n": 4, "seed": 0, **kwargs}
    with pytest.raises(ParameterError, match=pattern):
        getattr(Design, method)(args["n"], RANGES, seed=args["seed"])


# -- grid ------------------------------------------------------------------------
def test_grid_is_full_factorial_with_the_last_name_fastest() -> None:
    axes = {"mu": [0.1, 0.2], "contraction_coefficient": [0.1, 0.2, 0.3], "k": [0.5, 0.6]}
    d = Design.grid(axes)
    assert d.names == ("mu", "f", "k")
    assert len(d) == 12 and d.rows.shape == (12, 3)
    expected = [(mu, f, k) for mu in axes["mu"] for f in axes["contraction_coefficient"]
                for k in axes["k"]]
    assert [tuple(r) for r in d.rows.tolist()] == expected
    assert d.sample(1) == {"mu": 0.1, "f": 0.1, "k": 0.6}
    assert d.sample(-1) == {"mu": 0.2, "f": 0.3, "k": 0.6}
    assert (d.method, d.seed) == ("grid", None)
    assert d.ranges == {"mu": (0.1, 0.2), "f": (0.1, 0.3), "k": (0.5, 0.6)}


def test_grid_of_one_axis_keeps_the_given_order() -> None:
    d = Design.grid({"mu": [0.3, 0.1, 0.2]})
    assert d.rows[:, 0].tolist() == [0.3, 0.1, 0.2]


@pytest.mark.parametrize(("axes", "pattern"), [
    ({}, r"non-empty mapping"),
    ({"mu": []}, r"mu \(shear_modulus\) needs a non-empty list of values"),
    ({"mu": 0.2}, r"mu \(shear_modulus\) needs a non-empty list of values, got 0\.2"),
    ({"mu": [0.1, 0.2, 0.1]}, r"mu \(shear_modulus\) repeats the value 0\.1"),
    ({"mu": [0.1, -1.0]}, r"mu \(shear_modulus\) = -1\.0 MPa is outside its valid range"),
    ({"mu": [0.1, math.nan]}, r"value of mu \(shear_modulus\) = nan is not finite"),
    ({"axial": ["free", "spring"]}, r"option axial cannot be a grid axis"),
    ({"mu": [0.1], "shear_modulus": [0.2]}, r"'mu' and 'shear_modulus' both name mu"),
    ({"nope": [1.0]}, r"unknown parameter 'nope'"),
])
def test_bad_grids_are_refused(axes, pattern: str) -> None:
    with pytest.raises(ParameterError, match=pattern):
        Design.grid(axes)


# -- list ------------------------------------------------------------------------
def test_list_design_keeps_order_names_and_options() -> None:
    d = Design.from_list([
        {"shear_modulus": 0.3, "axial": "free"},
        {"axial": "spring", "mu": 0.1},
    ])
    assert d.names == ("mu", "axial")
    assert (d.method, d.seed, d.ranges) == ("list", None, {})
    assert len(d) == 2
    assert d.sample(0) == {"mu": 0.3, "axial": "free"}
    assert d.sample(1) == {"mu": 0.1, "axial": "spring"}
    with pytest.raises(IndexError, match="sample 2 is out of range for a design of 2"):
        d.sample(2)


def test_numeric_list_design_is_a_float_array() -> None:
    d = Design.from_list([{"mu": 1}, {"mu": 0.5}])
    assert d.rows.dtype == np.float64 and d.rows.shape == (2, 1)
    assert isinstance(d.sample(0)["mu"], float)


@pytest.mark.parametrize(("rows", "pattern"), [
    ([], r"non-empty sequence of samples"),
    ({"mu": 0.1}, r"non-empty sequence of samples"),
    ([{"mu": 0.1}, {"mu": 0.2, "f": 0.1}], r"sample 1 names other .*missing none, extra f"),
    ([{"mu": 0.1, "f": 0.1}, {"mu": 0.2}], r"sample 1 names other .*missing f, extra none"),
    ([{"mu": 0.1, "shear_modulus": 0.1}], r"sample 0: 'mu' and 'shear_modulus' both name mu"),
    ([{"mu": "0.1"}], r"sample 0: mu \(shear_modulus\) must be a finite number, got '0\.1'"),
    ([{"mu": 0.1}, {"mu": math.inf}], r"sample 1: mu \(shear_modulus\) = inf is not finite"),
    ([{"mu": 0.1}, 0.2], r"sample 1 must be a mapping"),
    ([{"axial": None}], r"sample 0: option axial must be a string, got None"),
    ([{"bogus": 1.0}], r"unknown parameter 'bogus'"),
])
def test_bad_lists_are_refused(rows, pattern: str) -> None:
    with pytest.raises(ParameterError, match=pattern):
        Design.from_list(rows)


def test_options_only_in_list_designs() -> None:
    with pytest.raises(ParameterError, match=r"options \(axial\) can only be columns of a list"):
        Design(("mu", "axial"), [[0.1, "free"]], "grid")


def test_design_refuses_malformed_direct_construction() -> None:
    with pytest.raises(ParameterError, match=r"method 'halton' is unknown"):
        Design(("mu",), np.array([[0.1]]), "halton")
    with pytest.raises(ParameterError, match=r"shape \(n_samples, 2\).*got shape \(3,\)"):
        Design(("mu", "f"), np.array([0.1, 0.2, 0.3]))
    with pytest.raises(ParameterError, match=r"at least one sample"):
        Design(("mu",), np.empty((0, 1)))
    with pytest.raises(ParameterError, match=r"a list design has no seed, got seed=3"):
        Design(("mu",), np.array([[0.1]]), "list", 3)
    with pytest.raises(ParameterError, match=r"one range per column: columns mu, f, ranges for mu"):
        Design(("mu", "f"), np.array([[0.1, 0.2]]), "random", 0, {"mu": (0.0, 1.0)})


def test_rows_are_read_only() -> None:
    d = Design.random(4, RANGES)
    with pytest.raises(ValueError, match="read-only"):
        d.rows[0, 0] = 1.0


# -- fingerprint -----------------------------------------------------------------
def test_fingerprint_changes_with_every_ingredient() -> None:
    rows = Design.latin_hypercube(8, RANGES, seed=0).rows
    names = ("mu", "f", "k")
    base = Design(names, rows, "latin_hypercube", 0, RANGES)
    bumped = rows.copy()
    bumped[5, 2] = np.nextafter(bumped[5, 2], 1.0)  # one ulp
    other_range = {**RANGES, "f": (0.05, np.nextafter(0.45, 1.0))}
    variants = {
        "value": Design(names, bumped, "latin_hypercube", 0, RANGES),
        "seed": Design(names, rows, "latin_hypercube", 1, RANGES),
        "method": Design(names, rows, "random", 0, RANGES),
        "range": Design(names, rows, "latin_hypercube", 0, other_range),
        "order": Design(names, rows[::-1], "latin_hypercube", 0, RANGES),
        "names": Design(("mu", "k", "f"), rows, "latin_hypercube", 0, RANGES),
        "fewer": Design(names, rows[:-1], "latin_hypercube", 0, RANGES),
    }
    fps = {k: v.fingerprint() for k, v in variants.items()}
    assert base.fingerprint() not in fps.values()
    assert len(set(fps.values())) == len(fps)
    assert Design(names, rows.copy(), "latin_hypercube", 0, dict(RANGES)) == base


def test_fingerprint_distinguishes_option_values_and_signed_zero() -> None:
    a = Design.from_list([{"c2": 0.0, "axial": "free"}])
    assert a.fingerprint() != Design.from_list([{"c2": 0.0, "axial": "spring"}]).fingerprint()
    assert a.fingerprint() != Design.from_list([{"c2": -0.0, "axial": "free"}]).fingerprint()


# -- CSV -------------------------------------------------------------------------
@pytest.mark.parametrize("method", SAMPLED)
def test_csv_round_trip_is_exact(tmp_path: Path, method: str) -> None:
    d = _make(method, n=32, seed=8)
    path = d.to_csv(tmp_path / "samples.csv")
    back = read_design(path)
    assert back.names == d.names
    assert np.array_equal(back.rows, d.rows)  # bit for bit
    assert (back.method, back.seed, back.ranges) == ("list", None, {})
    assert back == Design(d.names, d.rows)  # a list design of the same rows
    assert path.read_text().splitlines()[0] == "mu,f,k"


def test_csv_round_trip_with_options(tmp_path: Path) -> None:
    d = Design.from_list([{"mu": 0.1, "axial": "free", "growth_onset": "contraction"},
                          {"mu": 1 / 3, "axial": "spring", "growth_onset": 3.5}])
    back = read_design(d.to_csv(tmp_path / "opts.csv"))
    assert back == d
    assert back.sample(1) == {"mu": 1 / 3, "axial": "spring", "growth_onset": "3.5"}


def test_csv_with_names_whitespace_and_blank_lines(tmp_path: Path) -> None:
    path = _write(tmp_path, "s.csv", """
        shear_modulus , t_c,axial

        0.25, 3 ,free
        0.3,2.5,spring
    """)
    d = read_design(path)
    assert d.names == ("mu", "t_c", "axial")
    assert [d.sample(i) for i in range(len(d))] == [
        {"mu": 0.25, "t_c": 3.0, "axial": "free"},
        {"mu": 0.3, "t_c": 2.5, "axial": "spring"},
    ]


@pytest.mark.parametrize(("text", "pattern"), [
    ("mu,shear_modulus\n0.1,0.2\n",
     r"line 1, column 2: column 'shear_modulus' repeats column 1 \('mu'\)"),
    ("mu,mu\n0.1,0.2\n", r"line 1, column 2: column 'mu' repeats column 1"),
    ("mu,xyz\n0.1,0.2\n", r"line 1, column 2: unknown parameter 'xyz'"),
    ("mu,,f\n0.1,0.2,0.3\n", r"line 1, column 2: empty column name"),
    ("mu,f\n0.1,0.2\n0.1,\n", r"line 3, column 2 \(f\): empty cell"),
    ("mu,axial\n0.1,\n", r"line 2, column 2 \(axial\): empty cell"),
    ("mu,f\nabc,0.2\n", r"line 2, column 1 \(mu\): 'abc' is not a number"),
    ("mu,f\n0.1,0.2\n0.2,nan\n", r"line 3, column 2 \(f\): 'nan' is not a finite number"),
    ("mu,f\n0.1,0.2,0.3\n", r"line 2: 3 cells, the header has 2"),
    ("mu,f\n", r"has a header but no samples"),
    ("\n\n", r"is empty: expected a header"),
])
def test_bad_csv_is_refused_naming_file_line_and_column(tmp_path: Path, text: str,
                                                        pattern: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ParameterError, match=rf"design file '{path}'.*{pattern}"):
        read_design(path)


def test_csv_keeps_invalid_values_for_the_sweep_to_record(tmp_path: Path) -> None:
    path = _write(tmp_path, "s.csv", "mu,a_R\n0.3,4.6\n-1,4.4\n0.2,3.9\n")
    out = read_design(path).to_parameters(mw.parameters())
    assert isinstance(out[0], Parameters)
    assert isinstance(out[1], ParameterError) and "mu (shear_modulus) = -1.0" in str(out[1])
    assert isinstance(out[2], ParameterError) and "a_R (recoiled_wound_radius) = 3.9" in str(out[2])


@pytest.mark.parametrize(("name", "pattern"), [
    ("missing.csv", r"does not exist"),
    ("design.json", r"expected a \.csv or \.toml file"),
])
def test_read_design_refuses_missing_or_other_files(tmp_path: Path, name: str,
                                                    pattern: str) -> None:
    path = tmp_path / name
    if name.endswith(".json"):
        path.write_text("{}")
    with pytest.raises(ParameterError, match=rf"design file '{path}'.*{pattern}"):
        read_design(path)


# -- TOML ------------------------------------------------------------------------
@pytest.mark.parametrize("method", SAMPLED)
def test_toml_sampled_design_equals_the_constructor(tmp_path: Path, method: str) -> None:
    path = _write(tmp_path, "d.toml", f"""
        method = "{method}"
        number = 16
        seed = 42
        [ranges]
        mu = [0.1, 0.3]
        f = [0.05, 0.45]
        k = [0.1, 0.8]
    """)
    assert read_design(path) == getattr(Design, method)(16, RANGES, seed=42)


def test_toml_seed_defaults_to_zero_and_names_take_physical_ranges(tmp_path: Path) -> None:
    path = _write(tmp_path, "d.toml", """
        method = "latin_hypercube"
        number = 10
        ranges = ["mu", "contraction_onset"]
    """)
    d = read_design(path)
    assert d == Design.latin_hypercube(10, ["mu", "t_c"], seed=0)
    assert d.ranges == {"mu": (0.02, 0.52), "t_c": (2.0, 5.0)}


def test_toml_grid(tmp_path: Path) -> None:
    path = _write(tmp_path, "g.toml", """
        method = "grid"
        [ranges]
        mu = [0.1, 0.2, 0.3]
        k = [0.2, 0.4]
    """)
    d = read_design(path)
    assert d == Design.grid({"mu": [0.1, 0.2, 0.3], "k": [0.2, 0.4]})
    assert len(d) == 6


@pytest.mark.parametrize(("text", "pattern"), [
    ('method = "sobol"\nnumber = 8\nsamples = 3\nranges = ["mu"]\n',
     r"unknown keys 'samples'; expected method, number, seed, ranges"),
    ('number = 8\nranges = ["mu"]\n', r"method must be one of .*got none"),
    ('method = "halton"\nnumber = 8\nranges = ["mu"]\n', r"method must be one of .*got 'halton'"),
    ('method = "list"\nnumber = 8\nranges = ["mu"]\n', r"got 'list' \(a list of samples is a CSV"),
    ('method = "random"\nranges = ["mu"]\n', r"number \(of samples\) is required"),
    ('method = "random"\nnumber = 8\n', r"no ranges given"),
    ('method = "random"\nnumber = 8.0\nranges = ["mu"]\n', r"number of samples .* got 8\.0"),
    ('method = "sobol"\nnumber = 12\nranges = ["mu"]\n', r"power of two.*got 12"),
    ('method = "random"\nnumber = 8\nseed = -2\nranges = ["mu"]\n', r"seed .* got -2"),
    ('method = "random"\nnumber = 8\n[ranges]\nmu = [0.5, 0.1]\n',
     r"mu \(shear_modulus\) = \(0\.5, 0\.1\) MPa: low must be below high"),
    ('method = "random"\nnumber = 8\n[ranges]\nmu = [0.0, 0.1]\n',
     r"mu \(shear_modulus\) = 0\.0 MPa is outside its valid range \(0, inf\)"),
    ('method = "random"\nnumber = 8\nranges = ["q"]\n', r"q \(drag_coefficient\) has no default"),
    ('method = "random"\nnumber = 8\n[ranges]\naxial = [0, 1]\n', r"option axial cannot be"),
    ('method = "grid"\nnumber = 6\n[ranges]\nmu = [0.1, 0.2]\n', r"number is not used by a grid"),
    ('method = "grid"\nseed = 1\n[ranges]\nmu = [0.1, 0.2]\n', r"seed is not used by a grid"),
    ('method = "grid"\nranges = ["mu"]\n', r"a grid needs a \[ranges\] table"),
    ('method = "grid"\n[ranges]\nmu = [0.1, 0.1]\n', r"repeats the value 0\.1"),
    ('method = "random\n', r"is not valid TOML"),
])
def test_bad_toml_is_refused_naming_the_file(tmp_path: Path, text: str, pattern: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=rf"design file '{path}'.*{pattern}"):
        read_design(path)


# -- to_parameters ---------------------------------------------------------------
def test_to_parameters_returns_errors_for_invalid_rows() -> None:
    base = mw.parameters()
    d = Design.from_list([
        {"mu": 0.3, "a_R": 4.6},
        {"mu": 0.2, "a_R": 3.9},   # a_R < A = 4 mm
        {"mu": -1.0, "a_R": 4.4},  # mu must be > 0
        {"mu": 0.25, "a_R": 4.5},
    ])
    out = d.to_parameters(base)
    assert len(out) == 4
    assert isinstance(out[0], Parameters) and isinstance(out[3], Parameters)
    assert (out[0].mu, out[0].a_R, out[3].mu, out[3].a_R) == (0.3, 4.6, 0.25, 4.5)
    assert out[0].values() == {**base.values(), "mu": 0.3, "a_R": 4.6}
    assert isinstance(out[1], ParameterError)
    assert "a_R (recoiled_wound_radius) = 3.9 mm must exceed A" in str(out[1])
    assert isinstance(out[2], ParameterError)
    assert "mu (shear_modulus) = -1.0 MPa is outside its valid range" in str(out[2])


def test_to_parameters_applies_options_and_keeps_invalid_ones() -> None:
    base = mw.parameters(axial="spring")
    d = Design.from_list([{"axial": "free", "mu": 0.2}, {"axial": "sideways", "mu": 0.2}])
    good, bad = d.to_parameters(base)
    assert isinstance(good, Parameters) and good.axial == "free"
    assert isinstance(bad, ParameterError) and "'sideways'" in str(bad)


@pytest.mark.parametrize("method", SAMPLED)
def test_to_parameters_of_a_sampled_design_has_the_rows_values(method: str) -> None:
    d = _make(method, n=8, seed=2)
    out = d.to_parameters(mw.parameters())
    assert all(isinstance(p, Parameters) for p in out)
    got = np.array([[p[name] for name in d.names] for p in out])  # type: ignore[index]
    assert np.array_equal(got, d.rows)
