"""`smc-offboard tune`: differential evolution of the gains over a campaign's members."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from smc_offboard.commands.common import add_config
from smc_offboard.commands.options import add_engine
from smc_offboard.config import ConfigError


def register(sub: argparse._SubParsersAction) -> None:
    """Add `tune` to the subcommands."""
    tune_cmd = sub.add_parser(
        "tune",
        help="optimize the SMC gains over a campaign's training members",
        description="Differential evolution (scipy) over the controller keys a tuning file "
        "names, within their ranges, starting from the file's `start` gains (else the "
        "campaign's base gains). Every "
        "generation's population flies the training members in batches, over local processes "
        "or Dask; a candidate costs the mean over members of mean error + w × max error + a "
        "chattering penalty above a budget (a diverged, refused or saturated member costs "
        "failure_cost). Prints a line per generation and writes the best candidate as a gains "
        "YAML whose header records the objective, the training set and the seed. The search is "
        "repeatable: the same file and seed give the same gains on any number of workers.",
    )
    add_config(
        tune_cmd,
        "tuning YAML: the training campaign and the keys searched within their ranges "
        "(configs/tuning/)",
        required=True,
    )
    tune_cmd.add_argument(
        "--out",
        default="tuned_gains.yaml",
        metavar="PATH",
        help="where the gains YAML goes (default %(default)s)",
    )
    add_engine(tune_cmd)
    tune_cmd.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Search the gains, print each generation and write the best as a gains YAML."""
    from smc_offboard.campaign import tune

    spec = tune.load_tune(args.config)
    out = Path(args.out)
    if not out.parent.is_dir():
        raise ConfigError(None, "--out", f"directory {out.parent} does not exist")
    workers = args.workers or os.cpu_count() or 1
    population = max(5, spec.optimizer.popsize * len(spec.parameters))  # scipy's floor
    where = f"Dask ({args.dask})" if args.dask else f"{workers} local process(es)"
    print(
        f"tune: {len(spec.parameters)} parameters, population {population}, "
        f"{len(spec.members)} training members, up to {spec.optimizer.maxiter} generations "
        f"({population * len(spec.members)} runs each) on {where}",
        file=sys.stderr,
    )
    total = spec.optimizer.maxiter

    def progress(gen: tune.Generation) -> None:
        print(tune.format_generation(gen, total), file=sys.stderr, flush=True)

    try:
        result = tune.tune(spec, workers, args.dask, args.batch_size, progress)
    except RuntimeError as exc:
        print(f"smc-offboard: {exc}", file=sys.stderr)
        return 2
    command = f"smc-offboard tune --config {args.config} --out {args.out}"
    tune.write_gains(out, spec, result, command)
    for p, x in zip(spec.parameters, result.x):
        print(f"{p.name:<40} {p.from_search(float(x)):.6g}")
    print(
        f"best cost {result.cost:.5f} after {result.generations} generations, {result.runs} "
        f"runs in {result.wall_s:.0f} s; wrote {out}",
        file=sys.stderr,
    )
    return 0
