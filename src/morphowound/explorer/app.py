"""``morphowound explore``: a local Bokeh server app to try parameters and experiments.

Importing this module starts nothing: :class:`Explorer` builds the app of one
browser session into a Bokeh document, :func:`make_server` and :func:`serve` run
a server on 127.0.0.1. BokehJS and every stylesheet come from the installed
``bokeh`` package through that server (resources ``server``): the app needs no
internet. The logic behind the controls is in :mod:`morphowound.explorer.core`.

A run goes to a worker thread (:class:`~morphowound.explorer.core.Runner`); the
next control change cancels it, a long one shows its progress and a Cancel button.
"""

from __future__ import annotations

import html
import os
import secrets
import socket
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from bokeh.document import Document
from bokeh.layouts import column, row
from bokeh.models import CustomJS, InlineStyleSheet
from bokeh.models.ui import UIElement
from bokeh.models.widgets import Button, Checkbox, Div, Select, TextInput
from tornado.web import RequestHandler

from ..parameters import DEFAULT_SET, available_parameter_sets
from ..result import Status
from .core import (
    DEFAULT_CUT,
    DEFAULT_HALT,
    DEFAULT_LOAD,
    DEFAULT_UNTIL,
    PROTOCOL_FILE,
    RUN_FILE,
    Control,
    Outcome,
    Prepared,
    RunData,
    Runner,
    Settings,
    closed_percent,
    controls,
    end_value_text,
    heal_command,
    prepare,
    protocol_toml,
    run_label,
    settings_for_set,
)
from .views import PNG_JS, Views

__all__ = ["COMMAND_FILE", "PNG_FILE", "Explorer", "make_server", "serve"]

COMMAND_FILE = "morphowound-run.sh"
PNG_FILE = "morphowound-view.png"
NUMBER = "number"  # the entry of an option's menu that means "the value typed beside"
DELAY_ENV = "MORPHOWOUND_EXPLORER_DELAY"

CSS = """
:host { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; font-size: 13px; }
.mw-hint, :host(.mw-hint) { color: #555; font-size: 11px; line-height: 1.25; }
.mw-error, :host(.mw-error) { color: #b00020; font-size: 12px; line-height: 1.3;
                               font-weight: 600; }
:host(.mw-h) { font-size: 15px; font-weight: 700; margin-top: 10px;
               border-bottom: 1px solid #ccc; }
:host(.mw-title) { font-size: 20px; font-weight: 700; }
.mw-end { font-size: 20px; font-weight: 700; font-variant-numeric: tabular-nums; }
.mw-muted { color: #555; }
.mw-ok { color: #006400; }
.mw-warn { color: #8a5300; }
.mw-table { border-collapse: collapse; font-size: 12px; }
.mw-table caption { text-align: left; font-weight: 700; padding-bottom: 4px; }
.mw-table th { text-align: left; padding: 1px 8px 1px 0; font-weight: 600; }
.mw-table td { padding: 1px 8px 1px 0; }
.mw-table td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f4f4f4; padding: 6px; white-space: pre-wrap; word-break: break-all;
      font-size: 12px; margin: 2px 0 6px 0; }
a.mw-dl { display: inline-block; margin: 2px 8px 2px 0; padding: 3px 8px; border: 1px solid
          #0072B2; border-radius: 4px; color: #0072B2; text-decoration: none; }
.mw-bar { height: 8px; background: #ddd; border-radius: 4px; overflow: hidden; width: 260px; }
.mw-bar > div { height: 8px; background: #0072B2; }
"""


def _sheet() -> InlineStyleSheet:
    return InlineStyleSheet(css=CSS)


def _div(text: str = "", css: str = "", **kw: Any) -> Div:
    classes = [*([css] if css else []), *kw.pop("css_classes", [])]
    return Div(text=text, stylesheets=[_sheet()], css_classes=classes, **kw)


def _msg(text: str) -> str:
    """Text of a message Div, in an element the browser tests can find (``.mw-msg``)."""
    return f"<span class='mw-msg'>{text}</span>"


def _css_key(key: str) -> str:
    """A control key as a CSS class name: ``param:t_c`` -> ``param-t-c``."""
    return key.replace(":", "-").replace("_", "-").replace("#", "-")


# --------------------------------------------------------------------------- exports

_SESSIONS: dict[str, Explorer] = {}
_SESSIONS_LOCK = threading.Lock()


