# morphowound developer tasks. `make test` is the one command CI runs (.ci/run).
#
#   make venv         create .venv and install exactly what uv.lock pins (package, its
#                     dependencies and the test tools); refuses a lock out of date
#   make lock         re-resolve uv.lock after a change to pyproject.toml (or to take new releases)
#   make test         lint (ruff), types (mypy) and the fast suite (everything not marked slow)
#   make test-slow    the whole suite, slow verification included
#   make test-latest  the same checks in .venv-latest, with the newest versions pyproject.toml
#                     allows (not the lock): breakage from a new release, seen on purpose
#   make docs         the documentation site, built offline into build/docs/html (warnings are
#                     errors, internal links checked; the figures and the gallery are made afresh)
#   make demo       the main job: a default healing run -> out/heal.nc, out/heal.png, summary
#   make clean      remove caches and build outputs (keeps .venv); distclean also removes .venv

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PYTEST := $(BIN)/python -m pytest
# uv itself is pinned and lives in its own small environment, outside the locked one.
UV_VERSION := 0.13.15
TOOLS  := .tools
UV     := $(TOOLS)/bin/uv
export UV_PYTHON_DOWNLOADS := never
# byte-compile at install (pip did; uv does not by default): imports stay fast even where
# PYTHONDONTWRITEBYTECODE is set
export UV_COMPILE_BYTECODE := 1
LATEST := .venv-latest

.PHONY: venv lock test test-slow test-latest docs demo clean distclean

venv: $(STAMP)

$(UV):
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/python -m pip install --quiet --disable-pip-version-check uv==$(UV_VERSION)

# --locked: install from uv.lock and fail, saying so, when pyproject.toml asks for something
# the lock does not satisfy (run `make lock`). The package is installed editable, so source
# changes need no re-install; the environment is synced again when either file changes.
$(STAMP): pyproject.toml uv.lock | $(UV)
	@$(UV) sync --locked --python $(PYTHON) --quiet || { echo "make venv: the install from uv.lock failed;" \
	    "if uv says the lock needs updating, pyproject.toml and uv.lock disagree: run 'make lock'" \
	    "and commit uv.lock" >&2; exit 1; }
	@echo "compiling the kernels once (numba caches it on disk)..."
	$(BIN)/python -c "import morphowound as mw; mw.simulate(mw.parameters(), until=3, times=[3])"
	touch $@

lock: | $(UV)
	$(UV) lock --python $(PYTHON)

test: venv
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/mypy
	$(PYTEST) -q -m "not slow"

test-latest: | $(UV)
	rm -rf $(LATEST)
	$(UV) venv --quiet --python $(PYTHON) $(LATEST)
	$(UV) pip install --quiet --python $(LATEST)/bin/python --upgrade -e . --group test
	$(LATEST)/bin/ruff check src tests benchmarks examples
	$(LATEST)/bin/mypy
	$(LATEST)/bin/python -m pytest -q -m "not slow"

test-slow: venv
	$(PYTEST) -q

# The docs tools live in their own environment, installed from the same lock (the package,
# its dependencies, the test tools and the `docs` group), so that `make venv` and `make docs`
# do not remove each other's packages. The build starts from nothing each time: every image on
# the site is drawn by this build (docs/conf.py), never taken from an older one.
DOCS_VENV  := .venv-docs
DOCS_STAMP := $(DOCS_VENV)/.installed
DOCS_OUT   := build/docs

$(DOCS_STAMP): pyproject.toml uv.lock | $(UV)
	@UV_PROJECT_ENVIRONMENT=$(DOCS_VENV) $(UV) sync --locked --group docs \
	    --python $(PYTHON) --quiet || { echo "make docs: the install from uv.lock failed;" \
	    "if uv says the lock needs updating, run 'make lock' and commit uv.lock" >&2; exit 1; }
	touch $@

docs: $(DOCS_STAMP)
	rm -rf $(DOCS_OUT) docs/_generated docs/gallery docs/api
	MPLBACKEND=Agg $(DOCS_VENV)/bin/python -m sphinx -b html -W --keep-going -n -q \
	    docs $(DOCS_OUT)/html
	@echo "make docs: the site is in $(DOCS_OUT)/html/index.html"

demo: venv
	mkdir -p out
	$(BIN)/morphowound heal --out out/heal.nc --plot out/heal.png

clean:
	rm -rf build dist out .pytest_cache .hypothesis .benchmarks docs/_generated docs/gallery
	find . -path ./$(VENV) -prune -o -type d -name __pycache__ -exec rm -rf {} +
	find . -path ./$(VENV) -prune -o -type d -name "*.egg-info" -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) $(LATEST) $(TOOLS) $(DOCS_VENV)
