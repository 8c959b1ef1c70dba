"""`smc-offboard demo`: the bundled mock in lockstep, the paper square flown over real UDP, and
the metrics from both sides — the mock's ground truth and the client's telemetry.

The mock runs as a process of its own (`offboard.mock_process`) and says when it is ready:
only then does the flight start waiting for its heartbeat, so however long the mock takes to
start on a busy machine, `fly`'s heartbeat timeout measures the link, not the start-up."""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from smc_offboard.mavlink.signing import Signing
from smc_offboard.offboard.config import FlyConfig
from smc_offboard.offboard.flight import open_session
from smc_offboard.offboard.mission import Mission
from smc_offboard.offboard.mock_process import (
    LOG_TAIL_LINES,
    MockStartError,
    log_tail,
    start_mock_process,
    stop_mock_process,
)
from smc_offboard.offboard.report import METRICS_START_S, ExitCode, FlightReport
from smc_offboard.offboard.run import GainsArg, flown_gains, run_flight
from smc_offboard.sim.metrics import chattering_p2p
from smc_offboard.trajectory import Trajectory

# The lockstepped mock's clock before the stream, × real time (PX4's 10 s COM_DISARM_PRFLT
# between the arm and the first setpoint still leaves 2.5 s of wall).
PREFLIGHT_SPEED = 4.0


@dataclass
class DemoResult:
    """The flight report, the ground-truth figures and the run's timing."""

    report: FlightReport
    truth: dict[str, float | None]
    wall_time_s: float
    sim_time_s: float
    mock_log: str
    mock_counters: dict[str, float]

    @property
    def mock_log_tail(self) -> str:
        """The last `LOG_TAIL_LINES` lines of the mock's log."""
        return log_tail(self.mock_log)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "client": self.report.as_dict(),
            "ground_truth": self.truth,
            "wall_time_s": self.wall_time_s,
            "sim_time_s": self.sim_time_s,
            "real_time_factor": self.sim_time_s / self.wall_time_s if self.wall_time_s else None,
            "mock_counters": self.mock_counters,
        }


class DemoFlightError(RuntimeError):
    """A demo flight that a command's figures depend on did not complete."""

    def __init__(self, what: str, result: DemoResult) -> None:
        report = result.report
        super().__init__(f"{what} failed: {report.status} ({report.reason})")
        self.what, self.result = what, result
        self.exit_code = report.exit_code or ExitCode.SAFETY_STOP


def failure_text(result: DemoResult, what: str = "the demo flight") -> str:
    """What failed, and the tail of the mock's log: the lines a failed run prints on stderr."""
    report = result.report
    tail = result.mock_log_tail
    return (
        f"{what} did not complete: {report.status} ({report.reason}); exit code "
        f"{report.exit_code}\n"
        + (f"mock log (last {LOG_TAIL_LINES} lines):\n{tail}" if tail else "mock log: empty")
    )


def read_truth(truth_csv: Path) -> np.ndarray:
    """The mock's truth log as rows (`sitl_mock.truth_log.COLUMNS`, the numeric ones); no rows
    if the mock never wrote one."""
    if not truth_csv.exists():
        return np.empty((0, 20))
    with truth_csv.open() as rows:
        if not (rows.readline() and rows.readline()):
            return np.empty((0, 20))
    return np.atleast_2d(np.genfromtxt(truth_csv, delimiter=",", skip_header=1, usecols=range(20)))


def truth_metrics(
    data: np.ndarray, report: FlightReport, mission: Mission | None
) -> tuple[dict[str, float | None], float]:
    """SPEC §7 figures of the trajectory part of the flight (its `report`, the `mission` it
    flew), from the mock's truth log rows; and the simulated time the log spans."""
    sim_time = float(data[-1, 0] - data[0, 0]) if len(data) > 1 else 0.0
    empty: dict[str, float | None] = {
        "mean_position_error_m": None,
        "max_position_error_m": None,
        "rms_position_error_m": None,
        "chattering_p2p_n": None,
    }
    if report.mission_start_ms is None or mission is None:
        return empty, sim_time
    start_ms = report.mission_start_ms
    lo, hi = report.trajectory_window_ms
    boot_ms = data[:, 1]
    inside = (boot_ms >= lo + METRICS_START_S * 1000) & (boot_ms <= hi)
    if not inside.any():
        return empty, sim_time
    t_mission = (boot_ms[inside] - start_ms) / 1000.0
    ref = mission.reference.sample(t_mission).pos_ned
    error = np.linalg.norm(data[inside, 2:5] - ref, axis=1)
    square = (boot_ms >= lo) & (boot_ms <= hi)
    chatter = chattering_p2p(
        data[square, 0],
        data[square, 15:19],
        (data[square, 0][0] + METRICS_START_S, data[square, 0][-1] - METRICS_START_S),
        0.5,
    )
    return {
        "mean_position_error_m": float(error.mean()),
        "max_position_error_m": float(error.max()),
        "rms_position_error_m": float(np.sqrt(np.mean(error**2))),
        "chattering_p2p_n": chatter,
    }, sim_time


