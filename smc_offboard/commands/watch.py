"""`smc-offboard watch`: inspect a vehicle live and passively."""

from __future__ import annotations

import argparse
import sys

from smc_offboard.argtypes import positive_float, positive_int
from smc_offboard.commands.common import add_json, add_signing
from smc_offboard.commands.flying import client_signing, interrupt_flag
from smc_offboard.commands.options import add_rerun
from smc_offboard.commands.output import write_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add `watch` to the subcommands."""
    watch = sub.add_parser(
        "watch",
        help="inspect any PX4 or ArduPilot vehicle live, passively (Rerun dashboard)",
        description="Read a vehicle's telemetry and show it on fly's Rerun dashboard: pose and "
        "path in 3-D, position, velocity and attitude, the setpoints the autopilot reports it "
        "tracks (ATTITUDE_TARGET, POSITION_TARGET_LOCAL_NED), battery, estimator status, link "
        "health (rates, frames lost by sequence number, bad frames, signing rejects) and mode, "
        "arming and STATUSTEXT events. Passive: it never arms, changes modes, sends setpoints or "
        "writes parameters, and sends nothing at all except a once-a-second MAV_TYPE_GENERIC "
        "heartbeat on udpout: (to be heard; no GCS failsafe tracks it) and, with "
        "--request-rates, message-interval requests (both announced). Runs beside fly, MAVSDK "
        "or a ground station on a second link or through a router. Until Ctrl-C, SIGTERM or "
        "--duration; exit 0 when it saw the vehicle, 3 when no autopilot heartbeat came.",
    )
    watch.add_argument(
        "--connect",
        required=True,
        metavar="URL",
        help="as for fly: udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT (e.g. ArduPilot "
        "SITL's 5760), /dev/ttyUSB0,57600, udp://:14550",
    )
    add_rerun(watch)
    watch.add_argument(
        "--duration", type=positive_float, metavar="S", help="stop after S seconds (wall clock)"
    )
    watch.add_argument(
        "--system",
        type=positive_int,
        metavar="N",
        help="watch system N (default: the first autopilot heartbeat's)",
    )
    watch.add_argument(
        "--request-rates",
        type=positive_float,
        nargs="?",
        const=50.0,
        metavar="HZ",
        help="ask the autopilot for message intervals (SET_MESSAGE_INTERVAL): ATTITUDE, "
        "LOCAL_POSITION_NED, ATTITUDE_TARGET and POSITION_TARGET_LOCAL_NED at HZ (default 50), "
        "SYS_STATUS, BATTERY_STATUS, GPS_RAW_INT, EXTENDED_SYS_STATE and ESTIMATOR_STATUS "
        "(ArduPilot: EKF_STATUS_REPORT) at 2 Hz. Off by default: it changes the link's streams "
        "for everyone on it",
    )
    add_signing(
        watch,
        "what it sends (the heartbeat, rate requests) is signed, and frames with a bad signature "
        "or a replayed timestamp are dropped; without a key, signed frames are shown unverified.",
    )
    add_json(watch, "report")
    watch.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Watch until Ctrl-C, SIGTERM or --duration; the report's exit code."""
    from smc_offboard.offboard.watch import Watcher, open_watch_link
    from smc_offboard.offboard.watch_report import format_watch

    signing = client_signing(args)
    recorder = None
    if args.rerun:
        from smc_offboard.viz.watch_log import open_watch_recorder

        recorder, where = open_watch_recorder(args.rerun)
        print(f"rerun: {where}", file=sys.stderr)
    flag = interrupt_flag()  # Ctrl-C or SIGTERM ends the watch (exit 0)
    link = open_watch_link(args.connect, signing)
    try:
        watcher = Watcher(
            link,
            recorder,
            system=args.system,
            request_rates_hz=args.request_rates,
            progress=lambda line: print(f"watch: {line}", file=sys.stderr, flush=True),
        )
        report = watcher.run(flag.is_set, args.duration).as_dict()
    finally:
        link.close()
    print(format_watch(report), file=sys.stderr if args.json == "-" else sys.stdout)
    write_json(args.json, report)
    return report["exit_code"]
