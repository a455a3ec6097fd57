"""Result.table shows every requested output time (a long list abbreviated, with the count
of what it leaves out), times as given, no negative zero; heal separates start-up from the
run (issue 18, item 3)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.result import ABBREVIATED_ROWS, TABLE_ROWS, _fixed, _table_rows, _time_text

ROW = re.compile(r"^\s*(\S+)\s+(\d+\.\d{5})\s+(-?\d+\.\d{2})\s+(-?\d+\.\d{4})\s+(\d+\.\d{5})$")
GAP = re.compile(r"^\s*\.\.\. \((\d+) more output times?\)$")


def _rows(text: str) -> tuple[list[str], list[int]]:
    times, gaps = [], []
    for line in text.splitlines():
        if (m := ROW.match(line)) is not None:
            times.append(m.group(1))
        elif (g := GAP.match(line)) is not None:
            gaps.append(int(g.group(1)))
    return times, gaps


@pytest.fixture(scope="module")
def default_run() -> mw.Result:
    return mw.simulate(mw.parameters())  # every 0.25 day to day 25: 101 outputs


def test_every_requested_time_has_a_row_as_given() -> None:
    asked = ["3", "7", "11", "12.75", "25"]
    run = mw.simulate(mw.parameters(), times=[float(t) for t in asked])
    times, gaps = _rows(run.table())
    assert times == asked and gaps == []  # 12.75 stays 12.75 (not 12.8), 11 is not dropped


def test_a_long_list_is_abbreviated_and_says_what_it_leaves_out(default_run) -> None:
    text = default_run.table()
    times, gaps = _rows(text)
    n = default_run.times.size
    assert n == 101 and n > TABLE_ROWS
    assert len(times) + sum(gaps) == n  # every output is a row or counted in a gap
    assert times[0] == "0" and times[-1] == "25"
    assert len(times) <= ABBREVIATED_ROWS + 2
    assert f"({len(times)} of {n} output times shown" in text
    outputs = {_time_text(t) for t in default_run.times}
    assert set(times) <= outputs  # rows are outputs, not interpolated times


def test_rows_keep_the_switches_and_a_round_step() -> None:
    t = np.linspace(0.0, 400.0, 1601)
    rows = _table_rows(t, {25.0, 133.5}, TABLE_ROWS)
    shown = set(t[rows].tolist())
    assert {0.0, 25.0, 133.5, 400.0} <= shown
    assert {50.0 * k for k in range(9)} <= shown  # a step of 50 day keeps about 12 rows
    assert _table_rows(t[:TABLE_ROWS], set(), TABLE_ROWS) == list(range(TABLE_ROWS))


@pytest.mark.parametrize(("value", "digits", "text"), [
    (-1e-7, 4, "0.0000"), (-0.0, 2, "0.00"), (-0.00005001, 4, "-0.0001"), (1.23456, 2, "1.23"),
])
def test_no_negative_zero(value: float, digits: int, text: str) -> None:
    assert _fixed(value, digits) == text


@pytest.mark.parametrize(("t", "text"), [(12.75, "12.75"), (100.5, "100.5"), (25.0, "25"),
                                         (0.1, "0.1"), (1e-5, "1e-05")])
def test_times_print_as_given(t: float, text: str) -> None:
    assert _time_text(t) == text


def test_heal_shows_all_six_times_and_separates_start_up() -> None:
    out = CliRunner().invoke(main, ["heal", "--until", "60", "--times", "10,20,30,40,50,60"])
    assert out.exit_code == 0, out.output
    times, gaps = _rows(out.output)
    assert times == ["10", "20", "30", "40", "50", "60"] and gaps == []
    m = re.search(r"evaluations in ([\d.]+) s; start-up \(loading the compiled kernels\) "
                  r"([\d.]+) s", out.output)
    assert m is not None, out.output
    assert float(m.group(1)) >= 0.0 and float(m.group(2)) > 0.0
