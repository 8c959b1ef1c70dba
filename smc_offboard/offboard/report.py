"""How a flight ended and what it measured: exit codes, the abort signal, `FlightReport` (the
table and `--json` of `fly` and `demo`), and the link-timing warnings of its summary."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any

METRICS_START_S = 5.0  # SPEC §7: errors after the first 5 s of the trajectory
# A position frame more than this many periods after the previous one is late (warned about).
LATE_FRAME_PERIODS = 2.0
# A setpoint gap longer than this many periods is long (a period missed, beyond the jitter
# of a stack's stream scheduler: ArduCopter's 100 Hz stream comes at 10–12.5 ms).
LONG_GAP_PERIODS = 1.5
# The summary warns above this telemetry → setpoint latency (p99).
LATENCY_P99_WARN_US = 2000.0
# ... and when the in-flight position rate is below this fraction of the requested one.
RATE_SAG = 0.9


class ExitCode(enum.IntEnum):
    """Process exit codes of `fly` and `demo`."""

    COMPLETED = 0
    SAFETY_STOP = 1
    USAGE = 2
    LINK_OR_PREFLIGHT = 3
    INTERRUPTED = 130


class FlightAbort(Exception):  # noqa: N818 - a control-flow signal, not only an error
    """Ends the sequence: `status` names how, `position_lost` picks LAND over HOLD."""

    def __init__(self, status: str, reason: str, code: ExitCode, position_lost: bool = False):
        super().__init__(reason)
        self.status, self.reason, self.code = status, reason, code
        self.position_lost = position_lost


@dataclass
class FlightReport:
    """What happened, for the table and `--json`."""

    exit_code: int = 0
    status: str = "completed"
    reason: str = ""
    url: str = ""
    autopilot: str = ""
    controller: str = ""  # the controller_type flown (smc_offboard.controllers; or autopilot)
    # The gains file flown: --gains / gains=, or the per-autopilot one (empty: the gains of the
    # configuration itself).
    gains: str = ""
    # The autopilot stepped in lockstep with our setpoints (the bundled mock's --lockstep): its
    # clock, not the wall's, is the flight's.
    lockstep: bool = False
    modes: list[tuple[int, str, bool]] = field(default_factory=list)
    telemetry_hz: dict[str, float] = field(default_factory=dict)
    params: dict[str, float] = field(default_factory=dict)
    setpoints_sent: int = 0
    mission_setpoints: int = 0
    invalid_frames: int = 0
    held_setpoints: int = 0
    frozen_frames: int = 0
    glitch_frames: int = 0
    missed_periods: int = 0
    late_frames: int = 0
    mission_frames: int = 0
    flight_position_hz: float | None = None
    late_setpoints: int = 0
    long_setpoint_gaps: int = 0
    longest_setpoint_gap_ms: float | None = None
    mission_start_ms: int | None = None
    trajectory_window_ms: tuple[int, int] | None = None
    mean_position_error_m: float | None = None
    max_position_error_m: float | None = None
    # The SMC's X, Y command over the same window: RMS of the reaching laws' switching terms
    # (K1/N(S))·sign(S) over RMS of the whole feedback acceleration (command − reference
    # feed-forward), and the fraction of steps with |S| beyond the boundary layer.
    switching_share: float | None = None
    switching_outside_layer: float | None = None
    flight_sim_s: float | None = None
    flight_wall_s: float | None = None
    mission_wall_s: float | None = None
    latency_p50_us: float | None = None
    latency_p99_us: float | None = None
    hover_thrust: float | None = None
    hover_thrust_source: str = ""
    final_mode: str = ""
    final_armed: bool = False
    final_state: str = ""
    final_heartbeat_mode: str = ""
    final_height_m: float | None = None
    warnings: list[str] = field(default_factory=list)
    counters: dict[str, int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {k: v for k, v in self.__dict__.items()}


def timing_warnings(report: FlightReport, telemetry_hz: float) -> list[str]:
    """The link-timing figures a pilot should see in the summary (not only in the JSON).

    Frame gaps and the in-flight rate are on the autopilot's clock (time_boot_ms); setpoint
    gaps and latency on the wall's. In lockstep the autopilot waits for each setpoint, so on
    its clock every setpoint comes with its frame, at zero latency: only the frame figures say
    anything, and only they are judged."""
    warnings = []
    period_ms = 1000.0 / telemetry_hz
    rate = report.flight_position_hz
    if rate is not None and rate < RATE_SAG * telemetry_hz:
        warnings.append(
            f"telemetry sagged: LOCAL_POSITION_NED at {rate:.1f} Hz in flight "
            f"(asked {telemetry_hz:g} Hz)"
        )
    if report.late_frames:
        share = report.late_frames / max(report.mission_frames, 1)
        warnings.append(
            f"{report.late_frames} of {report.mission_frames} position frames ({share:.1%}) "
            f"came more than {LATE_FRAME_PERIODS * period_ms:.0f} ms after the previous one"
        )
    if report.lockstep:
        return warnings
    if report.long_setpoint_gaps:
        warnings.append(
            f"{report.long_setpoint_gaps} setpoint gaps longer than {LONG_GAP_PERIODS:g} periods "
            f"({LONG_GAP_PERIODS * period_ms:.0f} ms); longest "
            f"{report.longest_setpoint_gap_ms:.1f} ms"
        )
    p99 = report.latency_p99_us
    if p99 is not None and p99 > LATENCY_P99_WARN_US:
        warnings.append(
            f"telemetry → setpoint latency p99 {p99 / 1000:.2f} ms "
            f"(over {LATENCY_P99_WARN_US / 1000:g} ms; p50 {report.latency_p50_us / 1000:.2f} ms)"
        )
    return warnings
