"""Files in and out (issue 18, item 6): `params NAME --toml / --out F.toml` writes a file that
`--params` reads; CSV headers with units in brackets and other delimiters are read, or
refused with the reason; "did you mean" for a misspelt --set name and CSV column; a sweep
store refuses a clash by naming the setting that differs."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import morphowound as mw
from morphowound.cli import main
from morphowound.inference.calibration import read_wound_data
from morphowound.parameters import PARAMETERS, parameters_toml
from morphowound.sweeps import SweepStoreError, sweep

runner = CliRunner()


# -- params --toml / --out --------------------------------------------------------------
def test_params_toml_reads_back_with_params(tmp_path) -> None:
    out = runner.invoke(main, ["params", "bowden2016_equal_rates", "--set", "mu=0.3",
                               "--set", "axial=free", "--toml"])
    assert out.exit_code == 0, out.output
    data = tomllib.loads(out.output)
    assert data["values"]["mu"] == 0.3 and data["options"]["axial"] == "free"
    assert set(data["values"]) == {p.symbol for p in PARAMETERS}
    path = tmp_path / "mine.toml"
    path.write_text(out.output)
    want = mw.parameters("bowden2016_equal_rates", mu=0.3, axial="free")
    assert mw.load_parameters(path) == want
    # --params reads it: the run is the run of the same parameters
    table = runner.invoke(main, ["reference", "--params", str(path), "--json"])
    direct = runner.invoke(main, ["reference", "--params", "bowden2016_equal_rates",
                                  "--set", "mu=0.3", "--set", "axial=free", "--json"])
    assert table.exit_code == 0 and table.output == direct.output


def test_params_out_writes_the_file_and_every_float_reads_back_exactly(tmp_path) -> None:
    path = tmp_path / "p.toml"
    out = runner.invoke(main, ["params", "--set", "k=0.123456789012345", "--out", str(path)])
    assert out.exit_code == 0, out.output
    assert f"wrote {path}" in out.output
    assert mw.load_parameters(path).k == 0.123456789012345
    text = path.read_text()
    assert "mu = 0.2" in text and "# MPa;" in text  # units and ranges as comments
    p = mw.parameters(f=1 / 3)
    assert tomllib.loads(parameters_toml(p))["values"]["f"] == 1 / 3


def test_params_refuses_a_wrong_suffix_and_both_outputs(tmp_path) -> None:
    out = runner.invoke(main, ["params", "--out", str(tmp_path / "p.txt")])
    assert out.exit_code == 2 and ".toml" in out.output
    out = runner.invoke(main, ["params", "--toml", "--out", str(tmp_path / "p.toml")])
    assert out.exit_code == 2 and "give one" in out.output
    listing = runner.invoke(main, ["params"])
    assert listing.output.split() == mw.available_parameter_sets()  # unchanged


# -- did you mean -----------------------------------------------------------------------
@pytest.mark.parametrize(("given", "near"), [("mue", "'mu'"), ("shear_modulos", "'shear_modulus'"),
                                             ("axail", "'axial'")])
def test_a_misspelt_set_name_gets_the_nearest(given, near) -> None:
    out = runner.invoke(main, ["heal", "--set", f"{given}=0.3"])
    assert out.exit_code == 2
    assert f"unknown parameter '{given}' (did you mean {near}" in out.output
    with pytest.raises(mw.ParameterError, match=rf"did you mean {near}"):
        mw.parameters(**{given: 0.3})


def test_a_name_far_from_every_name_gets_the_list() -> None:
    with pytest.raises(mw.ParameterError) as err:
        mw.parameters(zzzz=1.0)
    assert "did you mean" not in str(err.value) and "valid names are" in str(err.value)


# -- CSV headers and delimiters ---------------------------------------------------------
def _csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "w.csv"
    path.write_text(text)
    return path


@pytest.mark.parametrize("text", [
    "day,radius,sd\n5,3.1,0.01\n10,2.2,0.01\n",
    "day [day],radius [mm],sd [mm]\n5,3.1,0.01\n10,2.2,0.01\n",
    "Day (days),Radius (mm),SD\n5,3.1,0.01\n10,2.2,0.01\n",
    "day;radius [mm];sd\n5;3.1;0.01\n10;2.2;0.01\n",
    "day\tradius\tsd\n5\t3.1\t0.01\n10\t2.2\t0.01\n",
    "# a comment, with commas\nday;radius;sd\n5;3.1;0.01\n10;2.2;0.01\n",
])
def test_units_in_brackets_and_other_delimiters_are_read(tmp_path, text) -> None:
    d = read_wound_data(_csv(tmp_path, text))
    assert d.day.tolist() == [5.0, 10.0] and d.value.tolist() == [3.1, 2.2]
    assert d.sd.tolist() == [0.01, 0.01] and d.observable == ("radius", "radius")


def test_an_area_header_with_its_unit(tmp_path) -> None:
    d = read_wound_data(_csv(tmp_path, "day,area [mm2]\n5,30.2\n"))
    assert d.observable == ("area",) and math.isclose(d.value[0], 30.2)


@pytest.mark.parametrize(("text", "reason"), [
    ("day,raduis\n5,3\n", r"unknown column 'raduis' \(did you mean 'radius'\?\)"),
    ("day,radius [cm]\n5,0.3\n", r"is in 'cm', but radius is read in mm; convert the values "
                                 r"to mm \(1 cm = 10 mm\)"),
    ("day [h],radius\n5,3\n", r"is in 'h', but day is read in day"),
    ("day,wound [mm],radius\n5,a,3\n", r"wound has no unit"),
    ("day radius sd\n5 3 0.01\n", r"separated by spaces; the file must separate them by "
                                  r"commas, semicolons or tabs"),
    ("day|radius\n5|3\n", r"separated by '\|'"),
    ("day;radius\n5;3,1\n", r"'3,1' is not a number \(a decimal comma\? write '3.1'\)"),
])
def test_what_cannot_be_read_is_refused_with_the_reason(tmp_path, text, reason) -> None:
    with pytest.raises(mw.ParameterError, match=reason):
        read_wound_data(_csv(tmp_path, text))


def test_fit_reports_the_header_problem_with_exit_2(tmp_path) -> None:
    out = runner.invoke(main, ["fit", str(_csv(tmp_path, "day,raduis\n5,3\n")), "--free", "f"])
    assert out.exit_code == 2 and "did you mean 'radius'" in out.output


# -- sweep stores -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def store(tmp_path_factory) -> tuple[Path, list[dict]]:
    path = tmp_path_factory.mktemp("store") / "s.zarr"
    samples = [{"k": 0.2}, {"k": 0.25}]
    sweep(samples, until=10.0, times=[5.0, 10.0], store=path, outputs=["wound_radius"])
    return path, samples


@pytest.mark.parametrize(("kwargs", "reason"), [
    ({"times": [0.0, 5.0, 10.0]}, r"the output times differ: the store has 2 \(5, 10 day\), "
                                  r"this sweep 3 \(0, 5, 10 day\)"),
    ({"outputs": ["wound_radius", "thickness"]}, r"the outputs differ"),
    ({"base": mw.parameters(mu=0.3)}, r"the base parameter set differs in mu: the store has "
                                      r"0\.2, this sweep 0\.3"),
    ({"rtol": 1e-7}, r"the simulate options .* differ"),
    ({"samples": [{"k": 0.2}, {"k": 0.3}]}, r"the design's values of k differ \(sample 1: "
                                            r"the store has 0\.25, this sweep 0\.3\)"),
    ({"samples": [{"k": 0.2}, {"k": 0.25}, {"k": 0.3}]}, r"the number of samples differs"),
])
def test_a_store_clash_names_the_setting_that_differs(store, kwargs, reason) -> None:
    path, samples = store
    args = {"until": 10.0, "times": [5.0, 10.0], "outputs": ["wound_radius"],
            "samples": samples, **kwargs}
    given = args.pop("samples")
    with pytest.raises(SweepStoreError, match=reason) as err:
        sweep(given, store=path, **args)
    assert "another sweep" in str(err.value)


def test_the_same_sweep_resumes_its_store(store) -> None:
    path, samples = store
    ds = sweep(samples, until=10.0, times=[5.0, 10.0], store=path, outputs=["wound_radius"])
    assert ds.attrs["samples_computed"] == 0 and np.all(np.isfinite(ds.wound_radius.values))
