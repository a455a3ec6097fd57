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
from morphowound.figures import FIGURES, make_figure

#: number -> (compute, plot) of the static figures (Figs 3-8)
STATIC_FIGURES = {n: (FIGURES[n].compute, FIGURES[n].plot) for n in range(3, 9)}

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


def _rendered(fig):
    """Attach an Agg canvas (a bare Figure's canvas draws nothing) and draw the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    return fig


def _curves(ax):
    """The labelled lines of an axes (reference lines drawn unlabelled are left out)."""
    return [ln for ln in ax.lines if not ln.get_label().startswith("_")]


@pytest.mark.parametrize("number", [3, 4, 5, 6, 7, 8])
def test_each_figure_builds_with_labelled_axes(datasets, number):
    from matplotlib.figure import Figure

    _, plot = STATIC_FIGURES[number]
    fig = plot(datasets[number])
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()
    assert ax.get_legend() is not None
    _rendered(fig)  # renders (mathtext included) without error


@pytest.mark.parametrize("number", [3, 4, 5, 6, 7, 8])
def test_every_axes_label_carries_a_unit(datasets, number):
    fig = STATIC_FIGURES[number][1](datasets[number])
    assert fig.axes
    for k, ax in enumerate(fig.axes):
        for which, label in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())):
            assert "[" in label and label.rstrip().endswith("]"), (
                f"Fig {number}, axes {k}: {which} label {label!r} has no unit in [...]"
            )


@pytest.mark.parametrize("number", [3, 4, 5, 6, 7, 8])
def test_one_heading_inside_the_figure_and_no_axes_titles(datasets, number):
    fig = _rendered(STATIC_FIGURES[number][1](datasets[number]))
    headings = [t for t in fig.texts if t.get_text().startswith(f"Fig {number}:")]
    assert len(headings) == 1, [t.get_text() for t in fig.texts]
    assert "set bowden2016" in headings[0].get_text()
    box = headings[0].get_window_extent()
    assert box.x0 >= 0.0 and box.x1 <= fig.bbox.width, "heading wider than the figure"
    assert all(ax.get_title() == "" for ax in fig.axes)


@pytest.mark.parametrize("number", [3, 5, 6, 8])
def test_curves_differ_in_line_style_and_colour(datasets, number):
    fig = STATIC_FIGURES[number][1](datasets[number])
    checked = 0
    for ax in fig.axes:
        family = [ln for ln in _curves(ax) if ln.get_label().startswith(("$\\mu$", "$N_z$", "$T_"))]
        if len(family) < 2:
            continue
        # the dash pattern itself: get_linestyle() calls every custom pattern "--"
        styles = [str(getattr(ln, "_unscaled_dash_pattern", ln.get_linestyle())) for ln in family]
        colours = [ln.get_color() for ln in family]
        assert len(set(styles)) == len(family), f"Fig {number}: repeated line style {styles}"
        assert len(set(colours)) == len(family), f"Fig {number}: repeated colour {colours}"
        checked += 1
    assert checked, f"Fig {number}: no family of curves found"


def _by_load(ax):
    """The N_z curves of an axes, keyed by their load [N] (from the legend label)."""
    out = {}
    for ln in _curves(ax):
        label = ln.get_label()
        if label.startswith("$N_z$ = "):
            out[float(label.removeprefix("$N_z$ = ").removesuffix(" N"))] = ln
    return out


def test_fig5_has_a_difference_panel(datasets):
    ds = datasets[5]
    fig = STATIC_FIGURES[5][1](ds)
    assert len(fig.axes) == 2
    ax_a, ax_b = fig.axes
    stress, diff = _by_load(ax_a), _by_load(ax_b)
    loads = [float(x) for x in ds["N_z"].values]
    assert sorted(stress) == sorted(diff) == sorted(loads)
    for nz in loads:  # (a): the edge stress itself
        np.testing.assert_array_equal(stress[nz].get_ydata(), ds["inner_stress"].sel(N_z=nz))
    # (b): the difference from N_z = 0, identically zero for N_z = 0 only
    zero = np.asarray(diff[0.0].get_ydata(), dtype=float)
    assert zero.size == ds["mu"].size and np.all(zero == 0.0)
    other = np.asarray(diff[10.0].get_ydata(), dtype=float)
    assert np.all(np.abs(other) > 1e-4)
    expected = ds["inner_stress"].sel(N_z=10.0) - ds["inner_stress"].sel(N_z=0.0)
    np.testing.assert_allclose(other, expected, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(diff[10.0].get_xdata(), ds["mu"])
    assert "N_z" in ax_b.get_ylabel() and "[MPa]" in ax_b.get_ylabel()


def test_fig5_without_zero_load_differences_from_the_smallest_load():
    ds = an.contraction_alone_stress(mu=[0.1, 0.3], N_z=(10.0, -5.0))
    fig = STATIC_FIGURES[5][1](ds)
    diff = _by_load(fig.axes[1])
    assert np.all(np.asarray(diff[-5.0].get_ydata()) == 0.0)
    assert np.all(np.abs(np.asarray(diff[10.0].get_ydata())) > 1e-4)
    assert "-5" in fig.axes[1].get_ylabel()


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
