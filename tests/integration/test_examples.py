"""The examples run as written (imported and called, as scikit-fem does)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _load(name: str):  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location(f"examples_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    sys.modules[f"examples_{name}"] = module  # dataclasses look their module up here
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


def test_healing_run_example(tmp_path):
    result = _load("healing_run").main(str(tmp_path), until=25.0)
    assert (tmp_path / "healing.nc").exists() and (tmp_path / "healing.png").exists()
    # the pinned converged a(25) (tests/validation/test_pinned_radius.py), to the 1e-6 mm
    # accuracy promise of the defaults
    assert result.wound_radius[-1] == pytest.approx(1.5102375858, abs=1e-6)


def test_custom_laws_example():
    mod = _load("custom_laws")
    out = mod.main(until=25.0)
    nh = out["neo-Hookean"]
    # Gent -> neo-Hookean as J_m -> infinity: the difference is O(strain^2 / J_m) ~ 1e-7 mm
    assert out["Gent J_m=1e+06"] == pytest.approx(nh, abs=1e-5)
    # a stiffer law closes less (as mu does, Fig 11); basal radial growth closes more
    assert out["Gent J_m=5"] > nh
    assert out["basal radial growth 0.005/day"] < nh


def test_gent_principal_terms_match_the_energy():
    Gent = _load("custom_laws").Gent
    law = Gent(0.2, 5.0)
    rng = np.random.default_rng(0)
    ar, at, az = rng.uniform(0.7, 1.4, size=(3, 50))
    h = 1e-6
    terms = law.principal_terms(ar, at, az)
    for i, t in enumerate(terms):
        args_p = [ar, at, az]
        args_m = [ar, at, az]
        args_p[i] = args_p[i] * (1 + h)
        args_m[i] = args_m[i] * (1 - h)
        # alpha dW/dalpha by a centred difference in ln(alpha): O(h^2) ~ 1e-12 relative
        fd = (law.energy(*args_p) - law.energy(*args_m)) / (np.log1p(h) - np.log1p(-h))
        assert np.allclose(t, fd, rtol=1e-8)
