"""`morphowound cite`: the citation from one source (morphowound.citation), which agrees
with the repository's CITATION.cff."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from morphowound import __version__, citation
from morphowound.cli import main
from morphowound.errors import ParameterError
from morphowound.explorer.report import BIBTEX, CITATION

ROOT = Path(__file__).resolve().parents[2]


def test_the_package_citation_is_the_repository_citation_cff():
    assert citation.cff() == (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert f"version: {__version__}\n" in citation.cff()


def test_cite_prints_bibtex_by_default():
    out = CliRunner().invoke(main, ["cite"])
    assert out.exit_code == 0, out.output
    assert out.output == citation.bibtex()
    assert out.output.startswith("@article{Bowden2016,")
    assert "doi = {10.1007/s10237-015-0716-7}" in out.output
    assert "@software{morphowound," in out.output and f"version = {{{__version__}}}" in out.output


@pytest.mark.parametrize("fmt", citation.FORMATS)
def test_each_format_acts(fmt):
    out = CliRunner().invoke(main, ["cite", "--format", fmt])
    assert out.exit_code == 0, out.output
    assert out.output == citation.cite(fmt)
    first = {"bibtex": "@article{Bowden2016,", "cff": "cff-version: 1.2.0",
             "text": "L. G. Bowden, H. M. Byrne"}[fmt]
    assert out.output.startswith(first)
    others = [citation.cite(f) for f in citation.FORMATS if f != fmt]
    assert out.output not in others


def test_a_bad_format_is_refused():
    out = CliRunner().invoke(main, ["cite", "--format", "ris"])
    assert out.exit_code == 2 and "ris" in out.output
    with pytest.raises(ParameterError) as info:
        citation.cite("ris")
    assert info.value.name == "format" and info.value.valid == "bibtex, cff, text"


def test_the_report_cites_from_the_same_source():
    assert citation.paper_bibtex() == BIBTEX and BIBTEX in citation.bibtex()
    assert citation.paper_text() == CITATION and citation.text().startswith(CITATION)
