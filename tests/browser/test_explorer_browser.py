"""The explorer and the report in a real browser (Debian's chromium through Playwright).

Each page must log no console error and send no request off this machine; the values it
shows must be those of ``morphowound.simulate`` for the same input.
"""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest

import morphowound as mw
from morphowound.parameters import PARAMETERS
from morphowound.result import read_result_dataset

TIMEOUT = 15_000  # ms


def expect():  # type: ignore[no-untyped-def]
    from playwright.sync_api import expect as _expect

    return _expect


def end_text(params: mw.Parameters, protocol: mw.Protocol | None = None,
             until: float = 25.0) -> str:
    r = mw.simulate(params, protocol, until=until)
    return f"a({r.times[-1]:g}) = {r.series['wound_radius'][-1]:.4f} mm"


def open_app(page, url: str) -> None:  # type: ignore[no-untyped-def]
    page.goto(url)
    expect()(page.locator("#end-value")).to_have_text(end_text(mw.parameters()),
                                                      timeout=30_000)


def type_into(page, key: str, text: str) -> None:  # type: ignore[no-untyped-def]
    box = page.locator(f".mw-{key} input")
    box.fill(text)
    box.press("Enter")


def slide_fields_to(page, t: float, edge_T_rr: float) -> None:  # type: ignore[no-untyped-def]
    """Move the slider of the field profiles to ``t`` [day] (as a drag does) and wait for
    the profiles of that time: T_rr at the wound edge is ``edge_T_rr``."""
    page.evaluate("(t) => { Bokeh.documents[0].get_model_by_name('field-time').value = t; }",
                  t)
    page.wait_for_function("""(want) => {
        const v = Bokeh.documents[0].get_model_by_name("fields_now").data.T_rr[0];
        return Math.abs(v - want) <= 1e-12 * Math.abs(want); }""", arg=edge_T_rr,
                           timeout=TIMEOUT)


def clean(rec) -> None:  # type: ignore[no-untyped-def]
    assert rec.console_errors == [], rec.console_errors
    assert rec.offline() == [], rec.offline()


def test_the_app_starts_offline_with_the_default_run(explorer, page, shots):
    p, rec = page
    open_app(p, explorer.url)
    assert p.title() == "morphowound explorer"
    # every control of the metadata is there, with its unit
    for info in PARAMETERS:
        key = info.symbol.replace("_", "-")
        expect()(p.locator(f".mw-param-{key} input")).to_have_value(
            re.compile(r"^[-+0-9.e]+$"))
    expect()(p.locator(".mw-param-mu").get_by_text("MPa", exact=True)).to_be_visible()
    expect()(p.locator(".mw-reference table")).to_contain_text("T_res")
    p.wait_for_timeout(300)
    p.screenshot(path=str(shots / "explorer.png"), full_page=False)
    clean(rec)
    assert all(u.startswith(explorer.url.rstrip("/").replace("http", "ws"))
               or u.startswith(explorer.url) for u in rec.requests), rec.requests


def test_a_parameter_an_option_and_a_protocol_change_the_end_value(explorer, page):
    p, rec = page
    open_app(p, explorer.url)
    type_into(p, "param-mu", "0.3")
    expect()(p.locator("#end-value")).to_have_text(end_text(mw.parameters(mu=0.3)),
                                                   timeout=TIMEOUT)
    p.locator(".mw-option-axial select").select_option("free")
    expect()(p.locator("#end-value")).to_have_text(
        end_text(mw.parameters(mu=0.3, axial="free")), timeout=TIMEOUT)
    p.locator(".mw-load-on input").check()  # the pressure window 10 N on [2, 14)
    protocol = mw.Protocol((mw.AxialCondition("load", 10.0, 2.0, 14.0),))
    expect()(p.locator("#end-value")).to_have_text(
        end_text(mw.parameters(mu=0.3, axial="free"), protocol), timeout=TIMEOUT)
    command = p.locator("#heal-command").inner_text()
    assert "--set mu=0.3" in command and "--set axial=free" in command
    assert "--load 10@2:14" in command
    clean(rec)


def test_an_invalid_value_shows_the_library_message_beside_it(explorer, page):
    p, rec = page
    open_app(p, explorer.url)
    before = p.locator("#end-value").inner_text()
    type_into(p, "param-mu", "-1")
    with pytest.raises(mw.ParameterError) as info:
        mw.parameters(mu="-1")
    expect()(p.locator(".mw-error-param-mu .mw-msg")).to_have_text(str(info.value), timeout=TIMEOUT)
    expect()(p.locator(".mw-message .mw-msg")).to_contain_text("Not run")
    assert p.locator("#end-value").inner_text() == before  # the last run stays drawn
    # a combination: the halt at the end time cannot act
    type_into(p, "param-mu", "0.2")
    expect()(p.locator(".mw-error-param-mu .mw-msg")).to_have_text("", timeout=TIMEOUT)
    p.locator(".mw-halt-on input").check()
    with pytest.raises(mw.ParameterError) as info:
        mw.simulate(mw.parameters(), mw.Protocol((mw.Halt(25.0),)), until=25.0)
    expect()(p.locator(".mw-error-halt .mw-msg")).to_have_text(str(info.value), timeout=TIMEOUT)
    type_into(p, "until", "400")  # now it can: remodelling to day 400
    expect()(p.locator(".mw-error-halt .mw-msg")).to_have_text("", timeout=TIMEOUT)
    expect()(p.locator("#end-value")).to_have_text(
        end_text(mw.parameters(), mw.Protocol((mw.Halt(25.0),)), 400.0), timeout=TIMEOUT)
    clean(rec)
    assert "Traceback" not in explorer.errors()


