"""`smc-offboard plot`: the paper's Figs. 5-8 as PNG from a Rerun recording."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    """Add `plot` to the subcommands."""
    plot = sub.add_parser(
        "plot",
        help="the paper's Figs. 5-8 as PNG from a --rerun recording",
        description="Read a Rerun recording of simulate, fly or demo (--rerun save:PATH.rrd) "
        "and write fig5_position.png, fig6_attitude.png, fig7_rotor_thrusts.png and "
        "fig8_path_3d.png in the style of the paper's figures. Needs matplotlib "
        "(pip install 'smc-offboard[plot]').",
    )
    plot.add_argument(
        "recording", metavar="RECORDING.rrd", help="a recording of --rerun save:PATH.rrd"
    )
    plot.add_argument("--out", default=".", metavar="DIR", help="where the PNGs go (default .)")
    plot.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the figures of a recording; 2 when it cannot be read."""
    from smc_offboard.viz.plot import PlotError, read_series, write_figures

    try:
        paths = write_figures(read_series(Path(args.recording)), Path(args.out))
    except PlotError as exc:
        print(f"smc-offboard plot: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0
