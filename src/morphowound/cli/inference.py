"""``morphowound fit``, ``design`` and ``identifiability``: what data say about the
parameters, and which experiment says more."""

from __future__ import annotations

import json
import sys
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from pathlib import Path

import click

from .._io import check_output_folder
from ..errors import ParameterError
from ..options import SolverOptions
from ..parameters import Parameters
from ..protocols import Cut, Protocol
from .app import main
from .options import (
    IMAGE_FORMATS,
    check_output,
    float_list,
    guard,
    params_of,
    params_option,
    plausible,
    process_pool_of,
    processes_option,
    protocol_of,
    save_figure,
    set_option,
    solver_options,
    solver_options_of,
    strict_option,
    write_all,
)


@main.command()
@click.argument("data", type=click.Path(dir_okay=False))
@click.argument("more_free", nargs=-1, metavar="")
@click.option("--free", "free", multiple=True, required=True, metavar="NAME [NAME ...]",
              help="The parameters to fit, e.g. --free k f (or --free k --free f, --free k,f).")
@params_option
@set_option
@click.option("--observable", type=click.Choice(["radius", "area"]), default=None,
              help="Fit the radius [mm] or the area [mm2] column (default: the one the file "
                   "has).")
@click.option("--sd", type=float, default=None,
              help="One sd for every row [unit of the observable]; overrides an sd column. "
                   "Without both the sd is estimated from the residuals.")
@click.option("--bounds", "bounds", multiple=True, metavar="NAME=LOW,HIGH",
              help="Search range of a free parameter (default: its physical range, an open "
                   "upper end capped at 10x the base value). Repeatable.")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml", help="The experiments of every wound (docs/protocols.md).")
@click.option("--until", type=float, default=None,
              help="End of the runs [day] (default: the last data day).")
@click.option("--starts", type=int, default=4, show_default=True,
              help="Optimiser starts: the base values and Latin-hypercube points.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the starts.")
@click.option("--level", type=float, default=0.95, show_default=True,
              help="Confidence level of the profile-likelihood intervals.")
@click.option("--no-profile", "no_profile", is_flag=True,
              help="Estimates and covariance only (no profiles, no intervals).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="FILE.png",
              help="Draw the fit with its residuals to FILE, and the profiles to "
                   "FILE.profiles.png (same suffix).")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"estimates", "intervals", "cost", "status", "reduced_chi2", '
                   '"p_value", "aic", "bic", ...} as JSON (with --posterior also '
                   '"posterior", "rhat", "ess", "loo", ...).')
@click.option("--posterior", "with_posterior", is_flag=True,
              help="Also sample the posterior (emcee ensemble; docs/bayes.md): means, sds, "
                   "95 % intervals, R-hat, ESS, PSIS-LOO. Without an sd (a column or --sd) "
                   "the noise sd is sampled too (see --noise).")
@click.option("--noise", type=click.Choice(["auto", "known", "estimate"]), default="auto",
              show_default=True,
              help="With --posterior: the measurement sd is known (the sd column or --sd; "
                   "refused without), estimated (one sd 'sigma' for every row, sampled with "
                   "the parameters, an sd column unused), or auto: known when the data give "
                   "it, else estimated.")
@click.option("--draws", type=int, default=6000, show_default=True,
              help="With --posterior: draws kept (walkers x steps).")
@click.option("--tune", type=int, default=150, show_default=True,
              help="With --posterior: steps of every walker discarded first.")
@click.option("--walkers", type=int, default=None,
              help="With --posterior: walkers (default max(16, 4 x free), even).")
@click.option("--prior", "prior_texts", multiple=True, metavar="NAME=KIND:A,B",
              help="With --posterior: the prior of a free parameter, KIND uniform:LOW,HIGH, "
                   "loguniform:LOW,HIGH, normal:MEAN,SD or lognormal:MEDIAN,SIGMA (default: "
                   "uniform on the search range); NAME sigma: of the estimated noise sd "
                   "[unit of the observable] (default: loguniform from 1e-4 to 1 x the "
                   "largest data value). Repeatable.")
