"""Physical plausibility before a run (issue 18, item 4, the parameter part): a value outside
the range the paper supports runs with a PlausibilityWarning naming the parameter, the value,
the range and the likely unit slip; Result.warnings holds the same; --strict refuses it.

The ranges are Table 1's and Sec 2.5's (the paper's text: "0 < f < 1.325", "2 - 5" days,
"0.02 < mu < 0.52", residual stress "between 0.005 and 0.1 MPa"); the issue's slips are
mu = 200 (kPa typed for MPa: T_res = 36.6 MPa, the wound opens to 776 mm), t_c = 1 and f = 2.
"""

from __future__ import annotations

import dataclasses
import json
import warnings

import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.parameters import PARAMETERS
from morphowound.parameters._plausible import PLAUSIBLE, plausibility


def _caught(params: mw.Parameters) -> list[mw.PlausibilityWarning]:
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        mw.check_plausible(params)
    assert all(isinstance(w.message, mw.PlausibilityWarning) for w in got)
    return [w.message for w in got]  # type: ignore[misc]


def test_the_ranges_are_the_papers() -> None:
    info = {p.symbol: p for p in PARAMETERS}
    for name in ("f", "t_c", "t_m", "mu"):  # one source: the table of the parameters
        assert (PLAUSIBLE[name].low, PLAUSIBLE[name].high) == (info[name].physical_low,
                                                               info[name].physical_high)
    assert (PLAUSIBLE["T_res"].low, PLAUSIBLE["T_res"].high) == (0.005, 0.1)  # Sec 2.5
    for name in ("k", "m", "n", "A", "L"):  # Table 1: "> 0"
        assert PLAUSIBLE[name].low == 0.0 and PLAUSIBLE[name].low_open
        assert not PLAUSIBLE[name].contains(0.0)


@pytest.mark.parametrize("name", mw.available_parameter_sets())
def test_the_shipped_sets_are_plausible(name) -> None:
    assert mw.check_plausible(mw.parameters(name)) == []  # and no warning (they are errors)


def test_kpa_for_mpa_is_named_with_the_value_and_range() -> None:
    got = _caught(mw.parameters(mu=200))
    mu, t_res = got
    assert (mu.name, mu.value, mu.valid) == ("mu", 200.0, "0.02 < mu < 0.52 MPa")
    text = str(mu)
    assert "mu (shear modulus) = 200 MPa is outside its physical range 0.02 < mu < 0.52 MPa" \
        in text and "kPa typed for MPa? 200 kPa = 0.2 MPa" in text
    # the residual tension the recoil implies: T_res is linear in mu (Sec 2.5), so 1000
    # times the default 0.0365615 MPa
    assert t_res.name == "T_res" and t_res.value == pytest.approx(36.5615, rel=1e-4)
    assert "0.005-0.1 MPa" in str(t_res) and "typed" not in str(t_res)


@pytest.mark.parametrize(("values", "name", "range_text"), [
    ({"t_c": 1.0}, "t_c", "2-5 day"),
    ({"f": 2.0}, "f", "0 < f < 1.325 MPa mm-1"),
    ({"k": 0.0}, "k", "k > 0 MPa-1 day-1"),
    ({"t_m": 20.0}, "t_m", "5-14 day"),
])
def test_the_issues_values_warn_without_a_slip(values, name, range_text) -> None:
    (w,) = _caught(mw.parameters(**values))
    assert (w.name, w.valid) == (name, range_text)
    assert "typed for" not in str(w)  # 1, 2 and 20 are near the range: no unit explains them


def test_hours_for_days_and_an_imposed_tension_in_kpa() -> None:
    tc, tm = _caught(mw.parameters(t_c=48.0, t_m=336.0))
    assert "hours typed for day? 48 hours = 2 day" in str(tc)
    assert "336 hours = 14 day" in str(tm)
    (t_res,) = _caught(mw.parameters(residual_stress=36.0))
    assert "imposed by residual_stress" in str(t_res) and "36 kPa = 0.036 MPa" in str(t_res)


def test_strict_refuses_naming_the_first() -> None:
    with pytest.raises(mw.ParameterError, match=r"mu \(shear modulus\) = 200 MPa") as err:
        mw.check_plausible(mw.parameters(mu=200), strict=True)
    assert err.value.name == "mu" and err.value.value == 200.0
    assert err.value.valid == "0.02 < mu < 0.52 MPa" and "T_res" in str(err.value)


def test_result_warnings_hold_them_first_and_once(tmp_path) -> None:
    res = mw.simulate(mw.parameters(t_c=1.0), until=5.0, times=[0.0, 5.0])
    want = [f.message for f in plausibility(res.params, res.reference.T_res)]
    assert len(want) == 1 and res.warnings[:1] == want
    assert dataclasses.replace(res).warnings.count(want[0]) == 1
    back = mw.open_run(res.to_netcdf(tmp_path / "r.nc"))
    assert back.warnings == res.warnings


def test_heal_warns_before_the_run_and_strict_refuses() -> None:
    runner = CliRunner()
    out = runner.invoke(main, ["heal", "--set", "t_c=1", "--until", "5", "--times", "5"])
    assert out.exit_code == 0, out.output
    lines = [ln for ln in out.stderr.splitlines() if "t_c (contraction onset) = 1 day" in ln]
    assert len(lines) == 1 and lines[0].startswith("warning: ")
    assert "status: success" in out.stdout
    js = runner.invoke(main, ["heal", "--set", "t_c=1", "--until", "5", "--times", "5",
                              "--json"])
    assert any("t_c (contraction onset)" in w for w in json.loads(js.stdout)["warnings"])
    refused = runner.invoke(main, ["heal", "--set", "mu=200", "--strict"])
    assert refused.exit_code == 2 and refused.stdout == ""
    assert "kPa typed for MPa" in refused.stderr and "--strict" in refused.stderr
    plain = runner.invoke(main, ["heal", "--strict", "--until", "5", "--times", "5"])
    assert plain.exit_code == 0 and "warning" not in plain.stderr
