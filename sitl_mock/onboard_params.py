"""The onboard attitude loop's gains as the stack's parameters: PX4's MC_* and IMU_* for the
PX4-style loop (`onboard: pid`), ArduCopter's ATC_* for AC_AttitudeControl (`onboard: atc`),
by their real names and in their units, so a client reads and sets them over MAVLink as it
would on the real stack."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, NamedTuple

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.flavours import Param

_DEG = math.pi / 180.0
_CDEG = _DEG / 100.0
_REAL = mavlink.MAV_PARAM_TYPE_REAL32


class Binding(NamedTuple):
    """One parameter: the gains field it sets, the element of a tuple field, the field's SI
    value per unit of the parameter's."""

    field: str
    index: int | None
    scale: float = 1.0
    param_type: int = _REAL


def _axes(names: tuple[str, str, str], field: str, scale: float = 1.0) -> dict[str, Binding]:
    return {name: Binding(field, i, scale) for i, name in enumerate(names)}


PX4 = {
    **_axes(("MC_ROLL_P", "MC_PITCH_P", "MC_YAW_P"), "attitude_p"),
    "MC_YAW_WEIGHT": Binding("yaw_weight", None),
    **_axes(("MC_ROLLRATE_MAX", "MC_PITCHRATE_MAX", "MC_YAWRATE_MAX"), "rate_max_radps", _DEG),
    **_axes(("MC_ROLLRATE_P", "MC_PITCHRATE_P", "MC_YAWRATE_P"), "rate_p"),
    **_axes(("MC_ROLLRATE_I", "MC_PITCHRATE_I", "MC_YAWRATE_I"), "rate_i"),
    **_axes(("MC_ROLLRATE_D", "MC_PITCHRATE_D", "MC_YAWRATE_D"), "rate_d"),
    **_axes(("MC_RR_INT_LIM", "MC_PR_INT_LIM", "MC_YR_INT_LIM"), "integral_limit"),
    "IMU_GYRO_CUTOFF": Binding("gyro_cutoff_hz", None),
    "IMU_DGYRO_CUTOFF": Binding("dgyro_cutoff_hz", None),
}


def _ap_rate(suffix: str, field: str) -> dict[str, Binding]:
    return _axes(tuple(f"ATC_RAT_{a}_{suffix}" for a in ("RLL", "PIT", "YAW")), field)


ARDUPILOT = {
    **_axes(("ATC_ANG_RLL_P", "ATC_ANG_PIT_P", "ATC_ANG_YAW_P"), "angle_p"),
    "ATC_INPUT_TC": Binding("input_tc_s", None),
    **_axes(("ATC_ACCEL_R_MAX", "ATC_ACCEL_P_MAX", "ATC_ACCEL_Y_MAX"), "accel_max_radps2", _CDEG),
    **_axes(("ATC_RATE_R_MAX", "ATC_RATE_P_MAX", "ATC_RATE_Y_MAX"), "rate_max_radps", _DEG),
    **_ap_rate("P", "rate_p"),
    **_ap_rate("I", "rate_i"),
    **_ap_rate("D", "rate_d"),
    **_ap_rate("IMAX", "rate_imax"),
    **_ap_rate("FLTT", "target_filter_hz"),
    **_ap_rate("FLTE", "error_filter_hz"),
    **_ap_rate("FLTD", "d_filter_hz"),
    "ATC_ANGLE_BOOST": Binding("angle_boost", None, 1.0, mavlink.MAV_PARAM_TYPE_INT8),
}

TABLES = {"pid": PX4, "atc": ARDUPILOT}


def params_of(onboard: str, gains: Any) -> list[Param]:
    """The parameters of the onboard loop `onboard` at `gains`, in the stack's units (none for
    a loop no stack runs)."""
    out = []
    for name, b in TABLES.get(onboard, {}).items():
        value = getattr(gains, b.field)
        if b.index is not None:
            value = value[b.index]
        out.append(Param(name, float(value) / b.scale, b.param_type))
    return out


def with_param(onboard: str, gains: Any, name: str, value: float) -> Any:
    """`gains` with parameter `name` set to `value` (stack units); ValueError when the value is
    out of the field's range (ArduPilot and PX4 clamp or refuse; here it is refused)."""
    b = TABLES[onboard][name]
    si: Any = bool(round(value)) if b.param_type != _REAL else value * b.scale
    if b.param_type == _REAL and si < 0.0:
        raise ValueError(f"{name} must be ≥ 0, got {value}")
    if b.field == "yaw_weight" and si > 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value}")
    if b.index is not None:
        current = list(getattr(gains, b.field))
        current[b.index] = si
        si = tuple(current)
    return dataclasses.replace(gains, **{b.field: si})
