"""`smc-offboard golden`: the inner law's golden vectors for the onboard C core."""

from __future__ import annotations

import argparse
from pathlib import Path

from smc_offboard.argtypes import positive_float


def register(sub: argparse._SubParsersAction) -> None:
    """Add `golden` to the subcommands."""
    golden_cmd = sub.add_parser(
        "golden",
        help="write the inner law's golden vectors for the onboard C core",
        description="Fly the paper square in closed loop with the Python inner law (Z, attitude, "
        "mixer) under Table II's, the tuned and an integral-surface gain set, and run scripted "
        "edge cases (clips, refusals, resets, yaw wrap); write every call's inputs and outputs "
        "as DIR/NAME.smcv with DIR/index.txt, the vectors onboard/tests/test_golden.c and "
        "tests/test_onboard_core.py check the C core against (format: smc_offboard/golden.py).",
    )
    golden_cmd.add_argument("--out", required=True, metavar="DIR", help="output directory")
    golden_cmd.add_argument(
        "--duration",
        type=positive_float,
        metavar="S",
        help="cut the closed-loop runs to S seconds (default: the whole 50 s square; the "
        "committed onboard/tests/vectors/ use 8)",
    )
    golden_cmd.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the golden vectors into --out."""
    from smc_offboard.golden import write_golden

    write_golden(Path(args.out), duration_s=args.duration, progress=print)
    return 0
