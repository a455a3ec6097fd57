"""Static figures (Figs 3-8): datasets labelled, figures build, bad input refused."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import xarray as xr

import morphowound as mw
from morphowound import closed_forms as cf
from morphowound.analyses import static as an
from morphowound.figures import STATIC_FIGURES, make_figure

#: Small resolutions so that the whole set builds in about a second.
SMALL = {
    3: {"B": [6.0, 20.0, 40.0], "mu": (0.1, 0.5)},
    4: {"mu": [0.05, 0.2, 0.5]},
    5: {"mu": [0.1, 0.3], "N_z": (0.0, 10.0)},
    6: {"n_points": 11, "n_nodes": 24},
    7: {"gamma_r": np.linspace(0.5, 2.0, 16), "gamma_theta": np.linspace(0.5, 2.0, 16)},
    8: {"n_points": 11, "n_nodes": 16},
}


@pytest.fixture(scope="module")
def datasets() -> dict[int, xr.Dataset]:
    return {n: compute(None, **SMALL[n]) for n, (compute, _) in STATIC_FIGURES.items()}


def test_registry_covers_figures_3_to_8():
    assert sorted(STATIC_FIGURES) == [3, 4, 5, 6, 7, 8]


@pytest.mark.parametrize("number", [3, 4, 5, 6, 7, 8])
def test_every_variable_and_coordinate_has_units_and_long_name(datasets, number):
    ds = datasets[number]
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert var.attrs.get("units"), f"Fig {number}: {name} has no units"
        assert var.attrs.get("long_name"), f"Fig {number}: {name} has no long_name"
    for key in ("title", "figure", "source", "parameters", "morphowound_version"):
        assert key in ds.attrs
    assert ds.attrs["figure"] == f"Bowden2016 Fig {number}"


@pytest.mark.parametrize("number", [3, 5, 7])
def test_datasets_round_trip_through_netcdf(datasets, number, tmp_path):
    path = tmp_path / f"fig{number}.nc"
    datasets[number].to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        xr.testing.assert_allclose(back.load(), datasets[number])


@pytest.mark.parametrize("number", [3, 4, 5, 6, 7, 8])
def test_each_figure_builds_with_labelled_axes(datasets, number):
    from matplotlib.figure import Figure

    _, plot = STATIC_FIGURES[number]
    fig = plot(datasets[number])
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()
    assert ax.get_legend() is not None
    fig.canvas.draw()  # renders (mathtext included) without error


def test_make_figure_runs_compute_and_plot():
    fig = make_figure(8, mw.parameters(mu=0.3), **SMALL[8])
    assert len(fig.axes[0].lines) >= 2


def test_make_figure_refuses_unknown_numbers():
    with pytest.raises(mw.ParameterError, match="figure number"):
        make_figure(2)


def test_static_analyses_refuse_bad_input():
    with pytest.raises(mw.ParameterError, match="B"):
        an.residual_stress_vs_domain(B=[4.0, 20.0])  # below a_R = 4.4 mm
    with pytest.raises(mw.ParameterError, match="mu"):
        an.residual_stress_vs_modulus(mu=[-0.1, 0.2])
    with pytest.raises(mw.ParameterError, match="band"):
        an.residual_stress_vs_modulus(band=(0.1, 0.005))
    with pytest.raises(mw.ParameterError, match="N_z"):
        an.contraction_alone_stress(mu=[0.2], N_z=[np.nan])
    with pytest.raises(mw.ParameterError, match="A0"):
        an.homogeneous_growth_map(A0=5.0, B0=4.0)
    with pytest.raises(mw.ParameterError, match="gamma_r"):
        an.homogeneous_growth_profiles(gamma_r=0.0)
    with pytest.raises(mw.ParameterError, match="gamma_theta"):
        an.homogeneous_growth_map(gamma_theta=[1.0, 0.9])


def test_closed_forms_refuse_bad_input():
    with pytest.raises(mw.ParameterError, match="mu"):
        cf.intact_residual_stress(1.02, 0.0)
    with pytest.raises(mw.ParameterError, match="B0"):
        cf.contraction_alone_inner_stress(5.0, 4.0, 1.8, 1.0, 0.2, 0.03)
    with pytest.raises(mw.ParameterError, match="b"):
        cf.homogeneous_growth_outer_residual(1.0, 1.6, 0.95, 4.0, 5.0)
    with pytest.raises(mw.ParameterError, match="lam"):
        cf.ungrown_radius(5.0, 4.0, 4.4, -1.0)


def test_closed_forms_broadcast():
    a = cf.homogeneous_growth_inner_radius([1.0, 2.0], [1.0, 2.0], 4.0, 5.0)
    np.testing.assert_allclose(a, [4.0, 8.0], rtol=1e-14)  # isotropic growth is a homothety
    t = cf.intact_residual_stress(np.array([1.0, 1.1]), np.array([[0.1], [0.2]]))
    assert t.shape == (2, 2) and np.all(t[:, 0] == 0.0)


def test_mooney_rivlin_runs_without_closed_form():
    p = mw.parameters(material="mooney_rivlin", c2=0.05)
    ds = an.homogeneous_growth_profiles(p, n_points=5, n_nodes=16)
    assert np.isnan(float(ds.a_eq23)) and np.isfinite(float(ds.a))
    d5 = an.contraction_alone_stress(p, mu=[0.2], N_z=(0.0,))
    assert np.isnan(float(d5.inner_stress_eq21[0, 0])) and float(d5.inner_stress[0, 0]) > 0.4
