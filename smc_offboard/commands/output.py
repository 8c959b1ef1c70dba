"""What the commands print and write: the flight summary and the JSON reports."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any


def finite_or_none(value: Any) -> Any:
    """`value`, or None for a NaN or an infinity (JSON has neither)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(target: str | None, data: dict[str, Any]) -> None:
    """`data` as JSON to the file `target`, or to stdout for '-'; nothing for None."""
    if not target:
        return
    text = json.dumps(data, indent=2, default=finite_or_none)
    if target == "-":
        print(text)
    else:
        Path(target).write_text(text + "\n", encoding="utf-8")


def format_flight(report: dict[str, Any]) -> str:
    """A readable summary of a flight report."""

    def fmt(value: Any, spec: str) -> str:
        return "n/a" if value is None else format(value, spec)

    modes = " → ".join(_mode_sequence(report["modes"]))
    rates = ", ".join(f"{k} {v:.0f} Hz" for k, v in report["telemetry_hz"].items())
    lines = [
        f"status: {report['status']}" + (f" ({report['reason']})" if report["reason"] else ""),
        f"autopilot: {report['autopilot'] or 'n/a'} on {report['url']}"
        + (f"; gains {report['gains']}" if report.get("gains") else ""),
        f"modes: {modes or 'n/a'}",
        f"telemetry: {rates or 'n/a'}; setpoints sent {report['setpoints_sent']}, "
        f"invalid frames {report['invalid_frames']}",
        f"tracking (telemetry): mean {fmt(report['mean_position_error_m'], '.3f')} m, "
        f"max {fmt(report['max_position_error_m'], '.3f')} m",
        f"latency telemetry → setpoint: p50 {fmt(report['latency_p50_us'], '.0f')} µs, "
        f"p99 {fmt(report['latency_p99_us'], '.0f')} µs",
    ]
    if report.get("switching_share") is not None:
        lines.append(
            f"sliding mode (X, Y): switching terms {report['switching_share']:.2f} of the "
            f"feedback acceleration (RMS); |S| beyond the boundary layer "
            f"{report['switching_outside_layer']:.0%} of steps"
        )
    if report.get("hover_thrust_source"):
        lines.append(
            f"hover thrust: {fmt(report['hover_thrust'], '.3f')} from "
            f"{report['hover_thrust_source']}"
        )
    if report.get("final_state"):
        lines.append(f"final state: {report['final_state']}")
    if report.get("lockstep"):
        lines.append(
            "clock: lockstep (the autopilot stepped with each setpoint): timing judged on its "
            "clock; wall-clock setpoint gaps and latency are not"
        )
    lines += [f"warning: {text}" for text in report.get("warnings", ())]
    if report.get("flight_wall_s"):
        lines.append(
            f"flight: {report['flight_sim_s']:.1f} s simulated in "
            f"{report['flight_wall_s']:.2f} s "
            f"({report['flight_sim_s'] / report['flight_wall_s']:.1f}x real time)"
        )
    return "\n".join(lines)


def _mode_sequence(changes: list) -> list[str]:
    """Mode changes as text, up to the disarm: what a stack shows once disarmed (PX4 goes
    back to OFFBOARD) is not where the vehicle is."""
    names: list[str] = []
    was_armed = False
    for _, mode, armed in changes:
        if was_armed and not armed:
            names.append("disarmed")
            break
        was_armed = was_armed or armed
        if not names or names[-1] != mode:
            names.append(mode)
    return names
