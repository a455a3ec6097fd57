"""``morphowound report RUN.nc --out report.html``: one self-contained HTML file.

The report holds the run's interactive plots (the views of the explorer, BokehJS
inlined), its parameters, protocol, solver statistics, provenance and the
citation. It loads nothing: no script, stylesheet, font or image comes from
anywhere but the file, so it reads offline and can be sent by e-mail.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import html
import json
import math
import os
from pathlib import Path
from typing import Any

from .._io import atomic_write
from ..citation import paper_bibtex, paper_text
from ..parameters import OPTIONS, PARAMETERS
from .core import (
    PROTOCOL_FILE,
    RunData,
    closed_percent,
    end_value_text,
    heal_command,
    protocol_toml,
)

__all__ = ["BIBTEX", "CITATION", "report_html", "write_report"]

#: The paper's citation, as text and as BibTeX (from the one source, morphowound.citation).
CITATION = paper_text()
BIBTEX = paper_bibtex()

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; font-size: 14px;
       margin: 16px auto; max-width: 1200px; padding: 0 12px; color: #111; }
h1 { font-size: 22px; margin: 0 0 4px 0; } h2 { font-size: 17px; margin: 22px 0 6px 0;
     border-bottom: 1px solid #ccc; }
.end { font-size: 22px; font-weight: 700; font-variant-numeric: tabular-nums; }
.muted { color: #555; } .warn { color: #8a5300; } .bad { color: #b00020; }
table { border-collapse: collapse; font-size: 13px; }
th, td { text-align: left; padding: 2px 10px 2px 0; vertical-align: top; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.changed td, tr.changed th { background: #fff3cd; }
pre { background: #f4f4f4; padding: 8px; white-space: pre-wrap; word-break: break-all;
      font-size: 12.5px; }
.cols { display: flex; gap: 32px; flex-wrap: wrap; }
@media print { .bk-root { break-inside: avoid; } }
"""

_TEMPLATE = """{% extends base %}
{% from macros import embed %}
{% block title %}{{ page_title }}{% endblock %}
{% block preamble %}<meta name="viewport" content="width=device-width, initial-scale=1">
{% endblock %}
{% block contents %}
<style>{{ css }}</style>
{{ header }}
<h2>Plots</h2>
<p class="muted">Drag to pan, scroll to zoom (toolbar at the right), click a legend entry
to hide a curve; the slider chooses the time of the stress and growth profiles.</p>
{{ embed(roots.plots) }}
{{ body }}
{% endblock %}
"""


def _e(x: Any) -> str:
    return html.escape(str(x))


def _num(x: Any) -> str:
    try:
        v = float(x)
    except (TypeError, ValueError):
        return _e(x)
    return f"{v:.6g}" if math.isfinite(v) else _e(v)


def _parameters_table(data: RunData) -> str:
    rows = ["<tr><th>symbol</th><th>name</th><th>value</th><th>unit</th><th>default</th>"
            "<th>description</th></tr>"]
    for p in PARAMETERS:
        v = data.values.get(p.symbol)
        changed = " class='changed'" if v is not None and float(v) != p.default else ""
        rows.append(f"<tr{changed}><th>{_e(p.symbol)}</th><td>{_e(p.name)}</td>"
                    f"<td class='num'>{_num(v) if v is not None else '-'}</td>"
                    f"<td>{_e(p.unit)}</td><td class='num'>{_num(p.default)}</td>"
                    f"<td>{_e(p.description)}</td></tr>")
    for o in OPTIONS:
        v = data.options.get(o.name, "-")
        changed = " class='changed'" if v != o.default else ""
        rows.append(f"<tr{changed}><th>{_e(o.name)}</th><td>option</td><td>{_e(v)}</td>"
                    f"<td></td><td>{_e(o.default)}</td><td>{_e(o.description)}</td></tr>")
    return "<table id='parameters'>" + "".join(rows) + "</table>"


def _describe(step: dict[str, Any]) -> str:
    kind = step.get("type")
    if kind == "load":
        window = f"[{_num(step.get('start', 0))}, {_num(step.get('end', math.inf))}) day"
        if step.get("kind", "load") == "load":
            return f"axial load N_z = {_num(step.get('value', 0))} N on {window}"
        return f"axial condition {_e(step.get('kind'))} on {window}"
    if kind == "cut":
        reheal = step.get("reheal")
        after = ("as the option rewound says" if reheal is None else
                 "contraction restarts (reheal)" if reheal else "contraction stays off")
        return (f"cut to current radius {_num(step.get('radius'))} mm at day "
                f"{_num(step.get('time'))}; {after}")
    if kind == "halt":
        return (f"halt the edges and λ at day {_num(step.get('time'))}; remodelling mode "
                f"{_e(step.get('mode') or 'option remodel')}")
    if kind == "change":
        values = ", ".join(f"{_e(k)} = {_num(v)}" for k, v in step.get("values", {}).items())
        return f"from day {_num(step.get('time'))}: {values}"
    return _e(json.dumps(step))


