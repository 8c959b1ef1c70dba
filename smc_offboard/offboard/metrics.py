"""What a flight measures as it goes (SPEC §7 errors, the SMC's switching share, setpoint
latency and gaps), and how that lands in its `FlightReport`. Pure: times come in as arguments."""

from __future__ import annotations

import math
import statistics

from smc_offboard.control.gains import CascadeGains, ErlGains
from smc_offboard.control.position import PositionLaw
from smc_offboard.control.reaching import switching_term
from smc_offboard.control.state import PositionReference
from smc_offboard.offboard.report import LONG_GAP_PERIODS, FlightReport


class SwitchingShare:
    """How much of the X, Y command the reaching laws' discontinuous terms make
    (docs/results/tuning.md)."""

    def __init__(self) -> None:
        self.switching2 = self.feedback2 = 0.0
        self.outside = self.steps = 0

    def add(self, law: PositionLaw, ref: PositionReference, gains: CascadeGains) -> None:
        """One step of `law`, just updated against `ref` with `gains`."""
        self._axis(law.surface_x, gains.x, law.acc_cmd[0] - ref.acc_ned[0])
        self._axis(law.surface_y, gains.y, law.acc_cmd[1] - ref.acc_ned[1])

    def _axis(self, surface: float, gains: ErlGains, feedback: float) -> None:
        self.switching2 += switching_term(surface, gains) ** 2
        self.feedback2 += feedback**2
        self.outside += abs(surface) > gains.boundary_layer
        self.steps += 1

    def share(self) -> float:
        """RMS of the switching terms over RMS of the feedback acceleration."""
        return math.sqrt(self.switching2 / self.feedback2) if self.feedback2 > 0.0 else 0.0


class FlightMetrics:
    """The figures collected frame by frame: position errors, switching share, and each
    setpoint's latency (from its frame's arrival) and gap to the one before it."""

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self.latency_s: list[float] = []
        self.last_sent_at: float | None = None
        self.longest_gap_s = 0.0
        self.errors: list[float] = []
        self.switching = SwitchingShare()

    def setpoint_sent(
        self, report: FlightReport, now: float, frame_at: float, airborne: bool
    ) -> None:
        """A setpoint handed to the socket at `now` for the frame that came at `frame_at`
        (monotonic seconds); `airborne`: during the mission."""
        report.setpoints_sent += 1
        self.latency_s.append(now - frame_at)
        if airborne:
            report.mission_setpoints += 1
            if self.last_sent_at is not None:
                gap = now - self.last_sent_at
                self.longest_gap_s = max(self.longest_gap_s, gap)
                if gap > LONG_GAP_PERIODS * self.period_s:
                    report.long_setpoint_gaps += 1
            self.last_sent_at = now

    def fill(self, report: FlightReport, flight_started_at: float | None) -> None:
        """The figures into `report`, at the end of the flight (`flight_started_at`: when the
        mission began, monotonic seconds)."""
        if self.last_sent_at is not None:
            report.longest_setpoint_gap_ms = self.longest_gap_s * 1e3
            report.mission_wall_s = self.last_sent_at - flight_started_at
        if self.errors:
            report.mean_position_error_m = statistics.fmean(self.errors)
            report.max_position_error_m = max(self.errors)
        if self.switching.steps:
            report.switching_share = self.switching.share()
            report.switching_outside_layer = self.switching.outside / self.switching.steps
        if self.latency_s:
            report.late_setpoints = sum(1 for lat in self.latency_s if lat > self.period_s)
            ordered = sorted(self.latency_s)
            report.latency_p50_us = ordered[len(ordered) // 2] * 1e6
            report.latency_p99_us = ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))] * 1e6
