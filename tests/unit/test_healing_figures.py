"""Time-dependent figures (Figs 9-16) and the figure registry: the artists hold the data.

The figures are checked on data, not on pixels: each test reads back what the lines and
bars of a figure hold and compares it with the dataset the figure was drawn from (the
registry's quick datasets, or small hand-made ones). The paper's claims about these
datasets are asserted in tests/validation/test_figures.py.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import re

import numpy as np
import pytest
import xarray as xr

import morphowound as mw
from morphowound.figures import FIGURES, figure_data, make_all, make_figure
from morphowound.figures import healing as hp

NUMBERS = list(range(9, 17))

#: how many panels each figure has (the quick datasets of Fig 14 have both modes)
PANELS = {9: 1, 10: 6, 11: 1, 12: 1, 13: 6, 14: 2, 15: 3, 16: 3}

#: figures whose x axis is categorical (one tick per varied parameter): no unit exists
#: for an axis of parameters of different units, so its ticks are checked instead
CATEGORICAL_X = {11, 12, 14}

#: tick label -> parameter symbol (written out here, not taken from the module)
TICK_SYMBOL = {"$k$": "k", "$m$": "m", "$n$": "n", "$f$": "f", r"$\mu$": "mu"}

UNIT = re.compile(r"\[[^\[\]]+\]\s*$")
LETTER = re.compile(r"^\([a-z]\)$")


@pytest.fixture(scope="module")
def datasets() -> dict[int, xr.Dataset]:
    return {n: figure_data(n, quick=True) for n in NUMBERS}


@pytest.fixture(scope="module")
def figures(datasets):
    return {n: FIGURES[n].plot(datasets[n]) for n in NUMBERS}


def _rendered(fig):
    """Attach an Agg canvas (a bare Figure's canvas draws nothing) and draw the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    return fig


def _curves(ax):
    """The labelled lines of an axes (reference lines drawn unlabelled are left out)."""
    return [ln for ln in ax.lines if not ln.get_label().startswith("_")]


def _assert_profile(line, R0, values) -> None:
    """A profile drawn on a fine grid interpolated from the solution: it spans the nodes, has
    many more points than they are, and passes through every node's value."""
    x, y = _floats(line.get_xdata()), _floats(line.get_ydata())
    R0, values = np.asarray(R0, dtype=float), np.asarray(values, dtype=float)
    assert x.size >= 10 * R0.size and np.all(np.diff(x) > 0)
    assert x[0] == R0[0] and x[-1] == R0[-1]
    at_nodes = np.searchsorted(x, R0)
    np.testing.assert_array_equal(x[at_nodes], R0)
    scale = max(1.0, float(np.max(np.abs(values))))
    np.testing.assert_allclose(y[at_nodes], values, rtol=0, atol=1e-12 * scale)


def _dash(line) -> str:
    """The dash pattern itself: get_linestyle() calls every custom pattern "--"."""
    return str(getattr(line, "_unscaled_dash_pattern", line.get_linestyle()))


def _letters(ax) -> list[str]:
    return [t.get_text() for t in ax.texts if LETTER.match(t.get_text())]


def _floats(values) -> np.ndarray:
    return np.asarray(values, dtype=float)


# --------------------------------------------------------------------------- every figure


@pytest.mark.parametrize("number", NUMBERS)
def test_each_figure_builds_and_renders_from_its_quick_dataset(figures, number):
    from matplotlib.figure import Figure

    fig = figures[number]
    assert isinstance(fig, Figure)
    assert len(fig.axes) == PANELS[number]
    assert all(_curves(ax) or ax.containers for ax in fig.axes), "an empty panel"
    _rendered(fig)  # renders (mathtext included) without error


@pytest.mark.parametrize("number", NUMBERS)
def test_every_axes_label_carries_a_unit(figures, datasets, number):
    fig = _rendered(figures[number])  # tick labels get their text when drawn
    for k, ax in enumerate(fig.axes):
        assert UNIT.search(ax.get_ylabel()), (
            f"Fig {number}, axes {k}: y label {ax.get_ylabel()!r} has no unit in [...]")
        x = ax.get_xlabel()
        if number in CATEGORICAL_X:
            mode = str(datasets[number].mode.values[k]) if number == 14 else None
            sub = datasets[number] if mode is None else datasets[number].sel(mode=mode)
            ticks = [TICK_SYMBOL[t.get_text()] for t in ax.get_xticklabels()]
            assert ticks == [str(p) for p in sub.parameter.values]
            assert x == "parameter varied"
        elif x == "":
            # a shared x axis labelled on the panel below (Fig 10's top row) only
            siblings = [s for s in ax.get_shared_x_axes().get_siblings(ax) if s is not ax]
            assert any(UNIT.search(s.get_xlabel()) for s in siblings), (
                f"Fig {number}, axes {k}: no x label, and none on a shared axis")
            assert not any(t.get_visible() and t.get_text() for t in ax.get_xticklabels())
        else:
            assert UNIT.search(x), f"Fig {number}, axes {k}: x label {x!r} has no unit"


@pytest.mark.parametrize("number", NUMBERS)
def test_panel_letters_in_order(figures, number):
    fig = figures[number]
    got = [_letters(ax) for ax in fig.axes]
    if PANELS[number] == 1:
        assert got == [[]]
    else:
        assert got == [[f"({c})"] for c in "abcdefgh"[: PANELS[number]]]


@pytest.mark.parametrize("number", NUMBERS)
def test_one_heading_naming_the_figure_and_its_parameter_set(figures, datasets, number):
    fig = figures[number]
    headings = [t.get_text() for t in fig.texts if t.get_text().startswith("Fig ")]
    assert len(headings) == 1, headings
    title = fig.get_suptitle()
    assert title == headings[0] and title.startswith(f"Fig {number}:")
    assert f"set {FIGURES[number].parameter_set}" in title
    assert f"set {datasets[number].attrs['parameter_set']}" in title
    assert datasets[number].attrs["title"] in title


# --------------------------------------------------------------------------- Fig 9


def test_fig9_line_is_the_wound_radius_and_marks_t_c_and_t_m(figures, datasets):
    ds, ax = datasets[9], figures[9].axes[0]
    main = [ln for ln in ax.lines if ln.get_label() == "wound radius $a(t)$"]
    assert len(main) == 1
    np.testing.assert_array_equal(main[0].get_xdata(), ds.time.values)
    np.testing.assert_array_equal(main[0].get_ydata(), ds.wound_radius.values)
    for name, key in (("$t_c$", "t_c_day"), ("$t_m$", "t_m_day")):
        lines = [ln for ln in ax.lines if ln.get_label().startswith(name)]
        assert len(lines) == 1, name
        np.testing.assert_array_equal(_floats(lines[0].get_xdata()), [ds.attrs[key]] * 2)
    assert ds.attrs["t_c_day"] == 2.0 and ds.attrs["t_m_day"] == 14.0  # the paper's set
    lo, hi = ax.get_ylim()
    assert lo == 0.0 and hi > float(ds.wound_radius.max())


# --------------------------------------------------------------------------- Fig 10


FIELDS = ("T_rr", "T_tt", "T_zz", "gamma_r", "gamma_theta", "gamma_z")


def test_fig10_each_panel_has_one_line_per_day_holding_the_field(figures, datasets):
    ds, fig = datasets[10], figures[10]
    days = [float(d) for d in ds.time.values]
    assert days == [2.0, 14.0, 25.0]
    for ax, name in zip(fig.axes, FIELDS, strict=True):
        curves = _curves(ax)
        assert [ln.get_label() for ln in curves] == [f"day {d:g}" for d in days], name
        assert len({_dash(ln) for ln in curves}) == len(days), f"{name}: repeated line style"
        for ln, d in zip(curves, days, strict=True):
            _assert_profile(ln, ds.R0.sel(time=d).values, ds[name].sel(time=d).values)


def test_fig10_profiles_are_the_solution_interpolated_between_the_nodes(figures, datasets):
    """Between the nodes the curve is the Chebyshev interpolant of the solver's grid (20
    nodes clustered by eps = 1e-3 mm at the defaults, docs/numerics.md), not a polyline."""
    from morphowound.grid import Grid

    ds, ax = datasets[10], figures[10].axes[0]
    r0 = ds.R0.sel(time=25.0).values
    grid = Grid(r0.size, float(r0[0]), float(r0[-1]), cluster=1e-3)
    np.testing.assert_allclose(grid.R0, r0, rtol=1e-12)
    line = _curves(ax)[2]
    x, y = _floats(line.get_xdata()), _floats(line.get_ydata())
    between = (x > r0[0]) & ~np.isin(x, r0)
    expected = grid.interpolate(ds.T_rr.sel(time=25.0).values, x[between])
    np.testing.assert_allclose(y[between], expected, rtol=0, atol=1e-12)
    chord = np.interp(x[between], r0, ds.T_rr.sel(time=25.0).values)
    assert np.max(np.abs(expected - chord)) > 1e-3  # [MPa]: a polyline would be visibly off


# --------------------------------------------------------------------------- bars


def _fraction_of(label: str) -> float:
    """'-10%' -> -0.1 (the legend label of a set of bars)."""
    return float(label.removesuffix("%")) / 100.0


def _bar_tops(ax) -> dict[tuple[str, float], tuple[float, float]]:
    """{(parameter, fraction): (bottom, top)} read off the bars and the x ticks."""
    ticks = _floats(ax.get_xticks())
    names = [TICK_SYMBOL[t.get_text()] for t in ax.get_xticklabels()]
    out: dict[tuple[str, float], tuple[float, float]] = {}
    for container in ax.containers:
        fr = _fraction_of(container.get_label())
        for rect in container.patches:
            centre = rect.get_x() + 0.5 * rect.get_width()
            k = int(np.argmin(np.abs(ticks - centre)))
            assert abs(ticks[k] - centre) < 0.5, "a bar away from every tick"
            key = (names[k], round(fr, 9))
            assert key not in out, f"two bars for {key}"
            out[key] = (rect.get_y(), rect.get_y() + rect.get_height())
    return out


def _check_bars(ax, sub: xr.Dataset, name: str) -> None:
    """Each bar of ``ax`` tops at ``sub[name]`` for its parameter and fraction, starts at
    the base value, and a dashed line marks the base value."""
    base = float(sub[f"{name}_base"])
    tops = _bar_tops(ax)
    expected = {(str(p), round(float(fr), 9)): float(sub[name].sel(parameter=p, fraction=fr))
                for p in sub.parameter.values for fr in sub.fraction.values}
    assert set(tops) == set(expected)
    for key, value in expected.items():
        bottom, top = tops[key]
        assert bottom == base, key
        if np.isfinite(value):
            assert top == pytest.approx(value, rel=1e-12, abs=1e-14), key
        else:
            assert np.isnan(top), key
    dashed = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    assert len(dashed) == 1
    np.testing.assert_array_equal(_floats(dashed[0].get_ydata()), [base, base])


def test_fig11_bars_hold_the_wound_radius_of_each_change(figures, datasets):
    ds = datasets[11]
    assert [str(p) for p in ds.parameter.values] == ["k", "mu"]  # the quick set
    _check_bars(figures[11].axes[0], ds, "wound_radius")


def test_fig12_bars_hold_the_net_volume_change_of_each_change(figures, datasets):
    ds = datasets[12]
    _check_bars(figures[12].axes[0], ds, "net_volume_change")
    # the zero line is drawn too, apart from the dashed base line
    zero = [ln for ln in figures[12].axes[0].lines
            if ln.get_linestyle() == "-" and np.all(_floats(ln.get_ydata()) == 0.0)]
    assert len(zero) == 1


def test_fig14_has_one_panel_per_mode_with_its_own_bars(figures, datasets):
    ds, fig = datasets[14], figures[14]
    modes = [str(m) for m in ds.mode.values]
    assert modes == ["paper", "equilibrium"] and len(fig.axes) == 2
    for ax, mode in zip(fig.axes, modes, strict=True):
        assert repr(mode) in ax.get_title()
        _check_bars(ax, ds.sel(mode=mode), "steady_state_time")


def _hand_made_fig14() -> xr.Dataset:
    """Three parameters, two modes with different bases, one run that never reached steady
    state (NaN)."""
    params, fractions = ["k", "m", "mu"], [-0.1, 0.1]
    values = np.array([[[130.0, 140.0], [150.0, 120.0], [145.0, 125.0]],
                       [[170.0, 181.0], [190.0, np.nan], [188.0, 160.0]]])
    ds = xr.Dataset(coords={"mode": ("mode", ["paper", "equilibrium"]),
                            "parameter": ("parameter", params),
                            "fraction": ("fraction", fractions)})
    ds["steady_state_time"] = (("mode", "parameter", "fraction"), values)
    ds["steady_state_time_base"] = ("mode", [135.0, 175.0])
    ds.attrs.update(figure="Bowden2016 Fig 14", title="hand-made", parameter_set="test",
                    steady_state_threshold_per_day=2e-4)
    return ds


def test_fig14_hand_made_bars_map_every_parameter_fraction_and_mode():
    ds = _hand_made_fig14()
    fig = hp.plot_remodelling_time_sensitivity(ds)
    for ax, mode in zip(fig.axes, ["paper", "equilibrium"], strict=True):
        _check_bars(ax, ds.sel(mode=mode), "steady_state_time")
    # the NaN run is marked "failed" at its bar, the others carry their value
    texts = [t.get_text() for t in fig.axes[1].texts]
    assert texts.count("failed") == 1
    assert "failed" not in [t.get_text() for t in fig.axes[0].texts]
    lo, hi = fig.axes[1].get_ylim()
    assert lo < 160.0 and hi > 190.0  # every finite bar inside the axes


# --------------------------------------------------------------------------- Fig 13


def test_fig13_panel_f_holds_the_mean_growth_against_time(figures, datasets):
    ds, ax = datasets[13], figures[13].axes[5]
    by_label = {ln.get_label(): ln for ln in _curves(ax)}
    expected = {r"$\gamma_r$": "mean_gamma_r", r"$\gamma_\theta$": "mean_gamma_theta",
                r"$\gamma_z$": "mean_gamma_z"}
    marks = {f"halt, day {ds.attrs['halt_day']:g}",
             f"steady state, day {ds.attrs['steady_state_time_day']:.0f}"}
    assert set(by_label) == set(expected) | marks
    for label, name in expected.items():
        np.testing.assert_array_equal(by_label[label].get_xdata(), ds.time.values)
        np.testing.assert_array_equal(by_label[label].get_ydata(), ds[name].values)
    assert len({_dash(by_label[label]) for label in expected}) == 3
    # the halt and the steady state marked by vertical lines, named in the legend
    verticals = sorted(float(by_label[label].get_xdata()[0]) for label in marks)
    assert verticals == pytest.approx(sorted([ds.attrs["halt_day"],
                                              ds.attrs["steady_state_time_day"]]))


# --------------------------------------------------------------------------- Fig 15


def test_fig15_panels_hold_each_case_and_panel_c_the_recoil_after_the_cut(figures, datasets):
    ds, fig = datasets[15], figures[15]
    cases = [str(c) for c in ds.case.values]
    t, cut = ds.time.values, float(ds.attrs["cut_time_day"])
    for ax, case in zip(fig.axes[:2], cases, strict=True):  # (a), (b): a(t) of the case
        assert ax.get_title() == case
        np.testing.assert_array_equal(ax.lines[0].get_ydata(),
                                      ds.wound_radius.sel(case=case).values)
    curves = _curves(fig.axes[2])
    assert len(curves) == len(cases)
    assert len({_dash(ln) for ln in curves}) == len(cases)
    after = t > cut
    for ln, case in zip(curves, cases, strict=True):
        assert ln.get_label().startswith(case)
        x, y = _floats(ln.get_xdata()), _floats(ln.get_ydata())
        np.testing.assert_allclose(x, t[after] - cut, rtol=0, atol=1e-12)
        assert x.min() > 0  # a log axis: the cut itself is not drawn
        a = ds.wound_radius.sel(case=case).values[after]
        np.testing.assert_allclose(y + float(ds.radius_after_cut.sel(case=case)), a,
                                   rtol=1e-13)
        # the curve passes through the recoil the dataset quotes at 0.1 day, 1 day, ...
        for dt in ds.after_cut.values:
            i = int(np.argmin(np.abs(x - dt)))
            assert abs(x[i] - dt) < 1e-9, f"no point {dt:g} day after the cut"
            assert y[i] == pytest.approx(float(ds.recoil.sel(case=case, after_cut=dt)),
                                         rel=1e-12, abs=1e-14)


# --------------------------------------------------------------------------- Fig 16


def _load_of(label: str) -> float:
    m = re.match(r"\$N_z\$ = ([+-]?\d+(?:\.\d+)?) N", label)
    assert m, label
    return float(m.group(1))


def test_fig16_three_panels_one_line_per_load(figures, datasets):
    ds, fig = datasets[16], figures[16]
    loads = sorted(float(x) for x in ds.N_z.values)
    assert loads == [-10.0, 0.0, 10.0]
    assert len(fig.axes) == 3
    for ax, name in zip(fig.axes, ("wound_radius", "tissue_volume", "thickness"), strict=True):
        curves = _curves(ax)
        assert sorted(_load_of(ln.get_label()) for ln in curves) == loads, name
        assert len({_dash(ln) for ln in curves}) == len(loads), f"{name}: repeated style"
        for ln in curves:
            n_z = _load_of(ln.get_label())
            np.testing.assert_array_equal(ln.get_xdata(), ds.time.values)
            np.testing.assert_array_equal(ln.get_ydata(), ds[name].sel(N_z=n_z).values)
        (window,) = ax.patches  # the treatment window, shaded
        assert window.get_x() == ds.attrs["treatment_start_day"]
        assert window.get_x() + window.get_width() == ds.attrs["treatment_end_day"]


# --------------------------------------------------------------------------- saved runs


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory) -> xr.Dataset:
    """A run written and read back as `morphowound plot RUN.nc` reads it; t_c and t_m are
    not the paper's, so the marks must come from the run's own parameters."""
    res = mw.simulate(mw.parameters(t_c=3.0, t_m=12.0), times=np.arange(0.0, 25.01, 0.5))
    path = tmp_path_factory.mktemp("run") / "run.nc"
    res.to_netcdf(path)
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def test_plot_healing_curve_draws_a_saved_run(saved_run):
    fig = hp.plot_healing_curve(saved_run)
    ax = fig.axes[0]
    main = [ln for ln in ax.lines if ln.get_label() == "wound radius $a(t)$"]
    np.testing.assert_array_equal(main[0].get_xdata(), saved_run.time.values)
    np.testing.assert_array_equal(main[0].get_ydata(), saved_run.wound_radius.values)
    marks = {ln.get_label()[:5]: float(ln.get_xdata()[0]) for ln in _curves(ax)[1:]}
    assert marks == {"$t_c$": 3.0, "$t_m$": 12.0}
    assert saved_run.attrs["parameter_set"] in ax.get_title()
    assert UNIT.search(ax.get_xlabel()) and UNIT.search(ax.get_ylabel())
    _rendered(fig)


