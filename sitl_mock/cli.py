"""`sitl-mock`: a MAVLink autopilot in pure Python that flies like PX4 SITL or ArduCopter SITL."""

from __future__ import annotations

import argparse
import dataclasses
import gc
import json
import math
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from sitl_mock.faults import KINDS as FAULT_KINDS
from sitl_mock.faults import (
    LINK_KEYS,
    Fault,
    FaultPlan,
    LinkImpairment,
    parse_fault,
    parse_impairment,
)
from sitl_mock.flavours import FLAVOURS
from sitl_mock.server import MockOptions, MockServer
from sitl_mock.stack import Home
from smc_offboard.argtypes import non_negative_float, positive_float
from smc_offboard.commands.common import add_autopilot, add_config, add_signing
from smc_offboard.config import ConfigError, load
from smc_offboard.controllers import onboard_loops
from smc_offboard.mavlink.signing import load_key
from smc_offboard.mavlink.transport import LinkError


def _sysid(text: str) -> int:
    value = int(text)
    if not 1 <= value <= 255:
        raise argparse.ArgumentTypeError(f"system id must be 1..255, got {text}")
    return value


def _ready_fd(text: str):
    """An inherited file descriptor, opened for writing the ready line."""
    try:
        return os.fdopen(int(text), "w")
    except (ValueError, OSError) as exc:
        raise argparse.ArgumentTypeError(f"not a writable descriptor: {text} ({exc})") from None


def _home(text: str) -> Home:
    try:
        lat, lon, alt = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected LAT,LON,ALT (deg, deg, m), got {text}"
        ) from None
    if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0 and math.isfinite(alt)):
        raise argparse.ArgumentTypeError(f"home out of range: {text}")
    return Home(lat, lon, alt)