def mock_arguments(
    autopilot: str,
    port: int,
    tmp: Path,
    lockstep: bool,
    mock_args: Sequence[str],
    onboard: str,
    scenario: Path | None,
    seed: int | None,
) -> list[str]:
    """`sitl-mock`'s arguments for a demo flight to our UDP `port`, its logs in `tmp`."""
    args = [
        "--autopilot",
        autopilot,
        "--out",
        f"udpout:127.0.0.1:{port}",
        "--truth-log",
        str(tmp / "truth.csv"),
        "--stats",
        str(tmp / "stats.json"),
        "--estimator-ready",
        "1",
    ]
    if lockstep:
        # Until the setpoint stream starts nothing paces a lockstepped clock: it runs at
        # --speed, and the preflight (estimate, rate check, arming, heartbeats a simulated
        # second apart) goes by that much faster than real time. The flight's clocks
        # restart at the first lockstep frame, so its figures are the same.
        args += ["--lockstep", "--speed", str(PREFLIGHT_SPEED)]
    args += mock_args
    args += ["--onboard", onboard]
    if scenario is not None:
        args += ["--config", str(scenario)]
    if seed is not None:
        args += ["--seed", str(seed)]
    return args


def run_demo(
    config: FlyConfig,
    trajectory: Trajectory,
    autopilot: str = "px4",
    scenario: Path | None = None,
    seed: int | None = None,
    lockstep: bool = True,
    mock_args: Sequence[str] = (),
    onboard: str = "auto",
    signing: Signing | None = None,
    recorder=None,
    progress=lambda line: None,
    interrupted=lambda: False,
    gains: GainsArg = None,
) -> DemoResult:
    """Start the mock as a subprocess pointed at our UDP port, wait until it is ready, fly
    (`run_flight`), stop the mock, measure. `mock_args` go to `sitl-mock` as they are (faults,
    a signing key file, for example); `signing` is the client's; `gains` a gains file the client
    flies (`run_flight`). A mock that does not get ready ends the run with a report saying so
    (and its log); never raises for it."""
    config, gains_file = flown_gains(config, gains)  # (bad gains: before the mock starts)
    session = open_session("udpin:127.0.0.1:0", config, signing)
    port = session.link.local_address[1]
    mission = None
    with tempfile.TemporaryDirectory(prefix="smc-demo-") as tmp_dir:
        tmp = Path(tmp_dir)
        log_path = tmp / "mock.log"
        args = mock_arguments(autopilot, port, tmp, lockstep, mock_args, onboard, scenario, seed)
        start = time.perf_counter()
        try:
            progress("starting the mock")
            mock = start_mock_process(args, log_path, interrupted)
        except MockStartError as exc:
            session.close()
            report = FlightReport(
                exit_code=exc.code, status=exc.status, reason=exc.reason, url=session.url
            )
            wall = time.perf_counter() - start
        else:
            try:
                flight = run_flight(
                    session,
                    config,
                    trajectory,
                    gains=gains_file or None,
                    autopilot=autopilot,
                    set_guid_options=True,
                    lockstep=lockstep,
                    interrupted=interrupted,
                    progress=progress,
                    recorder=recorder,
                )
                wall = time.perf_counter() - start
            finally:
                stop_mock_process(mock)
            report, mission = flight.report, flight.mission
        mock_log = log_path.read_text(errors="replace") if log_path.exists() else ""
        data = read_truth(tmp / "truth.csv")
        figures, sim_time = truth_metrics(data, report, mission)
        if recorder is not None and len(data) > 1:
            recorder.rotor_forces(data[:, 1] / 1000.0, data[:, 15:19])
        stats = tmp / "stats.json"
        counters = json.loads(stats.read_text()) if stats.exists() else {}
    return DemoResult(report, figures, wall, sim_time, mock_log, counters)
