"""`smc-offboard bench`: speed, SMC against PID, flights over UDP."""

from __future__ import annotations

import argparse

from smc_offboard.argtypes import non_negative_int
from smc_offboard.commands.common import add_json
from smc_offboard.config import ConfigError


def register(sub: argparse._SubParsersAction) -> None:
    """Add `bench` to the subcommands."""
    bench = sub.add_parser(
        "bench",
        help="the benchmark: speed, SMC against PID, flights over UDP",
        description="On this machine, medians over repeats: µs per law update (SMC and the "
        "PX4-style PID) and per plant step; real-time factor of the paper scenario in-process; "
        "the SMC-vs-PID tracking table (nominal, paper disturbances, mass and inertia mismatch, "
        "a 4 N side force, 20 % packet loss over the mock); the lockstep paper-square flight "
        "over UDP (real-time factor, the mock's µs per frame); a real-time 100 Hz flight "
        "(latency p50/p99, missed periods). --quick takes under a minute. Exit 0; a flight that "
        "does not complete ends the run with its exit code (as fly's), what failed and the "
        "tail of the mock's log on stderr.",
    )
    bench.add_argument("--quick", action="store_true", help="fewer iterations (seconds)")
    bench.add_argument(
        "--repeats",
        type=non_negative_int,
        default=5,
        help="repeats of each measurement; the median is reported (default 5)",
    )
    add_json(bench, "figures")
    bench.add_argument(
        "--docs",
        action="store_true",
        help="write docs/bench.json and the speed table of docs/results/speed.md",
    )
    bench.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark (bench.main); --quick never writes the docs."""
    from smc_offboard import bench

    if args.quick and args.docs:
        raise ConfigError(
            None,
            "--docs",
            "--quick never writes the docs: its figures are seconds-long samples",
        )
    return bench.main(
        quick=args.quick,
        json_path=args.json,
        repeats=args.repeats,
        docs=args.docs,
    )
