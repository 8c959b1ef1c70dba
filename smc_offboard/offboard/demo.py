"""`smc-offboard demo`: the bundled mock in lockstep, the paper square flown over real UDP, and
the metrics from both sides — the mock's ground truth and the client's telemetry."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from smc_offboard.mavlink.signing import Signing
from smc_offboard.offboard.config import FlyConfig
from smc_offboard.offboard.flight import Flight, open_session
from smc_offboard.offboard.report import METRICS_START_S, FlightReport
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


def read_truth(truth_csv: Path) -> np.ndarray:
    """The mock's truth log as rows (`sitl_mock.truth_log.COLUMNS`, the numeric ones)."""
    return np.atleast_2d(np.genfromtxt(truth_csv, delimiter=",", skip_header=1, usecols=range(20)))


def truth_metrics(data: np.ndarray, flight: Flight) -> tuple[dict[str, float | None], float]:
    """SPEC §7 figures of the trajectory part of the flight, from the mock's truth log rows; and
    the simulated time the log spans."""
    sim_time = float(data[-1, 0] - data[0, 0]) if len(data) > 1 else 0.0
    report = flight.report
    empty: dict[str, float | None] = {
        "mean_position_error_m": None,
        "max_position_error_m": None,
        "rms_position_error_m": None,
        "chattering_p2p_n": None,
    }
    if report.mission_start_ms is None or flight.mission is None:
        return empty, sim_time
    start_ms = report.mission_start_ms
    lo, hi = report.trajectory_window_ms
    boot_ms = data[:, 1]
    inside = (boot_ms >= lo + METRICS_START_S * 1000) & (boot_ms <= hi)
    if not inside.any():
        return empty, sim_time
    t_mission = (boot_ms[inside] - start_ms) / 1000.0
    ref = flight.mission.reference.sample(t_mission).pos_ned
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
) -> DemoResult:
    """Start the mock as a subprocess pointed at our UDP port, fly, stop the mock, measure.
    `mock_args` go to `sitl-mock` as they are (faults, a signing key file, for example);
    `signing` is the client's."""
    session = open_session("udpin:127.0.0.1:0", config, signing)
    port = session.link.local_address[1]
    with tempfile.TemporaryDirectory(prefix="smc-demo-") as tmp:
        truth = Path(tmp) / "truth.csv"
        stats = Path(tmp) / "stats.json"
        args = [
            sys.executable,
            "-m",
            "sitl_mock",
            "--autopilot",
            autopilot,
            "--out",
            f"udpout:127.0.0.1:{port}",
            "--truth-log",
            str(truth),
            "--stats",
            str(stats),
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
        start = time.perf_counter()
        mock = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            flight = Flight(
                session,
                config,
                trajectory,
                autopilot=autopilot,
                set_guid_options=True,
                interrupted=interrupted,
                progress=progress,
                recorder=recorder,
            )
            report = flight.run()
            wall = time.perf_counter() - start
        finally:
            session.close()
            mock.send_signal(signal.SIGTERM)
            try:
                _, mock_log = mock.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                mock.kill()
                _, mock_log = mock.communicate()
        data = read_truth(truth)
        figures, sim_time = truth_metrics(data, flight)
        if recorder is not None and len(data) > 1:
            recorder.rotor_forces(data[:, 1] / 1000.0, data[:, 15:19])
        counters = json.loads(stats.read_text()) if stats.exists() else {}
    return DemoResult(report, figures, wall, sim_time, mock_log, counters)
