"""Messages the mock streams or sends on request, built from the autopilot's state.

Each builder takes the `Autopilot` and returns one message; `BUILDERS` maps message ids to them
(what SET_MESSAGE_INTERVAL and REQUEST_MESSAGE may name). Positions and attitudes are the
sensors' view (noisy), on the simulated clock.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.frames import euler_to_quat

if TYPE_CHECKING:
    from sitl_mock.autopilot import Autopilot

M = mavlink
Builder = Callable[["Autopilot"], mavlink.MAVLink_message]


def heartbeat(ap: Autopilot) -> mavlink.MAVLink_message:
    if ap.in_failsafe:
        status = M.MAV_STATE_CRITICAL
    elif ap.flavour.name == "ardupilot":
        status = M.MAV_STATE_STANDBY if ap.vehicle.landed else M.MAV_STATE_ACTIVE
    else:
        status = M.MAV_STATE_ACTIVE if ap.armed else M.MAV_STATE_STANDBY
    return M.MAVLink_heartbeat_message(
        M.MAV_TYPE_QUADROTOR, ap.flavour.autopilot, ap.base_mode(), ap.mode.custom_mode, status, 3
    )


def attitude(ap: Autopilot) -> mavlink.MAVLink_message:
    meas = ap.vehicle.measured
    roll, pitch, yaw = meas.euler
    p, q, r = meas.rates_frd
    return M.MAVLink_attitude_message(ap.time_boot_ms, roll, pitch, yaw, p, q, r)


def attitude_quaternion(ap: Autopilot) -> mavlink.MAVLink_message:
    meas = ap.vehicle.measured
    p, q, r = meas.rates_frd
    return M.MAVLink_attitude_quaternion_message(
        ap.time_boot_ms, *euler_to_quat(*meas.euler), p, q, r, [0.0, 0.0, 0.0, 0.0]
    )


def local_position_ned(ap: Autopilot) -> mavlink.MAVLink_message:
    meas = ap.vehicle.measured
    return M.MAVLink_local_position_ned_message(ap.time_boot_ms, *meas.pos_ned, *meas.vel_ned)


def global_position_int(ap: Autopilot) -> mavlink.MAVLink_message:
    lat, lon, alt, rel = ap.global_position()
    meas = ap.vehicle.measured
    vx, vy, vz = (round(v * 100) for v in meas.vel_ned)
    hdg = round(math.degrees(meas.euler[2]) % 360.0 * 100) % 36000
    return M.MAVLink_global_position_int_message(
        ap.time_boot_ms, lat, lon, alt, rel, vx, vy, vz, hdg
    )


def gps_raw_int(ap: Autopilot) -> mavlink.MAVLink_message:
    lat, lon, alt, _ = ap.global_position()
    vel = ap.vehicle.measured.vel_ned
    ground_speed = math.hypot(vel[0], vel[1])
    cog = round(math.degrees(math.atan2(vel[1], vel[0])) % 360.0 * 100) % 36000
    fix = M.GPS_FIX_TYPE_3D_FIX if ap.healthy else M.GPS_FIX_TYPE_NO_FIX
    return M.MAVLink_gps_raw_int_message(
        ap.time_boot_ms * 1000, fix, lat, lon, alt, 80, 120, round(ground_speed * 100), cog, 14
    )


def sys_status(ap: Autopilot) -> mavlink.MAVLink_message:
    from sitl_mock.autopilot import ESTIMATOR_SENSORS, SENSORS

    health = SENSORS if ap.healthy else SENSORS & ~ESTIMATOR_SENSORS
    return M.MAVLink_sys_status_message(
        SENSORS, SENSORS, health, 250, 16200, 1200, 90, 0, 0, 0, 0, 0, 0
    )


def extended_sys_state(ap: Autopilot) -> mavlink.MAVLink_message:
    return M.MAVLink_extended_sys_state_message(M.MAV_VTOL_STATE_UNDEFINED, ap.landed_state())


def home_position(ap: Autopilot) -> mavlink.MAVLink_message:
    home = ap.home
    return M.MAVLink_home_position_message(
        round(home.lat_deg * 1e7),
        round(home.lon_deg * 1e7),
        round(home.alt_m * 1000),
        0.0,
        0.0,
        0.0,
        [1.0, 0.0, 0.0, 0.0],
        0.0,
        0.0,
        0.0,
        ap.time_boot_ms * 1000,
    )


def attitude_target(ap: Autopilot) -> mavlink.MAVLink_message:
    setpoint, thrust_norm = ap.applied_setpoint
    return M.MAVLink_attitude_target_message(
        ap.time_boot_ms, 7, list(euler_to_quat(*setpoint.euler)), 0.0, 0.0, 0.0, thrust_norm
    )


def system_time(ap: Autopilot) -> mavlink.MAVLink_message:
    return M.MAVLink_system_time_message(0, ap.time_boot_ms)


def timesync(ap: Autopilot) -> mavlink.MAVLink_message:
    return M.MAVLink_timesync_message(0, ap.time_boot_ms * 1_000_000)


def autopilot_version(ap: Autopilot) -> mavlink.MAVLink_message:
    flavour = ap.flavour
    return M.MAVLink_autopilot_version_message(
        flavour.capabilities,
        flavour.flight_sw_version,
        0,
        0,
        0,
        [0] * 8,
        [0] * 8,
        [0] * 8,
        0x1209,
        0x5740 if flavour.name == "ardupilot" else 0x0001,
        0x534D434F4646 + ap.sysid,
        [0] * 18,
    )


BUILDERS: dict[int, Builder] = {
    M.MAVLINK_MSG_ID_HEARTBEAT: heartbeat,
    M.MAVLINK_MSG_ID_ATTITUDE: attitude,
    M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: attitude_quaternion,
    M.MAVLINK_MSG_ID_LOCAL_POSITION_NED: local_position_ned,
    M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: global_position_int,
    M.MAVLINK_MSG_ID_GPS_RAW_INT: gps_raw_int,
    M.MAVLINK_MSG_ID_SYS_STATUS: sys_status,
    M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: extended_sys_state,
    M.MAVLINK_MSG_ID_HOME_POSITION: home_position,
    M.MAVLINK_MSG_ID_ATTITUDE_TARGET: attitude_target,
    M.MAVLINK_MSG_ID_SYSTEM_TIME: system_time,
    M.MAVLINK_MSG_ID_TIMESYNC: timesync,
    M.MAVLINK_MSG_ID_AUTOPILOT_VERSION: autopilot_version,
}

# Not sent before the estimator has converged (a real autopilot has no valid position yet).
POSITION_MESSAGES = frozenset(
    {
        M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
        M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
        M.MAVLINK_MSG_ID_HOME_POSITION,
    }
)

# A step's state as a position-paced client reads it: sent after the rest of the step.
FRAME_MESSAGES = frozenset({M.MAVLINK_MSG_ID_ATTITUDE, M.MAVLINK_MSG_ID_LOCAL_POSITION_NED})

# ArduPilot's REQUEST_DATA_STREAM groups (the SRx_ parameters' message sets, reduced).
DATA_STREAM_GROUPS: dict[int, tuple[int, ...]] = {
    M.MAV_DATA_STREAM_EXTENDED_STATUS: (
        M.MAVLINK_MSG_ID_SYS_STATUS,
        M.MAVLINK_MSG_ID_GPS_RAW_INT,
        M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE,
    ),
    M.MAV_DATA_STREAM_POSITION: (
        M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
        M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
    ),
    M.MAV_DATA_STREAM_EXTRA1: (M.MAVLINK_MSG_ID_ATTITUDE,),
    M.MAV_DATA_STREAM_EXTRA2: (M.MAVLINK_MSG_ID_ATTITUDE_TARGET,),
    M.MAV_DATA_STREAM_EXTRA3: (M.MAVLINK_MSG_ID_SYSTEM_TIME,),
}