def _cell(v: Any) -> str:
    if isinstance(v, (list, dict)):  # e.g. the history of the adaptive resolution
        n = len(v)
        return (f"<details><summary>{n} entr{'y' if n == 1 else 'ies'}</summary><pre>"
                f"{_e(json.dumps(v, indent=1))}</pre></details>")
    return _num(v)


def _dict_table(items: dict[str, Any], table_id: str) -> str:
    rows = "".join(f"<tr><th>{_e(k)}</th><td class='num'>{_cell(v)}</td></tr>"
                   for k, v in items.items())
    return f"<table id='{table_id}'>{rows}</table>"


def _body(data: RunData, source: str | None, digest: str | None) -> tuple[str, str]:
    closed = float(closed_percent(data)[-1]) if data.times.size else math.nan
    state = {"success": "", "closed": "warn"}.get(data.status, "bad")
    header = (f"<h1>morphowound run report{(': ' + _e(Path(source).name)) if source else ''}"
              f"</h1><div><span class='end' id='end-value'>{_e(end_value_text(data))}</span>"
              f" &nbsp; <span class='end muted'>{closed:.1f} % closed</span></div>"
              f"<div class='{state}'>status {_e(data.status)}: {_e(data.message)}</div>")
    if data.warnings:
        header += "".join(f"<div class='warn'>warning: {_e(w)}</div>" for w in data.warnings)
    steps = data.protocol.get("step", [])
    described = ("<ol>" + "".join(f"<li>{_describe(s)}</li>" for s in steps) + "</ol>"
                 if steps else "<p>No experiments: healing only.</p>")
    try:
        prepared = data.prepared()
        command = heal_command(prepared, out="run.nc")
        toml = protocol_toml(prepared)
    except Exception as exc:  # a file written by another version: say so, keep the rest
        command = f"(not reconstructed: {exc})"
        toml = json.dumps(data.protocol, indent=2)
    solver = {k: v for k, v in data.solver.items() if k != "grids"}
    grids = data.solver.get("grids", [])
    if grids:
        solver["grids"] = ", ".join(f"{g.get('nodes')} nodes (outputs {g['rows'][0]}-"
                                    f"{g['rows'][1] - 1})" for g in grids)
    provenance = {**data.provenance}
    if source:
        provenance["file"] = str(source)
    if digest:
        provenance["sha256 of the file"] = digest
    provenance["parameter set"] = data.parameter_set
    provenance["end time [day]"] = _num(data.until)
    provenance["output times"] = str(data.times.size)
    from .._version import __version__

    provenance["report written by"] = (
        f"morphowound {__version__} on {_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC')}")
    prov = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in provenance.items())
    note = (f"With the protocol above saved as <code>{PROTOCOL_FILE}</code>, this command "
            "reproduces the run:" if "--protocol" in command else
            "This command reproduces the run (the protocol above is in its options):")
    body = f"""
<div class="cols">
<div><h2>Reference state</h2>{_reference(data)}</div>
<div><h2>Solver statistics</h2>{_dict_table(data.stats, "solver-stats")}
<h2>Solver settings</h2>{_dict_table(solver, "solver-settings")}</div>
</div>
<h2>Parameters and options</h2>
<p class="muted">Units: mm, MPa, day, N. Highlighted: different from the default.</p>
{_parameters_table(data)}
<h2>Protocol</h2>{described}
<pre id="protocol-toml">{_e(toml)}</pre>
<h2>Reproduce</h2>
<p>{note}</p>
<pre id="heal-command">{_e(command)}</pre>
<h2>Provenance</h2><table id="provenance">{prov}</table>
<h2>Citation</h2><p id="citation">{_e(CITATION)}</p><pre>{_e(BIBTEX)}</pre>
"""
    return header, body


def _reference(data: RunData) -> str:
    from .views import reference_table

    return reference_table(data, caption=False)


def report_html(data: RunData, *, source: str | None = None, digest: str | None = None
                ) -> str:
    """The report of ``data`` as one HTML document (BokehJS inlined)."""
    from bokeh.embed import file_html
    from bokeh.resources import INLINE
    from jinja2 import Template

    from .views import Views

    views = Views()
    views.show(data)
    views.layout.name = "plots"
    header, body = _body(data, source, digest)
    title = f"morphowound report: {Path(source).name}" if source else "morphowound report"
    return file_html(views.layout, resources=INLINE, title=title,
                     template=Template(_TEMPLATE),
                     template_variables={"page_title": title, "css": _CSS,
                                         "header": header, "body": body})


def write_report(run: str | os.PathLike[str], out: str | os.PathLike[str]) -> Path:
    """Write the report of the saved run ``run`` (NetCDF) to ``out`` (HTML), atomically.

    Raises :class:`~morphowound.ParameterError` when ``run`` is not a saved run
    (:func:`morphowound.result.read_result_dataset`).
    """
    from ..result import read_result_dataset

    ds = read_result_dataset(run)
    data = RunData.from_dataset(ds)
    digest = hashlib.sha256(Path(run).read_bytes()).hexdigest()
    text = report_html(data, source=str(run), digest=digest)

    def write(tmp: str) -> None:
        Path(tmp).write_text(text, encoding="utf-8")

    return atomic_write(out, write)