def test_plot_fields_draws_a_saved_run_at_days_2_14_25_or_at_given_times(saved_run):
    for times, days in ((None, [2.0, 14.0, 25.0]), ([5.0, 20.0], [5.0, 20.0])):
        fig = hp.plot_fields(saved_run) if times is None else hp.plot_fields(saved_run, times)
        assert len(fig.axes) == 6
        assert saved_run.attrs["parameter_set"] in fig.get_suptitle()
        for ax, name in zip(fig.axes, FIELDS, strict=True):
            curves = _curves(ax)
            assert [ln.get_label() for ln in curves] == [f"day {d:g}" for d in days]
            for ln, d in zip(curves, days, strict=True):
                _assert_profile(ln, saved_run.R0.sel(time=d).values,
                                saved_run[name].sel(time=d).values)


def test_plot_fields_of_a_run_with_few_outputs_draws_each_output_time():
    ds = mw.simulate(mw.parameters(), until=7.0, times=[1.0, 3.0, 7.0]).to_xarray()
    fig = hp.plot_fields(ds)
    for ax, name in zip(fig.axes, FIELDS, strict=True):
        curves = _curves(ax)
        assert [ln.get_label() for ln in curves] == ["day 1", "day 3", "day 7"]
        for ln, i in zip(curves, range(3), strict=True):
            _assert_profile(ln, ds.R0.values[i], ds[name].values[i])


