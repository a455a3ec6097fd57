"""A list option given with spaces (``--times 2 14 25``) is refused with the list as the
option takes it, with commas; other extra arguments get no such hint."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from morphowound.cli import main


@pytest.mark.parametrize(("args", "hint"), [
    (["heal", "--times", "2", "14", "25"], "--times takes one value: give the list with "
                                           "commas, --times 2,14,25"),
    (["heal", "--set", "k=0.3", "--times", "2", "14"], "--times 2,14"),
    (["sweep", "d.csv", "--store", "s.zarr", "--times", "5", "25"], "--times 5,25"),
])
def test_a_list_given_with_spaces_gets_the_comma_form(args, hint):
    out = CliRunner().invoke(main, args)
    assert out.exit_code == 2
    assert "unexpected extra argument" in out.output and hint in out.output, out.output


def test_a_stray_argument_gets_no_list_hint():
    out = CliRunner().invoke(main, ["heal", "stray"])
    assert out.exit_code == 2
    assert "unexpected extra argument (stray)" in out.output
    assert "takes one value" not in out.output