@click.option("--chain", "chain_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.nc", help="With --posterior: write the chains as ArviZ "
                                      "InferenceData NetCDF (arviz.from_netcdf reads it).")
@click.option("--cut", "cut_text", default=None, metavar="RADIUS@DAY",
              help="With --posterior: how much the radii after a rewounding cut of RADIUS "
                   "[mm] at DAY would narrow the posterior, and the band of those radii.")
@processes_option
@strict_option
@solver_options
@guard
def fit(data: str, more_free: Sequence[str], free: Sequence[str], params_file: str | None,
        sets: Sequence[str], observable: str | None, sd: float | None, bounds: Sequence[str],
        protocol_file: str | None, until: float | None, starts: int, seed: int, level: float,
        no_profile: bool, plot: str | None, as_json: bool, with_posterior: bool, noise: str,
        draws: int, tune: int, walkers: int | None, prior_texts: Sequence[str],
        chain_file: str | None,
        cut_text: str | None, workers: int | None, strict: bool, rtol: float | None,
        nodes: int | None, resolution: str | None, time_limit: float) -> None:
    """Fit parameters to measured wound radii or areas (DATA.csv: day, radius [mm] or
    area [mm2], optional sd and wound columns), by weighted least squares from several
    starts, with profile-likelihood intervals (docs/calibration.md).

    An interval end that the profile does not reach within the bounds is open (null in
    the JSON): the parameter is not identifiable there. With the sd known (a column or
    --sd) the fit reports the reduced chi2 and a goodness-of-fit p-value; below 0.001 the
    model is rejected: status poor_fit and a warning. Exit status 0 for a fit (also with
    open ends or a poor fit), 1 when the fit failed, 2 for bad input (the data's line and
    column named).
    """
    from ..inference.calibration import REJECT_P, parse_bounds
    from ..inference.calibration import fit as fit_parameters

    names = [n.strip() for text in (*free, *more_free) for n in text.split(",") if n.strip()]
    check_output(plot, "--plot", IMAGE_FORMATS)
    base = params_of(params_file, sets)
    plausible(base, strict)  # (the start of the fit: its estimates are the data's)
    protocol = protocol_of(protocol_file, (), (), None, False) if protocol_file else None
    if with_posterior:
        with process_pool_of(workers) as executor:
            _fit_posterior(data, names, base, observable, sd,
                           parse_bounds(bounds) or None, protocol, until, starts, seed, level,
                           not no_profile, plot, as_json, draws, tune, walkers, prior_texts,
                           chain_file, cut_text,
                           solver_options_of(rtol, nodes, resolution, time_limit), noise,
                           executor)
        return
    ctx = click.get_current_context()
    given = [f"--{name.replace('_texts', '').replace('_file', '').replace('_text', '')}"
             for name in ("noise", "draws", "tune", "walkers", "prior_texts", "chain_file",
                          "cut_text")
             if ctx.get_parameter_source(name) is not click.core.ParameterSource.DEFAULT]
    if given:
        raise ParameterError(f"{', '.join(given)} need --posterior", name=given[0],
                             value=None, valid="with --posterior")
    with process_pool_of(workers) as executor:
        result = fit_parameters(data, names, base=base, observable=observable, sd=sd,
                                bounds=parse_bounds(bounds) or None,
                                protocol=protocol, until=until, starts=starts, seed=seed,
                                level=level, profile=not no_profile, executor=executor,
                                options=solver_options_of(rtol, nodes, resolution,
                                                          time_limit))
    written: list[str] = []
    if plot:
        from ..figures.calibration import plot_fit, plot_profiles

        save_figure(plot_fit(result), plot)
        written.append(plot)
        if result.profiles:
            second = str(Path(plot).with_suffix(".profiles" + Path(plot).suffix))
            save_figure(plot_profiles(result), second)
            written.append(second)
    if as_json:
        click.echo(json.dumps(result.to_json(), allow_nan=False))
    else:
        click.echo(result.table())
        for path in written:
            click.echo(f"wrote {path}")
    if result.status == "poor_fit":
        click.echo(f"warning: the model is rejected by the data ({result.goodness_text()}, "
                   f"below {REJECT_P:g}): the estimates are the model's best, its intervals are "
                   "not to be trusted; check the protocol, the sd and which parameters are "
                   "free", err=True)
    if result.status == "failed":
        click.echo(f"fit failed: {result.message}", err=True)
        sys.exit(1)