# --------------------------------------------------------------------------- datasets


@pytest.fixture(scope="module")
def all_datasets(datasets) -> dict[int, xr.Dataset]:
    return {n: datasets[n] if n in datasets else figure_data(n, quick=True) for n in FIGURES}


@pytest.mark.parametrize("number", sorted(FIGURES))
def test_every_quick_dataset_is_labelled_and_round_trips_through_netcdf(
        all_datasets, number, tmp_path):
    ds = all_datasets[number]
    assert ds.data_vars
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert isinstance(var.attrs.get("units"), str) and var.attrs["units"], (
            f"Fig {number}: {name} has no units")
        assert isinstance(var.attrs.get("long_name"), str) and var.attrs["long_name"], (
            f"Fig {number}: {name} has no long_name")
    assert ds.attrs["figure"] == f"Bowden2016 Fig {number}"
    path = tmp_path / f"fig{number}.nc"
    ds.to_netcdf(path, engine="h5netcdf")
    with xr.open_dataset(path, engine="h5netcdf") as back:
        xr.testing.assert_identical(back.load(), ds)


# --------------------------------------------------------------------------- registry


def test_registry_covers_exactly_figures_3_to_16():
    assert sorted(FIGURES) == list(range(3, 17))
    assert all(spec.number == n for n, spec in FIGURES.items())
    assert all(spec.caption and spec.parameter_set for spec in FIGURES.values())