class ExportHandler(RequestHandler):
    """``GET /export/TOKEN/NAME``: a file of the current run of session TOKEN."""

    def get(self, token: str, name: str) -> None:
        with _SESSIONS_LOCK:
            app = _SESSIONS.get(token)
        payload = app.export(name) if app is not None else None
        if payload is None:
            self.set_status(404)
            self.finish("no such export (the session ended, or no run yet)")
            return
        data, mime = payload
        self.set_header("Content-Type", mime)
        self.set_header("Content-Disposition", f'attachment; filename="{name}"')
        self.set_header("Cache-Control", "no-store")
        self.finish(data)


# --------------------------------------------------------------------------- the app


class Explorer:
    """The explorer of one browser session: controls, views, runs and pins.

    ``doc`` is the session's Bokeh document (``None`` builds the models only, e.g. for
    a test); ``delay`` [s] slows each progress report of a run (see :class:`Runner`).
    """

    def __init__(self, doc: Document | None = None, *, delay: float | None = None) -> None:
        if delay is None:
            delay = float(os.environ.get(DELAY_ENV, "0") or 0)
        self.doc = doc
        self.token = secrets.token_urlsafe(16)
        self.views = Views()
        self.current: tuple[Prepared, Any, RunData] | None = None
        self.pins: list[tuple[str, RunData]] = []
        self._suspended = False
        self._progress_shown = False
        self.errors: dict[str, Div] = {}
        self.inputs: dict[str, Any] = {}
        self._build_controls()
        self._build_main()
        post: Callable[[Callable[[], None]], Any]
        post = doc.add_next_tick_callback if doc is not None else (lambda fn: fn())
        self.runner = Runner(post, delay=delay)
        self.layout = row(self.sidebar, self.main, sizing_mode="stretch_width",
                          stylesheets=[_sheet()])
        with _SESSIONS_LOCK:
            _SESSIONS[self.token] = self
        if doc is not None:
            doc.title = "morphowound explorer"
            doc.add_root(self.layout)
            doc.on_session_destroyed(lambda _ctx: self.close())
        self.apply_settings(settings_for_set(DEFAULT_SET))
        self.request()

    # -- building -------------------------------------------------------------------------
    def _error_div(self, key: str) -> Div:
        div = _div("", "mw-error", css_classes=[f"mw-error-{_css_key(key)}"],
                   sizing_mode="stretch_width")
        self.errors[key] = div
        return div

    def _text(self, key: str, title: str, value: str, width: int = 100,
              suffix: str | None = None, description: str | None = None) -> TextInput:
        box = TextInput(title=title, value=value, width=width, suffix=suffix,
                        description=description, css_classes=[f"mw-{_css_key(key)}"],
                        name=key)
        box.on_change("value", self._changed)
        self.inputs[key] = box
        return box

    def _parameter(self, c: Control) -> UIElement:
        symbol, _, unit = c.label.partition(" ")
        box = self._text(c.key, symbol, "", width=200, suffix=unit.strip("[]") or None,
                         description=c.description)
        return column(box, _div(c.hint, "mw-hint", width=200), self._error_div(c.key),
                      width=210)

    def _option(self, c: Control) -> UIElement:
        parts: list[UIElement] = []
        if c.choices:
            entries: list[Any] = [*c.choices, *([NUMBER] if c.number else [])]
            menu = Select(title=c.name, options=entries,
                          width=200, description=c.description,
                          css_classes=[f"mw-{_css_key(c.key)}"], name=c.key)
            menu.on_change("value", self._changed)
            self.inputs[c.key] = menu
            parts.append(menu)
            if c.number:
                number = self._text(c.key + "#number", c.number, "", width=200)
                number.visible = False
                menu.js_on_change("value", CustomJS(args=dict(box=number, entry=NUMBER),
                                                    code="box.visible = cb_obj.value == entry"))
                parts.append(number)
        else:
            parts.append(self._text(c.key, c.name, "", width=200, description=c.description))
        parts += [_div(c.hint, "mw-hint", width=200), self._error_div(c.key)]
        return column(*parts, width=210)

    def _check(self, key: str, label: str) -> Checkbox:
        box = Checkbox(label=label, active=False, css_classes=[f"mw-{key}"], name=key)
        box.on_change("active", self._changed)
        self.inputs[key] = box
        return box

    def _build_controls(self) -> None:
        params, options = controls()
        sets: list[Any] = list(available_parameter_sets())
        self.set_select = Select(title="parameter set", value=DEFAULT_SET, options=sets,
                                 width=200,
                                 css_classes=["mw-set"], name="set")
        self.set_select.on_change("value", self._set_changed)

        def pairs(items: list[UIElement]) -> list[UIElement]:
            return [row(*items[i:i + 2]) for i in range(0, len(items), 2)]

        w = 105
        load = [self._check("load-on", "pressure window: axial load N on [T1, T2)"),
                row(self._text("load:N", "N", DEFAULT_LOAD[0], w, "N"),
                    self._text("load:T1", "T1", DEFAULT_LOAD[1], w, "day"),
                    self._text("load:T2", "T2", DEFAULT_LOAD[2], w, "day")),
                self._error_div("load")]
        cut = [self._check("cut-on", "rewound: cut at radius R at time T"),
               row(self._text("cut:R", "R", DEFAULT_CUT[0], w, "mm"),
                   self._text("cut:T", "T", DEFAULT_CUT[1], w, "day"),
                   column(_div("&nbsp;", height=14), self._check("cut-reheal", "reheal"))),
               self._error_div("cut")]
        halt = [self._check("halt-on", "halt the edges at T and remodel (Sec 3.5)"),
                self._text("halt:T", "T", DEFAULT_HALT, w, "day"),
                self._error_div("halt")]
        until = [self._text("until", "end time", DEFAULT_UNTIL, 130, "day",
                            "Run from day 0 to this day (remodelling runs go to e.g. 400)"),
                 self._error_div("until")]
        self.sidebar = column(
            _div("morphowound explorer", "mw-title"),
            _div("Bowden et al. 2016, a morphoelastic model of dermal wound closure. "
                 "Units: mm, MPa, day, N. Type a value and press Enter (or leave the box).",
                 "mw-hint", width=420),
            row(self.set_select, column(*until)), self._error_div("set"),
            _div("Experiments", "mw-h", width=420), *load, *cut, *halt,
            _div("Parameters", "mw-h", width=420), *pairs([self._parameter(c) for c in params]),
            _div("Options", "mw-h", width=420), *pairs([self._option(c) for c in options]),
            width=440, css_classes=["mw-sidebar"])

    def _build_main(self) -> None:
        self.status = _div("", css_classes=["mw-status"], sizing_mode="stretch_width")
        self.pin_button = Button(label="Pin this run", button_type="primary", width=120,
                                 css_classes=["mw-pin"])
        self.pin_button.on_click(self.pin)
        self.clear_button = Button(label="Clear pins", width=100, css_classes=["mw-clear"])
        self.clear_button.on_click(self.clear_pins)
        self.progress = _div("", css_classes=["mw-progress"], width=300)
        self.cancel_button = Button(label="Cancel the run", width=130, visible=False,
                                    button_type="warning", css_classes=["mw-cancel"])
        self.cancel_button.on_click(self.cancel)
        self.message = _div("", css_classes=["mw-message"], sizing_mode="stretch_width")
        self.exports = _div("", css_classes=["mw-exports"], sizing_mode="stretch_width")
        self.png_button = Button(label="PNG of the plots", width=140,
                                 css_classes=["mw-png"])
        self.png_button.js_on_click(CustomJS(args=dict(grid=self.views.grid, name=PNG_FILE),
                                             code=PNG_JS))
        self.views.reference.stylesheets = [_sheet()]
        self.main = column(
            self.status,
            row(self.pin_button, self.clear_button, self.progress, self.cancel_button),
            self.message,
            self.views.layout,
            row(self.views.reference,
                column(_div("Export", "mw-h"), self.png_button, self.exports,
                       sizing_mode="stretch_width"),
                sizing_mode="stretch_width"),
            sizing_mode="stretch_width", css_classes=["mw-main"])

    # -- controls <-> settings ------------------------------------------------------------
    def settings(self) -> Settings:
        """What the controls hold."""
        params, options = controls()
        values = {c.name: self.inputs[c.key].value for c in params}
        opts: dict[str, Any] = {}
        for c in options:
            widget = self.inputs[c.key]
            opts[c.name] = (self.inputs[c.key + "#number"].value
                            if c.choices and c.number and widget.value == NUMBER
                            else widget.value)
        v = {k: w.value for k, w in self.inputs.items() if isinstance(w, TextInput)}
        return Settings(
            parameter_set=self.set_select.value, values=values, options=opts,
            load=(v["load:N"], v["load:T1"], v["load:T2"])
            if self.inputs["load-on"].active else None,
            cut=(v["cut:R"], v["cut:T"], bool(self.inputs["cut-reheal"].active))
            if self.inputs["cut-on"].active else None,
            halt=v["halt:T"] if self.inputs["halt-on"].active else None,
            until=v["until"])

    def apply_settings(self, settings: Settings) -> None:
        """Show ``settings`` in the controls (without starting a run)."""
        self._suspended = True
        try:
            self.set_select.value = settings.parameter_set
            params, options = controls()
            for c in params:
                if c.name in settings.values:
                    self.inputs[c.key].value = str(settings.values[c.name])
            for c in options:
                if c.name not in settings.options:
                    continue
                text = str(settings.options[c.name])
                widget = self.inputs[c.key]
                if not c.choices or text in c.choices or not c.number:
                    widget.value = text
                else:
                    widget.value = NUMBER
                    self.inputs[c.key + "#number"].value = text
                if c.choices and c.number:
                    self.inputs[c.key + "#number"].visible = widget.value == NUMBER
        finally:
            self._suspended = False

    def _changed(self, _attr: str, _old: Any, _new: Any) -> None:
        if not self._suspended:
            self.request()

    def _set_changed(self, _attr: str, _old: Any, new: Any) -> None:
        if self._suspended:
            return
        self.apply_settings(settings_for_set(new))
        self.request()

    # -- runs -----------------------------------------------------------------------------
    def _show_errors(self, errors: dict[str, str]) -> None:
        for key, div in self.errors.items():
            text = _msg(html.escape(errors.get(key, "")))
            if div.text != text:
                div.text = text
        general = errors.get("run")
        if errors:
            first = general or next(iter(errors.values()))
            shown = ("showing the last valid run" if self.current is not None
                     else "nothing to show yet")
            self._say(f"<span class='mw-error'>Not run: {html.escape(first)}</span> <span "
                      f"class='mw-muted'>({shown}; the message is also beside the "
                      "control)</span>")
        else:
            self._say("")

    def _say(self, text: str) -> None:
        self.message.text = _msg(text)

    def request(self) -> None:
        """Read the controls and run them (the run in progress, if any, is cancelled)."""
        prepared = prepare(self.settings())
        self._show_errors(prepared.errors)
        if not prepared.ok:
            self.runner.cancel()
            self._hide_progress()
            return
        self.runner.submit(prepared, self._on_progress,
                           lambda gen, outcome: self._on_done(gen, prepared, outcome))

    def _on_progress(self, generation: int, fraction: float, t: float, until: float) -> None:
        if generation != self.runner.generation:
            return
        self._progress_shown = True
        self.progress.text = _msg(f"<div>running: t = {t:.4g} of {until:g} day "
                              f"({100 * fraction:.0f} %)</div><div class='mw-bar'>"
                              f"<div style='width:{100 * fraction:.1f}%'></div></div>")
        self.cancel_button.visible = True

    def _hide_progress(self) -> None:
        if self._progress_shown or self.progress.text:
            self.progress.text = ""
            self._progress_shown = False
        self.cancel_button.visible = False

    def cancel(self) -> None:
        """Stop the run in progress; the views keep the previous run."""
        self.runner.cancel()

    def _on_done(self, generation: int, prepared: Prepared, outcome: Outcome) -> None:
        if generation != self.runner.generation:
            return  # superseded by a newer request
        self._hide_progress()
        if outcome.cancelled:
            self._say("<span class='mw-warn'>Run cancelled</span> <span class='mw-muted'>"
                      "(showing the previous run; change a control to run again)</span>")
            return
        if outcome.errors:
            self._show_errors(outcome.errors)
            return
        result = outcome.result
        if result is None or not result.times.size:
            self._say("<span class='mw-error'>The run gave no output: "
                      f"{html.escape(result.message if result else '')}</span>")
            return
        data = RunData.from_result(result)
        keep = self.views.slider.value if self.current is not None else None
        self.current = (prepared, result, data)
        self.views.show(data, keep)
        self._show_status(prepared, result, data, outcome.seconds)
        self._show_exports(prepared, generation)

    def _show_status(self, prepared: Prepared, result: Any, data: RunData,
                     seconds: float) -> None:
        closed = float(closed_percent(data)[-1])
        state = {Status.SUCCESS: "mw-ok", Status.CLOSED: "mw-warn"}.get(result.status,
                                                                        "mw-error")
        self.status.text = (
            f"<span id='end-value' class='mw-end'>{html.escape(end_value_text(data))}</span>"
            f" &nbsp; <span class='mw-end mw-muted' id='closed-value'>{closed:.1f} % "
            f"closed</span><br><span class='{state}'>{html.escape(result.status.value)}: "
            f"{html.escape(result.message)}</span> <span class='mw-muted'>· "
            f"{html.escape(run_label(prepared))} · {1000 * seconds:.0f} ms</span>")
        notes = []
        if result.status is Status.FAILED:
            notes.append(f"<span class='mw-error'>Run failed: {html.escape(result.message)}; "
                         f"showing its output up to t = {data.end_time:g} day</span>")
        notes += [f"<span class='mw-warn'>warning: {html.escape(w)}</span>"
                  for w in result.warnings]
        self._say("<br>".join(notes))

    def _show_exports(self, prepared: Prepared, generation: int) -> None:
        base = f"/export/{self.token}"
        links = " ".join(
            f"<a class='mw-dl mw-dl-{k}' href='{base}/{name}?v={generation}' download='{name}'>"
            f"{text}</a>"
            for k, name, text in (("nc", RUN_FILE, "NetCDF of the run"),
                                  ("toml", PROTOCOL_FILE, "protocol TOML"),
                                  ("sh", COMMAND_FILE, "command")))
        self.exports.text = (
            f"{links}<div class='mw-hint'>the command that reproduces this run:</div>"
            f"<pre id='heal-command'>{html.escape(heal_command(prepared))}</pre>"
            f"<div class='mw-hint'>its protocol ({PROTOCOL_FILE}; "
            f"<code>morphowound heal --protocol {PROTOCOL_FILE}</code> with the same --set "
            f"and --until runs the same):</div>"
            f"<pre id='protocol-toml'>{html.escape(protocol_toml(prepared))}</pre>")

    def export(self, name: str) -> tuple[bytes, str] | None:
        """The bytes and MIME type of an export of the current run, or None."""
        if self.current is None:
            return None
        prepared, result, _data = self.current
        if name == RUN_FILE:
            with tempfile.TemporaryDirectory() as tmp:
                path = Path(tmp) / RUN_FILE
                result.to_netcdf(path)
                return path.read_bytes(), "application/x-netcdf"
        if name == PROTOCOL_FILE:
            return protocol_toml(prepared).encode(), "application/toml"
        if name == COMMAND_FILE:
            text = f"#!/bin/sh\n# reproduces the explorer's run\n{heal_command(prepared)}\n"
            return text.encode(), "text/x-shellscript"
        return None

    # -- pins -----------------------------------------------------------------------------
    def pin(self) -> None:
        """Overlay the current run on the time plots (the last few pinned are kept)."""
        if self.current is None:
            return
        prepared, _result, data = self.current
        from .views import MAX_PINS

        self.pins = [*self.pins, (run_label(prepared), data)][-MAX_PINS:]
        self.views.set_pins(self.pins)
        self.views.show(data, self.views.slider.value)  # rescale to the pins too

    def clear_pins(self) -> None:
        self.pins = []
        self.views.set_pins(self.pins)

    def close(self) -> None:
        self.runner.shutdown()
        with _SESSIONS_LOCK:
            _SESSIONS.pop(self.token, None)


