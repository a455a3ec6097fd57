"""The physical domain of a state as a terminal event (issue 10, docs/validity.md).

A run ends as ``failed`` when a growth stretch, the axial stretch or the hoop stretch of
the edge leaves [1/1000, 1000] (annulus.STRETCH_LIMIT). The event time is located on the
integrator's dense output; it is checked here against SciPy's BDF, whose event location
(a root finder on its own interpolant) shares nothing with the Radau kernel.
"""

from __future__ import annotations

import numpy as np
import pytest

import morphowound as mw
from morphowound import annulus
from morphowound.protocols import AxialCondition, Protocol
from morphowound.simulation import _unphysical_output

#: a +1000 N axial load from day 5 (pressure therapy is +-10 N): lambda grows past 1000
THICKENING = Protocol((AxialCondition("load", 1000.0, 5.0, 20.0),))


def _thickening(**kw: object) -> mw.Result:
    return mw.simulate(mw.parameters(axial="free"), THICKENING, throw=False, **kw)  # type: ignore[arg-type]


def test_the_thickness_bound_ends_the_run_where_an_independent_integrator_puts_it():
    radau = _thickening(rtol=1e-9, atol=1e-11)
    bdf = _thickening(rtol=1e-9, atol=1e-11, method="bdf")
    for res in (radau, bdf):
        assert res.status is mw.Status.FAILED
        assert "thickened to 1000 times its thickness" in res.message
        assert "t = 19.461" in res.message
        # the outputs stop before the event, inside the domain
        assert res.times[-1] < res.end_time < 20.0
        assert np.all(res.axial_stretch < annulus.STRETCH_LIMIT)
    # observed: 6.1e-8 day apart (BDF's own error at rtol 1e-9; Radau at 1e-9 and 1e-10
    # agree to 7e-11): 1e-6 day leaves a factor of 16
    assert radau.end_time == pytest.approx(bdf.end_time, abs=1e-6)
    # at the default tolerance the event is 3.9e-7 day from the rtol 1e-10 run
    assert _thickening().end_time == pytest.approx(radau.end_time, abs=2e-6)


def test_the_domain_event_is_one_algorithm_on_both_backends():
    # a fixed grid: adaptive refinement of this extreme on the interpreted backend would
    # take longer than the time limit
    compiled = mw.simulate(mw.parameters(k=1e6), throw=False, resolution="fixed")
    interpreted = mw.simulate(mw.parameters(k=1e6), throw=False, backend="interpreted",
                              resolution="fixed")
    for res in (compiled, interpreted):
        assert res.status is mw.Status.FAILED
        assert "growth stretch gamma_r = 0.001" in res.message
        assert 2.0 < res.end_time < 2.001  # growth (k = 1e6 per day) starts on day 2
    assert compiled.end_time == pytest.approx(interpreted.end_time, rel=1e-12)


def test_a_compressive_load_that_thins_the_dermis_ends_at_the_lower_bound():
    res = mw.simulate(mw.parameters(axial="free"),
                      Protocol((AxialCondition("load", -1e5, 5.0, 20.0),)), throw=False)
    assert res.status is mw.Status.FAILED
    assert "thinned to 1/1000 of its thickness L0" in res.message
    assert np.all(res.axial_stretch > 1 / annulus.STRETCH_LIMIT)


@pytest.mark.parametrize(("component", "value", "inside"), [
    (0, np.log(999.0), True), (0, np.log(1001.0), False), (5, -np.log(1001.0), False),
    (-1, 1e-3 * 1.001, True), (-1, 1e-3 * 0.999, False), (-1, 1001.0, False),
    (-2, 999.0 * 4.0, True), (-2, 1001.0 * 4.0, False)])
def test_the_domain_of_one_component(component: int, value: float, inside: bool):
    y = np.zeros(3 * 4 + 2)
    y[-2], y[-1] = 4.0, 1.0  # a = A0 = 4 mm, lambda = 1
    y[component] = value
    assert (annulus.outside_domain(y, 4.0) == -1) is inside


def test_every_output_of_a_result_is_checked_for_a_physical_state():
    res = mw.simulate(mw.parameters(), until=5.0)
    assert _unphysical_output(res.times, res.series, res.fields) is None

    def corrupt(series: str, i: int, value: float) -> str | None:
        s = {k: v.copy() for k, v in res.series.items()}
        s[series][i] = value
        return _unphysical_output(res.times, s, res.fields)

    t3 = f"t = {res.times[3]:g} day"
    assert t3 in (corrupt("wound_radius", 3, np.nan) or "")
    assert "inverted" in (corrupt("wound_radius", 3, res.outer_radius[3] + 1.0) or "")
    assert "inverted" in (corrupt("wound_radius", 3, 0.0) or "")
    assert "thickness" in (corrupt("thickness", 3, -1e-3) or "")
    f = {k: v.copy() for k, v in res.fields.items()}
    f["gamma_z"][4, 2] = -1.0
    assert "det G" in (_unphysical_output(res.times, res.series, f) or "")


def test_leaving_the_domain_is_no_artefact_of_the_grid():
    """f = 1.3, k = 2, m = 0.5 grows gamma_r past 1000 in the edge layer on day 11.47: the
    adaptive grid (16 -> 24 nodes, resolved) and a fixed 160-node grid clustered three
    times finer at rtol 1e-8 put the event 4.7e-8 day apart (1e-6: the rtol 1e-6 run's
    time-integration error, cf. the thickening case)."""
    p = mw.parameters(f=1.3, k=2.0, m=0.5)
    adaptive = mw.simulate(p, times=[25.0], nodes=16, throw=False)
    cluster = adaptive.solver["resolution"][-1]["cluster_mm"] / 3
    fine = mw.simulate(p, times=[25.0], nodes=160, resolution="fixed", cluster=cluster,
                       rtol=1e-8, atol=1e-10, throw=False)
    for res in (adaptive, fine):
        assert res.status is mw.Status.FAILED and "growth stretch gamma_r = 1e+03" in res.message
    assert adaptive.solver["resolution"][-1]["tail"] <= 1e-5  # resolved where it left
    assert adaptive.end_time == pytest.approx(fine.end_time, abs=1e-6)
