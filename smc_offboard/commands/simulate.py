"""`smc-offboard simulate`: fly a scenario in-process and print its SPEC §7 metrics."""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Any

from smc_offboard.argtypes import non_negative_float, non_negative_int
from smc_offboard.commands.common import add_config, add_json
from smc_offboard.commands.options import add_rerun
from smc_offboard.commands.output import finite_or_none, write_json
from smc_offboard.commands.scenario import scenario_for, set_key
from smc_offboard.config import ConfigError, default_scenario_path
from smc_offboard.controllers import controller_names, with_gains
from smc_offboard.sim.disturbances import estimate_error_filter
from smc_offboard.sim.simulator import ExitStatus, SimResult, check_scenario, simulate

PAPER_FIGURES = {"mean_position_error_m": 0.20, "chattering_p2p_n": 2.0}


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
    return {key: finite_or_none(value) for key, value in report.items()}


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


def register(sub: argparse._SubParsersAction) -> None:
    """Add `simulate` to the subcommands."""
    sim = sub.add_parser(
        "simulate",
        help="fly a scenario in-process (no MAVLink) and print its metrics",
        description="Run a scenario with the paper's split (X, Y at 100 Hz; Z and attitude at "
        "250 Hz) around the rigid-body plant, and print the SPEC §7 metrics. Exit code 0 when "
        "the run completed, 1 when it diverged or was refused, 2 on bad input.",
    )
    add_config(
        sim,
        "scenario YAML, or a campaign YAML whose member --seed names (default: the paper "
        f"square, {default_scenario_path()})",
    )
    add_json(sim, "metrics")
    sim.add_argument(
        "--seed",
        type=non_negative_int,
        help="override the scenario's noise seed; with a campaign file, the member to replay",
    )
    sim.add_argument(
        "--controller",
        choices=controller_names(),
        help="override the scenario's controller_type: smc, the PX4-style pid or the geometric se3",
    )
    sim.add_argument(
        "--duration", type=non_negative_float, metavar="S", help="override the run length, seconds"
    )
    sim.add_argument(
        "--gains",
        metavar="FILE",
        help="gains YAML of the controller that flies, instead of the scenario's (e.g. "
        "configs/gains/tuned.yaml for smc, configs/gains/pid_tuned.yaml with --controller pid)",
    )
    sim.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override one scenario key after loading, repeatable: e.g. --set "
        "controller.gains.x.ki=0 --set disturbances.wind_n=4 (VALUE in YAML syntax, checked "
        "against the key's range)",
    )
    add_rerun(sim)
    sim.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fly the scenario once and print its metrics; 0 when the run completed, 1 when not."""
    config = Path(args.config) if args.config else default_scenario_path()
    scenario = scenario_for(config, args.seed)
    if args.controller:
        scenario = dataclasses.replace(scenario, controller_type=args.controller)
    if args.gains:
        scenario = with_gains(scenario, scenario.controller_type, args.gains)
    if args.set:
        for item in args.set:
            scenario = set_key(scenario, item)
        problems = check_scenario(scenario)  # keys that are valid alone may clash together
        if problems:
            key, message = problems[0]
            raise ConfigError(None, f"--set {key}", message)
    rec = None
    if args.rerun:
        from smc_offboard.viz.log import log_simulation
        from smc_offboard.viz.recording import open_recording

        rec, where = open_recording(args.rerun)  # a bad spec fails before the run
    estimate_error_filter()  # a one-time import (scipy.signal): outside the run's clock
    start = time.perf_counter()
    result = simulate(scenario, seed=args.seed, duration_s=args.duration)
    wall = time.perf_counter() - start
    report = simulation_report(result, wall, config)
    if rec is not None:
        logged = time.perf_counter()
        log_simulation(rec, result.records, scenario.vehicle, scenario.trajectory.build())
        rec.flush()
        report["rerun_log_s"] = time.perf_counter() - logged
        print(f"rerun: {where}", file=sys.stderr)
    table_out = sys.stderr if args.json == "-" else sys.stdout
    print(format_table(report), file=table_out)
    write_json(args.json, report)
    return 0 if result.exit_status is ExitStatus.COMPLETED else 1
