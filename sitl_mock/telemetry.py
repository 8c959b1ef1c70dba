"""Messages the mock streams or sends on request, built from the autopilot's state.

Each builder takes the autopilot (what `Source` names) and returns one message; `BUILDERS` maps
message ids to them (what SET_MESSAGE_INTERVAL and REQUEST_MESSAGE may name). Positions and
attitudes are the sensors' view (noisy), on the simulated clock.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.flavours import ARMED, CUSTOM, OFFBOARD, Flavour, Mode
from sitl_mock.stack import Home
from sitl_mock.vehicle import SimVehicle
from smc_offboard.control.state import AttitudeReference
from smc_offboard.frames import euler_to_quat

M = mavlink
EARTH_RADIUS_M = 6_378_137.0
# MAV_SYS_STATUS_SENSOR bits newer than this pymavlink's enum.
SENSOR_AHRS = 1 << 21
PREARM_CHECK = 1 << 28
# Sensors a client's health checks look at (SYS_STATUS present/enabled/health).
SENSORS = (
    M.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | M.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | M.MAV_SYS_STATUS_SENSOR_3D_MAG
    | M.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | M.MAV_SYS_STATUS_SENSOR_GPS
    | M.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | M.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | M.MAV_SYS_STATUS_SENSOR_YAW_POSITION
    | M.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
    | M.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | M.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | M.MAV_SYS_STATUS_SENSOR_BATTERY
    | SENSOR_AHRS
    | PREARM_CHECK
)
ESTIMATOR_SENSORS = M.MAV_SYS_STATUS_SENSOR_GPS | PREARM_CHECK


class Source(Protocol):
    """What the builders read of the autopilot (`sitl_mock.autopilot.Autopilot`)."""

    flavour: Flavour
    vehicle: SimVehicle
    sysid: int
    home: Home
    mode: Mode
    armed: bool
    in_failsafe: bool
    # a setpoint has ever arrived (PX4's OFFBOARD flags)
    offboard_seen: bool
    # the attitude setpoint and normalized thrust the onboard loop flies
    applied_setpoint: tuple[AttitudeReference, float]

    @property
    def time_boot_ms(self) -> int:
        """The simulated clock in ms."""
        ...

    @property
    def healthy(self) -> bool:
        """Whether the estimator has converged."""
        ...

    def landed_state(self) -> int:
        """MAV_LANDED_STATE."""
        ...


Builder = Callable[[Source], mavlink.MAVLink_message]


def global_position(ap: Source) -> tuple[int, int, int, int]:
    """lat, lon (degE7), altitude AMSL and above home (mm) of the measured position."""
    pos = ap.vehicle.measured.pos_ned
    lat0 = math.radians(ap.home.lat_deg)
    lat = ap.home.lat_deg + math.degrees(pos[0] / EARTH_RADIUS_M)
    lon = ap.home.lon_deg + math.degrees(pos[1] / (EARTH_RADIUS_M * math.cos(lat0)))
    return (
        round(lat * 1e7),
        round(lon * 1e7),
        round((ap.home.alt_m - pos[2]) * 1000),
        round(-pos[2] * 1000),
    )


def heartbeat(ap: Source) -> mavlink.MAVLink_message:
    """HEARTBEAT: type, autopilot, base mode (custom, the mode's flags, armed), state."""
    if ap.in_failsafe:
        status = M.MAV_STATE_CRITICAL
    elif ap.flavour.name == "ardupilot":
        status = M.MAV_STATE_STANDBY if ap.vehicle.landed else M.MAV_STATE_ACTIVE
    else:
        status = M.MAV_STATE_ACTIVE if ap.armed else M.MAV_STATE_STANDBY
    # base_mode: custom mode enabled, the mode's flags, armed; PX4's OFFBOARD has no control
    # flags until a setpoint has said what it controls.
    flags = ap.mode.base_flags if ap.mode.kind != OFFBOARD or ap.offboard_seen else 0
    base_mode = CUSTOM | flags | (ARMED if ap.armed else 0)
    return M.MAVLink_heartbeat_message(
        M.MAV_TYPE_QUADROTOR, ap.flavour.autopilot, base_mode, ap.mode.custom_mode, status, 3
    )


def attitude(ap: Source) -> mavlink.MAVLink_message:
    """ATTITUDE: measured Euler angles and body rates."""
    meas = ap.vehicle.measured
    roll, pitch, yaw = meas.euler
    p, q, r = meas.rates_frd
    return M.MAVLink_attitude_message(ap.time_boot_ms, roll, pitch, yaw, p, q, r)


def attitude_quaternion(ap: Source) -> mavlink.MAVLink_message:
    """ATTITUDE_QUATERNION: the measured attitude as a quaternion, body rates."""
    meas = ap.vehicle.measured
    p, q, r = meas.rates_frd
    return M.MAVLink_attitude_quaternion_message(
        ap.time_boot_ms, *euler_to_quat(*meas.euler), p, q, r, [0.0, 0.0, 0.0, 0.0]
    )


def local_position_ned(ap: Source) -> mavlink.MAVLink_message:
    """LOCAL_POSITION_NED: measured position and velocity (the lockstep barrier)."""
    meas = ap.vehicle.measured
    return M.MAVLink_local_position_ned_message(ap.time_boot_ms, *meas.pos_ned, *meas.vel_ned)


def global_position_int(ap: Source) -> mavlink.MAVLink_message:
    """GLOBAL_POSITION_INT: the measured position about home, velocity, heading."""
    lat, lon, alt, rel = global_position(ap)
    meas = ap.vehicle.measured
    vx, vy, vz = (round(v * 100) for v in meas.vel_ned)
    hdg = round(math.degrees(meas.euler[2]) % 360.0 * 100) % 36000
    return M.MAVLink_global_position_int_message(
        ap.time_boot_ms, lat, lon, alt, rel, vx, vy, vz, hdg
    )


def gps_raw_int(ap: Source) -> mavlink.MAVLink_message:
    """GPS_RAW_INT: a 3D fix once the estimator has converged, none before."""
    lat, lon, alt, _ = global_position(ap)
    vel = ap.vehicle.measured.vel_ned
    ground_speed = math.hypot(vel[0], vel[1])
    cog = round(math.degrees(math.atan2(vel[1], vel[0])) % 360.0 * 100) % 36000
    fix = M.GPS_FIX_TYPE_3D_FIX if ap.healthy else M.GPS_FIX_TYPE_NO_FIX
    return M.MAVLink_gps_raw_int_message(
        ap.time_boot_ms * 1000, fix, lat, lon, alt, 80, 120, round(ground_speed * 100), cog, 14
    )


def sys_status(ap: Source) -> mavlink.MAVLink_message:
    """SYS_STATUS: the sensors present and enabled; GPS and pre-arm healthy once converged."""
    health = SENSORS if ap.healthy else SENSORS & ~ESTIMATOR_SENSORS
    return M.MAVLink_sys_status_message(
        SENSORS, SENSORS, health, 250, 16200, 1200, 90, 0, 0, 0, 0, 0, 0
    )


def extended_sys_state(ap: Source) -> mavlink.MAVLink_message:
    """EXTENDED_SYS_STATE: the landed state."""
    return M.MAVLink_extended_sys_state_message(M.MAV_VTOL_STATE_UNDEFINED, ap.landed_state())


def home_position(ap: Source) -> mavlink.MAVLink_message:
    """HOME_POSITION: where the vehicle booted."""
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


def attitude_target(ap: Source) -> mavlink.MAVLink_message:
    """ATTITUDE_TARGET: the attitude setpoint and thrust the onboard loop flies."""
    setpoint, thrust_norm = ap.applied_setpoint
    return M.MAVLink_attitude_target_message(
        ap.time_boot_ms, 7, list(euler_to_quat(*setpoint.euler)), 0.0, 0.0, 0.0, thrust_norm
    )


def system_time(ap: Source) -> mavlink.MAVLink_message:
    """SYSTEM_TIME: no UNIX time, the boot clock."""
    return M.MAVLink_system_time_message(0, ap.time_boot_ms)


def timesync(ap: Source) -> mavlink.MAVLink_message:
    """TIMESYNC: a request carrying our clock in ns."""
    return M.MAVLink_timesync_message(0, ap.time_boot_ms * 1_000_000)


def autopilot_version(ap: Source) -> mavlink.MAVLink_message:
    """AUTOPILOT_VERSION: capabilities, firmware version, vendor and product."""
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