@pytest.mark.parametrize("number", [2, 17])
def test_make_figure_refuses_numbers_outside_3_to_16(number):
    valid = ", ".join(str(n) for n in range(3, 17))
    with pytest.raises(mw.ParameterError, match=f"{number}.*valid: {valid}$"):
        make_figure(number)


def test_make_all_writes_images_data_and_an_index(tmp_path, datasets):
    calls = []
    written = make_all(tmp_path, numbers=[9, 16], quick=True,
                       progress=lambda *a: calls.append(a))
    names = ["fig09.png", "fig09.nc", "fig16.png", "fig16.nc", "index.md"]
    assert [p.name for p in written] == names
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)
    assert calls == [(1, 2, 9), (2, 2, 16)]
    for n in (9, 16):
        assert (tmp_path / f"fig{n:02d}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        with xr.open_dataset(tmp_path / f"fig{n:02d}.nc", engine="h5netcdf") as back:
            xr.testing.assert_allclose(back.load(), datasets[n], rtol=1e-12)
    text = (tmp_path / "index.md").read_text()
    sections = dict(s.split("\n", 1) for s in text.split("## Fig ")[1:])
    assert sorted(sections) == ["16", "9"]
    for n, pset in ((9, "bowden2016_equal_rates"), (16, "bowden2016, axial = free")):
        body = sections[str(n)]
        assert FIGURES[n].caption in body
        assert f"parameter set: `{pset}`" in body
        assert f"`morphowound figure {n} --out fig{n:02d}.png`" in body
        assert f"(fig{n:02d}.png)" in body and f"(fig{n:02d}.nc)" in body


def test_make_all_refuses_a_bad_format_or_figure_before_writing(tmp_path):
    out = tmp_path / "never"
    with pytest.raises(mw.ParameterError, match=r"'xyz'.*png, pdf, svg"):
        make_all(out, fmt="xyz", numbers=[9], quick=True)
    with pytest.raises(mw.ParameterError, match="17"):
        make_all(out, numbers=[9, 17], quick=True)
    assert not out.exists()


def test_refusals_of_the_healing_analyses_and_plots():
    from morphowound.analyses import healing as an
    from morphowound.figures.healing import plot_fields

    with pytest.raises(mw.ParameterError, match="t_c"):
        an.healing_curve(until=1.5, output_step=0.5)
    run = mw.simulate(mw.parameters(), times=[2.0, 14.0, 25.0]).to_xarray()
    with pytest.raises(mw.ParameterError, match=r"\[0, 25\]|\[2, 25\]"):
        plot_fields(run, [30.0])
    fig = plot_fields(run, [2.0, 2.1, 25.0])  # 2.1 is the output at day 2 again: drawn once
    assert len(fig.axes[0].lines) == 2 + 1  # two days and the zero line
