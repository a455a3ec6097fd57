"""Property tests of the healing solver across the physical parameter ranges of Table 1."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import morphowound as mw
from morphowound.simulation import tail_tolerance


@st.composite
def table1_parameters(draw):
    t_c = draw(st.floats(2.0, 5.0))
    return mw.parameters(
        k=draw(st.floats(0.0, 0.4)),
        m=draw(st.floats(0.0, 0.2)),
        n=draw(st.floats(0.0, 0.2)),
        f=draw(st.floats(0.0, 0.6)),
        mu=draw(st.floats(0.02, 0.52)),
        q=draw(st.floats(5e-4, 5e-3)),
        t_c=t_c,
        t_m=draw(st.floats(max(5.0, t_c + 0.5), 14.0)),
        a_R=4.0 * draw(st.floats(1.02, 1.3)),
        axial=draw(st.sampled_from(["spring", "spring_intact", "free"])),
    )


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(table1_parameters())
def test_runs_succeed_and_meet_their_conditions(p):
    res = mw.simulate(p, times=[0.0, 1.0, 5.0, 14.0, 25.0])
    assert res.success
    ref = res.reference
    assert np.all(res.wound_radius > 0) and np.all(np.isfinite(res.T_rr))
    assert np.allclose(res.T_rr[:, 0], res.contraction_stress, atol=1e-11, rtol=0)
    assert np.allclose(res.T_rr[:, -1], ref.T_res, atol=1e-11, rtol=0)
    g = res.gamma_r * res.gamma_theta * res.gamma_z
    current = np.pi * (res.r[:, -1] ** 2 - res.r[:, 0] ** 2) * res.axial_stretch * ref.L0
    assert np.allclose(current, res.tissue_volume, rtol=1e-11)
    assert np.all(g > 0)
    assert res.solver["resolution"][-1]["tail"] <= tail_tolerance(res.solver["rtol"])


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(table1_parameters())
def test_default_tolerances_are_within_1e_6_mm_across_the_range(p):
    """The accuracy promise (1e-6 mm) against a much finer run for random parameters.

    It holds inside the model's regime (docs/validity.md). A run that leaves it (e.g. f = 0:
    the wound opens to 28 mm, flagged "opens to") keeps the integrator's relative accuracy
    instead: the error controller works on relative errors, so 1e-7 of a(25)."""
    default = mw.simulate(p, times=[25.0])
    eps = default.solver["resolution"][-1]["cluster_mm"]
    fine = mw.simulate(p, times=[25.0], rtol=1e-10, atol=1e-12, nodes=80, cluster=eps / 2,
                       resolution="fixed")
    error = abs(default.wound_radius[-1] - fine.wound_radius[-1])
    if default.warnings:
        assert error < 1e-7 * fine.wound_radius[-1], default.warnings
    else:
        assert error < 1e-6


@st.composite
def far_parameters(draw):
    """Far beyond Table 1 as well: stiff, soft, fast, slow (issue 10's physics guards)."""
    return mw.parameters(
        k=draw(st.floats(0.0, 5.0)), m=draw(st.floats(0.0, 5.0)), n=draw(st.floats(0.0, 5.0)),
        f=draw(st.floats(0.0, 3.0)), mu=draw(st.floats(0.01, 5.0)),
        q=draw(st.sampled_from([0.0, 1e-4, 2e-3, 0.05])),
        axial=draw(st.sampled_from(["spring", "spring_intact", "free"])))


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          derandomize=True)  # the same inputs in CI as here (no database on a clean clone)
@given(far_parameters())
def test_a_successful_run_is_physical_and_any_other_says_why(p):
    """Never a silent non-physical success: success means finite outputs, 0 < a < b and a
    positive thickness and det G at every output; otherwise the status is closed or
    failed with a message."""
    res = mw.simulate(p, times=[1.0, 5.0, 10.0, 25.0], throw=False, time_limit=3.0)
    if res.success:
        for name in ("wound_radius", "outer_radius", "thickness", "tissue_volume"):
            assert np.all(np.isfinite(res.series[name])), name
        assert np.all(res.wound_radius > 0) and np.all(res.wound_radius < res.outer_radius)
        assert np.all(res.thickness > 0)
        assert np.all(res.gamma_r * res.gamma_theta * res.gamma_z > 0)
        assert np.all(np.isfinite(res.T_rr)) and np.all(np.isfinite(res.T_tt))
    else:
        assert len(res.message) > 20  # says what happened and when
