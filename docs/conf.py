"""Sphinx configuration of the morphowound documentation site (`make docs`).

The build is offline: no intersphinx inventories, MathJax served from the site itself
(sphinx-mathjax-offline), the theme's own assets only. Warnings are errors (`-W` in the
Makefile), and `-n` reports every cross-reference that does not resolve; MyST reports
every Markdown link to a page or heading that does not exist.

Every image on the site is drawn by this build: the paper's figures (Figs 3-16) by
:func:`morphowound.figures.make_figure` when the build starts (`_draw_figures` below), the
gallery's by running the scripts of ``examples/``. Nothing is taken from an older build.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

import morphowound

# numpydoc parses the docstrings of third-party base classes too (bokeh's Div writes an
# "Example" section); that is their text, not ours, and not a problem of this site.
warnings.filterwarnings("ignore", message="Unknown section Example", category=UserWarning,
                        module="numpydoc")

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
GENERATED = HERE / "_generated"

project = "morphowound"
author = "morphowound developers"
copyright = "morphowound developers"
release = morphowound.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",
    "numpydoc",
    "sphinx_click",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]
# sphinx-gallery's configuration holds functions, so Sphinx cannot cache it between builds
# (every `make docs` starts from nothing anyway); that notice is not about the content.
suppress_warnings = ["config.cache"]

# -- MyST (the Markdown pages) ---------------------------------------------------------
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath", "colon_fence"]

# -- API reference ---------------------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections carry the types and units
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
add_module_names = False
# -n: targets that cannot resolve by design (type names numpydoc and autodoc print from
# annotations of third-party or private objects) are listed here, nothing else.
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|npt|xr|xarray|pd|scipy|matplotlib|dask|zarr|click|concurrent)\..*"),
    (r"py:.*", r".*\._.*"),
    (r"py:.*", r"_.*"),
    (r"py:class", r"(abc|enum|dataclasses|typing|collections|tornado|bokeh)\..*"),
]


def _escape_bars(app, what, name, obj, options, lines):  # type: ignore[no-untyped-def]
    """Docstrings write |x| for an absolute value in plain text; reST would read it as a
    substitution. Escape such bars outside literals and roles (``...``, `...`)."""
    import re

    bars = re.compile(r"(?<![\\|])\|(?=\S)([^|`]*?\S)\|(?![|_])")
    for k, line in enumerate(lines):
        stripped = line.strip()
        if stripped.startswith("+") or (stripped.startswith("|") and stripped.endswith("|")
                                         and stripped.count("|") >= 3):  # a table row
            continue
        parts = re.split(r"(`+[^`]*`+)", line)
        lines[k] = "".join(part if part.startswith("`") else bars.sub(r"\\|\1\\|", part)
                           for part in parts)


def _resolve_short_names(app, env, node, contnode):  # type: ignore[no-untyped-def]
    """A Python reference by a short name (``Result``, ``FIGURES``) that names exactly one
    documented object resolves to it (docstrings cite names of other modules unqualified)."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip(".~")
    domain = env.get_domain("py")
    hits: set[str] = set()
    for name in (target, target.rsplit(".", 1)[-1]):
        hits = {full for full in domain.objects if full == name or full.endswith("." + name)}
        if hits:
            break
    if len(hits) > 1:  # the same object under a package and its module: the module's name
        here = node.get("py:module") or ""
        local = {h for h in hits if h.startswith(here + ".")} if here else set()
        hits = local if len(local) == 1 else {max(hits, key=len)}
    from sphinx.util.nodes import make_refnode

    if not hits:  # a module constant without a docstring: link to its module's page
        last = target.rsplit(".", 1)[-1]
        here = node.get("py:module") or ""
        owners = [m for m in ([here] if here else []) + sorted(domain.modules)
                  if (target in (last, f"{m}.{last}") or m.endswith(target[:-len(last) - 1]))
                  and m in sys.modules and hasattr(sys.modules[m], last)]
        if owners:
            entry = domain.modules[owners[0]]
            return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id,
                                contnode, owners[0])
    if len(hits) != 1:
        return None

    full = hits.pop()
    entry = domain.objects[full]
    return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode,
                        full)

# -- HTML --------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"morphowound {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 4,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_sidebars = {"**": ["sidebar-nav-bs"]}
html_show_sourcelink = False
html_copy_source = False

# -- Gallery (examples/, executed when the site is built) ---------------------------------


