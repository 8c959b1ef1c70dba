"""Option builders shared by `smc-offboard` and `sitl-mock`: one flag, one meaning, one help
text. A leaf: the mock's command line reaches none of the client (`smc_offboard.offboard`)."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from typing import Any

from smc_offboard.mavlink.signing import KEY_ENV

FLAVOURS = ("px4", "ardupilot")


def add_json(parser: argparse.ArgumentParser, what: str, *, moves_text: bool = True) -> None:
    """`--json PATH|-`: `what` as JSON to a file or to stdout; `moves_text`: what the command
    prints then goes to stderr (else it stays on stdout, before the JSON)."""
    moved = " (what it prints then goes to stderr)" if moves_text else " (after what it prints)"
    parser.add_argument(
        "--json",
        metavar="PATH|-",
        help=f"also write the {what} as JSON to PATH, or to stdout with '-'{moved}",
    )


def add_config(
    parser: argparse.ArgumentParser,
    takes: str,
    *,
    required: bool = False,
    type: Callable[[str], Any] | None = None,
) -> None:
    """`--config FILE`: the flag keeps its name in every command; `takes` says which file."""
    parser.add_argument("--config", required=required, type=type, metavar="FILE", help=takes)


def add_autopilot(
    parser: argparse.ArgumentParser,
    who: str,
    *,
    choices: Sequence[str] = FLAVOURS,
    default: str = "px4",
) -> None:
    """`--autopilot`: "which autopilot {who}", e.g. who="the vehicle runs"."""
    suffix = ": from the heartbeat" if default == "auto" else ""
    parser.add_argument(
        "--autopilot",
        choices=choices,
        default=default,
        help=f"which autopilot {who} (default {default}{suffix})",
    )


def add_signing(
    parser: argparse.ArgumentParser,
    effect: str,
    *,
    accept_unsigned: bool = False,
    key_type: Callable[[str], Any] | None = None,
) -> None:
    """The MAVLink 2 signing pair as a group: `--signing-key-file` and `--require-signed` (a
    client drops unsigned frames only when asked) or, with `accept_unsigned`,
    `--signing-allow-unsigned` (the mock drops them unless asked); `effect`, what a key does."""
    group = parser.add_argument_group(
        "MAVLink 2 signing",
        f"With a key (from --signing-key-file, else ${KEY_ENV} as 64 hex digits) {effect}",
    )
    group.add_argument(
        "--signing-key-file",
        type=key_type,
        metavar="PATH",
        help="the 32-byte key: 32 raw bytes or 64 hex digits (keep it chmod 600)",
    )
    if accept_unsigned:
        group.add_argument(
            "--signing-allow-unsigned",
            action="store_true",
            help="also accept unsigned messages (signed ones must still verify)",
        )
    else:
        group.add_argument(
            "--require-signed",
            action="store_true",
            help="also drop unsigned messages (needs a key)",
        )
