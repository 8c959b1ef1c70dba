"""`smc-offboard soak`: a long real-time flight against the mock under a fault mix."""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from smc_offboard.argtypes import positive_float
from smc_offboard.commands.common import add_autopilot, add_json
from smc_offboard.commands.flying import interrupt_flag, load_flight, progress
from smc_offboard.commands.options import add_fly_config, add_latency
from smc_offboard.commands.output import write_json
from smc_offboard.config import load


def register(sub: argparse._SubParsersAction) -> None:
    """Add `soak` to the subcommands."""
    soak = sub.add_parser(
        "soak",
        help="fly in real time for a long while under a fault mix and report",
        description="Fly the bundled mock in real time (not lockstep) for about --duration "
        "seconds — laps of the paper square, or a hover when there is no room for one — under "
        "a fault mix (default: the bundled soak mix: lossy, jittery link with duplicates and "
        "reordering, a spike, short NaN and frozen bursts, a gust, a weak rotor, repeating). "
        "Prints setpoints sent, the longest gap between them, failsafes, what was dropped and "
        "refused on each side, and the ground-truth tracking error. Exit 0 when the flight "
        "completed without a failsafe, 1 otherwise.",
    )
    soak.add_argument(
        "--duration", type=positive_float, default=600.0, metavar="S", help="seconds (600)"
    )
    soak.add_argument("--faults", metavar="FILE", help="fault mix YAML (configs/faults/soak.yaml)")
    add_autopilot(soak, "the mock behaves like and the client flies")
    add_fly_config(soak)
    add_latency(soak, "the fault mix's round trip, uplink + downlink latency_ms")
    soak.add_argument("--verbose", action="store_true", help="print the flight's progress")
    add_json(soak, "figures and the flight report")
    soak.set_defaults(func=run, mission=None)


def run(args: argparse.Namespace) -> int:
    """Fly the soak; its flight exit code, else 1 on a failsafe, 0 otherwise."""
    from sitl_mock.faults import FaultPlan
    from smc_offboard.offboard.soak import default_faults_path, format_soak, run_soak

    config, _ = load_flight(args)
    faults = Path(args.faults).resolve() if args.faults else default_faults_path()
    plan = load(FaultPlan, faults)  # a bad mix is an error now, not in the mock's log later
    if args.latency is None:
        # Predict across the mix's own round trip.
        round_trip_s = (plan.uplink.latency_ms + plan.downlink.latency_ms) / 1000.0
        config = dataclasses.replace(
            config, link=dataclasses.replace(config.link, latency_s=round_trip_s)
        )
    flag = interrupt_flag()
    print(
        f"soak: about {args.duration:g} s in real time against the {args.autopilot} mock, "
        f"faults {faults}",
        file=sys.stderr,
    )
    result, figures = run_soak(
        config,
        args.duration,
        faults,
        args.autopilot,
        progress=progress if args.verbose else (lambda line: None),
        interrupted=flag.is_set,
    )
    print(format_soak(figures), file=sys.stderr if args.json == "-" else sys.stdout)
    write_json(args.json, {**figures, "demo": result.as_dict()})
    if result.report.exit_code:
        if result.mock_log:
            print("mock log:\n" + result.mock_log[-2000:], file=sys.stderr)
        return result.report.exit_code
    return 1 if figures["failsafes"] else 0
