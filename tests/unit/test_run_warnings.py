"""A run's warnings through Python's warnings module (issue 18, item 4): categories of our
own, at the caller of simulate, the regime looked for at every step of the integrator
(so that the warnings do not depend on the output times), and each said once by the CLI."""

from __future__ import annotations

import warnings

import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.errors import MorphowoundWarning, PlausibilityWarning, RegimeWarning


def _run(**kw):
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        res = mw.simulate(mw.parameters(mu=200), throw=False, **kw)
    return res, got


def test_a_unit_slip_warns_through_python_at_the_caller() -> None:
    res, got = _run()
    plausible = [w for w in got if issubclass(w.category, PlausibilityWarning)]
    regime = [w for w in got if issubclass(w.category, RegimeWarning)]
    assert [w.message.name for w in plausible] == ["mu", "T_res"]  # T_res follows from mu
    assert "= 200 MPa" in str(plausible[0].message) and "kPa" in str(plausible[0].message)
    assert any("the wound opens to" in str(w.message) for w in regime)
    assert all(w.filename == __file__ for w in got)  # at the caller, not inside morphowound
    assert all(issubclass(w.category, MorphowoundWarning) for w in got)
    assert {str(w.message) for w in got} <= set(res.warnings)


def test_the_regime_does_not_depend_on_the_output_times() -> None:
    dense, _ = _run()
    sparse, _ = _run(times=[0.0, 3.0, 7.0, 11.0, 25.0])
    assert dense.warnings == sparse.warnings
    opens = [w for w in sparse.warnings if "opens to" in w]
    assert opens and "from t = 3 day" not in opens[0]  # found at a step, before day 3


def test_warn_false_keeps_them_in_the_result_only() -> None:
    res, got = _run(warn=False)
    assert got == [] and any("opens to" in w for w in res.warnings)
    with pytest.raises(mw.ParameterError, match="warn = 'yes' must be True or False"):
        mw.simulate(mw.parameters(), warn="yes")


def test_the_cli_says_each_warning_once() -> None:
    out = CliRunner().invoke(main, ["heal", "--set", "mu=200", "--until", "5",
                                    "--times", "0,5"])
    lines = [line for line in out.output.splitlines() if line.startswith("warning:")]
    assert len(lines) == len(set(lines))
    assert any("mu (shear modulus) = 200" in line for line in lines)
    assert not any("Warning" in line for line in out.output.splitlines())


def test_the_cli_shows_our_warnings_as_its_own_lines(capsys) -> None:
    from morphowound.cli.app import _show_warning

    _show_warning(RegimeWarning("the wound opens to 9 mm"), RegimeWarning, "x.py", 1)
    _show_warning(UserWarning("other"), UserWarning, "x.py", 7)
    err = capsys.readouterr().err
    assert err.startswith("warning: the wound opens to 9 mm\n")
    assert "x.py:7: UserWarning: other" in err
