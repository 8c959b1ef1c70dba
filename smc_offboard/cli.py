"""`smc-offboard`: the command line on top of the controller and the simulator.

Each command is a module of `smc_offboard.commands` with its parser and its run; this module
assembles the parser and dispatches.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from smc_offboard.commands import (
    bench,
    campaign,
    demo,
    figures,
    fit_estimate,
    fly,
    fuzz,
    golden,
    plot,
    simulate,
    soak,
    tune,
    watch,
)
from smc_offboard.config import ConfigError
from smc_offboard.mavlink.signing import SigningError
from smc_offboard.mavlink.transport import LinkError
from smc_offboard.viz.recording import RerunSpecError

# In the order `--help` lists them.
COMMANDS = (
    simulate,
    campaign,
    tune,
    figures,
    bench,
    plot,
    fit_estimate,
    fuzz,
    soak,
    fly,
    watch,
    demo,
    golden,
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `smc-offboard`, every command's options included."""
    parser = argparse.ArgumentParser(
        prog="smc-offboard",
        description="Cascade sliding-mode controller for quadrotors (Paiva et al.): fly PX4 and "
        "ArduPilot over MAVLink, try it on the bundled SITL mock, simulate it in-process, "
        "benchmark it.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `smc-offboard`."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"smc-offboard: configuration error: {exc}", file=sys.stderr)
        return 2
    except (LinkError, SigningError, RerunSpecError) as exc:
        print(f"smc-offboard: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("smc-offboard: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
