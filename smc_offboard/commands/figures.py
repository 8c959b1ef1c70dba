"""`smc-offboard figures`: fly the runs behind the README's tables, write or check them."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from smc_offboard.argtypes import positive_int


def register(sub: argparse._SubParsersAction) -> None:
    """Add `figures` to the subcommands."""
    figs = sub.add_parser(
        "figures",
        help="fly every run behind the README's measurement tables and write them",
        description="The deterministic figures the README quotes (the quick start's demo "
        "flights, the paper's experiment, the five-controller tracking table, the tuned gains' "
        "ablation, the held-out validation, the robustness campaign, the mock against real "
        "SITL, the per-autopilot gains on held-out members), all seeded and "
        "bit-for-bit repeatable, into docs/figures.json (calibration also reads the real "
        "SITLs' figures from docs/sitl.json, written by the opt-in tests/sitl); --readme "
        "rewrites the README's tables from it between their <!-- figures:NAME begin/end --> "
        "markers. About 25 minutes on 2 cores (calibration's 24 lockstep flights about 12). "
        "Speed figures are `bench`'s. --check compares a README with the file and flies nothing.",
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
    figs.add_argument("--readme", metavar="PATH", help="rewrite PATH's tables from the file")
    figs.add_argument(
        "--render-only",
        action="store_true",
        help="fly nothing: with --readme, rewrite the tables from the file as it is",
    )
    figs.add_argument(
        "--check",
        metavar="README",
        help="exit 1 when README's tables differ from the file's (nothing flies)",
    )
    figs.add_argument(
        "--workers", type=positive_int, help="processes for the campaigns (default: one per core)"
    )
    figs.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Compute the named sections into the figures file, or check a README against it."""
    from smc_offboard import figures

    path = Path(args.out) if args.out else figures.figures_path()
    if args.check:
        tables = figures.readme_tables(Path(args.check).read_text(encoding="utf-8"))
        stale = [
            name
            for name, table in figures.render(figures.read(path)).items()
            if tables.get(name) != table
        ]
        for name in stale:
            print(f"figures: {args.check}'s {name} table differs from {path}", file=sys.stderr)
        return 1 if stale else 0
    sections = [] if args.render_only else args.only or list(figures.SECTIONS)
    for name in sections:
        start = time.perf_counter()
        figures.write(path, figures.compute([name], args.workers))
        print(f"figures: {name} in {time.perf_counter() - start:.0f} s → {path}", file=sys.stderr)
    if args.readme:
        written = figures.write_readme(Path(args.readme), figures.read(path))
        print(f"figures: {args.readme}: rewrote {', '.join(written)}", file=sys.stderr)
    return 0
