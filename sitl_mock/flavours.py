"""What makes the mock PX4 or ArduCopter to a client: mode encodings, parameters, streams, habits.

Mode names are those pymavlink's `mode_string_v10` prints for the heartbeat; each mode has a
behaviour `kind` that the autopilot implements (hold, takeoff, land, rtl, offboard, guided).
"""

from __future__ import annotations

from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

# MAV_MODE_FLAG bits
CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
MANUAL = mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
STABILIZE = mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
GUIDED = mavlink.MAV_MODE_FLAG_GUIDED_ENABLED
AUTO = mavlink.MAV_MODE_FLAG_AUTO_ENABLED
ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED

HOLD, TAKEOFF, LAND, RTL, OFFBOARD, GUIDED_KIND = (
    "hold",
    "takeoff",
    "land",
    "rtl",
    "offboard",
    "guided",
)


@dataclass(frozen=True)
class Mode:
    """One flight mode: its name, its heartbeat encoding and the behaviour behind it."""

    name: str
    custom_mode: int
    base_flags: int
    kind: str


@dataclass(frozen=True)
class Param:
    """A parameter of the autopilot's table (PARAM protocol)."""

    name: str
    value: float
    param_type: int


@dataclass(frozen=True)
class CommandRule:
    """How a stack's COMMAND_LONG handler reads the params (numbered 1–7, as in MAVLink).

    `reads`: params the handler converts to an integer or compares with `<`: a NaN there raises
    the floating-point exception that ArduPilot SITL traps and aborts on. `reserved`: params
    that must be 0 (PX4 also takes NaN, its "unset"), else the command is refused with
    `refusal`.
    """

    reads: tuple[int, ...] = ()
    reserved: tuple[int, ...] = ()
    nan_is_unset: bool = False
    refusal: int = mavlink.MAV_RESULT_DENIED


@dataclass(frozen=True)
class Flavour:
    """An autopilot's identity and habits."""

    name: str
    autopilot: int
    modes: tuple[Mode, ...]
    initial_mode: str
    hold_mode: str
    land_mode: str
    takeoff_mode: str | None
    params: tuple[Param, ...]
    # message id → interval (s) streamed on a new link before anyone asks
    default_streams: dict[int, float]
    capabilities: int
    flight_sw_version: int
    # command id → how its handler reads the params (commands absent here read none)
    command_rules: dict[int, CommandRule]
    # SITL builds trap floating-point exceptions (ArduPilot's does, by default) and abort
    fpe_trap: bool

    def mode(self, name: str) -> Mode:
        """The mode called `name`."""
        for mode in self.modes:
            if mode.name == name:
                return mode
        raise KeyError(name)

    def mode_by_custom(self, custom_mode: int) -> Mode | None:
        """The mode a custom_mode value selects, or None."""
        for mode in self.modes:
            if mode.custom_mode == custom_mode:
                return mode
        return None


def px4_custom_mode(main: int, sub: int = 0) -> int:
    """PX4's custom_mode: main mode in bits 16–23, sub mode in bits 24–31 (SPEC §8)."""
    return (main << 16) | (sub << 24)


_P = mavlink.MAV_PARAM_TYPE_REAL32
_I = mavlink.MAV_PARAM_TYPE_INT32
_M = mavlink

PX4 = Flavour(
    name="px4",
    autopilot=mavlink.MAV_AUTOPILOT_PX4,
    modes=(
        Mode("MANUAL", px4_custom_mode(1), MANUAL | STABILIZE, HOLD),
        Mode("ALTCTL", px4_custom_mode(2), MANUAL | STABILIZE, HOLD),
        Mode("POSCTL", px4_custom_mode(3), MANUAL | STABILIZE, HOLD),
        Mode("ACRO", px4_custom_mode(5), MANUAL, HOLD),
        # Offboard attitude or position setpoints enable PX4's attitude control: STABILIZE
        # (HEARTBEAT.hpp sets flags from vehicle_control_mode; none before any setpoint).
        Mode("OFFBOARD", px4_custom_mode(6), STABILIZE, OFFBOARD),
        Mode("STABILIZED", px4_custom_mode(7), MANUAL | STABILIZE, HOLD),
        Mode("TAKEOFF", px4_custom_mode(4, 2), AUTO | GUIDED | STABILIZE, TAKEOFF),
        Mode("LOITER", px4_custom_mode(4, 3), AUTO | GUIDED | STABILIZE, HOLD),
        Mode("MISSION", px4_custom_mode(4, 4), AUTO | GUIDED | STABILIZE, HOLD),
        Mode("RTL", px4_custom_mode(4, 5), AUTO | GUIDED | STABILIZE, RTL),
        Mode("LAND", px4_custom_mode(4, 6), AUTO | GUIDED | STABILIZE, LAND),
    ),
    initial_mode="LOITER",
    hold_mode="LOITER",
    land_mode="LAND",
    takeoff_mode="TAKEOFF",
    params=(
        Param("COM_OF_LOSS_T", 1.0, _P),
        # Offboard-loss action (modes.OFFBOARD_LOSS_MODES): the mock holds (5) by default;
        # PX4's default is 0, Position (SIH without RC enters POSCTL).
        Param("COM_OBL_RC_ACT", 5, _I),
        Param("COM_DISARM_LAND", 2.0, _P),
        Param("COM_DISARM_PRFLT", 10.0, _P),
        Param("MPC_THR_HOVER", 0.5, _P),
        Param("MIS_TAKEOFF_ALT", 2.5, _P),
        Param("MPC_LAND_SPEED", 0.7, _P),
        Param("MPC_TKO_SPEED", 1.5, _P),
        Param("MAV_SYS_ID", 1, _I),
        # MAVSDK's health check reads these (non-zero sensor ids = calibrated).
        Param("CAL_GYRO0_ID", 1310988, _I),
        Param("CAL_ACC0_ID", 1310988, _I),
        Param("CAL_MAG0_ID", 197388, _I),
        Param("SYS_HITL", 0, _I),
    ),
    # PX4 SITL's onboard link (mavlink_main.cpp, MAVLINK_MODE_ONBOARD), the messages modelled.
    default_streams={
        _M.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
        _M.MAVLINK_MSG_ID_SYS_STATUS: 0.2,
        _M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 0.2,
        _M.MAVLINK_MSG_ID_ATTITUDE: 0.01,
        _M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: 0.02,
        _M.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 1.0 / 30.0,
        _M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 0.02,
        _M.MAVLINK_MSG_ID_GPS_RAW_INT: 0.1,
        _M.MAVLINK_MSG_ID_HOME_POSITION: 2.0,
        _M.MAVLINK_MSG_ID_ATTITUDE_TARGET: 0.1,
        _M.MAVLINK_MSG_ID_SYSTEM_TIME: 1.0,
        _M.MAVLINK_MSG_ID_TIMESYNC: 0.1,
    },
    capabilities=(
        _M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        | _M.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
        | _M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
        | _M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        | _M.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    ),
    flight_sw_version=(1 << 24) | (15 << 16) | (0 << 8) | 255,  # v1.15.0, official release
    # mavlink_receiver.cpp set_message_interval: param3, param4 and param7 must round to 0
    # (NaN passes), else FAILED. PX4 rounds the others with lroundf and takes NaN quietly.
    command_rules={
        _M.MAV_CMD_SET_MESSAGE_INTERVAL: CommandRule(
            reserved=(3, 4, 7), nan_is_unset=True, refusal=_M.MAV_RESULT_FAILED
        ),
    },
    fpe_trap=False,
)