def _figure_scraper(block, block_vars, gallery_conf):  # type: ignore[no-untyped-def]
    """Save every matplotlib Figure an example holds in its globals (our figures are built
    with ``matplotlib.figure.Figure``, which pyplot's scraper does not see)."""
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    seen = block_vars.setdefault("_morphowound_seen", set())
    paths = []
    image_names = block_vars["image_path_iterator"]
    for value in list(block_vars["example_globals"].values()):
        figs = value if isinstance(value, (list, tuple)) else [value]
        for fig in figs:
            if isinstance(fig, Figure) and id(fig) not in seen:
                seen.add(id(fig))
                path = next(image_names)
                fig.savefig(path, dpi=110)
                paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])


def _reset_argv(gallery_conf, script_vars):  # type: ignore[no-untyped-def]
    """Command-line arguments of each example: healing_run.py writes into a temporary folder."""
    if Path(script_vars["src_file"]).name == "healing_run.py":
        return [tempfile.mkdtemp(prefix="morphowound-docs-")]
    return []


sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "gallery",
    "filename_pattern": r".*\.py$",
    "image_scrapers": (_figure_scraper,),
    "reset_argv": _reset_argv,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "show_memory": False,
    "show_signature": False,
    "min_reported_time": 0,
    "within_subsection_order": "FileNameSortKey",
    "backreferences_dir": None,
    "first_notebook_cell": None,
    "write_computation_times": False,
}

# -- The paper's figures, drawn afresh by every build -----------------------------------


def _draw_figures(app) -> None:  # type: ignore[no-untyped-def]
    """Draw Figs 3-16 into docs/_generated/figures (PNG, 130 dpi) before the pages are read."""
    from morphowound.figures import FIGURES, make_figure

    out = GENERATED / "figures"
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    for number in FIGURES:
        make_figure(number).savefig(out / f"fig{number:02d}.png", dpi=130)
    print(f"morphowound docs: Figs 3-16 drawn in {time.perf_counter() - start:.1f} s",
          file=sys.stderr)


# -- API reference: one page per public module, found by walking the package ----------


def _public_modules() -> list[str]:
    import pkgutil

    names = ["morphowound"]
    for info in pkgutil.walk_packages(morphowound.__path__, "morphowound."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def _home_of(name: str, obj: object, modules: list[str]) -> str | None:
    """The public module whose page documents ``obj`` (a top-level name of the package)."""
    import importlib

    defined = getattr(obj, "__module__", None) or ""
    for module in sorted(modules, key=len, reverse=True):
        if module == "morphowound" or not (defined + ".").startswith(module + "."):
            continue
        if name in getattr(importlib.import_module(module), "__all__", (name,)):
            return module
    return None


def _defined_in_private(obj: object, package: str) -> bool:
    """Whether ``obj`` is defined in ``package`` itself or in one of its private modules."""
    defined = getattr(obj, "__module__", None) or package
    if defined == package:
        return True
    rest = defined.removeprefix(package + ".")
    return rest != defined and rest.split(".")[0].startswith("_")


def _write_api_pages() -> None:
    """docs/api/: an index and a page per public module (autodoc of its docstrings).

    The package's own page lists the names of ``import morphowound as mw`` with links to
    the module that documents each, so that nothing is documented twice."""
    import importlib

    api = HERE / "api"
    api.mkdir(exist_ok=True)
    modules = _public_modules()
    lines = ["API reference", "=============", "",
             "Generated from the numpydoc docstrings of every public module. Units are in",
             "square brackets at the end of each description: mm, MPa, day, N.", "",
             ".. toctree::", "   :maxdepth: 1", ""]
    lines += [f"   {name}" for name in modules]
    pages = {"index.rst": "\n".join(lines) + "\n"}
    for name in modules:
        title = f"``{name}``"
        head = f"{title}\n{'=' * len(title)}\n\n.. automodule:: {name}\n"
        if name == "morphowound":
            rows = []
            for export in morphowound.__all__:
                obj = getattr(morphowound, export)
                home = _home_of(export, obj, modules)
                if home is not None:
                    rows.append(f"- :py:obj:`mw.{export} <{home}.{export}>`")
                elif export == "__version__":
                    rows.append(f"- ``mw.__version__``: the version, ``{release}``")
            pages[f"{name}.rst"] = (head + "   :no-members:\n\nThe names of "
                                    "``import morphowound as mw``, each documented on its "
                                    "module's page:\n\n" + "\n".join(rows) + "\n")
        elif hasattr(module := importlib.import_module(name), "__path__"):
            # a package: what it defines, and what it re-exports from its private modules
            own = [n for n in getattr(module, "__all__", ())
                   if _defined_in_private(getattr(module, n), name)]
            pages[f"{name}.rst"] = head + (f"   :members: {', '.join(own)}\n"
                                           "   :show-inheritance:\n" if own else
                                           "   :no-members:\n")
        else:
            pages[f"{name}.rst"] = head + ("   :members:\n   :undoc-members:\n"
                                           "   :ignore-module-all:\n"
                                           "   :show-inheritance:\n")
    for file in api.glob("*.rst"):
        if file.name not in pages:
            file.unlink()
    for file_name, body in pages.items():
        target = api / file_name
        if not target.exists() or target.read_text() != body:
            target.write_text(body)


def _title_examples(app) -> None:  # type: ignore[no-untyped-def]
    """Give each gallery page a title: examples/*.py open with a one-line summary, not a
    reST heading (the scripts stay plain scripts). Runs after sphinx-gallery wrote them."""
    import re

    for page in (HERE / "gallery").glob("*.rst"):
        if page.name in ("index.rst", "sg_execution_times.rst"):
            continue
        text = page.read_text()
        label = re.search(r"^\.\. _sphx_glr_gallery_\S+:\n\n", text, flags=re.M)
        if label is None:
            continue
        rest = text[label.end():]
        first, _, body = rest.partition("\n\n")
        if re.match(r".+\n[=\-~^\"]{3,}$", first):  # already a heading
            continue
        title = " ".join(first.split()).rstrip(".")
        page.write_text(text[:label.end()] + f"{title}\n{'=' * len(title)}\n\n" + body)


def _run(what: str, command: list[str], **env: str) -> None:
    """Run one step of the build in a child process; a failure stops the build, saying why."""
    import subprocess

    start = time.perf_counter()
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, **env}, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"morphowound docs: {what} failed (exit {done.returncode}):\n"
                           f"{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    print(f"morphowound docs: {what} in {time.perf_counter() - start:.1f} s", file=sys.stderr)


