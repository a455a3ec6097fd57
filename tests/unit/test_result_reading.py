"""Reading saved runs: :func:`morphowound.result.read_result_dataset` refuses every
malformed file with one ParameterError naming the file and the problem, and
``morphowound plot`` / ``morphowound report`` turn it into exit status 2 before they draw
or write anything (no traceback, no Python warning, no file)."""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.result import VARIABLES, read_result_dataset

Mutation = Callable[[xr.Dataset], xr.Dataset]


@pytest.fixture(scope="module")
def good_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("good") / "good.nc"
    mw.simulate(mw.parameters(), until=25.0).to_netcdf(path)
    return path


def _good(good_file: Path) -> xr.Dataset:
    with xr.open_dataset(good_file, engine="h5netcdf") as ds:
        return ds.load()


def _all_nan(ds: xr.Dataset) -> xr.Dataset:
    d = ds.copy()
    for v in d.data_vars:
        d[v] = d[v] * np.nan
    return d


def _attr(name: str, value: object) -> Mutation:
    def mutate(ds: xr.Dataset) -> xr.Dataset:
        d = ds.copy()
        d.attrs[name] = value
        return d
    return mutate


def _drop_attr(name: str) -> Mutation:
    def mutate(ds: xr.Dataset) -> xr.Dataset:
        d = ds.copy()
        d.attrs.pop(name)
        return d
    return mutate


def _edit_json(name: str, edit: Callable[[dict], object]) -> Mutation:
    def mutate(ds: xr.Dataset) -> xr.Dataset:
        d = ds.copy()
        d.attrs[name] = json.dumps(edit(json.loads(d.attrs[name])))
        return d
    return mutate


def _var(name: str, make: Callable[[xr.Dataset], object]) -> Mutation:
    def mutate(ds: xr.Dataset) -> xr.Dataset:
        d = ds.copy()
        d[name] = make(d)
        return d
    return mutate


def _nan_R0(ds: xr.Dataset) -> xr.Dataset:
    r0 = ds.R0.values.copy()
    r0[3, 2] = np.nan
    return ds.assign_coords(R0=(("time", "node"), r0, ds.R0.attrs))


def _reversed_R0(ds: xr.Dataset) -> xr.Dataset:
    return ds.assign_coords(R0=(("time", "node"), ds.R0.values[:, ::-1].copy(), ds.R0.attrs))


def _swap_two_times(ds: xr.Dataset) -> xr.Dataset:
    t = ds.time.values.copy()
    t[[4, 5]] = t[[5, 4]]
    return ds.assign_coords(time=("time", t, ds.time.attrs))


def _repeat_a_time(ds: xr.Dataset) -> xr.Dataset:
    t = ds.time.values.copy()
    t[5] = t[4]
    return ds.assign_coords(time=("time", t, ds.time.attrs))


