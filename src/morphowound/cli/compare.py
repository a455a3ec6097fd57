"""``morphowound compare``: which model (strain energy, growth law, free set) the data
support, by least squares (cost, AIC, BIC) and the posterior's PSIS-LOO."""

from __future__ import annotations

import json
import warnings
from collections.abc import Sequence

import click

from .app import main
from .inference import report_warnings
from .options import (
    guard,
    params_of,
    params_option,
    plausible,
    process_pool_of,
    processes_option,
    protocol_of,
    set_option,
    solver_options,
    solver_options_of,
    strict_option,
)


@main.command("compare")
@click.argument("data", type=click.Path(dir_okay=False))
@click.option("--model", "models", multiple=True, required=True,
              metavar='"NAME=VALUE; free NAME ..."',
              help='A candidate model: ";"-separated parts, each NAME=VALUE (a parameter or '
                   'option, as --set), "free NAME NAME ..." or "prior NAME=KIND:A,B", and an '
                   'optional "label=TEXT". E.g. --model "material=fung; free k f fung_b". '
                   "Two or more.")
@params_option
@set_option
@click.option("--observable", type=click.Choice(["radius", "area"]), default=None,
              help="Compare on the radius [mm] or the area [mm2] column.")
@click.option("--sd", type=float, default=None,
              help="One sd for every row [unit of the observable]; overrides an sd column.")
@click.option("--noise", type=click.Choice(["auto", "known", "estimate"]), default="auto",
              show_default=True,
              help="The measurement sd is known (the sd column or --sd), estimated by each "
                   "model's posterior (one sd 'sigma' for every row), or auto: known when "
                   "the data give it, else estimated.")
@click.option("--protocol", "protocol_file", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.toml", help="The experiments of every wound (docs/protocols.md).")
@click.option("--until", type=float, default=None,
              help="End of the runs [day] (default: the last data day).")
@click.option("--draws", type=int, default=6000, show_default=True,
              help="Posterior draws of each model (walkers x steps).")
@click.option("--tune", type=int, default=150, show_default=True,
              help="Steps of every walker discarded first.")
@click.option("--walkers", type=int, default=None, help="Walkers of each model's ensemble.")
@click.option("--starts", type=int, default=4, show_default=True,
              help="Optimiser starts of each model's least-squares fit.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the sampler.")
@click.option("--json", "as_json", is_flag=True,
              help='Print {"models": [{"label", "cost", "aic", "bic", "elpd_loo", "se", '
                   '"elpd_diff", "diff_se", "rank", ...}], "choice", "verdict"} as JSON.')
@processes_option
@strict_option
@solver_options
@guard
def compare_command(data: str, models: Sequence[str], params_file: str | None,
                    sets: Sequence[str], observable: str | None, sd: float | None,
                    noise: str, protocol_file: str | None, until: float | None, draws: int,
                    tune: int, walkers: int | None, starts: int, seed: int, as_json: bool,
                    workers: int | None, strict: bool, rtol: float | None,
                    nodes: int | None, resolution: str | None, time_limit: float) -> None:
    """Compare models on DATA.csv (day, radius [mm] or area [mm2], optional sd;
    docs/bayes.md): per model the least-squares cost, AIC and BIC, and the PSIS-LOO elpd
    of its posterior, ranked, with the evidence in words. The choice is the simplest model
    that the best does not beat (by more than 4 and 2 standard errors of the elpd
    difference). Without an sd, each model's posterior samples the noise sd too.

    Exit status 0 with a ranking (a convergence or goodness-of-fit warning on stderr), 2
    for bad input.
    """
    from ..inference.comparison import ModelSpec, compare

    base = params_of(params_file, sets)
    plausible(base, strict)
    specs = [ModelSpec.parse(text, base) for text in models]
    protocol = protocol_of(protocol_file, (), (), None, False) if protocol_file else None
    with warnings.catch_warnings(record=True) as caught, process_pool_of(workers) as executor:
        warnings.simplefilter("always")
        result = compare(data, specs, observable=observable, sd=sd, noise=noise,
                         protocol=protocol,
                         until=until, draws=draws, tune=tune, walkers=walkers, seed=seed,
                         starts=starts, executor=executor,
                         options=solver_options_of(rtol, nodes, resolution, time_limit))
    if as_json:
        click.echo(json.dumps(result.to_json(), allow_nan=False))
    else:
        click.echo(result.table())
    report_warnings(caught)
