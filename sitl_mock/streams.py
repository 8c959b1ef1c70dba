"""Telemetry streams: each message's interval (the flavour's defaults, SET_MESSAGE_INTERVAL,
ArduPilot's REQUEST_DATA_STREAM), one-off requests (REQUEST_MESSAGE, capabilities), TIMESYNC,
and the order a step's messages go out in (the lockstep barrier last). The estimate faults
(blackout, NaN, frozen, spike) act on LOCAL_POSITION_NED here.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.commands import (
    ACCEPTED,
    DENIED,
    TEMPORARILY_REJECTED,
    UNSUPPORTED,
    CommandHandler,
    CommandResult,
    whole,
)
from sitl_mock.stack import Stack
from sitl_mock.telemetry import (
    BUILDERS,
    DATA_STREAM_GROUPS,
    FRAME_MESSAGES,
    POSITION_MESSAGES,
    Source,
)

M = mavlink


class Streams:
    """What is sent when: `due()` returns the messages whose interval has come round."""

    def __init__(self, stack: Stack, source: Source, estimate_steps: int) -> None:
        self.stack = stack
        self.source = source
        # LOCAL_POSITION_NED waits for the estimator's publication, every `estimate_steps`.
        self._estimate_steps = estimate_steps
        self.intervals: dict[int, float] = dict(stack.flavour.default_streams)
        self._next_due: dict[int, float] = {}
        self._earliest_due = 0.0
        self._frozen_position: mavlink.MAVLink_message | None = None
        self._statustext_id = 0
        self.handlers = {
            "TIMESYNC": self.on_timesync,
            "REQUEST_DATA_STREAM": self.on_request_data_stream,
        }
        self.commands: dict[int, CommandHandler] = {
            M.MAV_CMD_SET_MESSAGE_INTERVAL: self._cmd_message_interval,
            M.MAV_CMD_GET_MESSAGE_INTERVAL: self._cmd_get_message_interval,
            M.MAV_CMD_REQUEST_MESSAGE: self._cmd_request_message,
            M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: self._cmd_capabilities,
        }

    def due(self) -> list[mavlink.MAVLink_message]:
        """Stream messages whose interval has come round, and any STATUSTEXTs."""
        stack = self.stack
        now = stack.t_s + 1e-9
        out: list[mavlink.MAVLink_message] = []
        if now < self._earliest_due and not stack.statustext:
            return out
        frame = []
        vehicle = stack.vehicle
        fresh_estimate = (
            self._estimate_steps == 1
            or (vehicle.step_index - vehicle.origin_step) % self._estimate_steps == 0
        )
        for msg_id, interval in self.intervals.items():
            next_due = self._next_due.get(msg_id, 0.0)
            if now < next_due:
                continue
            if msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED and not fresh_estimate:
                continue  # due, but it waits for the estimator's next publication
            self._next_due[msg_id] = max(next_due + interval, now - 1e-9)
            if msg_id in POSITION_MESSAGES and not stack.healthy:
                continue
            if msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED and stack.faults:
                if stack.fault("position_blackout"):
                    stack.counters["fault_position_withheld"] += 1
                    continue
                if stack.fault("nan_position"):
                    stack.counters["fault_nan_position"] += 1
                    nan = math.nan
                    frame.append(
                        M.MAVLink_local_position_ned_message(
                            stack.time_boot_ms, nan, nan, nan, nan, nan, nan
                        )
                    )
                    continue
                if stack.fault("frozen_position") and self._frozen_position is not None:
                    # A stuck estimator: the same values again, with a fresh timestamp.
                    stack.counters["fault_frozen_position"] += 1
                    held = self._frozen_position
                    frame.append(
                        M.MAVLink_local_position_ned_message(
                            stack.time_boot_ms, held.x, held.y, held.z, held.vx, held.vy, held.vz
                        )
                    )
                    continue
            msg = BUILDERS[msg_id](self.source)
            if msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
                self._frozen_position = msg
                spike = stack.active_fault("spike_position") if stack.faults else None
                if spike:
                    stack.counters["fault_spike_position"] += 1
                    msg = M.MAVLink_local_position_ned_message(
                        msg.time_boot_ms,
                        msg.x + spike.value[0],
                        msg.y,
                        msg.z,
                        msg.vx,
                        msg.vy,
                        msg.vz,
                    )
            (frame if msg_id in FRAME_MESSAGES else out).append(msg)
        self._earliest_due = (
            min(self._next_due.get(i, 0.0) for i in self.intervals) if self.intervals else math.inf
        )
        for severity, text in stack.statustext:
            out.extend(self._statustext(severity, text.encode()))
        stack.statustext.clear()
        # The step's frame goes last, LOCAL_POSITION_NED at the very end: it closes the step
        # (the lockstep barrier), so a client pacing on it has seen everything of this step —
        # its attitude, and a heartbeat's mode — before it answers.
        frame.sort(key=lambda m: m.get_msgId() == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED)
        return out + frame

    def _statustext(self, severity: int, text: bytes) -> list[mavlink.MAVLink_message]:
        """One STATUSTEXT, or PX4's chunks of a longer text: 50 bytes each, one id per text,
        chunk_seq counting (MavlinkStreamStatustext). ArduCopter's are cut at 50 bytes here."""
        if self.stack.flavour.name != "px4":
            return [M.MAVLink_statustext_message(severity, text[:50])]
        text_id = self._statustext_id
        self._statustext_id = (text_id + 1) & 0xFFFF
        chunks = [text[i : i + 50] for i in range(0, max(len(text), 1), 50)]
        return [
            M.MAVLink_statustext_message(severity, chunk, text_id, seq)
            for seq, chunk in enumerate(chunks)
        ]

    def restart(self) -> None:
        """Every stream's schedule from now (the start of a lockstepped flight)."""
        now = self.stack.t_s
        self._next_due = dict.fromkeys(self.intervals, now)
        self._earliest_due = 0.0

    def on_timesync(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """Answer a TIMESYNC request (tc1 = 0) with our clock in ns."""
        if msg.tc1 != 0:
            return []
        return [M.MAVLink_timesync_message(self.stack.time_boot_ms * 1_000_000, msg.ts1)]

    def on_request_data_stream(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """ArduPilot's legacy stream request (MAVProxy uses it): stream groups at a rate."""
        stack = self.stack
        if not stack.for_me(msg):
            return []
        groups = DATA_STREAM_GROUPS.get(msg.req_stream_id, ())
        if msg.req_stream_id == M.MAV_DATA_STREAM_ALL:
            groups = tuple(i for ids in DATA_STREAM_GROUPS.values() for i in ids)
        for msg_id in groups:
            if msg.start_stop and msg.req_message_rate > 0:
                self.intervals[msg_id] = 1.0 / msg.req_message_rate
                self._next_due[msg_id] = stack.t_s
            elif not msg.start_stop:
                self.intervals.pop(msg_id, None)
        self._earliest_due = 0.0
        return []

    def _cmd_message_interval(self, p: list[float]) -> CommandResult:
        msg_id, interval_us = whole(p[0]), p[1]
        if msg_id not in BUILDERS or not math.isfinite(interval_us):
            return DENIED if msg_id in BUILDERS else UNSUPPORTED, []
        if interval_us < 0:
            self.intervals.pop(msg_id, None)
        elif interval_us == 0:
            default = self.stack.flavour.default_streams.get(msg_id)
            if default is None:
                self.intervals.pop(msg_id, None)
            else:
                self.intervals[msg_id] = default
                self._next_due[msg_id] = self.stack.t_s
        else:
            self.intervals[msg_id] = interval_us * 1e-6
            self._next_due[msg_id] = self.stack.t_s
        self._earliest_due = 0.0
        return ACCEPTED, []

    def _cmd_get_message_interval(self, p: list[float]) -> CommandResult:
        msg_id = whole(p[0])
        interval = self.intervals.get(msg_id)
        value = -1 if interval is None else round(interval * 1e6)
        return ACCEPTED, [M.MAVLink_message_interval_message(msg_id, value)]

    def _cmd_request_message(self, p: list[float]) -> CommandResult:
        msg_id = whole(p[0])
        if msg_id == M.MAVLINK_MSG_ID_PARAM_VALUE or msg_id not in BUILDERS:
            return UNSUPPORTED, []
        if (
            msg_id
            in (
                M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
                M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
                M.MAVLINK_MSG_ID_HOME_POSITION,
            )
            and not self.stack.healthy
        ):
            return TEMPORARILY_REJECTED, []
        return ACCEPTED, [BUILDERS[msg_id](self.source)]

    def _cmd_capabilities(self, p: list[float]) -> CommandResult:
        return ACCEPTED, [BUILDERS[M.MAVLINK_MSG_ID_AUTOPILOT_VERSION](self.source)]