def report_warnings(caught: Sequence[warnings.WarningMessage]) -> None:
    """Print the warnings of a posterior or a comparison on stderr, ``warning: ...``,
    once per category with the count of the others (a draw beyond the model's regime
    warns in each of its runs)."""
    kinds: dict[type[Warning], list[str]] = {}
    for w in caught:
        kinds.setdefault(w.category, []).append(str(w.message))
    for messages in kinds.values():
        for text in dict.fromkeys(messages[:1] if len(messages) > 3 else messages):
            more = f" (and {len(messages) - 1} more like it)" if len(messages) > 3 else ""
            click.echo(f"warning: {text}{more}", err=True)


def _cut_of(text: str) -> Cut:
    """``RADIUS@DAY`` -> a Cut of RADIUS [mm] at DAY [day]."""
    radius, at, day = text.partition("@")
    try:
        if not at:
            raise ValueError
        return Cut(radius=float(radius), time=float(day))
    except ValueError:
        raise ParameterError(f"--cut expects RADIUS@DAY (e.g. 1@25: a 1 mm cut at day 25), "
                             f"got {text!r}", name="--cut", value=text,
                             valid="RADIUS@DAY") from None


def _fit_posterior(data: str, names: list[str], base: Parameters, observable: str | None,
                   sd: float | None, bounds: dict[str, tuple[float, float]] | None,
                   protocol: Protocol | None, until: float | None, starts: int, seed: int,
                   level: float, profile: bool, plot: str | None, as_json: bool, draws: int,
                   tune: int, walkers: int | None, prior_texts: Sequence[str],
                   chain_file: str | None, cut_text: str | None,
                   options: SolverOptions, noise: str = "auto",
                   executor: Executor | None = None) -> None:
    """``fit --posterior``: the fit, the posterior, its files and report."""
    from ..inference.bayes import parse_priors, plot_posterior, posterior

    check_output(chain_file, "--chain", ("nc",))
    cut = _cut_of(cut_text) if cut_text is not None else None
    priors = {k: f"{kind}:{a!r},{b!r}" for k, (kind, a, b) in parse_priors(prior_texts).items()}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = posterior(data, names, priors=priors or None, draws=draws, tune=tune,
                           walkers=walkers, seed=seed, base=base, observable=observable,
                           sd=sd, bounds=bounds, protocol=protocol, until=until,
                           starts=starts, profile=profile, level=level, noise=noise,
                           executor=executor, options=options)
        narrowing = result.cut_narrowing(cut) if cut is not None else None
        jobs: list[tuple[str, Callable[[], object]]] = []
        if chain_file:
            jobs.append((chain_file, lambda: result.to_netcdf(chain_file)))
        if plot:
            from ..figures.calibration import plot_profiles

            fig = plot_posterior(result)
            jobs.append((plot, lambda: save_figure(fig, plot)))
            if result.fit.profiles:
                second = str(Path(plot).with_suffix(".profiles" + Path(plot).suffix))
                jobs.append((second, lambda: save_figure(plot_profiles(result.fit), second)))
        written = write_all(jobs)  # all or none
    if as_json:
        out = result.to_json()
        out["cut_narrowing"] = narrowing.to_json() if narrowing is not None else None
        out["chain"] = chain_file
        click.echo(json.dumps(out, allow_nan=False))
    else:
        click.echo(result.table())
        if narrowing is not None:
            ratio = ", ".join(f"{k} x {v:.3g}" for k, v in narrowing.ratio.items())
            c = narrowing.cut
            click.echo(f"\na cut of {c.radius:g} mm at day {c.time:g} (radii on days "
                       f"+{', +'.join(f'{x:g}' for x in narrowing.after)}, sd "
                       f"{narrowing.sd:g} mm) would narrow the posterior sd: {ratio} (weights' "
                       f"ESS {narrowing.weight_ess:.0f} of {narrowing.draws}); the 95 % band "
                       f"of those radii is {narrowing.spread.min():.3g}-"
                       f"{narrowing.spread.max():.3g} mm wide")
        for path in written:
            click.echo(f"wrote {path}")
    report_warnings(caught)
    if result.fit.status == "poor_fit":
        click.echo("warning: the model is rejected by the data "
                   f"({result.fit.goodness_text()}): the posterior assumes the model is right",
                   err=True)