# --------------------------------------------------------------------------- server


def _free_port(address: str) -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return int(s.getsockname()[1])


def _check_port(address: str, port: int) -> None:
    """Refuse a port that is taken, in a sentence (before the server tries it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
        try:
            s.bind((address, port))
        except OSError as exc:
            raise OSError(f"cannot listen on {address}:{port} ({exc.strerror or exc}); give "
                          "another --port (0 takes any free port)") from None


def make_server(port: int = 5006, address: str = "127.0.0.1") -> Any:
    """A Bokeh server of the explorer on ``address:port`` (0: any free port), not started.

    BokehJS is served by this server itself (resources ``server``): nothing is loaded
    from the internet.
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server
    from bokeh.settings import settings

    settings.resources.set_value("server")  # whatever BOKEH_RESOURCES says: no CDN
    port = _free_port(address) if port == 0 else port
    _check_port(address, port)

    def make_document(doc: Document) -> None:
        Explorer(doc)

    origins = [f"{address}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"]
    try:
        return Server({"/": Application(FunctionHandler(make_document))}, port=port,
                      address=address, allow_websocket_origin=origins,
                      extra_patterns=[(r"/export/([A-Za-z0-9_-]+)/([A-Za-z0-9_.-]+)",
                                       ExportHandler)])
    except OSError as exc:
        raise OSError(f"cannot listen on {address}:{port} ({exc.strerror or exc}); give "
                      "another --port (0 takes any free port)") from None


def serve(port: int = 5006, *, show: bool = True, address: str = "127.0.0.1",
          echo: Callable[[str], None] = print) -> None:
    """Run the explorer until Ctrl-C; ``show`` opens it in the default browser."""
    import morphowound as mw

    mw.simulate(mw.parameters(), until=3.0, times=[3.0])  # compile the kernels first
    server = make_server(port, address)
    server.start()
    url = f"http://{address}:{server.port}/"
    echo(f"morphowound explorer at {url} (Ctrl-C to stop)")
    if show:
        server.io_loop.add_callback(server.show, "/")
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
        echo("morphowound explorer stopped")
