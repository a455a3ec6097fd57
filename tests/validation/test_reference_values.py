"""The reference state at the default parameters against docs/model.md §14 ("Reproduced").

docs/model.md §14 quotes an independent reference computation: B0 = 19.38189 mm,
lambda_2 = 0.936367, lambda_1 = 0.939144, T_res = 0.0365615 MPa (A = 4, a_R = 4.4, B = 20 mm,
mu = 0.2 MPa). Each value is checked to the digits quoted: the tolerance is half a unit in
the last quoted digit, i.e. exactly "rounds to the quoted value".

The paper itself quotes T_res = 0.0376 MPa (Sec 3.5.1), which Eqs 16-20 do not give
(docs/model.md §4, §11); that discrepancy is documented, not tested as a target here.
"""

from __future__ import annotations

import pytest

import morphowound as mw


@pytest.fixture(scope="module")
def ref() -> mw.ReferenceState:
    return mw.solve_reference_state(mw.parameters("bowden2016"))


def test_stress_free_outer_radius(ref) -> None:
    # "19.38189": 5 decimals quoted -> half a unit in the last digit = 5e-6 mm.
    assert pytest.approx(19.38189, abs=5e-6) == ref.B0


def test_recoiled_axial_stretch(ref) -> None:
    # "0.936367": 6 decimals -> 5e-7.
    assert ref.lambda_2 == pytest.approx(0.936367, abs=5e-7)


def test_intact_axial_stretch(ref) -> None:
    # "0.939144": 6 decimals -> 5e-7.
    assert ref.lambda_1 == pytest.approx(0.939144, abs=5e-7)


def test_residual_tension(ref) -> None:
    # "0.0365615": 7 decimals -> 5e-8 MPa.
    assert ref.T_res == pytest.approx(0.0365615, abs=5e-8)
    # docs/model.md §4 / §11 give it with fewer digits: 0.03656 MPa (half unit 5e-6) ...
    assert ref.T_res == pytest.approx(0.03656, abs=5e-6)


def test_spec_check_values(ref) -> None:
    # docs/model.md §4 "check value": B0 ~ 19.382, lambda_2 ~ 0.9364, T_res ~ 0.0366 (half a unit in
    # the last quoted digit each).
    assert pytest.approx(19.382, abs=5e-4) == ref.B0
    assert ref.lambda_2 == pytest.approx(0.9364, abs=5e-5)
    assert ref.T_res == pytest.approx(0.0366, abs=5e-5)


def test_equal_rates_set_has_the_same_reference_state(ref) -> None:
    # The growth rates do not enter Eqs 16-20: identical inputs give identical output.
    other = mw.solve_reference_state(mw.parameters("bowden2016_equal_rates"))
    assert other == ref


def test_paper_value_is_not_what_the_equations_give(ref) -> None:
    # Documents the open point of docs/model.md §11 and §15: the paper's 0.0376 MPa is ~2.8 %
    # above what Eqs 16-20 give; guards against tuning the model towards it.
    assert abs(ref.T_res - 0.0376) > 1e-3