def _fault(text: str) -> Fault:
    try:
        return parse_fault(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _impairment(text: str) -> LinkImpairment:
    try:
        return parse_impairment(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `sitl-mock`."""
    parser = argparse.ArgumentParser(
        prog="sitl-mock",
        description="A MAVLink 2 autopilot in pure Python: heartbeats, modes, arming, commands and "
        "acks, parameters, message intervals, offboard/guided rules and failsafes of PX4 or "
        "ArduCopter, around the rigid-body quadrotor model and its onboard attitude loop. "
        "Defaults copy PX4 SITL's offboard link. Stops cleanly on Ctrl-C or SIGTERM.",
    )
    add_autopilot(parser, "the mock behaves like", choices=sorted(FLAVOURS))
    add_config(
        parser,
        "scenario YAML as for `smc-offboard simulate` (vehicle, plant, onboard loop, "
        "disturbances, estimate errors, seed) or a bundled one's name; default: the "
        "flavour's SITL, px4_sih for px4 (PX4 SIH's airframe, EKF2's estimate, PX4's attitude "
        "and rate loops), arducopter_sitl for ardupilot (ArduCopter SITL's quad, EKF3, "
        "AC_AttitudeControl); paper hosts the paper's 4 kg model with the super-twisting loop",
        type=Path,
    )
    parser.add_argument(
        "--out",
        default="udpout:127.0.0.1:14540",
        metavar="URL",
        help="main link: udpout:HOST:PORT sends there and answers whoever talks "
        "back (default udpout:127.0.0.1:14540, PX4's offboard-API port); "
        "udpin:HOST:PORT listens; tcpin:HOST:PORT listens for one TCP client at a time (as "
        "ArduPilot SITL's 5760); pty or pty:PATH makes a pseudo-terminal whose slave end is "
        "the serial device a client opens (PATH: a symlink to it); DEVICE[,BAUD] opens a "
        "serial device",
    )
    parser.add_argument("--gcs", metavar="URL", help="a second link, e.g. udpout:127.0.0.1:14550")
    parser.add_argument(
        "--serve",
        action="append",
        default=[],
        metavar="URL",
        help="another link, any kind --out takes (e.g. --serve tcpin:127.0.0.1:5760 --serve "
        "pty:/tmp/ttyMOCK); repeatable. Every link carries the same streams; servers bind "
        "127.0.0.1 unless told otherwise",
    )
    parser.add_argument("--sysid", type=_sysid, default=1, help="MAVLink system id (default 1)")
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="while a client streams setpoints, advance only after each of them "
        "(deterministic and as fast as both sides can go)",
    )
    parser.add_argument(
        "--speed",
        type=positive_float,
        default=1.0,
        help="real-time factor of the clock outside lockstep (default 1)",
    )
    parser.add_argument(
        "--truth-log",
        type=Path,
        metavar="PATH",
        help="write the vehicle's true state as CSV at the onboard rate",
    )
    parser.add_argument(
        "--onboard",
        choices=("auto", *onboard_loops()),
        default="auto",
        help="onboard attitude loop: auto (default), the scenario's `onboard` if it names a "
        "stack's loop, else sta; sta (or smc), the paper's super-twisting; pid, "
        "PX4's attitude P + rate PID (mc_att_control, mc_rate_control); atc, ArduCopter's "
        "AC_AttitudeControl (input shaping, square-root angle P, rate PIDs); se3, the "
        "geometric SE(3) attitude law. The SITL scenarios configs/scenarios/px4_sih.yaml "
        "and arducopter_sitl.yaml name pid and atc, at their stacks' defaults",
    )
    parser.add_argument(
        "--gains",
        type=Path,
        metavar="FILE",
        help="gains YAML for the onboard attitude loop instead of the scenario's, of the "
        "controller --onboard names (e.g. configs/gains/tuned.yaml for smc)",
    )
    parser.add_argument("--seed", type=int, help="override the scenario's noise seed")
    parser.add_argument(
        "--stats",
        type=Path,
        metavar="PATH",
        help="on exit, write every counter (link, signing, faults, failsafes) as JSON",
    )
    parser.add_argument(
        "--home",
        type=_home,
        default=Home(),
        metavar="LAT,LON,ALT",
        help="home position (default 47.397742,8.545594,488)",
    )
    parser.add_argument(
        "--estimator-ready",
        type=non_negative_float,
        default=2.0,
        metavar="S",
        help="simulated seconds until the position estimate is valid (default 2)",
    )
    parser.add_argument(
        "--duration", type=positive_float, metavar="S", help="stop after this much simulated time"
    )
    parser.add_argument(
        "--ready-fd",
        type=_ready_fd,
        metavar="FD",
        help="once the links are open and the vehicle is up (just before the first heartbeat), "
        "write the line `ready` to the inherited file descriptor FD and close it; a process that "
        "starts the mock waits for it (end of file instead: the mock exited) before it expects "
        "heartbeats, however long a busy machine takes to start the mock (`smc-offboard demo` "
        "does)",
    )
    parser.add_argument(
        "--fpe-trap",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="die of a NaN in a command parameter the stack converts or compares, as ArduPilot "
        "SITL does (default: on for ardupilot, off for px4; --no-fpe-trap answers as a flight "
        "controller build: is_zero(NaN) is false, so SET_MESSAGE_INTERVAL is DENIED)",
    )
    add_signing(
        parser,
        "every message sent is signed, and unsigned messages, bad signatures and replays are "
        "dropped (and counted).",
        accept_unsigned=True,
        key_type=Path,
    )
    faults = parser.add_argument_group(
        "faults",
        "Link impairments and timed faults, all seeded (--link-seed). Uplink is client → "
        "vehicle, downlink vehicle → client; delays run on the simulated clock, so a lockstepped "
        "flight meets the same faults every time. Flags override --faults.",
    )
    faults.add_argument(
        "--faults",
        type=Path,
        metavar="FILE",
        help="a fault mix as YAML: seed, uplink and downlink impairments, timed faults "
        "(see configs/faults/)",
    )
    spec = ",".join(f"{k}=N" for k in LINK_KEYS)
    faults.add_argument(
        "--link",
        type=_impairment,
        metavar="SPEC",
        help=f"impair the link both ways: {spec} (any subset; loss, duplicate and reorder are "
        "probabilities; jitter keeps the order; reorder holds a packet back 30 ms)",
    )
    faults.add_argument(
        "--uplink", type=_impairment, metavar="SPEC", help="as --link, client → vehicle only"
    )
    faults.add_argument(
        "--downlink", type=_impairment, metavar="SPEC", help="as --link, vehicle → client only"
    )
    faults.add_argument(
        "--loss",
        type=non_negative_float,
        metavar="P",
        help="shorthand for --link loss=P; in lockstep a lost frame or answer ends that "
        "frame's wait",
    )
    faults.add_argument(
        "--link-seed",
        type=int,
        metavar="N",
        help="seed of the link's draws (default: --seed, or 0)",
    )
    faults.add_argument(
        "--fault",
        type=_fault,
        action="append",
        default=[],
        metavar="KIND[:START[:DURATION[:VALUES]]]",
        help="a timed fault on the flight clock (seconds from the first lockstep frame, or from "
        f"boot); kinds: {', '.join(FAULT_KINDS)}; VALUES: spike_position M (10), "
        "gust FN,FE,FD newtons NED (5,0,0), rotor_loss ROTOR,FRACTION (1,0.3); repeatable",
    )
    return parser


def fault_plan(args: argparse.Namespace) -> FaultPlan:
    """The fault mix of `--faults` with the flags on top."""
    plan = load(FaultPlan, args.faults) if args.faults else FaultPlan()
    uplink, downlink = plan.uplink, plan.downlink
    if args.link is not None:
        uplink = downlink = args.link
    if args.loss is not None:
        uplink = dataclasses.replace(uplink, loss=args.loss)
        downlink = dataclasses.replace(downlink, loss=args.loss)
    uplink = args.uplink or uplink
    downlink = args.downlink or downlink
    seed = args.link_seed if args.link_seed is not None else args.seed
    return FaultPlan(
        plan.seed if seed is None else seed,
        uplink,
        downlink,
        plan.faults + tuple(args.fault),
        plan.repeat_s,
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `sitl-mock`."""
    args = build_parser().parse_args(argv)
    try:
        plan = fault_plan(args)
        key = load_key(args.signing_key_file, warn=lambda text: print(text, file=sys.stderr))
    except (ConfigError, ValueError) as exc:
        print(f"sitl-mock: {exc}", file=sys.stderr)
        return 2
    options = MockOptions(
        autopilot=args.autopilot,
        config=args.config,
        gains=args.gains,
        out=args.out,
        gcs=args.gcs,
        serve=tuple(args.serve),
        sysid=args.sysid,
        lockstep=args.lockstep,
        speed=args.speed,
        truth_log=args.truth_log,
        onboard=args.onboard,
        seed=args.seed,
        home=args.home,
        estimator_ready_s=args.estimator_ready,
        duration_s=args.duration,
        faults=plan.faults,
        fault_repeat_s=plan.repeat_s,
        uplink=plan.uplink,
        downlink=plan.downlink,
        link_seed=plan.seed,
        signing_key=key,
        signing_allow_unsigned=args.signing_allow_unsigned,
        fpe_trap=args.fpe_trap,
    )
    try:
        server = MockServer(options)
    except (ConfigError, LinkError, ValueError, OSError) as exc:
        print(f"sitl-mock: {exc}", file=sys.stderr)
        return 2
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: server.stop())
    local = ", ".join(f"{link.url} (connect: {link.client_url})" for link in server.links)
    clock = "lockstep" if options.lockstep else f"real time x{options.speed:g}"
    signed = ""
    if key is not None:
        signed = ", signing" + (" (unsigned accepted)" if args.signing_allow_unsigned else "")
    print(
        f"sitl-mock: {options.autopilot} sysid {options.sysid}, {local}, {clock}{signed}",
        file=sys.stderr,
        flush=True,
    )
    gc.collect()  # (the start-up's garbage, before the server freezes what is left)
    if args.ready_fd is not None:
        try:
            with args.ready_fd as ready:
                ready.write("ready\n")
        except OSError as exc:  # nobody waits any more: fly on for whoever connects
            print(f"sitl-mock: --ready-fd: {exc}", file=sys.stderr)
    server.run_until_trap()
    if server.trap is not None:
        # As ArduPilot SITL dies when it traps a NaN.
        print(f"sitl-mock: ERROR: {server.trap} - aborting", file=sys.stderr)
        return 1
    counters = server.all_counters()
    if args.stats:
        args.stats.write_text(json.dumps(counters, indent=1, sort_keys=True) + "\n")
    summary = ", ".join(f"{k}={v}" for k, v in sorted(counters.items()))
    print(f"sitl-mock: stopped at t={server.autopilot.t_s:.2f} s; {summary}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
