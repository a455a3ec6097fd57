"""Fixtures of the browser suite: the explorer in a subprocess, Debian's chromium driven by
Playwright (no browser download), and a page that records console errors and requests.

The suite skips, saying why, when Playwright or chromium is missing (.ci/run installs
chromium). Screenshots go to a temporary folder, or to $MORPHOWOUND_SCREENSHOT_DIR
(e.g. docs/images/explorer) when that is set.
"""

from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import pytest

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "chromium", "chromium-browser")
LOCAL_HOSTS = {"127.0.0.1", "localhost"}


def chromium_path() -> str | None:
    for name in CHROMIUM_CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


@pytest.fixture(scope="session")
def chromium() -> str:
    pytest.importorskip("playwright.sync_api",
                        reason="playwright is not installed (pip install playwright)")
    path = chromium_path()
    if path is None:
        pytest.skip("no chromium on this machine (apt-get install -y chromium; .ci/run does)")
    return path


@dataclass
class Server:
    """The explorer running in a subprocess."""

    proc: subprocess.Popen[str]
    url: str
    stderr: list[str] = field(default_factory=list)
    pumps: list[threading.Thread] = field(default_factory=list)

    def errors(self) -> str:
        return "".join(self.stderr)


def _pump(stream: Any, sink: list[str], lines: queue.Queue[str] | None) -> None:
    for line in iter(stream.readline, ""):
        sink.append(line)
        if lines is not None:
            lines.put(line)


def start_explorer(env_extra: dict[str, str] | None = None, timeout: float = 60.0) -> Server:
    """``morphowound explore --port 0 --no-browser``, ready (its page answers)."""
    env = {**os.environ, **(env_extra or {}), "PYTHONUNBUFFERED": "1"}
    env.pop("BOKEH_RESOURCES", None)
    proc = subprocess.Popen(
        [sys.executable, "-m", "morphowound", "explore", "--port", "0", "--no-browser"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    out: list[str] = []
    err: list[str] = []
    lines: queue.Queue[str] = queue.Queue()
    pumps = [threading.Thread(target=_pump, args=(proc.stdout, out, lines), daemon=True),
             threading.Thread(target=_pump, args=(proc.stderr, err, None), daemon=True)]
    for t in pumps:
        t.start()
    deadline = time.monotonic() + timeout
    url = None
    while url is None:
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            proc.wait()
            raise RuntimeError(f"the explorer did not start: {''.join(out)}{''.join(err)}")
        try:
            line = lines.get(timeout=0.5)
        except queue.Empty:
            continue
        if "http://" in line:
            url = line[line.index("http://"):].split()[0]
    assert urlparse(url).hostname == "127.0.0.1", url  # bound to the loopback by default
    while True:  # ready when the page answers
        try:
            with urllib.request.urlopen(url, timeout=5) as response:
                if response.status == 200:
                    break
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)
    return Server(proc, url, err, pumps)


def stop_explorer(server: Server) -> None:
    server.proc.send_signal(signal.SIGINT)  # Ctrl-C: the server stops cleanly
    try:
        server.proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        server.proc.kill()
        server.proc.wait()
    for t in server.pumps:  # the pipes are at their end: read to it, then closed
        t.join(timeout=5)
    for stream in (server.proc.stdout, server.proc.stderr):
        if stream is not None:
            stream.close()


@pytest.fixture(scope="session")
def explorer(chromium: str) -> Iterator[Server]:
    server = start_explorer()
    yield server
    stop_explorer(server)
    assert "Traceback" not in server.errors(), server.errors()


@pytest.fixture(scope="session")
def explorer_factory(chromium: str) -> tuple[Any, Any]:
    """(start, stop) of a further explorer, e.g. with another environment."""
    return start_explorer, stop_explorer


@pytest.fixture(scope="session")
def browser(chromium: str) -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium, headless=True,
                              args=["--disable-gpu", "--no-sandbox"])
        yield b
        b.close()


@dataclass
class Recorder:
    """What a page did: console errors, page errors, every request and web socket."""

    console_errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)
    blocked: list[str] = field(default_factory=list)

    def attach(self, context: Any, page: Any) -> None:
        page.on("console", lambda m: self.console_errors.append(m.text)
                if m.type == "error" else None)
        page.on("pageerror", lambda e: self.console_errors.append(str(e)))
        page.on("request", lambda r: self.requests.append(r.url))
        page.on("websocket", lambda ws: self.requests.append(ws.url))

        def route(r: Any) -> None:  # anything that would leave the machine is refused
            url = r.request.url
            parsed = urlparse(url)
            if parsed.scheme in ("data", "blob", "file") or parsed.hostname in LOCAL_HOSTS:
                r.continue_()
            else:
                self.blocked.append(url)
                r.abort()

        context.route("**/*", route)

    def offline(self) -> list[str]:
        """Requests that went anywhere but this machine (should be none)."""
        bad = [u for u in self.requests if urlparse(u).scheme not in ("data", "blob", "file")
               and urlparse(u).hostname not in LOCAL_HOSTS]
        return bad + self.blocked


@pytest.fixture
def page(browser: Any) -> Iterator[tuple[Any, Recorder]]:
    context = browser.new_context(viewport={"width": 1500, "height": 1150},
                                  accept_downloads=True)
    p = context.new_page()
    rec = Recorder()
    rec.attach(context, p)
    yield p, rec
    context.close()


@pytest.fixture(scope="session")
def shots(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Where screenshots go: $MORPHOWOUND_SCREENSHOT_DIR, else a temporary folder."""
    folder = os.environ.get("MORPHOWOUND_SCREENSHOT_DIR")
    path = Path(folder) if folder else tmp_path_factory.mktemp("screenshots")
    path.mkdir(parents=True, exist_ok=True)
    return path
