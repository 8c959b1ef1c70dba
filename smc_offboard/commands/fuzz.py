"""`smc-offboard fuzz`: seeded garbage and mutated MAVLink into the mock and the client."""

from __future__ import annotations

import argparse
import sys
import traceback

from smc_offboard.argtypes import non_negative_int
from smc_offboard.commands.common import add_autopilot, add_json
from smc_offboard.commands.output import write_json
from smc_offboard.sim.scenario import Scenario


def register(sub: argparse._SubParsersAction) -> None:
    """Add `fuzz` to the subcommands."""
    fuzz = sub.add_parser(
        "fuzz",
        help="feed seeded garbage and mutated MAVLink to the mock and the client",
        description="Mutated, truncated, spliced and random MAVLink datagrams (seeded) into the "
        "mock's flight stack and the client's session, in-process. Prints throughput and what "
        "was dropped; exit 1, with the datagram, if an exception escapes.",
    )
    fuzz.add_argument(
        "--frames", type=non_negative_int, default=1_000_000, help="datagrams per target (1e6)"
    )
    fuzz.add_argument("--seed", type=non_negative_int, default=0, help="generator seed (0)")
    fuzz.add_argument(
        "--target",
        choices=("mock", "client", "both"),
        default="both",
        help="the mock's flight stack, the client's session or both (default both)",
    )
    add_autopilot(fuzz, "the fuzzed mock behaves like")
    add_json(fuzz, "figures", moves_text=False)
    fuzz.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fuzz each target; 1, with the datagram, when an exception escapes."""
    from sitl_mock.autopilot import Autopilot
    from sitl_mock.flavours import FLAVOURS
    from smc_offboard.mavlink.fuzz import FuzzError, fuzz
    from smc_offboard.mavlink.session import Session

    targets = ["mock", "client"] if args.target == "both" else [args.target]
    results = []
    try:
        for target in targets:
            if target == "mock":
                # A flight-controller build: ArduPilot SITL would die of the first NaN command.
                ap = Autopilot(
                    FLAVOURS[args.autopilot], Scenario(), estimator_ready_s=0.0, fpe_trap=False
                )

                def tick(ap: Autopilot = ap) -> None:
                    ap.step()
                    ap.due()

                results.append(fuzz("mock", ap.handle, args.seed, args.frames, tick))
            else:
                session = Session("udpin:127.0.0.1:0")
                try:
                    results.append(fuzz("client", session.dispatch, args.seed, args.frames))
                finally:
                    session.close()
    except FuzzError as exc:
        print(f"smc-offboard fuzz: FAILED: {exc}", file=sys.stderr)
        traceback.print_exception(exc.__cause__)
        return 1
    data = []
    for r in results:
        c = r.counters
        print(
            f"{r.target:6s}: {r.datagrams} datagrams in {r.seconds:.1f} s ({r.rate:,.0f}/s); "
            f"{r.messages} messages handled, {c['bad_frames']} bad frames dropped; "
            "no exception escaped"
        )
        data.append({**r.__dict__, "counters": dict(c), "rate_per_s": r.rate})
    write_json(args.json, {"seed": args.seed, "results": data})
    return 0