def _draw_studies(app) -> None:  # type: ignore[no-untyped-def]
    """The images of the identifiability page and of the explorer page, made afresh.

    - ``morphowound identifiability`` and ``morphowound design`` (the commands the page
      documents) write docs/_generated/identifiability/;
    - the three browser tests that take the explorer's screenshots write
      docs/_generated/explorer/ (they need Debian's chromium, which .ci/run installs).
    """
    study = GENERATED / "identifiability"
    _run("the identifiability study", [sys.executable, "-m", "morphowound", "identifiability",
                                       "--out", str(study)])
    _run("the design of a rewounding experiment",
         [sys.executable, "-m", "morphowound", "design", "--free", "k", "f", "--cut-days",
          "10,15,20,25", "--cut-radii", "0.5,1,2", "--sd", "0.01", "--plot",
          str(study / "design.png")])
    shots = GENERATED / "explorer"
    tests = ("test_the_app_starts_offline_with_the_default_run or "
             "test_pinned_runs_overlay_and_the_slider_moves_the_fields or "
             "test_the_report_opens_offline_without_console_errors")
    _run("the explorer screenshots (browser tests)",
         [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-rs",
          "tests/browser", "-k", tests],
         MORPHOWOUND_SCREENSHOT_DIR=str(shots), PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD="1")
    missing = [n for n in ("explorer.png", "explorer-pinned.png", "report.png")
               if not (shots / n).is_file()]
    if missing:
        raise RuntimeError(f"morphowound docs: no explorer screenshots {missing}: the browser "
                           "tests skipped (they need chromium: apt-get install chromium)")


def _drop_unnamed_arguments(app, ctx, lines):  # type: ignore[no-untyped-def]
    """`fit` and `design` take extra values of --free through an argument with an empty
    metavar (not shown by --help); leave it out of the command reference as --help does."""
    kept: list[str] = []
    skipping = False
    for line in lines:
        if line.rstrip() == ".. option::":
            skipping = True
            continue
        if skipping and (not line.strip() or line.startswith(" ")):
            continue
        skipping = False
        kept.append(line)
    lines[:] = kept


def setup(app):  # type: ignore[no-untyped-def]
    os.environ.setdefault("MPLBACKEND", "Agg")
    _write_api_pages()
    app.connect("builder-inited", _draw_figures)
    app.connect("builder-inited", _draw_studies)
    app.connect("builder-inited", _title_examples, priority=900)
    app.connect("autodoc-process-docstring", _escape_bars)
    app.connect("missing-reference", _resolve_short_names)
    app.connect("sphinx-click-process-arguments", _drop_unnamed_arguments)
    return {"parallel_read_safe": True}
