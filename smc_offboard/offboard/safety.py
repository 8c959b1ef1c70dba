"""The ways out of a flight: the in-flight stops (geofence, a takeover), leaving the vehicle
safe after any abort, and saying how it was left."""

from __future__ import annotations

import math
from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.control.state import VehicleState
from smc_offboard.mavlink.autopilots import ARDUPILOT, ModeCommand, modes
from smc_offboard.mavlink.session import Session, SessionError, result_name
from smc_offboard.offboard.config import LAND, FlyConfig, GeofenceParams
from smc_offboard.offboard.report import ExitCode, FlightAbort, FlightReport

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
# Within this of the height it armed at (and still), the vehicle is on the ground: a stop
# disarms instead of holding.
ON_GROUND_M = 0.15
# Within this of the height it armed at, a disarmed vehicle is landed.
LANDED_HEIGHT_M = 0.3


def check_geofence(fence: GeofenceParams, state: VehicleState) -> None:
    """Leaving the fence around home ends the flight."""
    x, y, z = state.pos_ned
    if math.hypot(x, y) > fence.radius_m or -z > fence.max_altitude_m:
        raise FlightAbort(
            "geofence",
            f"geofence breach at ({x:.1f}, {y:.1f}, {z:.1f}) m "
            f"(radius {fence.radius_m:g} m, altitude {fence.max_altitude_m:g} m)",
            ExitCode.SAFETY_STOP,
        )


def check_takeover(session: Session, offboard: ModeCommand) -> None:
    """A mode change or a disarm by the pilot or a failsafe ends the flight (never fought)."""
    if session.mode != offboard.name or not session.armed:
        raise FlightAbort(
            "takeover",
            f"mode changed to {session.mode}"
            f"{'' if session.armed else ' (disarmed)'} by the pilot or a failsafe; "
            "not fighting it",
            ExitCode.SAFETY_STOP,
        )


def on_ground(session: Session, ground_z: float | None, mission_started: bool) -> bool:
    """Near the height it armed at (`ground_z`) and still; without either, before the
    mission."""
    pos = session.position
    if pos is None or ground_z is None:
        return not mission_started
    return abs(pos.z - ground_z) < ON_GROUND_M and abs(pos.vz) < 0.2


def make_safe(
    session: Session,
    config: FlyConfig,
    abort: FlightAbort,
    ground_z: float | None,
    mission_started: bool,
    progress: Callable[[str], None],
) -> None:
    """Leave the vehicle safe: takeover → touch nothing; on the ground → disarm; in the
    air → hold (or land), confirmed by ACK."""
    if abort.status == "takeover" or session.target_system == 0:
        return
    try:
        if not session.armed:
            return
        if on_ground(session, ground_z, mission_started):
            session.command_wait(M.MAV_CMD_COMPONENT_ARM_DISARM, 0)
            session.pump_until(lambda: not session.armed, config.link.mode_timeout_s)
            progress("disarmed on the ground")
            return
        action = (
            config.interrupt_action
            if abort.code == ExitCode.INTERRUPTED
            else config.failsafe_action
        )
        table = modes(session.flavour)
        lost = abort.position_lost and session.flavour == ARDUPILOT
        wanted = table["LAND"] if action == LAND or lost else table["HOLD"]
        for mode in (wanted, table["LAND"]):
            result = session.command_wait(M.MAV_CMD_DO_SET_MODE, *mode.params)
            if result == ACCEPTED:
                session.pump_until(
                    lambda m=mode: session.mode == m.name, config.link.mode_timeout_s
                )
                progress(f"safety: {abort.reason}; vehicle left in {session.mode}")
                return
            progress(f"safety: {mode.name} refused: {result_name(result)}")
    except SessionError as exc:
        progress(f"safety: could not command a safe mode: {exc}")


def final_state(report: FlightReport, session: Session, ground_z: float | None) -> None:
    """The vehicle as it is: armed in a mode, or disarmed (landed or not). A stack may show
    another mode once disarmed (PX4 falls back to OFFBOARD's last owner): that is kept
    apart, as `final_heartbeat_mode`."""
    report.final_armed = session.armed
    report.final_heartbeat_mode = session.mode
    report.final_mode = session.mode
    if session.armed or not report.modes:
        report.final_state = f"armed, {session.mode}" if session.armed else "disarmed"
        return
    # The mode it was in when it disarmed (the heartbeat that shows the disarm may show
    # the mode it falls back to already).
    for i, (_, _, armed) in enumerate(report.modes):
        if i and not armed and report.modes[i - 1][2]:
            report.final_mode = report.modes[i - 1][1]
    pos = session.position
    if pos is not None and ground_z is not None:
        report.final_height_m = ground_z - pos.z
    # Disarmed by the stack's own land detector in LAND, or back at its arming height.
    landed = report.final_mode == modes(session.flavour)["LAND"].name or (
        report.final_height_m is not None and abs(report.final_height_m) < LANDED_HEIGHT_M
    )
    report.final_state = "landed, disarmed" if landed else "disarmed"
