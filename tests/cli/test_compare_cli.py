"""`morphowound fit --posterior` and `morphowound compare` as a user types them: the JSON
keys, the chain file, the convergence warning, and bad input (exit 2, the option named)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import pytest
from click.testing import CliRunner

from morphowound.cli import main

ROOT = str(Path(__file__).resolve().parents[2])
HEALING = ROOT + "/examples/data/identifiability/daily_radii_healing.csv"
FUNG = ROOT + "/examples/data/bayes/daily_radii_fung.csv"


def _run(*args: str):  # type: ignore[no-untyped-def]
    return CliRunner().invoke(main, list(args))


@pytest.mark.parametrize("args,says", [
    (["fit", HEALING, "--free", "k", "--draws", "100"], "--draws need --posterior"),
    (["fit", HEALING, "--free", "k", "--prior", "k=normal:0.2,0.1"], "--prior need"),
    (["fit", HEALING, "--free", "k", "--posterior", "--prior", "k=cauchy:0,1"], "cauchy"),
    (["fit", HEALING, "--free", "k", "--posterior", "--cut", "1at25"], "RADIUS@DAY"),
    (["fit", HEALING, "--free", "k", "--posterior", "--chain", "x.txt"], "--chain"),
    (["compare", HEALING, "--model", "free k"], "at least two models"),
    (["compare", HEALING, "--model", "free k", "--model", "material=fung"],
     "names no free parameter"),
    (["compare", HEALING, "--model", "free k", "--model", "material=fung; k f"],
     "is not NAME=VALUE"),
    (["compare", HEALING, "--model", "free k", "--model", "material=rubber; free k"],
     "rubber"),
    (["fit", HEALING, "--free", "k", "--posterior", "--workers", "0"],
     "--workers must be an integer >= 1, got 0"),
    (["compare", HEALING, "--model", "free k", "--model", "free k f", "--workers", "0"],
     "--workers must be an integer >= 1, got 0"),
])
def test_bad_input_exits_2_naming_it(args: list[str], says: str) -> None:
    out = _run(*args)
    assert out.exit_code == 2, out.output
    assert says in out.output


def test_noise_options_refuse_what_contradicts(tmp_path: Path) -> None:
    data = tmp_path / "nosd.csv"
    data.write_text("day,radius\n5,4.0\n10,3.0\n15,2.0\n")
    out = _run("fit", str(data), "--free", "k", "--posterior", "--noise", "known")
    assert out.exit_code == 2 and "needs the measurement sd" in out.output
    out = _run("fit", str(data), "--free", "k", "--posterior", "--noise", "estimate",
               "--sd", "0.01")
    assert out.exit_code == 2 and "noise = 'estimate' asks to estimate it" in out.output
    out = _run("fit", str(data), "--free", "k", "--noise", "estimate")
    assert out.exit_code == 2 and "--noise need --posterior" in out.output
    out = _run("compare", HEALING, "--noise", "sometimes", "--model", "free k", "--model",
               "free f")
    assert out.exit_code == 2 and "sometimes" in out.output


def test_fit_posterior_without_sd_samples_sigma(tmp_path: Path) -> None:
    """Data without an sd column: `fit --posterior` samples the noise sd too, and says so
    in its JSON (posterior.sigma [mm], noise.mode)."""
    rows = [line for line in Path(HEALING).read_text().splitlines()
            if line and not line.startswith("#")]
    head = rows[0].split(",")
    keep = [i for i, name in enumerate(head) if name != "sd"]
    data = tmp_path / "nosd.csv"
    data.write_text("\n".join(",".join(r.split(",")[i] for i in keep) for r in rows) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        out = _run("fit", str(data), "--free", "f", "--set", "k=0.25", "--posterior",
                   "--draws", "80", "--tune", "5", "--walkers", "8", "--starts", "1",
                   "--no-profile", "--json", "--prior", "sigma=loguniform:0.001,0.1")
    assert out.exit_code == 0, out.output
    got = json.loads(out.stdout)
    assert set(got["posterior"]) == {"f", "sigma"}
    assert 0.001 <= got["posterior"]["sigma"]["interval"][0] < 0.1
    assert got["noise"]["mode"] == "estimated" and got["noise"]["unit"] == "mm"
    assert got["priors"]["sigma"].startswith("sigma: loguniform (low 0.001, high 0.1)")
    assert got["reduced_chi2"] is None  # the fit estimated the sd: no chi2 test


def test_fit_posterior_json_chain_and_warning(tmp_path: Path) -> None:
    chain = tmp_path / "chain.nc"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # arviz's notice, in the test process
        out = _run("fit", HEALING, "--free", "f", "--set", "k=0.25", "--posterior",
                   "--draws", "80", "--tune", "5", "--walkers", "8", "--starts", "1",
                   "--no-profile", "--json", "--chain", str(chain))
    assert out.exit_code == 0, out.output
    got = json.loads(out.stdout)
    post = got["posterior"]["f"]
    assert set(post) == {"mean", "sd", "median", "interval"}
    assert post["interval"][0] < got["estimates"]["f"] < post["interval"][1]
    assert set(got["rhat"]) == {"f"} and set(got["ess"]) == {"f"}
    for key in ("aic", "bic", "reduced_chi2", "p_value", "loo", "acceptance"):
        assert key in got
    assert got["sampler"]["walkers"] == 8 and got["sampler"]["steps"] == 10
    assert got["chain"] == str(chain) and chain.stat().st_size > 0
    # 8 walkers x 10 steps cannot pass the checks: the warning says so on stderr
    assert not got["converged"]
    assert "warning: the posterior of f did not converge" in out.stderr


def test_compare_ranks_the_generating_law_first(tmp_path: Path) -> None:
    """Fung data (b = 1.5): neo-Hookean with f free cannot fit them (at the same k and f
    the Fung curve is 0.16 mm = 16 sd wider at day 10), the Fung law with b = 1.5 fixed
    can: a clear elpd difference."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        out = _run("compare", FUNG, "--set", "k=0.25", "--model", "label=nh; free f",
                   "--model", "label=fung; material=fung; fung_b=1.5; free f",
                   "--draws", "96", "--tune", "6", "--walkers", "8", "--starts", "1",
                   "--json")
    assert out.exit_code == 0, out.output
    got = json.loads(out.stdout)
    assert [m["label"] for m in got["models"]] == ["fung", "nh"]
    assert got["choice"] == "fung"
    first, second = got["models"]
    assert second["elpd_diff"] > 4.0 and first["elpd_diff"] == 0.0
    assert second["aic"] > first["aic"]
    assert "favour the first clearly" in got["verdict"]


