"""What `watch` feeds its recorder from each message kind: the vehicle's pose, the setpoints it
reports tracking, battery, estimator and GPS figures. Pure: a message in, recorder calls out."""

from __future__ import annotations

from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.frames import quat_to_euler
from smc_offboard.offboard.recorders import WatchLog

UINT16_MAX = 65535
# POSITION_TARGET_LOCAL_NED type_mask: position and velocity ignore bits, per axis.
POS_IGNORE = (1, 2, 4)
VEL_IGNORE = (8, 16, 32)
ATT_IGNORE, THRUST_IGNORE = 128, 64
# What a message kind feeds the recorder: (recorder, the autopilot's clock in s, message).
Feed = Callable[[WatchLog, float, mavlink.MAVLink_message], None]


def _position(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    rec.position(t_s, (msg.x, msg.y, msg.z), (msg.vx, msg.vy, msg.vz))


def _attitude(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    rec.attitude(t_s, (msg.roll, msg.pitch, msg.yaw))


def _attitude_quaternion(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    euler = tuple(float(v) for v in quat_to_euler((msg.q1, msg.q2, msg.q3, msg.q4)))
    rec.attitude(t_s, euler)


def _attitude_target(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    euler = None
    if not msg.type_mask & ATT_IGNORE:
        euler = tuple(float(v) for v in quat_to_euler(tuple(msg.q)))
    thrust = None if msg.type_mask & THRUST_IGNORE else float(msg.thrust)
    rec.attitude_target(t_s, euler, thrust)


def _position_target(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    mask = msg.type_mask
    pos = tuple(None if mask & bit else v for bit, v in zip(POS_IGNORE, (msg.x, msg.y, msg.z)))
    vel = tuple(None if mask & bit else v for bit, v in zip(VEL_IGNORE, (msg.vx, msg.vy, msg.vz)))
    rec.position_target(t_s, pos, vel)


def _sys_status(rec: WatchLog, t: float, msg: mavlink.MAVLink_message) -> None:
    if msg.voltage_battery != UINT16_MAX:
        rec.scalar("battery/voltage_v", t, msg.voltage_battery / 1000.0)
    if msg.current_battery >= 0:
        rec.scalar("battery/current_a", t, msg.current_battery / 100.0)
    if msg.battery_remaining >= 0:
        rec.scalar("battery/remaining_pct", t, float(msg.battery_remaining))
    enabled = msg.onboard_control_sensors_present & msg.onboard_control_sensors_enabled
    unhealthy = enabled & ~msg.onboard_control_sensors_health
    rec.scalar("estimator/unhealthy_sensors", t, float(bin(unhealthy).count("1")))
    rec.scalar("estimator/cpu_load_pct", t, msg.load / 10.0)


def _battery_status(rec: WatchLog, t: float, msg: mavlink.MAVLink_message) -> None:
    base = f"battery/{msg.id}"
    cells = [v for v in msg.voltages if v != UINT16_MAX]
    cells += [v for v in getattr(msg, "voltages_ext", ()) or () if v not in (0, UINT16_MAX)]
    if cells:
        rec.scalar(f"{base}/voltage_v", t, sum(cells) / 1000.0)
    if msg.current_battery >= 0:
        rec.scalar(f"{base}/current_a", t, msg.current_battery / 100.0)
    if msg.battery_remaining >= 0:
        rec.scalar(f"{base}/remaining_pct", t, float(msg.battery_remaining))
    if msg.current_consumed >= 0:
        rec.scalar(f"{base}/consumed_mah", t, float(msg.current_consumed))


def _estimator_status(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    for name in ("vel_ratio", "pos_horiz_ratio", "pos_vert_ratio", "mag_ratio", "hagl_ratio"):
        rec.scalar(f"estimator/{name}", t_s, float(getattr(msg, name)))
    rec.scalar("estimator/pos_horiz_accuracy_m", t_s, msg.pos_horiz_accuracy)
    rec.scalar("estimator/pos_vert_accuracy_m", t_s, msg.pos_vert_accuracy)


def _ekf_status(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    for name in (
        "velocity_variance",
        "pos_horiz_variance",
        "pos_vert_variance",
        "compass_variance",
        "terrain_alt_variance",
    ):
        rec.scalar(f"estimator/{name}", t_s, float(getattr(msg, name)))


def _gps_raw(rec: WatchLog, t_s: float, msg: mavlink.MAVLink_message) -> None:
    rec.scalar("estimator/gps_fix_type", t_s, float(msg.fix_type))
    if msg.satellites_visible != 255:
        rec.scalar("estimator/satellites", t_s, msg.satellites_visible)


FEEDS: dict[str, Feed] = {
    "LOCAL_POSITION_NED": _position,
    "ATTITUDE": _attitude,
    "ATTITUDE_QUATERNION": _attitude_quaternion,
    "ATTITUDE_TARGET": _attitude_target,
    "POSITION_TARGET_LOCAL_NED": _position_target,
    "SYS_STATUS": _sys_status,
    "BATTERY_STATUS": _battery_status,
    "ESTIMATOR_STATUS": _estimator_status,
    "EKF_STATUS_REPORT": _ekf_status,
    "GPS_RAW_INT": _gps_raw,
}
