"""What a client must know of PX4 and ArduCopter: identities, mode encodings, the commands that
select them (SPEC §8)."""

from __future__ import annotations

from dataclasses import dataclass

from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink

M = mavlink
CUSTOM = M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
PX4, ARDUPILOT = "px4", "ardupilot"
AUTOPILOT_IDS = {M.MAV_AUTOPILOT_PX4: PX4, M.MAV_AUTOPILOT_ARDUPILOTMEGA: ARDUPILOT}
# Heartbeats from these are not the vehicle's autopilot.
NOT_AUTOPILOT_TYPES = frozenset(
    {M.MAV_TYPE_GCS, M.MAV_TYPE_ONBOARD_CONTROLLER, M.MAV_TYPE_GIMBAL, M.MAV_TYPE_CAMERA}
)


@dataclass(frozen=True)
class ModeCommand:
    """A mode as heartbeats name it and the DO_SET_MODE params (param1 = custom) that select it."""

    name: str
    params: tuple[float, ...]


# PX4: param2 = main mode, param3 = sub mode (px4_custom_mode.h).
PX4_MODES = {
    "OFFBOARD": ModeCommand("OFFBOARD", (CUSTOM, 6, 0)),
    "HOLD": ModeCommand("LOITER", (CUSTOM, 4, 3)),
    "LAND": ModeCommand("LAND", (CUSTOM, 4, 6)),
}
# ArduCopter: param2 = mode number (mode.h). BRAKE stops and holds without pilot input.
ARDUPILOT_MODES = {
    "GUIDED_NOGPS": ModeCommand("GUIDED_NOGPS", (CUSTOM, 20)),
    "GUIDED": ModeCommand("GUIDED", (CUSTOM, 4)),
    "HOLD": ModeCommand("BRAKE", (CUSTOM, 17)),
    "LOITER": ModeCommand("LOITER", (CUSTOM, 5)),
    "LAND": ModeCommand("LAND", (CUSTOM, 9)),
}

GUID_OPTIONS_THRUST_AS_THRUST = 8


def is_autopilot_heartbeat(msg: mavlink.MAVLink_message) -> bool:
    """A heartbeat from a flight stack (not a GCS, companion, gimbal or camera)."""
    return (
        msg.get_type() == "HEARTBEAT"
        and msg.type not in NOT_AUTOPILOT_TYPES
        and msg.autopilot != M.MAV_AUTOPILOT_INVALID
    )


def flavour_of(msg: mavlink.MAVLink_message) -> str | None:
    """'px4' or 'ardupilot' from a heartbeat's autopilot field; None for others."""
    return AUTOPILOT_IDS.get(msg.autopilot)


def mode_name(msg: mavlink.MAVLink_message) -> str:
    """The heartbeat's mode as pymavlink names it (PX4: OFFBOARD, LOITER …; ArduCopter:
    GUIDED_NOGPS, BRAKE …)."""
    return mavutil.mode_string_v10(msg)


def modes(flavour: str) -> dict[str, ModeCommand]:
    """The mode table of an autopilot flavour."""
    return PX4_MODES if flavour == PX4 else ARDUPILOT_MODES
