"""`smc-offboard figures`: fly the runs behind the docs' tables, write or check them."""

from __future__ import annotations

import argparse

from smc_offboard.argtypes import positive_int


def register(sub: argparse._SubParsersAction) -> None:
    """Add `figures` to the subcommands."""
    figs = sub.add_parser(
        "figures",
        help="fly every run behind the docs' measurement tables and write them",
        description="The deterministic figures the docs quote (the quick start's demo "
        "flights, the paper's experiment, the five-controller tracking table, the tuned gains' "
        "ablation, the held-out validation, the robustness campaign, the mock against real "
        "SITL, the per-autopilot gains on held-out members), all seeded and "
        "bit-for-bit repeatable, into docs/figures.json (calibration also reads the real "
        "SITLs' figures from docs/sitl.json, written by the opt-in tests/sitl); --docs "
        "rewrites the tables from it in README.md and docs/, between their "
        "<!-- figures:NAME begin/end --> markers. About 25 minutes on 2 cores (calibration's "
        "24 lockstep flights about 12). Speed figures are `bench`'s. --check compares the "
        "pages' tables and the sentences quoting the figures with the file and flies nothing.",
    )
    figs.add_argument(
        "--only",
        action="append",
        choices=(
            "quickstart",
            "paper",
            "tracking",
            "ablation",
            "validation",
            "robustness",
            "calibration",
            "sitl",
            "pairing",
        ),
        help="only this section (repeatable); the file keeps the others",
    )
    figs.add_argument("--out", metavar="PATH", help="the figures file (default docs/figures.json)")
    figs.add_argument(
        "--docs",
        action="store_true",
        help="rewrite the tables in README.md and docs/ from the file",
    )
    figs.add_argument(
        "--render-only",
        action="store_true",
        help="fly nothing: with --docs, rewrite the tables from the file as it is",
    )
    figs.add_argument(
        "--check",
        action="store_true",
        help="exit 1 when the pages' tables or quoted figures differ from the file's "
        "(nothing flies)",
    )
    figs.add_argument(
        "--workers", type=positive_int, help="processes for the campaigns (default: one per core)"
    )
    figs.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute the named sections into the figures file, or check the pages against it."""
    from smc_offboard.figures import command

    return command.main(
        args.only, args.out, args.docs, args.render_only, args.check, args.workers
    )