@main.command("design")
@click.argument("more_free", nargs=-1, metavar="")
@click.option("--free", "free", multiple=True, metavar="NAME [NAME ...]",
              help="The parameters to learn (default k f): --free k f, --free k,f.")
@params_option
@set_option
@click.option("--cut-days", "cut_days", default="10,15,20,25", show_default=True,
              metavar="T1,T2,...", help="Candidate rewounding days [day].")
@click.option("--cut-radii", "cut_radii", default="0.5,1,2", show_default=True,
              metavar="R1,R2,...", help="Candidate cut radii [mm].")
@click.option("--sd", type=float, default=0.01, show_default=True,
              help="sd of the healing radii [mm].")
@click.option("--cut-sd", "cut_sd", type=float, default=None,
              help="sd of the post-cut radii [mm] (default: --sd).")
@click.option("--healing-days", "healing_days", default=None, metavar="D1,D2,...",
              help="Days of the healing radii [day] (default 1,2,...,25).")
@click.option("--after", default="0.1,0.25,0.5,1,2,3,5", show_default=True,
              metavar="DT1,DT2,...", help="Post-cut samples: the radii at the cut day + "
                                          "these [day].")
@click.option("--until", type=float, default=30.0, show_default=True,
              help="Last observation day [day]; a cut must come before it.")
@click.option("--partner", "partner", multiple=True, metavar="NAME=VALUE",
              help="The ridge partner's value of a free parameter (the others are fitted "
                   "to the healing curve); default: the first free parameter 1.96 "
                   "healing-only standard errors lower. Repeatable.")
@click.option("--reheal", is_flag=True,
              help="After the cut contraction restarts (default: the option rewound).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="FILE.png",
              help="Draw the information and separation of each candidate and the best "
                   "cut's recoil.")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"best": {...}, "candidates": [...], ...} as JSON.')
