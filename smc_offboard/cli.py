"""`smc-offboard`: the command line on top of the controller and the simulator."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smc_offboard.config import ConfigError, default_scenario_path, load
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, SimResult, check_scenario, simulate

PAPER_FIGURES = {"mean_position_error_m": 0.20, "chattering_p2p_n": 2.0}


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def simulation_report(result: SimResult, wall_time_s: float, config: Path) -> dict[str, Any]:
    """The JSON object of `simulate --json` (non-finite figures become null)."""
    report: dict[str, Any] = {
        **result.metrics.as_dict(),
        "sim_time_s": result.sim_time_s,
        "wall_time_s": wall_time_s,
        "real_time_factor": result.sim_time_s / wall_time_s if wall_time_s > 0 else None,
        "exit_status": result.exit_status.value,
        "reason": result.reason,
        "seed": result.seed,
        "config": str(config),
    }
    return {key: _finite_or_none(value) for key, value in report.items()}


def format_table(report: dict[str, Any]) -> str:
    """A readable table of a simulation report, beside the paper's figures."""
    rows = [
        ("mean position error", "mean_position_error_m", "m", "{:.3f}"),
        ("RMS position error", "rms_position_error_m", "m", "{:.3f}"),
        ("max position error", "max_position_error_m", "m", "{:.3f}"),
        ("RMS yaw error", "rms_yaw_error_rad", "rad", "{:.4f}"),
        ("chattering (p2p)", "chattering_p2p_n", "N", "{:.2f}"),
        ("simulated time", "sim_time_s", "s", "{:.2f}"),
        ("wall time", "wall_time_s", "s", "{:.2f}"),
        ("real-time factor", "real_time_factor", "x", "{:.1f}"),
    ]
    lines = [f"{'metric':<22}{'value':>10}  {'unit':<5}{'paper':>7}", "-" * 46]
    for label, key, unit, fmt in rows:
        value = report.get(key)
        text = "n/a" if value is None else fmt.format(value)
        paper = PAPER_FIGURES.get(key)
        paper_text = f"≈{paper:.2f}" if paper is not None else ""
        lines.append(f"{label:<22}{text:>10}  {unit:<5}{paper_text:>7}")
    status = report["exit_status"]
    lines.append(f"exit status: {status}" + (f" ({report['reason']})" if report["reason"] else ""))
    return "\n".join(lines)


def load_scenario(path: Path) -> Scenario:
    """Load and check a scenario; problems are `ConfigError`s naming the file and key."""
    scenario = load(Scenario, path)
    for key, message in check_scenario(scenario):
        raise ConfigError(path, key, message)
    return scenario


def _cmd_simulate(args: argparse.Namespace) -> int:
    config = Path(args.config) if args.config else default_scenario_path()
    scenario = load_scenario(config)
    start = time.perf_counter()
    result = simulate(scenario, seed=args.seed, duration_s=args.duration)
    wall = time.perf_counter() - start
    report = simulation_report(result, wall, config)
    table_out = sys.stderr if args.json == "-" else sys.stdout
    print(format_table(report), file=table_out)
    if args.json:
        text = json.dumps(report, indent=2)
        if args.json == "-":
            print(text)
        else:
            Path(args.json).write_text(text + "\n", encoding="utf-8")
    return 0 if result.exit_status is ExitStatus.COMPLETED else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    from smc_offboard import bench

    return bench.main(quick=args.quick, json_path=args.json, repeats=args.repeats)


def _non_negative_float(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"must be a finite number ≥ 0, got {text}")
    return value


def _non_negative_int(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be ≥ 0, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `smc-offboard`."""
    parser = argparse.ArgumentParser(
        prog="smc-offboard",
        description="Cascade sliding-mode controller for quadrotors (Paiva et al.): simulate "
        "it in-process, benchmark it.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sim = sub.add_parser(
        "simulate",
        help="fly a scenario in-process (no MAVLink) and print its metrics",
        description="Run a scenario with the paper's split (X, Y at 100 Hz; Z and attitude at "
        "250 Hz) around the rigid-body plant, and print the SPEC §7 metrics. Exit code 0 when "
        "the run completed, 1 when it diverged or was refused, 2 on bad input.",
    )
    sim.add_argument(
        "--config",
        metavar="FILE",
        help=f"scenario YAML (default: the paper square, {default_scenario_path()})",
    )
    sim.add_argument(
        "--json",
        metavar="PATH|-",
        help="also write the metrics as JSON to PATH, or to stdout with '-' "
        "(the table then goes to stderr)",
    )
    sim.add_argument("--seed", type=_non_negative_int, help="override the scenario's noise seed")
    sim.add_argument(
        "--duration", type=_non_negative_float, metavar="S", help="override the run length, seconds"
    )
    sim.set_defaults(func=_cmd_simulate)

    bench = sub.add_parser(
        "bench",
        help="measure the speed of the laws, the plant and the paper scenario",
        description="Time the outer-law update, the inner-law update, the plant step (µs, "
        "median over repeats) and the real-time factor of the in-process paper scenario.",
    )
    bench.add_argument("--quick", action="store_true", help="fewer iterations (seconds)")
    bench.add_argument(
        "--repeats",
        type=_non_negative_int,
        default=5,
        help="repeats of each measurement; the median is reported (default 5)",
    )
    bench.add_argument("--json", metavar="PATH|-", help="also write the figures as JSON")
    bench.set_defaults(func=_cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `smc-offboard`."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"smc-offboard: configuration error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("smc-offboard: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
