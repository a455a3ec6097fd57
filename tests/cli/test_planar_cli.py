"""``morphowound planar``: shapes, JSON, files, and refusals."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from morphowound.cli import main


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_planar_json_and_files(runner, tmp_path) -> None:
    nc, vtk, png = tmp_path / "run.nc", tmp_path / "vtk", tmp_path / "edge.png"
    xdmf = tmp_path / "x" / "run.xdmf"
    xdmf.parent.mkdir()
    out = runner.invoke(main, ["planar", "--wound", "ellipse:4,2", "--mesh-size", "1.5",
                               "--until", "1", "--times", "0,0.5,1", "--json", "--out", str(nc),
                               "--vtk", str(vtk), "--plot", str(png), "--xdmf", str(xdmf)])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    for key in ("times", "area", "equivalent_radius", "semi_axes", "status", "elements",
                "seconds"):
        assert key in data
    assert data["status"] == "success"
    assert data["times"] == [0.0, 0.5, 1.0]
    # at t = 0 the intact skin: the ellipse as cut (S1), area pi a b
    assert data["area"][0] == pytest.approx(math.pi * 8.0, rel=1e-4)
    assert data["semi_axes"][0] == pytest.approx([4.0, 2.0], rel=1e-6)
    # the recoil opens the wound
    assert data["semi_axes"][-1][0] > 4.0 and data["semi_axes"][-1][1] > 2.0
    assert data["equivalent_radius"][1] == pytest.approx(math.sqrt(data["area"][1] / math.pi))
    assert nc.stat().st_size > 0 and png.stat().st_size > 0
    assert len(list(vtk.glob("*.vtu"))) == 3
    # the XDMF series: its HDF5 file beside it (not in the working folder), one step per
    # output, the displacement of the edge's x extreme equal to the JSON's semi-axis
    import meshio
    import numpy as np

    assert sorted(q.name for q in xdmf.parent.iterdir()) == ["run.h5", "run.xdmf"]
    with meshio.xdmf.TimeSeriesReader(str(xdmf)) as rd:
        pts, _cells = rd.read_points_cells()
        assert rd.num_steps == 3
        t0, start, _c0 = rd.read_data(0)
        t, pdata, cdata = rd.read_data(2)
    # at t = 0 the intact skin S1: the S0 mesh stretched uniformly, x = s X
    ratio = start["displacement"][:, :2] / np.where(pts[:, :2] == 0, np.nan, pts[:, :2])
    assert t0 == 0.0 and np.nanmax(ratio) - np.nanmin(ratio) < 1e-12 < np.nanmin(ratio)
    assert t == pytest.approx(1.0) and "T_tt" in cdata
    assert np.all(np.isfinite(pdata["displacement"]))
    import xarray as xr

    with xr.open_dataset(nc, engine="h5netcdf") as ds:
        assert ds.attrs["wound"] == "ellipse:4,2"
        assert ds["face_nodes"].attrs["cf_role"] == "face_node_connectivity"
        assert float(ds["area"][0]) == pytest.approx(data["area"][0])


@pytest.mark.parametrize(("args", "words"), [
    (["--wound", "square:3"], ["wound", "circle:R"]),
    (["--wound", "slash:1,2"], ["slash", "at least its width"]),
    (["--wound", "ellipse:15,2"], ["half the domain radius"]),
    (["--mesh-size", "-1"], ["mesh_size", "(0, inf)"]),
    (["--set", "q=0"], ["q", "drag"]),
    (["--load", "10@5:20", "--until", "4"], ["would not act", "until"]),
    (["--wound", "ellipse:4,2", "--tip-size", "-1"], ["tip_size", "(0, mesh_size"]),
    (["--closure", "merge"], ["--closure", "join", "stop"]),
])
def test_planar_bad_input_exits_2(runner, args, words) -> None:
    out = runner.invoke(main, ["planar", *args])
    assert out.exit_code == 2, out.output
    for w in words:
        assert w in out.output


def test_planar_protocol_file_refuses_a_halt(runner, tmp_path) -> None:
    """A protocol file with a halt (the remodelling step) is refused before any run, with
    the step named; load windows are what the planar model takes."""
    f = tmp_path / "halt.toml"
    f.write_text('[[step]]\ntype = "halt"\ntime = 2.0\n')
    out = runner.invoke(main, ["planar", "--until", "3", "--protocol", str(f)])
    assert out.exit_code == 2, out.output
    assert "does not support the protocol step" in out.output and "halt" in out.output
    assert "load windows" in out.output


def test_planar_closure_and_tip_size_reach_the_model(runner, monkeypatch) -> None:
    # the options are passed on as given (simulate_planar's own tests verify what they do)
    from morphowound.planar import model

    seen: dict[str, object] = {}
    real = model.simulate_planar

    def spy(*args, **kwargs):  # type: ignore[no-untyped-def]
        seen.update(closure=kwargs.get("closure"), tip_size=kwargs.get("tip_size"))
        return real(*args, **kwargs)

    monkeypatch.setattr(model, "simulate_planar", spy)
    out = runner.invoke(main, ["planar", "--wound", "ellipse:4,2", "--until", "0.5",
                               "--closure", "stop", "--tip-size", "0.25", "--json"])
    assert out.exit_code == 0, out.output
    assert seen == {"closure": "stop", "tip_size": 0.25}
    out = runner.invoke(main, ["planar", "--wound", "ellipse:4,2", "--until", "0.5", "--json"])
    assert seen == {"closure": "join", "tip_size": None}


@pytest.mark.parametrize("wound,wedge,hint", [("circle:4", [], True),
                                              ("circle:4", ["--wedge", "8"], False),
                                              ("ellipse:4,2", [], False)])
def test_a_circle_cut_short_points_to_the_wedge(runner, monkeypatch, wound, wedge, hint):
    # a run that stops early (here: a volume limit no step can meet) exits 1; for a circle
    # off a wedge the message adds where its round, axisymmetric answer is
    from morphowound.planar import model

    real = model.simulate_planar
    monkeypatch.setattr(model, "simulate_planar",
                        lambda *a, **k: real(*a, **k, volume_limit=1e-9))
    out = runner.invoke(main, ["planar", "--wound", wound, "--until", "0.5", "--mesh-size",
                               "1", *wedge])
    assert out.exit_code == 1
    assert "run ended early" in out.stderr
    assert ("--wedge 64 gives its axisymmetric a(t)" in out.stderr) is hint
