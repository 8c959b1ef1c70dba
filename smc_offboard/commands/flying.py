"""What the commands that fly over MAVLink share: the configuration with the command line's
overrides, signing, the Rerun recorder, Ctrl-C, progress lines."""

from __future__ import annotations

import argparse
import dataclasses
import signal
import sys
import threading

from smc_offboard.mavlink.signing import KEY_ENV, Signing, SigningError, load_key
from smc_offboard.offboard.config import FlyConfig, load_fly_config
from smc_offboard.trajectory import Trajectory


def interrupt_flag() -> threading.Event:
    """An event that Ctrl-C and SIGTERM set (the flight then leaves the vehicle safe)."""
    flag = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: flag.set())
    return flag


def progress(line: str) -> None:
    """A progress line of a flight, on stderr."""
    print(f"smc-offboard: {line}", file=sys.stderr, flush=True)


def load_flight(args: argparse.Namespace) -> tuple[FlyConfig, Trajectory]:
    """The fly configuration and mission, with the command line's overrides (but `--gains`,
    which the flight applies: `offboard.run.run_flight`, so it names them in its report)."""
    config, trajectory = load_fly_config(args.config, args.mission)
    if getattr(args, "controller", None):
        config = dataclasses.replace(config, controller_type=args.controller)
    if args.latency is not None:
        config = dataclasses.replace(
            config, link=dataclasses.replace(config.link, latency_s=args.latency)
        )
    return config, trajectory


def client_signing(args: argparse.Namespace) -> Signing | None:
    """The client's MAVLink 2 signing, from --signing-key-file or the environment."""
    key = load_key(args.signing_key_file)
    if key is None:
        if args.require_signed:
            raise SigningError(f"--require-signed needs a key (--signing-key-file or ${KEY_ENV})")
        return None
    return Signing(key, require_signed=args.require_signed)


def flight_recorder(args: argparse.Namespace, config: FlyConfig):
    """The flight's Rerun recorder, if --rerun asks for one."""
    if not args.rerun:
        return None
    from smc_offboard.viz.flight_log import open_flight_recorder

    recorder, where = open_flight_recorder(args.rerun, config.vehicle)
    print(f"rerun: {where}", file=sys.stderr)
    return recorder
