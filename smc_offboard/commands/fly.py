"""`smc-offboard fly`: fly a mission on a PX4 or ArduPilot autopilot over MAVLink."""

from __future__ import annotations

import argparse
import sys

from smc_offboard.commands.flying import (
    client_signing,
    flight_recorder,
    interrupt_flag,
    load_flight,
    progress,
)
from smc_offboard.commands.options import add_flight
from smc_offboard.commands.output import format_flight, write_json
from smc_offboard.offboard.run import flown_gains, run_flight


def register(sub: argparse._SubParsersAction) -> None:
    """Add `fly` to the subcommands."""
    fly = sub.add_parser(
        "fly",
        help="fly a mission on a PX4 or ArduPilot autopilot over MAVLink",
        description="Connect, check telemetry rates and the position estimate, arm, stream "
        "setpoints, switch to OFFBOARD (PX4) or GUIDED_NOGPS (ArduCopter), fly the mission with "
        "the outer sliding-mode loop (SET_ATTITUDE_TARGET at the telemetry rate), land and "
        "disarm. Stale or invalid telemetry, a geofence breach, Ctrl-C or SIGTERM stop the "
        "controller and leave the vehicle in hold (or land); a pilot's mode change is "
        "respected. Exit codes: 0 completed, 1 safety stop or takeover, 2 bad input, 3 link or "
        "preflight failure (nothing left armed), 130 interrupted.",
    )
    fly.add_argument(
        "--connect",
        required=True,
        metavar="URL",
        help="udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, /dev/ttyACM0,921600 "
        "or MAVSDK's udp://:14540 (an empty host listens on 127.0.0.1 only)",
    )
    add_flight(fly, "the vehicle runs")
    fly.add_argument(
        "--set-guid-options",
        action="store_true",
        help="ArduPilot: set GUID_OPTIONS bit 3 (thrust as thrust) if it is clear, "
        "instead of refusing to fly",
    )
    fly.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fly the mission and print the report; the report's exit code."""
    config, trajectory = load_flight(args)
    flown_gains(config, args.gains)  # (a bad file is bad input: before the recorder opens)
    flight = run_flight(
        args.connect,
        config,
        trajectory,
        gains=args.gains,
        autopilot=args.autopilot,
        signing=client_signing(args),
        set_guid_options=args.set_guid_options,
        interrupted=interrupt_flag().is_set,
        progress=progress,
        recorder=flight_recorder(args, config),
    )
    report = flight.report.as_dict()
    print(format_flight(report), file=sys.stderr if args.json == "-" else sys.stdout)
    write_json(args.json, report)
    return report["exit_code"]
