"""The explorer's plots (Bokeh), shared by the app and the HTML report.

:class:`Views` builds the figures once; :meth:`Views.show` puts a run into them and
:meth:`Views.set_pins` overlays pinned runs. The time slider of the field profiles
works in the browser alone (a ``CustomJS`` over every output time), so the same
views work on the server and in a standalone HTML file. Colours and line styles
are those of :mod:`morphowound.figures.style` (line style first, colour second).
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from bokeh.core.properties import value
from bokeh.layouts import column, group_tools
from bokeh.models import (
    ColumnDataSource,
    CustomJS,
    GridPlot,
    HoverTool,
    LinearAxis,
    Range1d,
    Toolbar,
)
from bokeh.models.annotations import Legend, LegendItem, Span
from bokeh.models.renderers import GlyphRenderer
from bokeh.models.widgets import Div, Slider
from bokeh.plotting import figure

from ..figures.style import COLORS, LINESTYLES
from .core import GROWTH, STRESSES, RunData, closed_percent, end_value_text

__all__ = ["MAX_PINS", "Views", "bokeh_dash", "reference_table"]

#: Pinned runs drawn at once (each gets the next colour and line style of the style).
MAX_PINS = len(COLORS) - 1

_FIELD_LABELS = {"T_rr": "T_rr", "T_tt": "T_θθ", "T_zz": "T_zz",
                 "gamma_r": "γ_r", "gamma_theta": "γ_θ", "gamma_z": "γ_z"}
_MPL_DASH = {"-": "solid", "--": "dashed", "-.": "dashdot", ":": "dotted"}


def bokeh_dash(style: Any) -> Any:
    """A matplotlib line style of :data:`~morphowound.figures.style.LINESTYLES` for Bokeh."""
    if isinstance(style, str):
        return _MPL_DASH.get(style, "solid")
    _offset, pattern = style
    return [int(2 * x) for x in pattern]


def _pin_style(k: int) -> tuple[str, Any]:
    return COLORS[1 + k % MAX_PINS], bokeh_dash(LINESTYLES[1 + k % (len(LINESTYLES) - 1)])


_TOOLS = "pan,box_zoom,wheel_zoom,reset,save"


def _figure(title: str, x_label: str, y_label: str, **kw: Any) -> Any:
    fig: Any = figure(title=title, x_axis_label=x_label, y_axis_label=y_label, tools=_TOOLS,
                 height=kw.pop("height", 250), sizing_mode="stretch_width",
                 min_width=320, **kw)
    fig.toolbar.logo = None
    fig.title.text_font_size = "12px"
    fig.xaxis.axis_label_text_font_style = "normal"
    fig.yaxis.axis_label_text_font_style = "normal"
    return fig


def _series_columns(data: RunData | None) -> dict[str, Any]:
    if data is None or not data.times.size:
        return {"time": [], "a": [], "closed": [], "l": [], "V": []}
    return {"time": data.times, "a": data.series["wound_radius"],
            "closed": closed_percent(data), "l": data.series["thickness"],
            "V": data.series["tissue_volume"]}


def _field_columns(data: RunData | None, i: int | None = None) -> dict[str, Any]:
    """Every field of every output time, flattened (time-major), or those of output ``i``."""
    names = ("R0", *STRESSES, *GROWTH)
    if data is None or not data.times.size:
        return {k: [] for k in names}
    if i is None:
        return {k: np.ascontiguousarray(data.fields[k]).ravel() for k in names}
    return {k: np.asarray(data.fields[k][i]) for k in names}


# In the browser: the slider picks the output nearest its value and slices the fields.
_SLIDER_JS = """
const t = run.data.time;
if (t.length == 0) { return; }
let i = 0, best = Infinity;
for (let k = 0; k < t.length; k++) {
  const d = Math.abs(t[k] - slider.value);
  if (d < best) { best = d; i = k; }
}
const n = Math.round(all.data.R0.length / t.length);
const out = {};
for (const name of Object.keys(all.data)) {
  out[name] = Array.from(all.data[name].slice(i * n, (i + 1) * n));
}
now.data = out;
const when = "t = " + Number(t[i].toPrecision(6)) + " day";
stress.title.text = "stresses at " + when;
growth.title.text = "growth at " + when;
"""

# The whole grid of plots as one PNG, drawn in the browser (BokehJS's own export).
PNG_JS = """
const view = Bokeh.index.find_one(grid);
if (view == null) { return; }
view.export("png").to_blob().then((blob) => {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
});
"""


class Views:
    """The figures of one run and its pinned comparisons.

    ``grid`` (all plots, one toolbar), ``slider`` (time of the field profiles),
    ``reference`` (a table of the reference state) and ``layout`` (all of it).
    """

    def __init__(self) -> None:
        self.run = ColumnDataSource(_series_columns(None), name="run")
        self.all_fields = ColumnDataSource(_field_columns(None), name="fields_all")
        self.fields = ColumnDataSource(_field_columns(None), name="fields_now")
        self.pins = [ColumnDataSource(_series_columns(None), name=f"pin{k}")
                     for k in range(MAX_PINS)]

        r = self.radius = _figure("wound radius and area closed", "time [day]",
                                  "wound radius a [mm]", height=290)
        r.y_range = Range1d(start=0.0, end=5.0)
        self.closed_range = Range1d(start=-25.0, end=100.0)
        r.extra_y_ranges = {"closed": self.closed_range}
        r.add_layout(LinearAxis(y_range_name="closed", axis_label="area closed [%]",
                                axis_label_text_font_style="normal"), "right")
        self.t_c = Span(location=2.0, dimension="height", line_color="#8c8c8c",
                        line_dash="dashed", line_width=1)
        self.t_m = Span(location=14.0, dimension="height", line_color="#8c8c8c",
                        line_dash="dashdot", line_width=1)
        r.add_layout(self.t_c)
        r.add_layout(self.t_m)
        main = r.line("time", "a", source=self.run, color=COLORS[0], line_width=2,
                      line_dash=bokeh_dash(LINESTYLES[0]))
        closed = r.line("time", "closed", source=self.run, y_range_name="closed",
                        color=COLORS[5], line_width=1.5, line_dash=bokeh_dash(LINESTYLES[3]))
        self.pin_radius = [r.line("time", "a", source=s, color=c, line_dash=d, line_width=1.8)
                           for s, (c, d) in zip(self.pins, map(_pin_style, range(MAX_PINS)),
                                                strict=True)]
        r.add_tools(HoverTool(renderers=[main], tooltips=[
            ("t", "@time{0.[00]} day"), ("a", "@a{0.0000} mm"), ("closed", "@closed{0.0} %")]))
        self._main_item = LegendItem(label=value("current run"), renderers=[main])
        self._closed_item = LegendItem(label=value("area closed [%] (right axis)"),
                                       renderers=[closed])
        self.legend = Legend(items=[self._main_item, self._closed_item],
                             location="top_right", click_policy="hide",
                             label_text_font_size="11px", background_fill_alpha=0.7)
        r.add_layout(self.legend)

        self.thickness = _figure("dermal thickness", "time [day]", "thickness l [mm]",
                                 x_range=r.x_range)
        self.volume = _figure("tissue volume", "time [day]", "tissue volume V [mm³]",
                              x_range=r.x_range)
        for fig, col in ((self.thickness, "l"), (self.volume, "V")):
            fig.line("time", col, source=self.run, color=COLORS[0], line_width=2)
            for s, (c, d) in zip(self.pins, map(_pin_style, range(MAX_PINS)), strict=True):
                fig.line("time", col, source=s, color=c, line_dash=d, line_width=1.8)

        self.stress = _figure("stresses", "reference radius R0 [mm]", "stress [MPa]",
                              x_axis_type="log")
        self.growth = _figure("growth", "reference radius R0 [mm]", "growth stretch [-]",
                              x_axis_type="log")
        for fig, names in ((self.stress, STRESSES), (self.growth, GROWTH)):
            items = []
            for k, name in enumerate(names):
                line = fig.line("R0", name, source=self.fields, color=COLORS[k], line_width=2,
                                line_dash=bokeh_dash(LINESTYLES[k]))
                items.append(LegendItem(label=value(_FIELD_LABELS[name]), renderers=[line]))
            fig.add_layout(Legend(items=items, location="top_right", click_policy="hide",
                                  label_text_font_size="11px", background_fill_alpha=0.7))

        self.slider = Slider(start=0.0, end=25.0, value=25.0, step=0.25,
                             title="time of the stress and growth profiles [day]",
                             sizing_mode="stretch_width", name="field-time",
                             css_classes=["mw-field-time"])
        self.slider.js_on_change("value", CustomJS(
            args=dict(run=self.run, all=self.all_fields, now=self.fields, slider=self.slider,
                      stress=self.stress, growth=self.growth), code=_SLIDER_JS))

        figures = (self.radius, self.thickness, self.volume, self.stress, self.growth)
        tools = group_tools([t for fig in figures for t in fig.toolbar.tools])
        for fig in figures:
            fig.toolbar_location = None
        self.grid = GridPlot(children=[
            (self.radius, 0, 0, 1, 2),
            (self.thickness, 1, 0, 1, 1), (self.volume, 1, 1, 1, 1),
            (self.stress, 2, 0, 1, 1), (self.growth, 2, 1, 1, 1),
        ], toolbar=Toolbar(tools=tools, logo=None), toolbar_location="right",
            sizing_mode="stretch_width", name="plots")
        self.reference = Div(text=reference_table(None), name="reference",
                             css_classes=["mw-reference"])
        self.layout = column(self.grid, self.slider, sizing_mode="stretch_width")

    # -- content ----------------------------------------------------------------------
    def show(self, data: RunData, field_time: float | None = None) -> None:
        """Draw ``data`` (the fields at ``field_time`` [day], default the end)."""
        t = data.times
        self.run.data = _series_columns(data)
        a = data.series["wound_radius"]
        tops = [float(np.max(v[np.isfinite(v)])) for v in
                [np.asarray(a, dtype=float)] + [np.asarray(s.data["a"], dtype=float)
                                                for s in self.pins]
                if np.isfinite(v).any()]
        top = max(tops) if tops and a.size else 5.0
        self.radius.y_range.start, self.radius.y_range.end = 0.0, 1.15 * top
        closed = closed_percent(data) if a.size else np.zeros(0)
        finite = closed[np.isfinite(closed)]
        low = float(finite.min()) if finite.size else 0.0  # NaN-free (a checked run has some)
        self.closed_range.start = min(0.0, 5.0 * math.floor(low / 5.0))
        self.t_c.location = float(data.values.get("t_c", math.nan))
        self.t_m.location = float(data.values.get("t_m", math.nan))
        self.t_c.visible = bool(t.size and t[0] <= self.t_c.location <= t[-1])
        self.t_m.visible = bool(t.size and t[0] <= self.t_m.location <= t[-1])
        self._main_item.label = value(f"current run: {end_value_text(data)}")
        self.all_fields.data = _field_columns(data)
        end = float(t[-1]) if t.size else 1.0
        start = float(t[0]) if t.size else 0.0
        when = end if field_time is None else min(max(float(field_time), start), end)
        i = data.index_at(when) if t.size else 0
        self.fields.data = _field_columns(data, i)
        label = f"t = {float(t[i]):.6g} day" if t.size else "no output"
        self.stress.title.text = f"stresses at {label}"
        self.growth.title.text = f"growth at {label}"
        step = float(np.median(np.diff(t))) if t.size > 1 else 1.0
        self.slider.update(start=start, end=max(end, start + step), step=step,
                           value=float(t[i]) if t.size else end)
        self.reference.text = reference_table(data)

    def set_pins(self, pins: Sequence[tuple[str, RunData]]) -> None:
        """Overlay the pinned runs ``(label, data)`` (the last :data:`MAX_PINS`)."""
        pins = list(pins)[-MAX_PINS:]
        items = [self._main_item, self._closed_item]
        for k, source in enumerate(self.pins):
            if k < len(pins):
                label, data = pins[k]
                source.data = _series_columns(data)
                items.append(LegendItem(label=value(f"{label}: {end_value_text(data)}"),
                                        renderers=[self.pin_radius[k]]))
            else:
                source.data = _series_columns(None)
        self.legend.items = items

    @property
    def pin_renderers(self) -> list[GlyphRenderer]:
        return list(self.pin_radius)


_REFERENCE_ROWS = (
    ("B0", "stress-free outer radius (S0)", "mm"),
    ("A0", "stress-free wound radius (S0)", "mm"),
    ("L0", "stress-free thickness (S0)", "mm"),
    ("lambda_1", "λ1: axial stretch, intact (S1)", "-"),
    ("lambda_2", "λ2: axial stretch, recoiled (S2)", "-"),
    ("a_R", "recoiled wound radius (S2)", "mm"),
    ("b_R", "recoiled outer radius (S2)", "mm"),
    ("T_res", "residual tension of the intact skin", "MPa"),
)


def reference_table(data: RunData | None, caption: bool = True) -> str:
    """The reference state (Secs 2.3-2.5) as an HTML table."""
    rows = []
    for key, text, unit in _REFERENCE_ROWS:
        v = (data.reference.get(key) if data is not None else None)
        shown = f"{float(v):.6g}" if v is not None else "-"
        rows.append(f"<tr><th>{html.escape(key)}</th><td class='num'>{shown}</td>"
                    f"<td>{html.escape(unit)}</td><td>{html.escape(text)}</td></tr>")
    head = "<caption>reference state</caption>" if caption else ""
    return "<table class='mw-table'>" + head + "".join(rows) + "</table>"
