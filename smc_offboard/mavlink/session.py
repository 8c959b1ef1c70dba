"""A MAVLink session with one autopilot: heartbeats, telemetry, commands and params.

Single-threaded: `pump(timeout)` reads and dispatches whatever arrives; commands and parameter
reads are sent at once and their answers collected as they come, so a caller can keep streaming
setpoints while it waits. Wall-clock time (`time.monotonic`) is used only for link timeouts;
the vehicle's clock is its `time_boot_ms`.
"""

from __future__ import annotations

import math
import select
import struct
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.frames import quat_to_euler
from smc_offboard.mavlink.autopilots import (
    PX4,
    flavour_of,
    is_autopilot_heartbeat,
    mode_name,
)
from smc_offboard.mavlink.links import open_link
from smc_offboard.mavlink.signing import Signing

M = mavlink
# What the session reads; the rest of a busy stream is skipped undecoded.
WANTED = frozenset(
    {
        M.MAVLINK_MSG_ID_HEARTBEAT,
        M.MAVLINK_MSG_ID_ATTITUDE,
        M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
        M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
        M.MAVLINK_MSG_ID_COMMAND_ACK,
        M.MAVLINK_MSG_ID_PARAM_VALUE,
        M.MAVLINK_MSG_ID_SYS_STATUS,
        M.MAVLINK_MSG_ID_STATUSTEXT,
    }
)


class SessionError(RuntimeError):
    """A protocol step that failed, with the autopilot's result code where there is one."""

    def __init__(self, message: str, result: int | None = None) -> None:
        self.result = result
        if result is not None:
            message = f"{message} (result {result_name(result)})"
        super().__init__(message)


def result_name(result: int) -> str:
    """MAV_RESULT as text, e.g. 'TEMPORARILY_REJECTED (1)'."""
    entry = M.enums["MAV_RESULT"].get(result)
    name = entry.name.removeprefix("MAV_RESULT_") if entry else "UNKNOWN"
    return f"{name} ({result})"


@dataclass
class Attitude:
    """The latest ATTITUDE (or ATTITUDE_QUATERNION, converted)."""

    time_boot_ms: int
    euler: tuple[float, float, float]
    rates_frd: tuple[float, float, float]


@dataclass
class PendingCommand:
    """A command sent and not yet acknowledged."""

    command: int
    params: tuple[float, ...]
    sent_at: float
    sent_ms: int
    attempts: int = 1
    result: int | None = None


@dataclass
class SessionStats:
    """What the session saw and sent."""

    counters: Counter[str] = field(default_factory=Counter)
    mode_changes: list[tuple[int, str, bool]] = field(default_factory=list)
    statustexts: list[str] = field(default_factory=list)


