"""The version lives in one leaf module, read by the package, its modules and hatch."""

from __future__ import annotations

import ast
import importlib.metadata
import tomllib
from pathlib import Path

import morphowound as mw
from morphowound import _version, sweeps

ROOT = Path(__file__).resolve().parents[2]


def test_version_module_is_a_leaf():
    tree = ast.parse(Path(_version.__file__).read_text())
    imports = [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)]
    assert imports == []


def test_one_version_everywhere():
    assert mw.__version__ == _version.__version__
    assert sweeps.__version__ is _version.__version__
    assert importlib.metadata.version("morphowound") == _version.__version__


def test_hatch_reads_the_version_module():
    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    path = data["tool"]["hatch"]["version"]["path"]
    assert (ROOT / path).resolve() == Path(_version.__file__).resolve()