# name -> (mutation, words the message must hold)
CASES: dict[str, tuple[Mutation, list[str]]] = {
    "all_nan": (_all_nan, ["wound radius has no finite value"]),
    "nan_times": (lambda ds: ds.assign_coords(time=ds.time * np.nan),
                  ["output times are not finite"]),
    "one_nan_time": (lambda ds: ds.assign_coords(time=ds.time.where(ds.time != ds.time[3])),
                     ["1 of its", "output times are not finite"]),
    "unsorted_times": (lambda ds: ds.assign_coords(time=ds.time.values[::-1].copy()),
                       ["not strictly increasing"]),
    "swapped_times": (_swap_two_times, ["not strictly increasing"]),
    "repeated_time": (_repeat_a_time, ["not strictly increasing"]),
    "inf_values": (lambda ds: ds.assign(wound_radius=ds.wound_radius * np.inf,
                                        T_rr=ds.T_rr * np.inf),
                   ["wound_radius", "infinite"]),
    "inf_field": (_var("T_zz", lambda d: d.T_zz.where(d.T_zz.node != 3, -np.inf)),
                  ["T_zz", "infinite"]),
    "neg_radius": (_var("wound_radius", lambda d: -d.wound_radius),
                   ["wound radius is not positive"]),
    "zero_radius": (_var("wound_radius", lambda d: d.wound_radius.where(d.time != d.time[2], 0.0)),
                    ["wound radius is not positive"]),
    "radius_beyond_outer": (_var("wound_radius", lambda d: 2.0 * d.outer_radius),
                            ["not below the outer radius"]),
    "nan_R0": (_nan_R0, ["node radii R0"]),
    "reversed_R0": (_reversed_R0, ["node radii R0"]),
    "string_var": (_var("wound_radius",
                        lambda d: ("time", np.array(["x"] * d.sizes["time"], dtype=object))),
                   ["wound_radius", "not numeric"]),
    "wrong_dims": (_var("wound_radius", lambda d: (("time", "node"), d.T_rr.values)),
                   ["wound_radius", "dimensions (time, node)", "not (time)"]),
    "field_on_time_only": (_var("T_rr", lambda d: ("time", d.wound_radius.values)),
                           ["T_rr", "dimensions (time)", "not (time, node)"]),
    "zero_nodes": (lambda ds: ds.isel(node=slice(0, 0)), ["0 nodes"]),
    "one_node": (lambda ds: ds.isel(node=slice(0, 1)), ["1 node "]),
    "no_times": (lambda ds: ds.isel(time=slice(0, 0)), ["no output times"]),
    "no_time_coordinate": (lambda ds: ds.drop_vars("time"), ["misses the variables time"]),
    "no_wound_radius": (lambda ds: ds.drop_vars("wound_radius"),
                        ["misses the variables wound_radius"]),
    "bad_params_attr": (_attr("parameters", "[1, 2"), ["parameters", "not valid JSON"]),
    "params_a_list": (_attr("parameters", "[1, 2]"), ["parameters", "JSON list", "JSON object"]),
    "params_a_number_attr": (_attr("parameters", np.int64(1)), ["parameters", "not valid JSON"]),
    "params_not_numbers": (_edit_json("parameters", lambda p: {**p, "t_c": "two"}),
                           ["parameters", "not finite numbers", "t_c"]),
    "bad_options_attr": (_attr("options", "]"), ["options", "not valid JSON"]),
    "bad_refstate_attr": (_attr("reference_state", "null"),
                          ["reference_state", "JSON null", "JSON object"]),
    "no_refstate_attr": (_drop_attr("reference_state"), ["reference_state is missing"]),
    "refstate_without_A": (_edit_json("reference_state",
                                      lambda r: {k: v for k, v in r.items() if k != "A"}),
                           ["reference_state", "wound radius A"]),
    "refstate_A_zero": (_edit_json("reference_state", lambda r: {**r, "A": 0.0}),
                        ["reference_state", "wound radius A"]),
    "refstate_not_numbers": (_edit_json("reference_state", lambda r: {**r, "T_res": "x"}),
                             ["reference_state", "T_res"]),
    "bad_protocol_attr": (_attr("protocol", "{{not json"), ["protocol", "not valid JSON"]),
    "protocol_steps_not_objects": (_attr("protocol", '{"step": [1, 2]}'),
                                   ["protocol", "steps"]),
    "protocol_change_values_a_list": (
        _attr("protocol", '{"step": [{"type": "change", "time": 3, "values": [1]}]}'),
        ["protocol", "steps"]),
    "bad_segments_attr": (_attr("segments", "3"), ["segments", "JSON number", "JSON list"]),
    "segments_not_objects": (_attr("segments", '["a"]'), ["segments", "JSON objects"]),
    "bad_solver_attr": (_attr("solver", "]"), ["solver", "not valid JSON"]),
    "solver_grids_without_rows": (_edit_json("solver", lambda s: {**s, "grids": [{"nodes": 20}]}),
                                  ["solver", "grids"]),
    "bad_solver_stats_attr": (_attr("solver_stats", "x"), ["solver_stats", "not valid JSON"]),
    "bad_warnings_attr": (_attr("warnings", "{not a list"), ["warnings", "not valid JSON"]),
    "warnings_a_text": (_attr("warnings", '"careful"'), ["warnings", "JSON string"]),
    "warnings_not_texts": (_attr("warnings", "[1]"), ["warnings", "list of texts"]),
    "unknown_format": (_attr("format", "morphowound.result/abc"), ["unknown result format"]),
    "newer_format": (_attr("format", "morphowound.result/99"), ["newer"]),
}


@pytest.fixture(params=sorted(CASES))
def malformed(request: pytest.FixtureRequest, good_file: Path, tmp_path: Path
              ) -> tuple[Path, list[str]]:
    mutate, words = CASES[request.param]
    path = tmp_path / f"{request.param}.nc"
    mutate(_good(good_file)).to_netcdf(path, engine="h5netcdf")
    return path, words