def test_the_exports_reproduce_the_run(explorer, page, tmp_path):
    p, rec = page
    open_app(p, explorer.url)
    type_into(p, "param-k", "0.3")
    params = mw.parameters(k=0.3)
    expect()(p.locator("#end-value")).to_have_text(end_text(params), timeout=TIMEOUT)
    with p.expect_download() as dl:
        p.locator("a.mw-dl-nc").click()
    nc = tmp_path / dl.value.suggested_filename
    dl.value.save_as(nc)
    assert nc.name == "morphowound-run.nc"
    ds = read_result_dataset(nc)
    want = mw.simulate(params)
    np.testing.assert_allclose(ds.wound_radius.values, want.series["wound_radius"],
                               rtol=1e-12, atol=0)
    np.testing.assert_allclose(ds.T_rr.values, want.fields["T_rr"], rtol=1e-12, atol=1e-15)
    with p.expect_download() as dl:
        p.locator("a.mw-dl-toml").click()
    toml = tmp_path / "p.toml"
    dl.value.save_as(toml)
    assert mw.Protocol.load(toml) == mw.Protocol()
    with p.expect_download() as dl:
        p.locator(".mw-png button").click()
    png = tmp_path / "view.png"
    dl.value.save_as(png)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    # the command, run as it is shown, gives the same run
    command = p.locator("#heal-command").inner_text().split()
    assert command[:2] == ["morphowound", "heal"]
    out = subprocess.run([sys.executable, "-m", "morphowound", *command[1:], "--json"],
                         cwd=tmp_path, capture_output=True, text=True, check=True)
    import json

    got = json.loads(out.stdout)["wound_radius"][-1]
    assert got == pytest.approx(want.series["wound_radius"][-1], rel=1e-12)
    clean(rec)


def test_pinned_runs_overlay_and_the_slider_moves_the_fields(explorer, page, shots):
    p, rec = page
    open_app(p, explorer.url)
    first = p.locator("#end-value").inner_text()
    p.locator(".mw-pin button").click()
    type_into(p, "param-f", "0.4")
    expect()(p.locator("#end-value")).to_have_text(end_text(mw.parameters(f=0.4)),
                                                   timeout=TIMEOUT)
    p.locator(".mw-pin button").click()
    type_into(p, "param-f", "0.1")
    expect()(p.locator("#end-value")).to_have_text(end_text(mw.parameters(f=0.1)),
                                                   timeout=TIMEOUT)
    pins = p.evaluate("""() => [0, 1, 2].map((k) => {
        const s = Bokeh.documents[0].get_model_by_name("pin" + k);
        return s.data.a.length ? s.data.a[s.data.a.length - 1] : null; })""")
    assert f"{pins[0]:.4f}" in first
    assert pins[1] == pytest.approx(mw.simulate(mw.parameters(f=0.4)).series[
        "wound_radius"][-1], rel=1e-12)
    assert pins[2] is None
    # the slider of the field profiles works in the browser alone
    f01 = mw.simulate(mw.parameters(f=0.1))
    slide_fields_to(p, 5.0, f01.fields["T_rr"][int(np.abs(f01.times - 5.0).argmin()), 0])
    p.wait_for_timeout(400)
    p.screenshot(path=str(shots / "explorer-pinned.png"), full_page=False)
    p.locator(".mw-clear button").click()
    p.wait_for_function("""() => Bokeh.documents[0].get_model_by_name("pin0")
        .data.a.length == 0""", timeout=TIMEOUT)
    clean(rec)


def test_a_long_run_shows_progress_and_can_be_cancelled(explorer_factory, page):
    start, stop = explorer_factory
    server = start({"MORPHOWOUND_EXPLORER_DELAY": "0.1"})  # 100 reports: 10 s a run
    try:
        p, rec = page
        p.goto(server.url)
        p.locator("#end-value").wait_for(timeout=60_000)
        before = p.locator("#end-value").inner_text()
        p.locator(".mw-halt-on input").check()  # invalid at until 25: not run
        type_into(p, "until", "400")
        expect()(p.locator(".mw-progress .mw-msg")).to_contain_text("running", timeout=TIMEOUT)
        expect()(p.locator(".mw-cancel button")).to_be_visible()
        p.locator(".mw-cancel button").click()
        expect()(p.locator(".mw-message .mw-msg")).to_contain_text("cancelled", timeout=TIMEOUT)
        expect()(p.locator(".mw-cancel button")).to_be_hidden()
        assert p.locator("#end-value").inner_text() == before
        clean(rec)
    finally:
        stop(server)
    assert "Traceback" not in server.errors(), server.errors()


def test_the_report_opens_offline_without_console_errors(chromium, page, tmp_path, shots):
    p, rec = page
    run = tmp_path / "run.nc"
    protocol = mw.Protocol((mw.AxialCondition("load", -10.0, 2.0, 14.0), mw.Halt(25.0)))
    result = mw.simulate(mw.parameters(mu=0.3), protocol, until=100.0)
    result.to_netcdf(run)
    out = tmp_path / "report.html"
    subprocess.run([sys.executable, "-m", "morphowound", "report", str(run), "--out",
                    str(out)], check=True, capture_output=True)
    p.goto(out.as_uri())
    expect()(p.locator("#end-value")).to_have_text(
        f"a(100) = {result.series['wound_radius'][-1]:.4f} mm")
    p.wait_for_function("() => window.Bokeh !== undefined && Bokeh.documents.length == 1",
                        timeout=TIMEOUT)
    i = int(np.abs(result.times - 10.0).argmin())
    slide_fields_to(p, 10.0, result.fields["T_rr"][i, 0])
    p.wait_for_timeout(500)
    p.screenshot(path=str(shots / "report.png"), full_page=False)
    assert all(u.startswith("file://") for u in rec.requests), rec.requests
    clean(rec)
