"""One integrator source: the compiled and interpreted backends run the same code.

Every step type runs on both backends; the results agree to round-off and the step
counts are equal (the same algorithm, not two implementations). SciPy's BDF is the
independent cross-check of the Radau solution itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import morphowound as mw
from morphowound.materials import NeoHookean

CASES = {
    "healing": (dict(), None, 6.0),
    "mooney_rivlin": (dict(material="mooney_rivlin", c2=0.03), None, 6.0),
    "spring_intact": (dict(axial="spring_intact"), None, 4.0),
    "load_window": (dict(axial="free"), mw.Protocol((mw.AxialCondition("load", 10.0, 3, 5),)),
                    6.0),
    "stretch_window": (dict(), mw.Protocol((mw.AxialCondition("stretch", 0.0, 3, 5),)), 6.0),
    "halt_paper": (dict(remodel="paper"), mw.Protocol((mw.Halt(4.0),)), 8.0),
    "halt_equilibrium": (dict(remodel="equilibrium"), mw.Protocol((mw.Halt(4.0),)), 8.0),
    "cut_remove": (dict(f=0.5), mw.Protocol((mw.Cut(3.0, 5.0),)), 6.0),
    "cut_reheal": (dict(f=0.5, t_c=0.5, t_m=1.0),
                   mw.Protocol((mw.Cut(3.5, 2.0, reheal=True),)), 4.0),
    "quasi_static": (dict(q=0.0), None, 6.0),
    "quasi_static_halt": (dict(q=0.0, remodel="equilibrium"), mw.Protocol((mw.Halt(4.0),)), 6.0),
    "recoiled_start": (dict(start="recoiled"), None, 4.0),
}


@dataclass(frozen=True)
class UserNeoHookean(NeoHookean):
    """The neo-Hookean law as a user-defined class: it runs through the Python law hooks."""


@pytest.mark.parametrize("name", list(CASES))
def test_every_step_type_takes_the_same_steps_on_both_backends(name):
    overrides, protocol, until = CASES[name]
    p = mw.parameters(**overrides)
    times = np.linspace(0.0, until, 9)
    runs = [mw.simulate(p, protocol, until=until, times=times, backend=b)
            for b in ("compiled", "interpreted")]
    a, b = runs
    assert a.solver["backend"] == "compiled" and b.solver["backend"] == "interpreted"
    assert a.status is b.status is mw.Status.SUCCESS
    for key in ("nsteps", "nrejected", "ncalls", "nfev", "njev", "nsegments"):
        assert a.stats[key] == b.stats[key], key
    # the same floating-point operations up to NumPy/LLVM reassociation: round-off only
    np.testing.assert_allclose(a.wound_radius, b.wound_radius, rtol=0, atol=1e-11)
    np.testing.assert_allclose(a.T_rr, b.T_rr, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.gamma_r, b.gamma_r, rtol=0, atol=1e-11)


def test_a_user_law_runs_compiled_and_reproduces_the_builtin_law():
    """A user-defined copy of the neo-Hookean law is traced into the same kernel: it runs
    compiled and gives the built-in numbers exactly (same steps)."""
    p = mw.parameters()
    kw = dict(until=6.0, times=[2.0, 6.0])
    builtin = mw.simulate(p, **kw)
    user = mw.simulate(p, material=UserNeoHookean(p.mu), **kw)
    assert user.solver["backend"] == "compiled"
    np.testing.assert_allclose(user.wound_radius, builtin.wound_radius, rtol=0, atol=1e-13)
    assert user.stats["nsteps"] == builtin.stats["nsteps"]


def test_an_unknown_backend_is_refused():
    with pytest.raises(mw.ParameterError, match="backend"):
        mw.simulate(mw.parameters(), backend="numba")


def test_failure_is_reported_identically_on_both_backends():
    p = mw.parameters(f=1.3, k=2.0, m=0.5)
    kw = dict(nodes=16, resolution="fixed", throw=False, times=np.arange(0.0, 25.1, 1.0))
    a, b = (mw.simulate(p, backend=x, **kw) for x in ("compiled", "interpreted"))
    assert a.status is b.status is mw.Status.FAILED
    assert a.message == b.message
    assert a.times.size == b.times.size > 0


def test_progress_is_reported_alike_on_every_backend_and_method():
    p = mw.parameters()
    seen: dict[str, list[float]] = {}
    for key, kw in {"compiled": dict(backend="compiled"),
                    "interpreted": dict(backend="interpreted"),
                    "bdf": dict(method="bdf")}.items():
        calls: list[float] = []
        mw.simulate(p, until=5.0, times=[5.0], progress=lambda t, end, c=calls: c.append(t),
                    **kw)
        seen[key] = calls
        assert calls and calls[-1] == pytest.approx(5.0) and np.all(np.diff(calls) >= 0)
    # the same steps: reported times differ by round-off amplified by the step-size
    # controller (measured 2e-10 day), far below any step (> 1e-3 day)
    assert seen["compiled"] == pytest.approx(seen["interpreted"], abs=1e-8)


@pytest.mark.parametrize("name", ["halt_equilibrium", "cut_remove", "load_window"])
def test_bdf_agrees_with_radau(name):
    """An independent integrator on the same right-hand side: agreement to the tolerances."""
    overrides, protocol, until = CASES[name]
    p = mw.parameters(**overrides)
    kw = dict(until=until, times=[until], rtol=1e-9, atol=1e-11)
    a = mw.simulate(p, protocol, **kw)
    b = mw.simulate(p, protocol, method="bdf", **kw)
    # both at rtol 1e-9: the time-integration error is ~1e-8 mm (error ~ rtol, numerics.md)
    assert a.wound_radius[-1] == pytest.approx(b.wound_radius[-1], abs=1e-6)
    np.testing.assert_allclose(a.T_rr[-1], b.T_rr[-1], rtol=0, atol=1e-6)


def test_progress_chunks_change_no_step():
    """The integrator stops every few steps to report progress (and let Ctrl-C act); it
    resumes exactly where it stopped, so the run is bitwise the same as without chunks."""
    proto = mw.Protocol((mw.Halt(25.0, "equilibrium"),))
    plain = mw.simulate(mw.parameters(), proto, until=60.0)
    calls = []
    chunked = mw.simulate(mw.parameters(), proto, until=60.0,
                          progress=lambda t, end: calls.append(t))
    assert len(calls) > 20
    np.testing.assert_array_equal(plain.wound_radius, chunked.wound_radius)
    np.testing.assert_array_equal(plain.gamma_theta, chunked.gamma_theta)
    assert plain.stats["nsteps"] == chunked.stats["nsteps"]
