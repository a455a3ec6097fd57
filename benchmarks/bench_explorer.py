"""Benchmark: how fast the explorer redraws after a control change (a 25-day run).

Run from the repository root (needs chromium and playwright, as the browser tests):

    .venv/bin/python benchmarks/bench_explorer.py              # about 15 s
    .venv/bin/python benchmarks/bench_explorer.py --json
    .venv/bin/python benchmarks/bench_explorer.py --until 400 --halt-at 25

It starts ``morphowound explore`` in a subprocess, opens it in headless chromium and
types a new value of mu into its box, again and again. Each time it measures, inside
the page, from the Enter key to the change of the end value text (``a(25) = ...``)
and to the next frame painted after it: the redraw a user sees. The target is 300 ms
on a 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import time
import urllib.request

CHROMIUM = "/usr/bin/chromium"

# In the page: the time of the Enter key, and of the change of #end-value (inside the
# shadow roots of Bokeh's widgets) and of the frame after it.
SETUP_JS = """() => {
  function deep(root, sel) {
    const hit = root.querySelector(sel);
    if (hit) return hit;
    for (const el of root.querySelectorAll("*")) {
      if (el.shadowRoot) { const x = deep(el.shadowRoot, sel); if (x) return x; }
    }
    return null;
  }
  window.__mw = {deep: deep, t0: null, t1: null, t2: null};
  window.addEventListener("keydown", (e) => {
    if (e.key == "Enter") { window.__mw.t0 = performance.now(); }
  }, true);
}"""

ARM_JS = """(old) => {
  const m = window.__mw;
  m.t0 = m.t1 = m.t2 = null;
  const el = m.deep(document, "#end-value");
  const root = el.getRootNode();
  const obs = new MutationObserver(() => {
    const now = m.deep(document, "#end-value");
    if (now && now.textContent != old && m.t1 === null) {
      m.t1 = performance.now();
      requestAnimationFrame(() => { m.t2 = performance.now(); });
      obs.disconnect();
    }
  });
  obs.observe(root, {subtree: true, childList: true, characterData: true});
}"""


def start(env: dict[str, str]) -> tuple[subprocess.Popen[str], str]:
    proc = subprocess.Popen([sys.executable, "-m", "morphowound", "explore", "--port", "0",
                             "--no-browser"], stdout=subprocess.PIPE, text=True, env=env)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    url = line[line.index("http://"):].split()[0]
    for _ in range(100):
        try:
            with urllib.request.urlopen(url, timeout=5):
                break
        except OSError:
            time.sleep(0.1)
    return proc, url


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20, help="control changes measured")
    ap.add_argument("--until", type=float, default=25.0, help="end time of the run [day]")
    ap.add_argument("--halt-at", type=float, default=None, help="halt (remodel) from day T")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    from playwright.sync_api import sync_playwright

    import morphowound as mw

    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc, url = start(env)
    samples: list[tuple[float, float]] = []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True)
            page = browser.new_page(viewport={"width": 1500, "height": 1100})
            page.goto(url)
            page.locator("#end-value").wait_for(timeout=60_000)
            page.evaluate(SETUP_JS)

            def settle_on(text: str) -> None:
                page.wait_for_function(
                    "(want) => { const e = window.__mw.deep(document, '#end-value');"
                    " return e && e.textContent == want; }", arg=text, timeout=30_000)

            if args.halt_at is not None:
                page.locator(".mw-halt-on input").check()
                page.locator(".mw-halt-T input").fill(f"{args.halt_at:g}")
                page.locator(".mw-halt-T input").press("Enter")
            box = page.locator(".mw-until input")
            box.fill(f"{args.until:g}")
            box.press("Enter")
            protocol = mw.Protocol((mw.Halt(args.halt_at),)) if args.halt_at else None
            for k in range(args.repeats + 2):  # the first two warm up
                mu = 0.2 + 0.005 * ((k % 10) + 1)
                old = page.evaluate("() => window.__mw.deep(document, '#end-value')"
                                    ".textContent")
                r = mw.simulate(mw.parameters(mu=mu), protocol, until=args.until)  # before
                box = page.locator(".mw-param-mu input")
                box.fill(f"{mu:g}")
                page.evaluate(ARM_JS, old)
                time.sleep(0.2)  # the machine at rest when the key goes down
                box.press("Enter")
                settle_on(f"a({r.times[-1]:g}) = {r.series['wound_radius'][-1]:.4f} mm")
                page.wait_for_function("() => window.__mw.t2 !== null", timeout=30_000)
                m = page.evaluate("() => window.__mw")
                if k >= 2:
                    samples.append((m["t1"] - m["t0"], m["t2"] - m["t0"]))
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=15)
    text = [s[0] for s in samples]
    frame = [s[1] for s in samples]
    out = {
        "until_day": args.until, "halt_at_day": args.halt_at, "repeats": len(samples),
        "text_median_ms": statistics.median(text), "text_max_ms": max(text),
        "frame_median_ms": statistics.median(frame), "frame_max_ms": max(frame),
        "frame_p90_ms": sorted(frame)[int(0.9 * (len(frame) - 1))],
        "target_ms": 300.0, "cores": os.cpu_count(),
    }
    if args.json:
        print(json.dumps(out))
        return
    print(f"explorer redraw, {out['repeats']} changes of mu, runs to day {args.until:g}"
          + (f" (halt at {args.halt_at:g})" if args.halt_at else "") + f", {os.cpu_count()} "
          "cores:")
    print(f"  Enter -> end value text   median {out['text_median_ms']:6.1f} ms, "
          f"max {out['text_max_ms']:6.1f} ms")
    print(f"  Enter -> next frame       median {out['frame_median_ms']:6.1f} ms, "
          f"p90 {out['frame_p90_ms']:6.1f} ms, max {out['frame_max_ms']:6.1f} ms "
          f"(target {out['target_ms']:.0f} ms)")


if __name__ == "__main__":
    main()
