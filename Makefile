# morphowound developer tasks. `make test` is the one command CI runs (.ci/run).
#
#   make venv       create .venv (if missing) and install the package with its test extra
#   make test       lint (ruff), types (mypy) and the fast suite (everything not marked slow)
#   make test-slow  the whole suite, slow verification included
#   make demo       the main job: a default healing run -> out/heal.nc, out/heal.png, summary
#   make clean      remove caches and build outputs (keeps .venv); distclean also removes .venv

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PYTEST := $(BIN)/python -m pytest

.PHONY: venv test test-slow demo clean distclean

venv: $(STAMP)

# Created only when missing; an existing environment is reused as it is.
$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# Re-installed only when pyproject.toml is newer than the stamp (editable install:
# source changes need no re-install).
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	@echo "compiling the kernels once (numba caches it on disk)..."
	$(BIN)/python -c "import morphowound as mw; mw.simulate(mw.parameters(), until=3, times=[3])"
	touch $@

test: venv
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/mypy
	$(PYTEST) -q -m "not slow"

test-slow: venv
	$(PYTEST) -q

demo: venv
	mkdir -p out
	$(BIN)/morphowound heal --out out/heal.nc --plot out/heal.png

clean:
	rm -rf build dist out .pytest_cache .hypothesis .benchmarks
	find . -path ./$(VENV) -prune -o -type d -name __pycache__ -exec rm -rf {} +
	find . -path ./$(VENV) -prune -o -type d -name "*.egg-info" -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