# ArduCopter always sets MANUAL_INPUT | STABILIZE, and GUIDED while it controls horizontal
# position (mode.h Mode::Number; GCS_MAVLink_Copter.cpp base_mode).
_AP = MANUAL | STABILIZE
_ACM = {
    "STABILIZE": (0, _AP, HOLD),
    "ACRO": (1, _AP, HOLD),
    "ALT_HOLD": (2, _AP, HOLD),
    "AUTO": (3, _AP | GUIDED, HOLD),
    "GUIDED": (4, _AP | GUIDED, GUIDED_KIND),
    "LOITER": (5, _AP | GUIDED, HOLD),
    "RTL": (6, _AP | GUIDED, RTL),
    "LAND": (9, _AP | GUIDED, LAND),
    "POSHOLD": (16, _AP | GUIDED, HOLD),
    "BRAKE": (17, _AP | GUIDED, HOLD),
    "GUIDED_NOGPS": (20, _AP, GUIDED_KIND),
}
# Modes ArduCopter arms in from a GCS (mode.h allows_arming).
ARDUPILOT_ARMABLE = frozenset(
    {"STABILIZE", "ACRO", "ALT_HOLD", "LOITER", "POSHOLD", "GUIDED", "GUIDED_NOGPS"}
)

ARDUPILOT = Flavour(
    name="ardupilot",
    autopilot=mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
    modes=tuple(Mode(name, num, flags, kind) for name, (num, flags, kind) in _ACM.items()),
    initial_mode="STABILIZE",
    hold_mode="LOITER",
    land_mode="LAND",
    takeoff_mode=None,
    params=(
        Param("GUID_OPTIONS", 0, _I),  # bit 3 (8): SET_ATTITUDE_TARGET thrust is thrust
        Param("GUID_TIMEOUT", 3.0, _P),
        Param("WPNAV_SPEED_UP", 250.0, _P),  # cm/s: climb at thrust 1, takeoff climb
        Param("WPNAV_SPEED_DN", 150.0, _P),  # cm/s: descent at thrust 0
        Param("LAND_SPEED", 50, _I),  # cm/s
        Param("DISARM_DELAY", 10, _I),  # s
        Param("MOT_THST_HOVER", 0.5, _P),
        # ArduPilot 4.7 renamed SYSID_THISMAV to MAV_SYSID (AP_Param converts the stored value
        # once at boot; over MAVLink the old name is unknown, as any other unknown name).
        Param("MAV_SYSID", 1, _I),
    ),
    default_streams={
        _M.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
        _M.MAVLINK_MSG_ID_TIMESYNC: 10.0,
    },
    capabilities=(
        _M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
        | _M.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
        | _M.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
        | _M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
        | _M.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    ),
    flight_sw_version=(4 << 24) | (5 << 16) | (7 << 8) | 255,  # Copter 4.5.7
    # GCS_Common.cpp: set_message_interval refuses `!is_zero(param3)` with DENIED; arming
    # compares param1 and param2 with is_equal; DO_SET_MODE, the message requests and TAKEOFF
    # cast params to integers or compare them.
    command_rules={
        _M.MAV_CMD_SET_MESSAGE_INTERVAL: CommandRule(reads=(1, 2, 3), reserved=(3,)),
        _M.MAV_CMD_GET_MESSAGE_INTERVAL: CommandRule(reads=(1,)),
        _M.MAV_CMD_REQUEST_MESSAGE: CommandRule(reads=(1,)),
        _M.MAV_CMD_COMPONENT_ARM_DISARM: CommandRule(reads=(1, 2)),
        _M.MAV_CMD_DO_SET_MODE: CommandRule(reads=(1, 2)),
        _M.MAV_CMD_NAV_TAKEOFF: CommandRule(reads=(7,)),
        _M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: CommandRule(reads=(1,)),
    },
    fpe_trap=True,
)

FLAVOURS = {"px4": PX4, "ardupilot": ARDUPILOT}