class Session:
    """One link to one autopilot (sysid `target_system`, component 1)."""

    def __init__(
        self,
        url: str,
        sysid: int = 245,
        compid: int = M.MAV_COMP_ID_ONBOARD_COMPUTER,
        command_timeout_s: float = 1.0,
        command_retries: int = 3,
        signing: Signing | None = None,
    ) -> None:
        self.url = url
        # Any link kind (UDP, TCP, serial), each with our own signing checks.
        self.link = open_link(url, sysid, compid, WANTED, signing)
        self.command_timeout_s = command_timeout_s
        self.command_retries = command_retries
        self.target_system = 0
        self.target_component = 1
        self.flavour: str | None = None
        self.heartbeat: mavlink.MAVLink_message | None = None
        self.heartbeat_ms = -1
        self.mode = ""
        self.armed = False
        self.attitude: Attitude | None = None
        self.position: mavlink.MAVLink_message | None = None
        self.position_at = -math.inf
        self.sys_status: mavlink.MAVLink_message | None = None
        self.sys_status_at = -math.inf
        self.stats = SessionStats()
        self._pending: dict[int, PendingCommand] = {}
        self._params: dict[str, mavlink.MAVLink_message] = {}
        self._last_own_heartbeat = -math.inf
        self._statustext_id = 0

    # --- I/O ---------------------------------------------------------------------------------

    def pump(self, timeout: float) -> None:
        """Wait up to `timeout` s for data, then handle all that is waiting; keep our heartbeat
        and command retries going. Returns as soon as something was handled."""
        self._housekeeping()
        ready, _, _ = select.select([self.link.fileno()], [], [], max(timeout, 0.0))
        if ready:
            for msg in self.link.receive():
                self.dispatch(msg)

    def pump_until(self, done: Callable[[], bool], timeout: float) -> bool:
        """Pump until `done()` holds (True) or `timeout` seconds pass (False)."""
        deadline = time.monotonic() + timeout
        while not done():
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                return False
            self.pump(min(remaining, 0.05))
        return True

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Send one message."""
        self.link.send(msg)

    def _housekeeping(self) -> None:
        now = time.monotonic()
        if now - self._last_own_heartbeat >= 1.0:
            self._last_own_heartbeat = now
            self.send(
                M.MAVLink_heartbeat_message(
                    M.MAV_TYPE_ONBOARD_CONTROLLER,
                    M.MAV_AUTOPILOT_INVALID,
                    0,
                    0,
                    M.MAV_STATE_ACTIVE,
                    3,
                )
            )
        # On the wall clock only while telemetry is quiet: while frames flow, the autopilot's
        # clock is the one to go by (a lockstepped simulator may run at any pace).
        timeout = self.command_timeout_s
        if now - self.position_at >= timeout:
            for pending in self._pending.values():
                if pending.result is None and now - pending.sent_at >= timeout:
                    self._retry(pending, now)

    def _retry_on_autopilot_clock(self) -> None:
        # Checked as each new frame comes in, before it is answered: against a lockstepped
        # simulator a retry then always lands at the same simulated instant.
        timeout_ms = self.command_timeout_s * 1000.0
        for pending in self._pending.values():
            if pending.result is None and self.time_boot_ms - pending.sent_ms >= timeout_ms:
                self._retry(pending, time.monotonic())

    def _retry(self, pending: PendingCommand, now: float) -> None:
        if pending.attempts > self.command_retries:
            return
        pending.attempts += 1
        pending.sent_at, pending.sent_ms = now, self.time_boot_ms
        self.stats.counters["command_retries"] += 1
        self._send_command(pending.command, pending.params, pending.attempts - 1)

    # --- incoming ----------------------------------------------------------------------------

    def dispatch(self, msg: mavlink.MAVLink_message) -> None:
        """Take in one decoded message (what `pump` does with each that arrives)."""
        kind = msg.get_type()
        src = msg.get_srcSystem()
        if kind == "HEARTBEAT":
            self._on_heartbeat(msg)
            return
        if self.target_system == 0 or src != self.target_system:
            self.stats.counters["foreign_messages"] += 1
            return
        if kind == "LOCAL_POSITION_NED":
            # Only a newer frame is news: a duplicate or an older one overtaken on the link is
            # counted and dropped, so `position` is always the newest.
            previous = self.position
            if previous is not None and msg.time_boot_ms <= previous.time_boot_ms:
                late = msg.time_boot_ms < previous.time_boot_ms
                self.stats.counters["late_position_frames" if late else "duplicate_frames"] += 1
                return
            self.position, self.position_at = msg, time.monotonic()
            self.stats.counters["position_frames"] += 1
            if self._pending:
                self._retry_on_autopilot_clock()
        elif kind == "ATTITUDE":
            if self.attitude is not None and msg.time_boot_ms < self.attitude.time_boot_ms:
                self.stats.counters["late_attitude_frames"] += 1
                return
            self.attitude = Attitude(
                msg.time_boot_ms,
                (msg.roll, msg.pitch, msg.yaw),
                (msg.rollspeed, msg.pitchspeed, msg.yawspeed),
            )
            counters = self.stats.counters
            if not counters["attitude_frames"]:
                # ATTITUDE is here: ATTITUDE_QUATERNION, its twin, need not be decoded.
                decoder = self.link.decoder
                if decoder.wanted is not None:
                    decoder.wanted = decoder.wanted - {M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION}
            counters["attitude_frames"] += 1
        elif kind == "ATTITUDE_QUATERNION":
            self.attitude = Attitude(
                msg.time_boot_ms,
                quat_to_euler((msg.q1, msg.q2, msg.q3, msg.q4)),
                (msg.rollspeed, msg.pitchspeed, msg.yawspeed),
            )
            self.stats.counters["attitude_quaternion_frames"] += 1
        elif kind == "COMMAND_ACK":
            pending = self._pending.get(msg.command)
            if pending is not None and msg.result != M.MAV_RESULT_IN_PROGRESS:
                pending.result = msg.result
        elif kind == "PARAM_VALUE":
            self._params[msg.param_id] = msg
        elif kind == "SYS_STATUS":
            self.sys_status, self.sys_status_at = msg, time.monotonic()
        elif kind == "STATUSTEXT":
            texts = self.stats.statustexts
            if msg.chunk_seq and msg.id == self._statustext_id and texts:
                # A later chunk of a text over 50 bytes (MAVLink 2: one id, chunk_seq
                # counting), as PX4 sends Commander's longer refusals (its first text's id
                # is 0, so a continuation is told by chunk_seq alone).
                texts[-1] += msg.text
            else:
                texts.append(msg.text)
            self._statustext_id = msg.id

    def _on_heartbeat(self, msg: mavlink.MAVLink_message) -> None:
        if not is_autopilot_heartbeat(msg) or msg.get_srcComponent() != 1:
            return
        src = msg.get_srcSystem()
        if self.target_system == 0:
            self.target_system = src
        elif src != self.target_system:
            self.stats.counters["foreign_heartbeats"] += 1
            return
        self.heartbeat = msg
        # Heartbeats carry no timestamp: stamp them with the autopilot clock as last seen.
        self.heartbeat_ms = self.time_boot_ms
        if self.flavour is None:
            self.flavour = flavour_of(msg)
        mode = mode_name(msg)
        armed = bool(msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
        if mode != self.mode or armed != self.armed:
            self.stats.mode_changes.append((self.time_boot_ms, mode, armed))
        self.mode, self.armed = mode, armed

    @property
    def time_boot_ms(self) -> int:
        """The autopilot's clock as last seen."""
        stamps = [0]
        if self.position is not None:
            stamps.append(self.position.time_boot_ms)
        if self.attitude is not None:
            stamps.append(self.attitude.time_boot_ms)
        return max(stamps)

    # --- commands and params -----------------------------------------------------------------

    def command(self, command: int, *params: float) -> None:
        """Send a COMMAND_LONG, unused params 0 (MAVLink's reserved value: ArduPilot refuses
        a SET_MESSAGE_INTERVAL whose param3 is not 0, and its SITL aborts on a NaN); its ACK is
        collected by pump()."""
        full = tuple(float(p) for p in params) + (0.0,) * (7 - len(params))
        self._pending[command] = PendingCommand(command, full, time.monotonic(), self.time_boot_ms)
        self._send_command(command, full, 0)

    def _send_command(self, command: int, params: tuple[float, ...], confirmation: int) -> None:
        self.stats.counters["commands_sent"] += 1
        self.send(
            M.MAVLink_command_long_message(
                self.target_system, self.target_component, command, confirmation, *params
            )
        )

    def _timed_out(self, pending: PendingCommand, now: float) -> bool:
        """No ACK within the timeout on the local clock — or on the autopilot's, which runs
        faster than the wall when a simulator is lockstepped to us."""
        timeout = self.command_timeout_s
        return (
            now - pending.sent_at >= timeout
            or self.time_boot_ms - pending.sent_ms >= timeout * 1000.0
        )

    def command_result(self, command: int) -> int | None:
        """The ACK's result, None while waiting; raises when every retry went unanswered."""
        pending = self._pending.get(command)
        if pending is None:
            raise KeyError(command)
        if (
            pending.result is None
            and pending.attempts > self.command_retries
            and self._timed_out(pending, time.monotonic())
        ):
            raise SessionError(
                f"no COMMAND_ACK for {_command_name(command)} after {pending.attempts} tries "
                f"from {self.url}"
            )
        return pending.result

    def command_wait(self, command: int, *params: float) -> int:
        """Send a command and wait for its ACK (with retries); returns the result."""
        self.command(command, *params)
        result: list[int | None] = [None]

        def answered() -> bool:
            result[0] = self.command_result(command)
            return result[0] is not None

        budget = self.command_timeout_s * (self.command_retries + 1) + 0.5
        if not self.pump_until(answered, budget):
            self.command_result(command)  # raises with the details
        return result[0]

    def param_read(self, name: str, timeout: float = 3.0) -> float:
        """Read a parameter (decoded per the autopilot's encoding)."""
        self._params.pop(name, None)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.send(
                M.MAVLink_param_request_read_message(
                    self.target_system, self.target_component, name.encode(), -1
                )
            )
            if self.pump_until(lambda: name in self._params, 0.5):
                return self._decode(self._params[name])
        raise SessionError(f"no PARAM_VALUE for {name} from {self.url}")

    def param_set(self, name: str, value: float, param_type: int, timeout: float = 3.0) -> float:
        """Set a parameter and return the value the autopilot echoes."""
        self._params.pop(name, None)
        wire = self._encode(value, param_type)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.send(
                M.MAVLink_param_set_message(
                    self.target_system, self.target_component, name.encode(), wire, param_type
                )
            )
            if self.pump_until(lambda: name in self._params, 0.5):
                return self._decode(self._params[name])
        raise SessionError(f"no PARAM_VALUE echo for {name} from {self.url}")

    def _decode(self, msg: mavlink.MAVLink_message) -> float:
        if msg.param_type == M.MAV_PARAM_TYPE_REAL32 or self.flavour != PX4:
            return float(msg.param_value)
        # PX4 sends integers bytewise (the int32's bytes in the float field).
        return float(struct.unpack("<i", struct.pack("<f", msg.param_value))[0])

    def _encode(self, value: float, param_type: int) -> float:
        if param_type == M.MAV_PARAM_TYPE_REAL32 or self.flavour != PX4:
            return float(value)
        return struct.unpack("<f", struct.pack("<i", int(value)))[0]

    def close(self) -> None:
        """Close the link."""
        self.link.close()


def _command_name(command: int) -> str:
    entry = M.enums["MAV_CMD"].get(command)
    return entry.name if entry else str(command)
