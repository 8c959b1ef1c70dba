"""The setpoints on the wire (SPEC §8): pure encoders, a message out of a command."""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.control.state import PositionReference
from smc_offboard.frames import euler_to_quat

M = mavlink
# SET_ATTITUDE_TARGET type_mask: body rates ignored (SPEC §8).
IGNORE_BODY_RATES = 7
# SET_POSITION_TARGET_LOCAL_NED type_mask: position, velocity, acceleration and yaw used.
IGNORE_YAW_RATE = 2048


def attitude_target(
    time_boot_ms: int,
    target_system: int,
    target_component: int,
    euler: tuple[float, float, float],
    thrust_norm: float,
) -> mavlink.MAVLink_set_attitude_target_message:
    """SET_ATTITUDE_TARGET: q(φ*, θ*, ψ*) and the normalized thrust (SPEC §6), body rates
    ignored; `time_boot_ms` echoes the frame it answers."""
    return M.MAVLink_set_attitude_target_message(
        time_boot_ms,
        target_system,
        target_component,
        IGNORE_BODY_RATES,
        list(euler_to_quat(*euler)),
        0.0,
        0.0,
        0.0,
        thrust_norm,
    )


def position_target(
    time_boot_ms: int, target_system: int, target_component: int, ref: PositionReference
) -> mavlink.MAVLink_set_position_target_local_ned_message:
    """SET_POSITION_TARGET_LOCAL_NED: position, velocity, acceleration and yaw, NED."""
    return M.MAVLink_set_position_target_local_ned_message(
        time_boot_ms,
        target_system,
        target_component,
        M.MAV_FRAME_LOCAL_NED,
        IGNORE_YAW_RATE,
        *ref.pos_ned,
        *ref.vel_ned,
        *ref.acc_ned,
        ref.yaw,
        0.0,
    )
