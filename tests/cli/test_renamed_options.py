"""One vocabulary (issue 18, item 2): an option renamed for it keeps its old spelling for
one release, with a deprecation message; both spellings at once, or neither of a required
one, are refused by name."""

from __future__ import annotations

from click.testing import CliRunner

from morphowound.cli import main
from morphowound.cli.options import RENAMED


def _sweep(tmp_path, *args: str):
    csv = tmp_path / "s.csv"
    csv.write_text("k\n0.2\n")
    return CliRunner().invoke(main, ["sweep", str(csv), "--until", "1", "--times", "1",
                                     *args])


def test_the_old_spelling_still_works_and_says_so(tmp_path) -> None:
    store = tmp_path / "old.zarr"
    out = _sweep(tmp_path, "--out", str(store))
    assert out.exit_code == 0, out.output
    assert "warning: sweep --out is deprecated: use --store" in out.output
    assert store.exists()
    new = _sweep(tmp_path, "--store", str(tmp_path / "new.zarr"))
    assert new.exit_code == 0 and "deprecated" not in new.output


def test_both_or_neither_are_refused(tmp_path) -> None:
    both = _sweep(tmp_path, "--out", str(tmp_path / "a.zarr"), "--store",
                  str(tmp_path / "b.zarr"))
    assert both.exit_code == 2 and "--out is the old spelling of --store" in both.output
    neither = _sweep(tmp_path)
    assert neither.exit_code == 2 and "Missing option '--store'" in neither.output


def test_old_spellings_are_hidden_from_help() -> None:
    for command, names in RENAMED.items():
        text = CliRunner().invoke(main, [command, "--help"]).output
        for old, new in names.items():
            assert new in text and f"{old} " not in text.replace(f"formerly {old}", "")