def test_the_reader_refuses_each_malformed_file_naming_it_and_the_problem(malformed):
    path, words = malformed
    with pytest.raises(mw.ParameterError) as info:
        read_result_dataset(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    for word in words:
        assert word in message
    assert "\n" not in message


def _files(root: Path) -> set[Path]:
    return set(root.rglob("*"))


def _invoke(args: list[str]) -> tuple[int, str, BaseException | None]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = CliRunner().invoke(main, args)
    assert [str(w.message) for w in caught] == []  # no Python warning
    return out.exit_code, out.output, out.exception


@pytest.mark.parametrize("command", ["plot", "report"])
def test_plot_and_report_refuse_each_malformed_file_with_exit_2_and_write_nothing(
        malformed, command, tmp_path):
    path, words = malformed
    out = tmp_path / ("p" if command == "plot" else "p.html")
    before = _files(tmp_path)
    code, output, exc = _invoke([command, str(path), "--out", str(out)])
    assert code == 2, output
    assert isinstance(exc, SystemExit)  # the command ended itself, no escaped exception
    assert "Traceback" not in output
    lines = [ln for ln in output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}: ")
    assert all(word in lines[0] for word in words)
    assert _files(tmp_path) == before


def test_a_good_file_is_read_plotted_and_reported(good_file, tmp_path):
    ds = read_result_dataset(good_file)
    assert set(VARIABLES) <= set(ds.variables)
    before = _files(tmp_path)
    code, output, _ = _invoke(["plot", str(good_file), "--out", str(tmp_path / "p")])
    assert code == 0, output
    code, output, _ = _invoke(["report", str(good_file), "--out", str(tmp_path / "r.html")])
    assert code == 0, output
    assert _files(tmp_path) - before == {tmp_path / "p_fig9.png", tmp_path / "p_fig10.png",
                                         tmp_path / "r.html"}


@pytest.mark.parametrize("attribute", ["parameters", "options", "protocol", "segments", "solver",
                                       "solver_stats", "warnings"])
def test_a_file_without_an_optional_attribute_is_still_read(good_file, tmp_path, attribute):
    path = tmp_path / "r.nc"
    _drop_attr(attribute)(_good(good_file)).to_netcdf(path, engine="h5netcdf")
    read_result_dataset(path)
    code, output, _ = _invoke(["report", str(path), "--out", str(tmp_path / "r.html")])
    assert code == 0, output


def test_a_run_with_nan_contraction_stress_is_still_read(good_file, tmp_path):
    # NaN is what a run writes for a held edge (VARIABLES): not a defect
    path = tmp_path / "held.nc"
    _var("contraction_stress", lambda d: d.contraction_stress * np.nan)(
        _good(good_file)).to_netcdf(path, engine="h5netcdf")
    read_result_dataset(path)


def test_a_run_with_one_output_time_plots_and_reports_without_warnings(good_file, tmp_path):
    path = tmp_path / "one.nc"
    _good(good_file).isel(time=slice(5, 6)).to_netcdf(path, engine="h5netcdf")
    t = float(read_result_dataset(path).time[0])
    code, output, _ = _invoke(["plot", str(path), "--out", str(tmp_path / "p"),
                               "--times", f"{t:g}"])
    assert code == 0, output
    code, output, _ = _invoke(["report", str(path), "--out", str(tmp_path / "r.html")])
    assert code == 0, output
    assert {p.name for p in tmp_path.iterdir()} == {"one.nc", "p_fig9.png", "p_fig10.png",
                                                    "r.html"}


def test_the_healing_curve_of_one_output_time_shows_a_point_in_a_sensible_range(good_file):
    from morphowound.figures.healing import plot_fields, plot_healing_curve

    ds = _good(good_file).isel(time=slice(5, 6))
    t = float(ds.time[0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = plot_healing_curve(ds)
        fields = plot_fields(ds)  # the default: the one output time
    ax = fig.axes[0]
    lo, hi = ax.get_xlim()
    assert lo < t < hi and hi - lo >= 1.0
    line = ax.lines[0]
    assert line.get_marker() == "o" and list(line.get_xdata()) == [t]
    assert [ln.get_label() for ln in fields.axes[0].lines if ln.get_label().startswith("day")] \
        == [f"day {t:g}"]


def test_default_field_times_lie_within_the_run():
    from morphowound.figures.healing import default_field_times

    assert default_field_times([0.0, 1.0, 2.0]) == [0.0, 1.0, 2.0]
    assert default_field_times(np.arange(0.0, 25.25, 0.25)) == [2.0, 14.0, 25.0]
    assert default_field_times(np.arange(0.0, 10.25, 0.25)) == [2.0]
    assert default_field_times(np.arange(5.0, 6.0, 0.1)) == pytest.approx([5.0, 5.5, 5.9])
