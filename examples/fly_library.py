"""Our client used as a library: fly a hover with the sliding-mode outer loop over a serial
link (the mock's pseudo-terminal, as a flight controller's UART would be), MAVLink 2 signed
both ways, the mock in lockstep so the run is deterministic; print the report.

    python examples/fly_library.py                          # starts a PX4-flavoured mock itself
    python examples/fly_library.py --connect /dev/ttyACM0,921600 --mission hover   # a vehicle

Exit: the flight's exit code (0 completed, 1 safety stop, 3 link or preflight failure).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

from smc_offboard.api import fly, load_fly_config


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", help="a fly --connect URL (default: start the mock)")
    parser.add_argument("--mission", default="hover", help="paper_square, hover or a YAML file")
    parser.add_argument("--config", help="a fly configuration YAML (default: the bundled one)")
    args = parser.parse_args()
    config, _ = load_fly_config(args.config, None)
    if args.config is None:
        # A configuration is a frozen dataclass: change what you need, the rest stays checked.
        config = dataclasses.replace(
            config,
            takeoff_s=2.0,
            descend_s=2.0,
            # (The tracking figures start 5 s into the trajectory, SPEC §7.)
            mission=dataclasses.replace(config.mission, hover_s=6.0),
        )
    mock, key = None, None
    if args.connect is None:
        from sitl_mock.api import start_mock

        key = os.urandom(32)  # a fresh key for this run, given to both sides
        mock = start_mock(
            "px4", lockstep=True, seed=1, links=("serial",), signing_key=key, estimator_ready_s=1.0
        )
        args.connect = f"{mock.serial},921600"  # a pty ignores the baud rate; a UART does not
    try:
        report = fly(
            args.connect,
            args.mission,
            config=config,
            signing_key=key,
            require_signed=key is not None,
            progress=lambda line: print(f"fly: {line}"),
        )
    finally:
        if mock is not None:
            mock.stop()
    error = report.mean_position_error_m
    print(
        f"status {report.status}{f' ({report.reason})' if report.reason else ''}; "
        f"{report.setpoints_sent} setpoints, tracking mean "
        f"{'n/a' if error is None else f'{error:.3f} m'} (telemetry); frames signed and "
        f"verified: {report.counters.get('signature_ok', 0)}"
    )
    if mock is not None:
        truth = mock.counters()
        print(
            f"mock: {truth.get('lockstep_frames', 0)} lockstep frames, "
            f"{truth.get('signature_ok', 0)} signed frames verified, "
            f"{truth.get('unsigned_rejected', 0)} unsigned rejected; armed {mock.autopilot.armed}"
        )
    return report.exit_code


if __name__ == "__main__":
    sys.exit(main())
