"""`smc-offboard demo`: fly the paper square against the bundled mock in lockstep."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from smc_offboard.argtypes import non_negative_int
from smc_offboard.commands.common import FLAVOURS
from smc_offboard.commands.flying import (
    client_signing,
    flight_recorder,
    interrupt_flag,
    load_flight,
    progress,
)
from smc_offboard.commands.options import add_flight
from smc_offboard.commands.output import format_flight, write_json
from smc_offboard.config import default_scenario_path, load, scenario_path, sitl_scenario_path
from smc_offboard.controllers import ONBOARD_ALIASES, gains_path, onboard_loops
from smc_offboard.offboard.config import AUTOPILOT
from smc_offboard.offboard.demo import failure_text, run_demo
from smc_offboard.offboard.mock_process import LOG_TAIL_LINES, READY_TIMEOUT_S
from smc_offboard.offboard.run import flown_gains
from smc_offboard.sim.scenario import Scenario


def register(sub: argparse._SubParsersAction) -> None:
    """Add `demo` to the subcommands."""
    demo = sub.add_parser(
        "demo",
        help="fly the paper square against the bundled mock (lockstep, real UDP)",
        description="Start the bundled SITL mock in lockstep, fly the paper square over UDP on "
        "127.0.0.1 exactly as `fly` would, land, and print the metrics from the mock's ground "
        "truth and from the client's telemetry. The flight starts once the mock says it is "
        f"ready (sitl-mock --ready-fd), up to {READY_TIMEOUT_S:g} s on a busy machine. Exit "
        "codes as fly's: 0 completed, 1 safety stop, 2 bad input (also a mock refusing its "
        "arguments, e.g. a bad --faults file), 3 link or preflight failure (also a mock not "
        f"ready within {READY_TIMEOUT_S:g} s, or exiting first), 130 interrupted; a failure "
        f"prints what failed and the last {LOG_TAIL_LINES} lines of the mock's log on stderr.",
    )
    add_flight(
        demo,
        "the mock behaves like and the client flies",
        autopilot_choices=FLAVOURS,
        autopilot_default="px4",
    )
    demo.add_argument(
        "--scenario",
        metavar="FILE|NAME",
        help="the mock's scenario YAML (plant, disturbances, onboard loop) or a bundled one's "
        "name; default: the flavour's SITL, px4_sih (PX4 SIH's airframe, EKF2's estimate, "
        "PX4's attitude and rate loops) or arducopter_sitl (ArduCopter SITL's quad, EKF3, "
        "AC_AttitudeControl). `--scenario paper --gains paper` is the paper's own world: its "
        "4 kg model and the super-twisting inner loop",
    )
    demo.add_argument(
        "--onboard",
        choices=(
            "auto",
            *(name for name in onboard_loops() if name not in ONBOARD_ALIASES.values()),
        ),
        default="auto",
        help="the mock's onboard attitude loop: auto (default) is the scenario's `onboard` if "
        "it names a stack's (pid: PX4's, atc: ArduCopter's), else the outer loop's own (sta, "
        "the super-twisting law, under smc; pid under pid; se3 under se3). --gains reaches "
        "the mock only when it flies the outer loop's own",
    )
    demo.add_argument("--seed", type=non_negative_int, help="the mock's noise seed")
    demo.add_argument(
        "--faults",
        metavar="FILE",
        help="a fault mix for the mock (configs/faults/*.yaml: link impairments, glitches, "
        "gusts, rotor loss)",
    )
    demo.add_argument("--verbose", action="store_true", help="print the flight's progress")
    demo.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fly the demo against the mock and print the client's and the truth's metrics."""
    config, trajectory = load_flight(args)
    flown_gains(config, args.gains)  # (a bad file is bad input: before anything starts)
    signing = client_signing(args)
    mock_args = ["--faults", str(Path(args.faults).resolve())] if args.faults else []
    # The outer loop's own inner loop (the SMC's: sta; the autopilot's position loop flies over
    # the SMC's too).
    own = "sta" if config.controller_type in ("smc", AUTOPILOT) else config.controller_type
    onboard = args.onboard
    world = scenario_path(args.scenario) if args.scenario else sitl_scenario_path(args.autopilot)
    paper_world = world.resolve() == default_scenario_path().resolve()
    if onboard == "auto":
        stack = load(Scenario, world).onboard
        onboard = own if stack == "own" else stack
    if args.gains and onboard == own:
        mock_args += ["--gains", str(gains_path(args.gains).resolve())]
    if args.signing_key_file:
        # (A key from the environment reaches the mock by inheritance.)
        mock_args += ["--signing-key-file", str(Path(args.signing_key_file).resolve())]
    recorder = flight_recorder(args, config)
    flag = interrupt_flag()
    result = run_demo(
        config,
        trajectory,
        autopilot=args.autopilot,
        scenario=scenario_path(args.scenario) if args.scenario else None,
        seed=args.seed,
        mock_args=mock_args,
        onboard=onboard,
        signing=signing,
        recorder=recorder,
        progress=progress if args.verbose else (lambda line: None),
        interrupted=flag.is_set,
        gains=args.gains,
    )
    data = result.as_dict()
    out = sys.stderr if args.json == "-" else sys.stdout
    print(format_flight(data["client"]), file=out)
    truth = data["ground_truth"]

    def fmt(key: str, spec: str) -> str:
        return "n/a" if truth[key] is None else format(truth[key], spec)

    print(
        f"ground truth (mock): mean {fmt('mean_position_error_m', '.3f')} m, "
        f"RMS {fmt('rms_position_error_m', '.3f')} m, max {fmt('max_position_error_m', '.3f')}"
        f" m, chattering {fmt('chattering_p2p_n', '.2f')} N"
        + ("  (paper: mean ≈ 0.20 m, chattering ≈ 2 N)" if paper_world else ""),
        file=out,
    )
    if data["client"]["exit_code"] != 0:
        print(failure_text(result), file=sys.stderr)
    write_json(args.json, data)
    return data["client"]["exit_code"]
