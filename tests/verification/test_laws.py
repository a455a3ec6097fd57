"""Laws written once: every shipped law against an independent computation.

* the stress differences of each strain energy against its closed form written here by
  hand, and against a central finite difference of its energy (the derivation is
  symbolic, the check numerical);
* the limits that reduce a law to the neo-Hookean one (Fung b -> 0, Gent J_m -> inf,
  Mooney-Rivlin c2 = 0) and the growth laws to Eq 24;
* the generated compiled hooks against the generated NumPy hooks (to 1e-12), and whole
  runs on both backends;
* a law defined in this file runs compiled; a ParameterChange acts as named on a law
  passed to simulate, and the result records the laws that ran.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import morphowound as mw
from morphowound import kernels
from morphowound.errors import ParameterError
from morphowound.growth import (
    BasalGrowth,
    MechanosensitiveGrowth,
    SaturatingGrowth,
    growth_from_parameters,
)
from morphowound.lawgen import kernel_laws, law_parameter
from morphowound.lawmath import exp
from morphowound.materials import (
    Fung,
    Gent,
    InvariantEnergy,
    MooneyRivlin,
    NeoHookean,
    StrainEnergy,
)

RNG = np.random.default_rng(7)
AR, AT = RNG.uniform(0.6, 1.6, 40), RNG.uniform(0.6, 1.6, 40)
AZ = 1.0 / (AR * AT)  # incompressible
I1 = AR**2 + AT**2 + AZ**2

CLOSED = {  # (law, T_tt - T_rr, T_zz - T_rr) [MPa], written by hand
    "neo_hookean": (NeoHookean(0.2), 0.2 * (AT**2 - AR**2), 0.2 * (AZ**2 - AR**2)),
    "mooney_rivlin": (MooneyRivlin(0.2, 0.03), 2 * (AT**2 - AR**2) * (0.07 + 0.03 * AZ**2),
                      2 * (AZ**2 - AR**2) * (0.07 + 0.03 * AT**2)),
    "gent": (Gent(0.2, 5.0), 0.2 * (AT**2 - AR**2) / (1 - (I1 - 3) / 5.0),
             0.2 * (AZ**2 - AR**2) / (1 - (I1 - 3) / 5.0)),
    "fung": (Fung(0.2, 1.5), 0.2 * (AT**2 - AR**2) * np.exp(1.5 * (I1 - 3)),
             0.2 * (AZ**2 - AR**2) * np.exp(1.5 * (I1 - 3))),
}


@pytest.mark.parametrize("name", CLOSED)
def test_stress_differences_equal_the_closed_form(name):
    law, d_t, d_z = CLOSED[name]
    got_t, got_z = law.stress_differences(AR, AT, AZ)
    assert np.allclose(got_t, d_t, rtol=1e-13, atol=1e-15)
    assert np.allclose(got_z, d_z, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("name", CLOSED)
def test_principal_terms_are_a_finite_difference_of_the_energy(name):
    """alpha_i dW/dalpha_i by central differences of W(alpha_r, alpha_theta, alpha_z)
    (h = 1e-5: truncation ~1e-10, round-off ~1e-11 at W ~ 0.1 MPa)."""
    law = CLOSED[name][0]
    terms = law.principal_terms(AR, AT, AZ)
    h = 1e-5
    for i, got in enumerate(terms):
        up = [AR.copy(), AT.copy(), AZ.copy()]
        dn = [AR.copy(), AT.copy(), AZ.copy()]
        up[i] *= 1 + h
        dn[i] *= 1 - h
        fd = (law.energy(*up) - law.energy(*dn)) / (2 * h)  # = alpha_i dW/dalpha_i
        assert np.allclose(got, fd, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("law", [Fung(0.2, 1e-9), Gent(0.2, 1e9), MooneyRivlin(0.2, 0.0)])
def test_the_limits_are_the_neo_hookean_law(law):
    ref = NeoHookean(0.2).stress_differences(AR, AT, AZ)
    got = law.stress_differences(AR, AT, AZ)
    assert np.allclose(got, ref, rtol=1e-7, atol=1e-12)


def test_reference_state_with_a_limit_law_equals_the_neo_hookean_closed_forms():
    """Sec 2.3 (Eqs 16-20) solved for the law itself: Fung b -> 0 and Gent J_m -> inf give
    the neo-Hookean reference state (its closed forms, closed_forms.py)."""
    p = mw.parameters()
    nh = mw.solve_reference_state(p)
    for law in (Fung(0.2, 1e-9), Gent(0.2, 1e9)):
        ref = mw.solve_reference_state(p, law)
        assert ref.T_res == pytest.approx(nh.T_res, rel=1e-6)
        assert pytest.approx(nh.B0, rel=1e-8) == ref.B0
    stiff = mw.solve_reference_state(p.with_values(material="fung", fung_b=1.0))
    assert stiff.T_res > nh.T_res * 1.01  # the recoil of a stiffer law needs more tension


GROWTH = [MechanosensitiveGrowth(0.2, 0.1, 0.1, 0.04),
          BasalGrowth(0.2, 0.1, 0.1, 0.04, 0.004, 0.001, -0.002),
          SaturatingGrowth(0.2, 0.1, 0.1, 0.04, 0.05)]


@pytest.mark.parametrize("law", GROWTH, ids=lambda g: type(g).__name__)
def test_growth_rates_against_eq24_written_by_hand(law):
    t_rr, t_tt, t_zz = RNG.normal(0, 0.05, (3, 30))
    gamma = RNG.uniform(0.8, 1.2, (3, 30))
    got = law.log_rates(t_rr, t_tt, t_zz, gamma)
    s = getattr(law, "T_s", None)
    sat = (lambda x: s * np.tanh(x / s)) if s else (lambda x: x)
    want = np.stack([0.2 * sat(t_rr - 0.04), 0.1 * sat(t_tt - 0.04), 0.1 * sat(t_zz)])
    want = want + np.array([[getattr(law, "b_r", 0.0)], [getattr(law, "b_theta", 0.0)],
                            [getattr(law, "b_z", 0.0)]])
    assert np.allclose(got, want, rtol=1e-14, atol=1e-16)


def _hooks(law_m, law_g):
    """The kernel's hook calls, compiled (by address) and interpreted, the constants P and
    the hook vector of the two laws."""
    laws = kernel_laws(law_m, law_g)
    K = kernels.module()
    P = np.concatenate([np.zeros(K.P_LAW),
                        [float(getattr(law_m, f)) for f in mw.lawgen.law_fields(law_m)],
                        [float(getattr(law_g, f)) for f in mw.lawgen.law_fields(law_g)]])
    return K, kernels.namespace(True, laws=laws), P, kernels.hook_vector(laws)


@pytest.mark.parametrize("law_g", GROWTH, ids=lambda g: type(g).__name__)
def test_generated_linearisation_is_the_derivative_of_the_rates(law_g):
    """kappa = d(sum of log rates)/dT_rr at fixed D_t, D_z: compiled hook against a central
    difference (h = 1e-6 MPa) of the compiled rates hook; s0 = sum - kappa T_rr."""
    K, _, P, H = _hooks(NeoHookean(0.2), law_g)
    n = 25
    t_rr, d_t, d_z = RNG.normal(0, 0.05, (3, n))
    y = RNG.normal(0, 0.1, 3 * n + 2)
    kappa, s0, r0, rp, rm = (np.zeros(n), np.zeros(n), np.zeros(3 * n + 2),
                             np.zeros(3 * n + 2), np.zeros(3 * n + 2))
    K.growth_linearisation(t_rr, d_t, d_z, y, P, kappa, s0, H)
    K.growth_log_rates(t_rr, d_t, d_z, y, P, r0, H)
    K.growth_log_rates(t_rr + 1e-6, d_t, d_z, y, P, rp, H)
    K.growth_log_rates(t_rr - 1e-6, d_t, d_z, y, P, rm, H)

    def total(r):
        return r[:n] + r[n:2 * n] + r[2 * n:3 * n]

    assert np.allclose(kappa, (total(rp) - total(rm)) / 2e-6, rtol=1e-7, atol=1e-9)
    assert np.allclose(s0, total(r0) - kappa * t_rr, rtol=1e-12, atol=1e-15)
    assert H[K.H_AFFINE] == (not isinstance(law_g, SaturatingGrowth))


@pytest.mark.parametrize("law_m", [c[0] for c in CLOSED.values()], ids=list(CLOSED))
def test_compiled_and_numpy_hooks_agree(law_m):
    for law_g in GROWTH:
        K, ns, P, H = _hooks(law_m, law_g)
        n = 17
        ar, at = RNG.uniform(0.8, 1.25, (2, n))
        az = 1 / (ar * at)
        a, b = (np.zeros(n), np.zeros(n)), (np.zeros(n), np.zeros(n))
        K.stress_differences(ar, at, az, P, *a, H)
        ns["stress_differences"](ar, at, az, P, *b, H)
        assert np.allclose(a, b, rtol=1e-12, atol=1e-15)
        t_rr, d_t, d_z = RNG.normal(0, 0.05, (3, n))
        y = RNG.normal(0, 0.1, 3 * n + 2)
        for hook, size in (("growth_log_rates", 3 * n + 2),):
            u, v = np.zeros(size), np.zeros(size)
            getattr(K, hook)(t_rr, d_t, d_z, y, P, u, H)
            ns[hook](t_rr, d_t, d_z, y, P, v, H)
            assert np.allclose(u, v, rtol=1e-12, atol=1e-15)
        u, v = (np.zeros(n), np.zeros(n)), (np.zeros(n), np.zeros(n))
        K.growth_linearisation(t_rr, d_t, d_z, y, P, *u, H)
        ns["growth_linearisation"](t_rr, d_t, d_z, y, P, *v, H)
        assert np.allclose(u, v, rtol=1e-12, atol=1e-15)


# a user law, written as the docs say: one formula, a few lines
@dataclass(frozen=True)
class Exponential(InvariantEnergy):
    """W = mu/(2b) (exp(b (I1 - 3)) - 1), by a user (the Fung law under another name)."""

    mu: float = law_parameter(0.2, unit="MPa", low=0.0, low_open=True)
    b: float = law_parameter(1.0, unit="1", low=0.0, low_open=True)

    def W(self, I1, I2):  # type: ignore[no-untyped-def]
        return self.mu / (2 * self.b) * (exp(self.b * (I1 - 3)) - 1)


@pytest.fixture(scope="module")
def fung_run():
    return mw.simulate(mw.parameters(material="fung", fung_b=1.0), times=[10.0, 25.0])


def test_a_user_law_runs_compiled_and_equals_the_shipped_one(fung_run):
    p = mw.parameters()
    res = mw.simulate(p, times=[10.0, 25.0], material=Exponential(0.2, 1.0))
    assert res.solver["backend"] == "compiled"
    assert res.solver["laws"]["material"]["class"].endswith("Exponential")
    assert res.solver["laws"]["material"]["fields"] == {"mu": 0.2, "b": 1.0}
    # the same law by another route: the same steps, the same numbers
    assert np.allclose(res.wound_radius, fung_run.wound_radius, rtol=1e-12)


def test_both_backends_run_every_shipped_law_alike(fung_run):
    """The interpreted backend runs the NumPy hooks generated with the compiled ones: the
    same algorithm, so the same steps; a(t) agrees to round-off (1e-11 relative)."""
    cases = [dict(material="fung", fung_b=1.0), dict(material="gent", gent_Jm=5.0),
             dict(material="mooney_rivlin", c2=0.03), dict(growth="basal", basal_r=0.004),
             dict(growth="saturating", T_sat=0.05)]
    for kw in cases:
        p = mw.parameters(**kw)
        c = fung_run if kw.get("fung_b") else mw.simulate(p, times=[10.0, 25.0])
        i = mw.simulate(p, times=[10.0, 25.0], backend="interpreted")
        assert c.solver["backend"] == "compiled" and i.solver["backend"] == "interpreted"
        assert np.allclose(c.wound_radius, i.wound_radius, rtol=1e-11, atol=0), kw
        assert c.stats["nsteps"] == i.stats["nsteps"], kw


def test_an_untraceable_law_runs_on_its_own_methods_and_says_why():
    @dataclass(frozen=True)
    class Branchy(StrainEnergy):
        """The neo-Hookean law behind a branch on the stretch (no expression for it)."""

        mu: float = 0.2

        def energy(self, ar, at, az):  # type: ignore[no-untyped-def]
            return 0.5 * self.mu * (ar**2 + at**2 + az**2 - 3)

        def principal_terms(self, ar, at, az):  # type: ignore[no-untyped-def]
            return tuple(self.mu * np.where(x > 1, x * x, x**2) for x in (ar, at, az))

    with pytest.warns(mw.lawgen.LawWarning, match="interpreted"):
        res = mw.simulate(mw.parameters(), times=[25.0], material=Branchy(0.2))
    assert res.solver["backend"] == "interpreted"
    ref = mw.simulate(mw.parameters(), times=[25.0])
    assert res.wound_radius[-1] == pytest.approx(ref.wound_radius[-1], abs=1e-8)
    with pytest.raises(ParameterError, match="backend = 'compiled' needs laws"):
        mw.simulate(mw.parameters(), times=[25.0], material=Branchy(0.2), backend="compiled")


def test_a_parameter_change_keeps_the_user_law_and_acts_as_named():
    """The bug of main: any ParameterChange switched a user law back to the parameters'
    (a user NeoHookean(0.3) with a change of f alone ran with mu = 0.2 after day 10)."""
    change = mw.Protocol((mw.ParameterChange(time=10.0, values={"f": 0.3}),))
    base = mw.parameters(mu=0.3)
    user = mw.simulate(mw.parameters(), change, times=[25.0], material=NeoHookean(0.3))
    builtin = mw.simulate(base, change, times=[25.0])
    # same law, same T_res? no: the reference state is solved for the user's material
    assert user.reference.T_res == pytest.approx(builtin.reference.T_res, rel=1e-12)
    assert user.wound_radius[-1] == pytest.approx(builtin.wound_radius[-1], rel=1e-12)
    laws = user.solver["laws"]
    assert laws["material"]["fields"] == {"mu": 0.3}
    assert laws["by_segment"][0]["material"]["fields"] == {"mu": 0.3}
    # a change of the law's own parameter acts on the user law
    stiffen = mw.Protocol((mw.ParameterChange(time=10.0, values={"mu": 0.4}),))
    u2 = mw.simulate(mw.parameters(), stiffen, times=[25.0], material=NeoHookean(0.3))
    b2 = mw.simulate(base, stiffen, times=[25.0])
    assert u2.wound_radius[-1] == pytest.approx(b2.wound_radius[-1], rel=1e-12)
    assert u2.solver["laws"]["by_segment"][0]["material"]["fields"] == {"mu": 0.4}


def test_a_change_of_a_law_parameter_chosen_by_the_parameters_acts():
    p = mw.parameters(growth="basal", basal_r=0.0)
    on = mw.Protocol((mw.ParameterChange(time=5.0, values={"basal_r": 0.004}),))
    res = mw.simulate(p, on, times=[25.0])
    assert res.solver["laws"]["by_segment"][0]["growth"]["fields"]["b_r"] == 0.004
    # growth acts from t_c = 2 day: switched on at day 5 the basal rate closes the wound
    # less than when on throughout, and more than when off
    off = mw.simulate(p, times=[25.0]).wound_radius[-1]
    always = mw.simulate(p.with_values(basal_r=0.004), times=[25.0]).wound_radius[-1]
    assert always + 1e-3 < res.wound_radius[-1] < off - 1e-3


def test_a_user_growth_law_keeps_its_own_T_res():
    p = mw.parameters()
    ref = mw.solve_reference_state(p)
    law = growth_from_parameters(p, ref.T_res)
    same = mw.simulate(p, times=[25.0], growth=law)
    other = mw.simulate(p, times=[25.0], growth=MechanosensitiveGrowth(0.2, 0.1, 0.1, 0.0))
    assert same.wound_radius[-1] == pytest.approx(
        mw.simulate(p, times=[25.0]).wound_radius[-1], rel=1e-12)
    assert abs(other.wound_radius[-1] - same.wound_radius[-1]) > 1e-3


@pytest.mark.parametrize("build, field", [
    (lambda: NeoHookean(-1.0), "mu"), (lambda: NeoHookean(float("nan")), "mu"),
    (lambda: MechanosensitiveGrowth(float("nan"), 0.1, 0.1, 0.04), "k"),
    (lambda: Gent(0.2, 0.0), "J_m"), (lambda: Fung(0.2, -1.0), "b"),
    (lambda: SaturatingGrowth(0.2, 0.1, 0.1, 0.04, 0.0), "T_s"),
])
def test_law_objects_are_validated_where_they_are_built(build, field):
    with pytest.raises(ParameterError, match=rf"\.{field} = .* outside its valid range"):
        build()


def test_a_gent_limit_the_recoil_violates_is_refused():
    """The recoiled skin has I1 - 3 of order 0.01-0.03 near the edge (s = 1.03, a_R/A =
    1.1): J_m = 0.01 leaves no stress there, refused before the run naming the law."""
    with pytest.raises(ParameterError, match=r"Gent \(mu = 0.2, J_m = 0.01\).*domain"):
        mw.simulate(mw.parameters(material="gent", gent_Jm=0.01), times=[25.0])


@pytest.mark.parametrize("backend", ["compiled", "interpreted"])
def test_a_run_leaving_the_gent_domain_ends_failed_and_says_so(backend):
    """Strong contraction without growth compresses the edge until I1 - 3 reaches J_m =
    0.2: the stress is undefined beyond, so the run fails there, naming the law."""
    p = mw.parameters(material="gent", gent_Jm=0.2, f=1.3, k=0.0, m=0.0, n=0.0)
    res = mw.simulate(p, times=[25.0], throw=False, backend=backend)
    assert res.status is mw.Status.FAILED
    assert "edge of the Gent law's domain" in res.message
    assert 2.0 < res.end_time < 25.0  # during contraction, which starts at t_c = 2 day


def test_a_law_parameter_is_an_ordinary_parameter(tmp_path, fung_run):
    """Swept, set from the CLI and written to (and read back from) a parameter file."""
    import json

    from click.testing import CliRunner

    from morphowound.cli import main
    from morphowound.sweeps import sweep

    base = mw.parameters(material="fung")
    ds = sweep([{"fung_b": 1.0}, {"fung_b": 2.0}], base=base, times=[25.0],
               outputs=["wound_radius"])
    runs = ds["wound_radius"].values.ravel()
    assert runs[0] == pytest.approx(fung_run.wound_radius[-1], rel=1e-12)
    assert runs[1] == pytest.approx(
        mw.simulate(base.with_values(fung_b=2.0), times=[25.0]).wound_radius[-1], rel=1e-12)
    out = CliRunner().invoke(main, ["heal", "--set", "material=fung", "--set", "fung_b=1",
                                    "--times", "10,25", "--json"])
    assert out.exit_code == 0, out.output
    summary = json.loads(out.output)
    assert summary["wound_radius"] == pytest.approx(list(fung_run.wound_radius), rel=1e-12)
    assert summary["laws"]["material"] == {"class": "morphowound.materials.Fung",
                                           "fields": {"mu": 0.2, "b": 1.0},
                                           "chosen_by": "parameters"}
    path = tmp_path / "fung.toml"
    mw.save_parameters(base.with_values(fung_b=1.5), path)
    back = mw.load_parameters(path)
    assert back.material == "fung" and back.fung_b == 1.5


def test_the_reference_state_is_that_of_the_law_and_its_own_parameters():
    """Chosen by the parameters or passed in, the same law gives the same reference state
    (the cache of the first keyed every constant of the law, not only mu and c2: gent_Jm
    = 5 once reused the state of gent_Jm = 10)."""
    p = mw.parameters()
    for kw, law in ((dict(material="gent", gent_Jm=5.0), Gent(0.2, 5.0)),
                    (dict(material="fung", fung_b=2.0), Fung(0.2, 2.0))):
        chosen = mw.solve_reference_state(p.with_values(**kw))
        given = mw.solve_reference_state(p, law)
        assert chosen.T_res == pytest.approx(given.T_res, rel=1e-13)
        assert pytest.approx(given.B0, rel=1e-13) == chosen.B0
    assert (mw.solve_reference_state(p.with_values(material="gent", gent_Jm=5.0)).T_res
            != mw.solve_reference_state(p.with_values(material="gent", gent_Jm=10.0)).T_res)


def test_a_new_law_traced_from_several_threads_at_once_runs_compiled_in_each():
    """Tracing patches SymPy for its duration; concurrent first runs of one new law (a
    threaded sweep) each get the compiled kernel, none a spurious fallback."""
    from concurrent.futures import ThreadPoolExecutor

    @dataclass(frozen=True)
    class Quartic(InvariantEnergy):
        mu: float = law_parameter(0.2, unit="MPa", low=0.0, low_open=True)

        def W(self, I1, I2):  # type: ignore[no-untyped-def]
            return 0.5 * self.mu * (I1 - 3) + 0.01 * (I1 - 3) ** 2

    with ThreadPoolExecutor(4) as pool:
        found = list(pool.map(lambda _: kernel_laws(Quartic(0.2), GROWTH[0]), range(4)))
    assert len({f.key for f in found}) == 1
