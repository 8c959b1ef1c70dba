"""`smc-offboard soak`: a long real-time flight against the bundled mock under a fault mix, and
the figures that say whether the loop held: setpoints sent, the longest gap between them,
failsafes, what was dropped or refused, and the tracking error."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

from smc_offboard.config import bundled_configs_dir
from smc_offboard.offboard.config import FlyConfig
from smc_offboard.offboard.demo import DemoResult, run_demo
from smc_offboard.trajectory import TrajectoryParams


def default_faults_path() -> Path:
    """The bundled soak mix."""
    return bundled_configs_dir() / "faults" / "soak.yaml"


def soak_config(config: FlyConfig, duration_s: float) -> FlyConfig:
    """`config` with a mission that fills `duration_s` of flight: laps of the paper square when
    there is room for one, else a hover."""
    square = config.mission
    overhead = config.takeoff_s + config.descend_s + square.hover_s + square.final_hover_s
    laps = math.floor((duration_s - overhead) / (4 * square.side_s))
    if laps >= 1 and square.kind == "paper_square":
        mission = dataclasses.replace(square, laps=laps)
    else:
        hover_s = max(duration_s - config.takeoff_s - config.descend_s, 1.0)
        mission = TrajectoryParams(kind="hover", start_ned=square.start_ned, hover_s=hover_s)
    return dataclasses.replace(config, mission=mission)


def soak_figures(result: DemoResult) -> dict[str, Any]:
    """The soak's summary from both sides."""
    report, mock = result.report, result.mock_counters
    client = report.counters

    def total(counters: dict[str, float], *keys: str) -> int:
        return int(sum(counters.get(k, 0) for k in keys))

    return {
        "status": report.status,
        "reason": report.reason,
        "flight_wall_s": report.flight_wall_s,
        "setpoints_sent": report.setpoints_sent,
        "mission_setpoints": report.mission_setpoints,
        "mission_wall_s": report.mission_wall_s,
        "setpoint_rate_hz": report.mission_setpoints / report.mission_wall_s
        if report.mission_wall_s
        else None,
        "longest_setpoint_gap_ms": report.longest_setpoint_gap_ms,
        "latency_p99_us": report.latency_p99_us,
        "failsafes": {k: v for k, v in mock.items() if k.startswith("failsafe_")},
        "mock_dropped": {
            "uplink_lost": total(mock, "uplink_lost"),
            "downlink_lost": total(mock, "downlink_lost"),
            "duplicated": total(mock, "uplink_duplicated", "downlink_duplicated"),
            "reordered": total(mock, "uplink_reordered", "downlink_reordered"),
            "bad_frames": total(mock, "bad_frames"),
            "signing_rejected": total(
                mock, "unsigned_rejected", "bad_signature", "replayed", "stale_timestamp"
            ),
        },
        "faults_injected": {k: v for k, v in mock.items() if k.startswith("fault_")},
        "client_invalid": {
            "invalid_frames": report.invalid_frames,
            "glitch_frames": report.glitch_frames,
            "frozen_frames": report.frozen_frames,
            "held_setpoints": report.held_setpoints,
            "late_frames": total(client, "late_position_frames", "late_attitude_frames"),
            "duplicate_frames": total(client, "duplicate_frames"),
            "bad_frames": total(client, "bad_frames"),
            "missed_periods": report.missed_periods,
        },
        "tracking_truth": result.truth,
    }


def run_soak(
    config: FlyConfig,
    duration_s: float,
    faults: Path,
    autopilot: str = "px4",
    progress=lambda line: None,
    interrupted=lambda: False,
) -> tuple[DemoResult, dict[str, Any]]:
    """Fly for about `duration_s` in real time under `faults`; the result and its figures."""
    config = soak_config(config, duration_s)
    result = run_demo(
        config,
        config.mission.build(),
        autopilot=autopilot,
        lockstep=False,
        mock_args=["--faults", str(faults)],
        progress=progress,
        interrupted=interrupted,
    )
    return result, soak_figures(result)


def format_soak(figures: dict[str, Any]) -> str:
    """The summary as lines of text."""

    def kv(mapping: dict[str, Any]) -> str:
        return ", ".join(f"{k} {v}" for k, v in mapping.items()) or "none"

    truth = figures["tracking_truth"]
    mean, worst = truth["mean_position_error_m"], truth["max_position_error_m"]
    gap = figures["longest_setpoint_gap_ms"]
    rate = figures["setpoint_rate_hz"]
    reason = f" ({figures['reason']})" if figures["reason"] else ""
    return "\n".join(
        [
            f"soak: {figures['status']}{reason}",
            f"setpoints sent: {figures['setpoints_sent']}"
            + (
                f" ({figures['mission_setpoints']} in the mission: {rate:.1f} Hz over "
                f"{figures['mission_wall_s']:.0f} s)"
                if rate
                else ""
            ),
            "longest gap between setpoints: " + (f"{gap:.1f} ms" if gap is not None else "n/a"),
            f"failsafes: {kv(figures['failsafes'])}",
            f"dropped by the link / mock: {kv(figures['mock_dropped'])}",
            f"faults injected: {kv(figures['faults_injected'])}",
            f"client invalid / dropped: {kv(figures['client_invalid'])}",
            "tracking (ground truth): "
            + (f"mean {mean:.3f} m, max {worst:.3f} m" if mean is not None else "n/a"),
        ]
    )
