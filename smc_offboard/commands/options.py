"""Option builders shared by the commands of `smc-offboard` that fly or simulate (those
`sitl-mock` shares too are in `common`): one flag, one meaning, one help text."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from smc_offboard.argtypes import non_negative_float, positive_int
from smc_offboard.commands.common import FLAVOURS, add_autopilot, add_config, add_json, add_signing
from smc_offboard.controllers import controller_names
from smc_offboard.offboard.config import AUTOPILOT, default_fly_config_path
from smc_offboard.viz.recording import HELP as RERUN_HELP


def add_fly_config(parser: argparse.ArgumentParser) -> None:
    """`--config FILE` of the commands that fly over MAVLink (fly, demo, soak)."""
    add_config(parser, f"fly configuration YAML (default {default_fly_config_path()})")


def add_rerun(parser: argparse.ArgumentParser) -> None:
    """`--rerun SPEC`: where the Rerun recording goes."""
    parser.add_argument("--rerun", metavar="SPEC", help=RERUN_HELP)


def add_latency(
    parser: argparse.ArgumentParser, default: str = "the configuration's link.latency_s"
) -> None:
    """`--latency S`: the round trip the outer loop predicts across; `default`, its source."""
    parser.add_argument(
        "--latency",
        type=non_negative_float,
        metavar="S",
        help="round-trip link latency to predict across, seconds (default: "
        f"{default}; e.g. 0.04 for 20 ms each way)",
    )


CLIENT_SIGNING = (
    "everything sent is signed, and telemetry with a bad signature or a replayed timestamp is "
    "dropped."
)


def add_engine(parser: argparse.ArgumentParser) -> None:
    """Where a campaign's batches run (campaign, tune)."""
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on Dask: 'local' starts a LocalCluster on 127.0.0.1 with --workers processes; "
        "an address (tcp://HOST:8786) uses that scheduler, whose workers need smc_offboard "
        "installed. Needs pip install 'smc_offboard[campaign]'",
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        help="local processes (default: one per core; 1 runs in this process)",
    )
    parser.add_argument(
        "--batch-size",
        type=positive_int,
        default=250,
        help="vehicles stepped together per task (default %(default)s; more is faster per "
        "member and uses about 1 MB per member)",
    )


def add_flight(
    parser: argparse.ArgumentParser,
    autopilot: str,
    autopilot_choices: Sequence[str] = ("auto", *FLAVOURS),
    autopilot_default: str = "auto",
) -> None:
    """The options of a flight over MAVLink (fly, demo); `autopilot`, who `--autopilot` names."""
    add_autopilot(parser, autopilot, choices=autopilot_choices, default=autopilot_default)
    add_fly_config(parser)
    parser.add_argument(
        "--gains",
        metavar="FILE|NAME",
        help="controller gains YAML, or a bundled set's name (paper: Table II; tuned: the "
        "paper-model tune; px4, ardupilot: tuned over that autopilot's own loop), flown on "
        "any autopilot instead of the configuration's. Without it the SMC flies the "
        "configuration's autopilot_gains: configs/gains/px4.yaml on PX4, ardupilot.yaml on "
        "ArduPilot. demo gives it to the mock's onboard loop too when that is the outer "
        "loop's own",
    )
    parser.add_argument(
        "--mission",
        metavar="NAME|FILE",
        help="paper_square, hover, or a YAML trajectory (kind: waypoints …)",
    )
    parser.add_argument(
        "--controller",
        choices=(*controller_names(), AUTOPILOT),
        help="outer loop (overrides controller_type): smc, the PX4-style pid, the geometric "
        "se3 (Lee et al. 2010), or autopilot: "
        "no outer loop here, the reference (position, velocity, acceleration, yaw) goes to "
        "the autopilot's own position controller as SET_POSITION_TARGET_LOCAL_NED (PX4 "
        "OFFBOARD; ArduCopter GUIDED after a NAV_TAKEOFF), the baseline to compare against",
    )
    add_rerun(parser)
    add_latency(parser)
    add_signing(parser, CLIENT_SIGNING)
    add_json(parser, "report")
