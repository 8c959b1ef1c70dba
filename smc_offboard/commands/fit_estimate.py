"""`smc-offboard fit-estimate`: fit the mock's estimate-error model to SITL dataflash logs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from smc_offboard.commands.scenario import load_scenario
from smc_offboard.config import ConfigError, scenario_path


def register(sub: argparse._SubParsersAction) -> None:
    """Add `fit-estimate` to the subcommands."""
    fit_est = sub.add_parser(
        "fit-estimate",
        help="fit the mock's estimate-error model to ArduPilot SITL dataflash logs",
        description="Read ArduCopter SITL dataflash logs (.BIN) of `fly` flights, "
        "take EKF3's position and velocity (XKF1, core 0) against the simulator's truth (SIM2, "
        "SIM) from 5 s after the switch to GUIDED_NOGPS to the switch out of it, and fit the "
        "settling error of a scenario's disturbances.noise (velocity_offset_frd_mps and the "
        "keys after it) by least squares, all logs at once. Prints the keys as YAML with how "
        "much of the error they explain; what is left is the drift's. SITL writes its logs "
        "under logs/ in its working directory.",
    )
    fit_est.add_argument("logs", nargs="+", metavar="LOG", help="dataflash logs, one per flight")
    fit_est.add_argument(
        "--against",
        metavar="SCENARIO",
        help="fit nothing: print how much of each log's velocity error this scenario's "
        "settling error explains (a file, or a bundled scenario's name: arducopter_sitl)",
    )
    fit_est.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fit the settling error to the logs, or say how much a scenario explains."""
    from smc_offboard.dataflash import DataflashError, estimate_record
    from smc_offboard.sim.estimate_fit import explained, fit_settling, model_vector

    try:
        records = [estimate_record(Path(path)) for path in args.logs]
    except (OSError, DataflashError) as exc:
        print(f"smc-offboard fit-estimate: {exc}", file=sys.stderr)
        return 2

    def pair(values: tuple[float, float]) -> str:
        return f"[{values[0]:.4f}, {values[1]:.4f}]"

    if args.against:
        try:
            noise = load_scenario(scenario_path(args.against)).disturbances.noise
            x = model_vector(noise)
        except (ConfigError, ValueError) as exc:
            print(f"smc-offboard fit-estimate: {exc}", file=sys.stderr)
            return 2
        for path, record in zip(args.logs, records):
            share, left = explained(record, x)
            print(
                f"{path}: {args.against}'s settling error explains {share:.0%} of the "
                f"velocity error; what is left: σ {pair(left)} m/s"
            )
        return 0
    fit = fit_settling(records)
    print(
        f"# {len(records)} flight(s): the model explains {fit.explained:.0%} of the "
        "velocity error's variance"
    )
    print("noise:")
    print(f"  heading_offset_rad: {fit.heading_offset_rad:.4f}")
    print(f"  heading_bias_rad: {fit.heading_bias_rad:.4f}")
    print(f"  velocity_offset_frd_mps: {pair(fit.velocity_offset_frd_mps)}")
    print(f"  offset_tau_s: {fit.offset_tau_s:.2f}")
    print(f"  offset_from_acceleration_s: {pair(fit.offset_from_acceleration_s)}")
    print(f"  offset_from_velocity_per_s: {pair(fit.offset_from_velocity_per_s)}")
    print(f"  position_lag_s: {fit.position_lag_s:.4f}")
    print(f"  drift_tau_s: {fit.drift_tau_s:.2f}")
    print(f"# the drift's horizontal part (drift_mps N, E; bias_tau_s): σ {pair(fit.residual_mps)}")
    print(f"# m/s over {fit.residual_tau_s:.1f} s; the vertical keys are not fitted")
    return 0
