"""Setpoints from a client: SET_ATTITUDE_TARGET (the offboard attitude stream) and
SET_POSITION_TARGET_LOCAL_NED (targets for the stack's own position controller), checked as
each stack checks them (SPEC §8), and the stream's freshness the failsafes judge.
"""

from __future__ import annotations

import math
from collections import deque

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.flavours import GUIDED_KIND
from sitl_mock.position_hold import PositionHold
from sitl_mock.stack import Stack
from smc_offboard.control.state import AttitudeReference, PositionReference
from smc_offboard.frames import quat_to_euler

M = mavlink
GUID_OPTIONS_THRUST_AS_THRUST = 8
# SET_ATTITUDE_TARGET type_mask bits
IGNORE_THRUST = 64
IGNORE_ATTITUDE = 128
# SET_POSITION_TARGET_LOCAL_NED type_mask bits
POSITION_IGNORED = 0b111
IGNORE_VELOCITY = 0b111 << 3
IGNORE_ACCELERATION = 0b111 << 6
IGNORE_YAW = 1 << 10


class Setpoints:
    """The last setpoints a client sent, and when."""

    def __init__(self, stack: Stack, hold: PositionHold) -> None:
        self.stack = stack
        self.hold = hold
        self.times: deque[float] = deque(maxlen=8)
        self.attitude: AttitudeReference | None = None
        self.position: PositionReference | None = None
        self.thrust_norm = 0.0
        # ArduCopter's GUID_TIMEOUT ran out: it levels and holds altitude until the next one.
        self.guided_timed_out = False
        self.handlers = {
            "SET_ATTITUDE_TARGET": self.on_attitude_target,
            "SET_POSITION_TARGET_LOCAL_NED": self.on_position_target,
        }

    def stream_active(self) -> bool:
        """PX4's offboard signal (OffboardChecks): the last setpoint is under COM_OF_LOSS_T
        old. One fresh setpoint suffices, as MAVSDK's start() relies on; arming, switching to
        OFFBOARD while armed and the offboard-loss failsafe all judge this one signal."""
        times = self.times
        return bool(times) and self.stack.t_s - times[-1] < self.stack.param("COM_OF_LOSS_T")

    def thrust_is_thrust(self) -> bool:
        """ArduCopter's GUID_OPTIONS bit 3: SET_ATTITUDE_TARGET's thrust is thrust, not a
        climb rate."""
        return int(self.stack.param("GUID_OPTIONS")) & GUID_OPTIONS_THRUST_AS_THRUST != 0

    def on_attitude_target(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """An attitude and thrust setpoint: kept when the stack would fly it, else counted."""
        stack = self.stack
        if not stack.for_me(msg) or msg.target_system == 0:
            return []
        q = tuple(msg.q)
        thrust = msg.thrust
        if msg.type_mask & IGNORE_ATTITUDE:
            stack.counters["setpoint_unsupported"] += 1
            return []
        norm = math.sqrt(sum(v * v for v in q)) if all(math.isfinite(v) for v in q) else math.nan
        ignore_thrust = bool(msg.type_mask & IGNORE_THRUST)
        if not math.isfinite(norm) or (not ignore_thrust and not math.isfinite(thrust)):
            stack.counters["setpoint_non_finite"] += 1
            return []
        if not ignore_thrust and not 0.0 <= thrust <= 1.0:
            stack.counters["setpoint_out_of_range"] += 1
            return []
        if stack.flavour.name == "ardupilot":
            if stack.mode.kind != GUIDED_KIND:
                stack.counters["setpoint_wrong_mode"] += 1
                return []
            if ignore_thrust:
                stack.counters["setpoint_unsupported"] += 1
                return []
            if abs(norm * norm - 1.0) >= 1e-3:
                stack.counters["setpoint_bad_quaternion"] += 1
                return []
        elif norm < 0.5:
            stack.counters["setpoint_bad_quaternion"] += 1
            return []
        q = tuple(v / norm for v in q)
        stack.counters["setpoints"] += 1
        self.times.append(stack.t_s)
        stack.offboard_seen = True
        self.attitude = AttitudeReference(quat_to_euler(q))
        self.position = None
        if not ignore_thrust:
            self.thrust_norm = thrust
        if self.guided_timed_out:
            self.guided_timed_out = stack.in_failsafe = False
        return []

    def on_position_target(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """A position, velocity, acceleration and yaw target for the stack's own position
        controller (PX4 offboard position control; ArduCopter GUIDED, not GUIDED_NOGPS)."""
        stack = self.stack
        if not stack.for_me(msg) or msg.target_system == 0:
            return []
        if msg.coordinate_frame != M.MAV_FRAME_LOCAL_NED or msg.type_mask & POSITION_IGNORED:
            stack.counters["position_target_unsupported"] += 1
            return []
        values = (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy, msg.afz)
        yaw = msg.yaw if not msg.type_mask & IGNORE_YAW else stack.vehicle.measured.euler[2]
        if not all(math.isfinite(v) for v in (*values, yaw)):
            stack.counters["setpoint_non_finite"] += 1
            return []
        if stack.flavour.name == "ardupilot" and stack.mode.name != "GUIDED":
            stack.counters["setpoint_wrong_mode"] += 1
            return []
        zero = (0.0, 0.0, 0.0)
        vel = zero if msg.type_mask & IGNORE_VELOCITY else values[3:6]
        acc = zero if msg.type_mask & IGNORE_ACCELERATION else values[6:9]
        target = PositionReference(values[:3], vel, acc, yaw, 0.0, 0.0)
        if self.position is None:
            self.hold.controller.reset(stack.vehicle.measured)
        self.position = target
        self.attitude = None
        stack.counters["position_targets"] += 1
        self.times.append(stack.t_s)
        stack.offboard_seen = True
        return []
