"""--strict wherever parameters are given (issue 18, item 4): a unit slip is refused before
any run, with the parameter, its value, the range and the slip named (exit status 2);
without --strict the command says it once as a warning."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from morphowound.cli import main
from morphowound.cli.vocabulary import option_rows

ROOT = Path(__file__).parents[2]
DATA = ROOT / "examples" / "data" / "identifiability" / "daily_radii_healing.csv"


def _args(command: str, tmp_path: Path) -> list[str]:
    csv = tmp_path / "s.csv"
    csv.write_text("k\n0.2\n")
    return {"heal": ["heal", "--until", "1"], "reference": ["reference"],
            "planar": ["planar", "--until", "0.1"],
            "sweep": ["sweep", str(csv), "--store", str(tmp_path / "s.zarr"), "--until", "1"],
            "sensitivity": ["sensitivity", str(ROOT / "examples" / "sensitivity.toml")],
            "fit": ["fit", str(DATA), "--free", "k"], "design": ["design"],
            "compare": ["compare", str(DATA), "--model", "free k", "--model", "free f"],
            }.get(command, [command])


STRICT = sorted({r.command for r in option_rows() if r.names[0] == "--strict"})


def test_every_command_that_takes_parameters_has_strict() -> None:
    takes = {r.command for r in option_rows() if r.names[0] == "--set"}
    assert takes - set(STRICT) == {"params", "figure"}  # (they run nothing, or the paper's)
    assert {"heal", "reference", "planar", "sweep", "sensitivity", "fit", "design",
            "compare"} <= set(STRICT)


@pytest.mark.parametrize("command", ["heal", "reference", "planar", "sweep", "sensitivity",
                                     "fit", "design", "compare"])
def test_strict_refuses_a_unit_slip_before_any_run(command, tmp_path) -> None:
    out = CliRunner().invoke(main, [*_args(command, tmp_path), "--set", "mu=200", "--strict"])
    assert out.exit_code == 2, out.output
    assert "mu (shear modulus) = 200 MPa" in out.output and "kPa typed for MPa" in out.output
    assert not (tmp_path / "s.zarr").exists()