def test_fit_posterior_on_worker_processes_draws_the_same_chain() -> None:
    """--workers 2 runs the model in a pool of two processes: the same runs, so the same
    walkers, draws and diagnostics as in this process (only the timings differ)."""
    args = ["fit", HEALING, "--free", "f", "--set", "k=0.25", "--posterior", "--draws", "80",
            "--tune", "5", "--walkers", "8", "--starts", "1", "--no-profile", "--json"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        here, there = _run(*args), _run(*args, "--workers", "2")
    assert here.exit_code == there.exit_code == 0, there.output
    a, b = json.loads(here.stdout), json.loads(there.stdout)
    for key in ("posterior", "rhat", "ess", "acceptance", "estimates", "loo"):
        assert a[key] == b[key], key
    assert a["sampler"]["evaluations"] == b["sampler"]["evaluations"]


@pytest.mark.parametrize("command", [
    ["fit", HEALING, "--free", "f", "--set", "k=0.25", "--posterior", "--draws", "40",
     "--tune", "2", "--walkers", "8", "--starts", "1", "--no-profile", "--json"],
    ["fit", HEALING, "--free", "f", "--set", "k=0.25", "--starts", "1", "--no-profile",
     "--json"],
    ["compare", HEALING, "--model", "free f", "--model", "free f m", "--set", "k=0.25",
     "--draws", "40", "--tune", "2", "--walkers", "8", "--starts", "1", "--json"],
])
def test_workers_sends_the_runs_to_a_pool_of_that_many_processes(monkeypatch, command):
    """--workers N opens batch.process_pool(N) and every batch of runs goes to it (a
    thread pool that counts its tasks stands in for the processes here)."""
    import contextlib
    from concurrent.futures import ThreadPoolExecutor

    import morphowound.batch

    opened: list[int] = []
    tasks: list[int] = []

    class Counting(ThreadPoolExecutor):
        def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def, override]
            tasks.append(1)
            return super().submit(fn, *args, **kwargs)

    @contextlib.contextmanager
    def fake(processes, *, name="processes"):  # type: ignore[no-untyped-def]
        opened.append(processes)
        with Counting(2) as pool:
            yield pool

    monkeypatch.setattr(morphowound.batch, "process_pool", fake)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        out = _run(*command, "--workers", "3")
    assert out.exit_code == 0, out.output
    assert opened == [3] and len(tasks) > 0