@strict_option
@solver_options
@guard
def design_command(more_free: Sequence[str], free: Sequence[str], params_file: str | None,
                   sets: Sequence[str], cut_days: str, cut_radii: str, sd: float,
                   cut_sd: float | None, healing_days: str | None, after: str, until: float,
                   partner: Sequence[str], reheal: bool, plot: str | None,
                   as_json: bool, strict: bool, rtol: float | None, nodes: int | None,
                   resolution: str | None, time_limit: float) -> None:
    """Rate candidate rewounding cuts (day, radius) by what their recoil adds to healing
    data: the Fisher information of the free parameters (ln det gain over healing only,
    from finite-difference sensitivities) and the separation of the recoils of two
    parameter sets with the same healing curve; name the best (docs/identifiability.md).

    A candidate that cannot run (a cut outside the tissue, a day not before --until) is
    listed as infeasible. Exit status 0 with a best candidate, 2 for bad input or when
    no candidate is feasible.
    """
    from ..inference.experiment_design import DEFAULT_HEALING_DAYS, design_experiment

    names = [n.strip() for text in (*free, *more_free) for n in text.split(",") if n.strip()]
    names = names or ["k", "f"]
    check_output(plot, "--plot", IMAGE_FORMATS)
    base = params_of(params_file, sets)
    plausible(base, strict)
    fixed: dict[str, float] = {}
    for text in partner:
        key, eq, value = text.partition("=")
        try:
            fixed[key.strip()] = float(value)
        except ValueError:
            raise ParameterError(f"--partner expects NAME=VALUE, got {text!r}",
                                 name="--partner", value=text, valid="NAME=VALUE") from None
        if not eq or not key.strip():
            raise ParameterError(f"--partner expects NAME=VALUE, got {text!r}",
                                 name="--partner", value=text, valid="NAME=VALUE")
    result = design_experiment(
        names, base=base,
        cut_days=float_list(cut_days, "--cut-days", "day") or [],
        cut_radii=float_list(cut_radii, "--cut-radii", "mm") or [],
        sd=sd, cut_sd=cut_sd,
        healing_days=float_list(healing_days, "--healing-days", "day") or DEFAULT_HEALING_DAYS,
        after=float_list(after, "--after", "day") or [], until=until,
        partner=fixed or None, reheal=True if reheal else None,
        options=solver_options_of(rtol, nodes, resolution, time_limit))
    written: list[str] = []
    if plot and result.best is not None:
        from ..figures.identifiability import plot_design

        save_figure(plot_design(result), plot)
        written.append(plot)
    if as_json:
        click.echo(json.dumps(dict(result.to_json(), plot=plot if written else None),
                              allow_nan=False))
    else:
        click.echo(result.table())
        for path in written:
            click.echo(f"wrote {path}")
    if result.best is None:
        reasons = "; ".join(f"{c.label}: {c.message}" for c in result.infeasible)
        click.echo(f"error: no feasible candidate ({reasons})", err=True)
        sys.exit(2)


@main.command("identifiability")
@click.option("--out", required=True, type=click.Path(file_okay=False), metavar="DIR",
              help="Folder to write data/ (the synthetic datasets, README, cut.toml), "
                   "results.json, results.md and the plots to.")
@click.option("--seed", type=int, default=2016, show_default=True, help="Noise seed.")
@click.option("--grid", type=int, default=25, show_default=True,
              help="Points per axis of the joint profiles (0: none).")
@click.option("--starts", type=int, default=4, show_default=True,
              help="Optimiser starts of each fit.")
@click.option("--quick", is_flag=True,
              help="A smoke test: grid 5, 2 starts (the numbers are not those of the docs).")
@click.option("--json", "as_json", is_flag=True, help="Print the numbers as JSON.")
@guard
def identifiability_command(out: str, seed: int, grid: int, starts: int, quick: bool,
                            as_json: bool) -> None:
    """Reproduce the identifiability study of k and f on SYNTHETIC data: fits with
    profile likelihoods to healing data alone and with the radii after a rewounding cut
    (Fig 15's cut), joint profiles, and Fig 15's "same healing curve, different recoil"
    (docs/identifiability.md). Takes about a minute on two cores.
    """
    from ..figures.identifiability import write_study
    from ..inference.identifiability import identifiability_study

    check_output_folder(out, "--out")
    if quick:
        grid, starts = min(grid, 5), min(starts, 2)

    def progress(message: str) -> None:
        if not as_json:
            click.echo(message, err=True)

    study = identifiability_study(seed=seed, grid=grid, starts=starts, progress=progress)
    paths = write_study(study, out)
    if as_json:
        click.echo(json.dumps(study.to_json(), allow_nan=False))
    else:
        click.echo(study.table())
        click.echo(f"wrote {len(paths)} files to {out}")
