"""`morphowound report RUN.nc --out report.html`: one self-contained HTML file (its
opening in a browser, offline and without console errors, is in tests/browser)."""

from __future__ import annotations

import re

import pytest

import morphowound as mw
from morphowound.explorer.report import BIBTEX, CITATION, write_report
from morphowound.parameters import PARAMETERS


@pytest.fixture(scope="module")
def run(tmp_path_factory):  # type: ignore[no-untyped-def]
    path = tmp_path_factory.mktemp("report") / "run.nc"
    protocol = mw.Protocol((mw.AxialCondition("load", 10.0, 2.0, 14.0), mw.Halt(25.0)))
    result = mw.simulate(mw.parameters(mu=0.3), protocol, until=60.0)
    result.to_netcdf(path)
    return path, result


@pytest.fixture(scope="module")
def page(run):  # type: ignore[no-untyped-def]
    path, _ = run
    out = path.with_name("report.html")
    write_report(path, out)
    return out.read_text(encoding="utf-8")


def test_the_report_loads_nothing_from_anywhere(page):
    assert not re.search(r"<script[^>]+\bsrc\s*=", page, re.I)
    assert not re.search(r"<link\b", page, re.I)
    assert not re.search(r"<img\b[^>]*\bsrc\s*=\s*['\"]?(https?:)?//", page, re.I)
    assert not re.search(r"@import|url\(\s*['\"]?https?:", page, re.I)
    assert "BEGIN bokeh.min.js" in page  # BokehJS is inside the file


def test_the_report_holds_the_run(page, run):
    _, result = run
    a = result.series["wound_radius"][-1]
    assert f"a(60) = {a:.4f} mm" in page
    for p in PARAMETERS:
        assert f"<th>{p.symbol}</th>" in page
    assert "axial load N_z = 10 N on [2, 14) day" in page
    assert "halt the edges" in page
    assert "morphowound heal --params bowden2016 --set mu=0.3 --load 10@2:14 --halt-at 25 "\
           "--until 60 --out run.nc" in page
    assert "id='solver-stats'" in page and "nfev" in page
    assert "sha256 of the file" in page and "morphowound.result/1" in page
    assert CITATION.replace('"', "&#34;") in page or CITATION.replace('"', "&quot;") in page
    assert BIBTEX.splitlines()[0] in page
    assert "T_res" in page and "lambda_1" in page


