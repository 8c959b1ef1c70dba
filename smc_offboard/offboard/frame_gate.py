"""Which position frames become the controller's state: stale, non-finite, frozen or jumping
telemetry never becomes a setpoint (STYLE: NaN or stale input is refused, not passed on).

The gate counts what it refuses into the flight's report and keeps the frame timing the
mission loop runs on: `last_frame_ms`, the autopilot's time_boot_ms of the last valid frame.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.control.state import VehicleState
from smc_offboard.offboard.config import LinkParams
from smc_offboard.offboard.report import LATE_FRAME_PERIODS, ExitCode, FlightAbort, FlightReport


class FrameGate:
    """The checks each LOCAL_POSITION_NED (with the latest attitude) passes, and their counts."""

    def __init__(self, link: LinkParams, report: FlightReport) -> None:
        self.link = link
        self.report = report
        self.last_frame_ms: int | None = None
        # The last frame of the mission (valid or not), for its position rate.
        self.last_mission_ms: int | None = None
        self.invalid_in_row = 0
        self._previous_values: tuple[float, ...] | None = None
        # The last frame that passed every check: (time_boot_ms, position, velocity).
        self._last_valid: tuple[int, tuple[float, ...], tuple[float, ...]] | None = None

    def arrived(self, stamp_ms: int, airborne: bool, autopilot_flies: bool) -> None:
        """A new frame at `stamp_ms`: its gap to the last valid one counted (missed periods,
        late frames in the mission); a gap past the stale timeout ends the flight, unless the
        autopilot flies on its own."""
        cfg = self.link
        # (The session keeps only ever-newer frames: duplicates and late ones never get here.)
        if self.last_frame_ms is not None:
            gap_ms = stamp_ms - self.last_frame_ms
            if gap_ms > 1500.0 / cfg.telemetry_hz:
                self.report.missed_periods += 1
            if airborne:
                self.report.mission_frames += 1
                self.last_mission_ms = stamp_ms
                if gap_ms > LATE_FRAME_PERIODS * 1000.0 / cfg.telemetry_hz:
                    self.report.late_frames += 1
            if gap_ms > cfg.stale_timeout_s * 1000.0 and not autopilot_flies:
                # Stale on the autopilot's clock: frames stopped and resumed (a link blackout
                # that a lockstepped simulator passes through in no wall time at all).
                raise FlightAbort(
                    "stale_telemetry",
                    f"no position for {gap_ms / 1000:.2f} s of autopilot time",
                    ExitCode.SAFETY_STOP,
                    position_lost=True,
                )

    def admit(
        self,
        pos: mavlink.MAVLink_message,
        att: mavlink.MAVLink_message | None,
        airborne: bool,
        autopilot_flies: bool,
    ) -> VehicleState | None:
        """The frame as a VehicleState, or None (counted invalid) if `_state` refuses it."""
        state = self._state(pos, att, airborne, autopilot_flies)
        if state is None:
            self.report.invalid_frames += 1
            self.invalid_in_row += 1
            return None
        self.invalid_in_row = 0
        self.last_frame_ms = pos.time_boot_ms
        return state

    def check_invalid_limit(self, autopilot_flies: bool) -> None:
        """Persistently invalid telemetry ends the flight, unless the autopilot flies on its
        own."""
        if self.invalid_in_row >= self.link.invalid_limit and not autopilot_flies:
            raise FlightAbort(
                "invalid_telemetry",
                f"{self.invalid_in_row} invalid telemetry frames in a row",
                ExitCode.SAFETY_STOP,
                position_lost=True,
            )

    def _state(
        self,
        pos: mavlink.MAVLink_message,
        att: mavlink.MAVLink_message | None,
        airborne: bool,
        autopilot_flies: bool,
    ) -> VehicleState | None:
        """The frame as a VehicleState, or None if anything in it is non-finite, it repeats the
        previous frame exactly (frozen), it jumps away from the last valid frame (a glitch), or
        the attitude is older than the stale timeout."""
        if att is None or pos.time_boot_ms - att.time_boot_ms > self.link.stale_timeout_s * 1e3:
            return None
        values = (pos.x, pos.y, pos.z, pos.vx, pos.vy, pos.vz)
        # In flight a real estimator's output never repeats to the last bit from frame to
        # frame; a stuck one does. Frozen frames count as invalid. (On the ground an estimator
        # may legitimately hold still, so the check runs during the mission only.)
        frozen = airborne and values == self._previous_values
        self._previous_values = values
        if frozen:
            self.report.frozen_frames += 1
            return None
        state = VehicleState(values[:3], values[3:], att.euler, att.rates_frd)
        if not state.is_finite():
            return None
        # (A touchdown stops the vehicle more abruptly than any glitch gate allows.)
        if not autopilot_flies and self._is_glitch(pos.time_boot_ms, values):
            self.report.glitch_frames += 1
            return None
        self._last_valid = (pos.time_boot_ms, values[:3], values[3:])
        return state

    def _is_glitch(self, stamp_ms: int, values: tuple[float, ...]) -> bool:
        """A jump no vehicle makes: position off the last valid frame's p + v dt, or velocity
        off its v, by more than the gates, widened by the acceleration bound over the gap."""
        if self._last_valid is None:
            return False
        cfg = self.link
        last_ms, p0, v0 = self._last_valid
        dt = (stamp_ms - last_ms) / 1000.0
        a = cfg.glitch_accel_mps2
        predicted = (p0[0] + v0[0] * dt, p0[1] + v0[1] * dt, p0[2] + v0[2] * dt)
        return (
            math.dist(values[:3], predicted) > cfg.glitch_gate_m + 0.5 * a * dt * dt
            or math.dist(values[3:], v0) > cfg.glitch_gate_mps + a * dt
        )
