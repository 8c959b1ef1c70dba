"""Modes and arming: mode changes (commanded or by failsafe), arming and the automatic disarms,
the failsafes (PX4's offboard loss, ArduCopter's GUID_TIMEOUT), and what the onboard loop flies
in each mode.
"""

from __future__ import annotations

import math

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.commands import (
    ACCEPTED,
    DENIED,
    FAILED,
    TEMPORARILY_REJECTED,
    CommandHandler,
    CommandResult,
    whole,
)
from sitl_mock.flavours import (
    ARDUPILOT_ARMABLE,
    CUSTOM,
    GUIDED_KIND,
    HOLD,
    LAND,
    OFFBOARD,
    RTL,
    TAKEOFF,
    Mode,
)
from sitl_mock.position_hold import PositionHold
from sitl_mock.setpoints import Setpoints
from sitl_mock.stack import Stack
from smc_offboard.control.state import AttitudeReference

M = mavlink
# COM_OBL_RC_ACT → the mode PX4's offboard-loss failsafe enters (Failsafe::
# fromOffboardLossActParam); the actions the mock has no mode for (6 Terminate, 7 Disarm) hold.
OFFBOARD_LOSS_MODES = {0: "POSCTL", 1: "ALTCTL", 2: "STABILIZED", 3: "RTL", 4: "LAND", 5: "LOITER"}


class Modes:
    """The stack's mode and arming logic over the shared `Stack`."""

    def __init__(self, stack: Stack, hold: PositionHold, setpoints: Setpoints) -> None:
        self.stack = stack
        self.hold = hold
        self.setpoints = setpoints
        # PX4 goes back to the last mode the user chose that allows arming once it disarms
        # (UserModeIntention::onDisarm; LAND and RTL prevent arming): after an offboard
        # flight that landed, the heartbeat shows OFFBOARD again.
        self._mode_after_disarm = stack.mode
        self._landed_since: float | None = 0.0
        self._armed_at = 0.0
        self._took_off = False
        self._takeoff_alt_m = 0.0
        self.handlers = {"SET_MODE": self.on_set_mode}
        self.commands: dict[int, CommandHandler] = {
            M.MAV_CMD_COMPONENT_ARM_DISARM: self._cmd_arm,
            M.MAV_CMD_DO_SET_MODE: self._cmd_set_mode,
            M.MAV_CMD_NAV_TAKEOFF: self._cmd_takeoff,
            M.MAV_CMD_NAV_LAND: self._cmd_land,
            M.MAV_CMD_NAV_RETURN_TO_LAUNCH: self._cmd_rtl,
        }

    # --- modes -------------------------------------------------------------------------------

    def set_mode(self, mode: Mode, why: str = "") -> None:
        """Enter `mode` and start its behaviour from the current state."""
        stack = self.stack
        if mode == stack.mode:
            return
        stack.mode = mode
        stack.in_failsafe = why in ("offboard loss",)
        stack.event(f"mode {mode.name}" + (f" ({why})" if why else ""))
        meas = stack.vehicle.measured
        pos = meas.pos_ned
        yaw = meas.euler[2]
        self.setpoints.guided_timed_out = False
        self.hold.climb_target_z = None
        if mode.kind not in (OFFBOARD, GUIDED_KIND):
            self.setpoints.position = None
        if mode.kind == TAKEOFF:
            alt = self._takeoff_alt_m or stack.param("MIS_TAKEOFF_ALT")
            self.hold.start((pos[0], pos[1], -alt), yaw, TAKEOFF)
        elif mode.kind == LAND:
            self.hold.start((pos[0], pos[1], pos[2]), yaw, LAND)
        elif mode.kind == RTL:
            self.hold.start((0.0, 0.0, min(pos[2], -2.0)), yaw, RTL)
        else:
            self.hold.start(pos, yaw, HOLD)

    def failsafes(self) -> None:
        """PX4's offboard loss (COM_OF_LOSS_T, then COM_OBL_RC_ACT) and ArduCopter's guided
        attitude-target timeout (GUID_TIMEOUT: level and hold altitude)."""
        stack = self.stack
        setpoints = self.setpoints
        now = stack.t_s
        last = setpoints.times[-1] if setpoints.times else -math.inf
        # PX4 takes no failsafe action while disarmed (Failsafe::checkStateAndMode): OFFBOARD
        # chosen with no stream stays OFFBOARD, and the arm is what it refuses.
        if stack.armed and stack.mode.kind == OFFBOARD and not setpoints.stream_active():
            action = int(stack.param("COM_OBL_RC_ACT"))
            target = OFFBOARD_LOSS_MODES.get(action, stack.flavour.hold_mode)
            stack.counters["failsafe_offboard_loss"] += 1
            stack.event("Failsafe activated\t", M.MAV_SEVERITY_CRITICAL)
            self.set_mode(stack.flavour.mode(target), "offboard loss")
        if (
            stack.mode.kind == GUIDED_KIND
            and setpoints.attitude is not None
            and not setpoints.guided_timed_out
            and now - last > stack.param("GUID_TIMEOUT")
        ):
            setpoints.guided_timed_out = True
            stack.in_failsafe = True
            stack.counters["failsafe_guided_timeout"] += 1
            stack.event("Guided: attitude target timeout, levelling", M.MAV_SEVERITY_WARNING)
            self.hold.climb_target_z = stack.vehicle.measured.pos_ned[2]

    def command(self) -> tuple[AttitudeReference, float]:
        """The attitude setpoint and normalized thrust the onboard loop flies now."""
        stack = self.stack
        setpoints = self.setpoints
        hold = self.hold
        meas = stack.vehicle.measured
        kind = stack.mode.kind
        target = setpoints.position
        if target is not None and (kind == OFFBOARD or stack.mode.name == "GUIDED"):
            return hold.control(meas, target)
        attitude = setpoints.attitude
        external = kind == OFFBOARD or (kind == GUIDED_KIND and attitude is not None)
        if external and not setpoints.guided_timed_out and attitude is not None:
            if stack.flavour.name == "ardupilot" and not setpoints.thrust_is_thrust():
                return attitude, hold.climb_rate_thrust(setpoints.thrust_norm, meas)
            return attitude, setpoints.thrust_norm
        if kind == GUIDED_KIND and setpoints.guided_timed_out:
            level = AttitudeReference((0.0, 0.0, attitude.euler[2]))
            return level, hold.climb_rate_thrust(0.5, meas)
        if stack.vehicle.landed and hold.target_kind != TAKEOFF:
            return AttitudeReference((0.0, 0.0, meas.euler[2])), 0.0
        return hold.hold(meas)

    def target_reached(self, kind: str) -> None:
        """The position hold reached a TAKEOFF or RTL target: hold there, or land."""
        hold = self.hold
        if kind == TAKEOFF:
            self._took_off = True
            target = hold.target
            flavour = self.stack.flavour
            if flavour.takeoff_mode and self.stack.mode.kind == TAKEOFF:
                self.set_mode(flavour.mode(flavour.hold_mode), "takeoff complete")
            # Hold at the takeoff altitude, not wherever the climb was when it was judged done.
            hold.start(target.pos_ned, target.yaw, HOLD)
        elif kind == RTL:
            hold.target_kind = LAND
            hold.ref_pos = list(self.stack.vehicle.measured.pos_ned)

    def landed_state(self) -> int:
        """MAV_LANDED_STATE of EXTENDED_SYS_STATE."""
        stack = self.stack
        if stack.vehicle.landed:
            return M.MAV_LANDED_STATE_ON_GROUND
        if stack.mode.kind == TAKEOFF or self.hold.target_kind == TAKEOFF:
            return M.MAV_LANDED_STATE_TAKEOFF
        if stack.mode.kind == LAND or self.hold.target_kind == LAND:
            return M.MAV_LANDED_STATE_LANDING
        return M.MAV_LANDED_STATE_IN_AIR

    # --- arming ------------------------------------------------------------------------------

    def landing_logic(self) -> None:
        """Landed state, and the automatic disarms of each autopilot."""
        stack = self.stack
        vehicle = stack.vehicle
        now = stack.t_s
        if not vehicle.landed:
            self._landed_since = None
            self._took_off = self._took_off or vehicle.state.pos_ned[2] < -0.5
            return
        if self._landed_since is None:
            self._landed_since = now
        if not stack.armed:
            return
        landed_for = now - self._landed_since
        if stack.flavour.name == "px4":
            if self._took_off and landed_for >= stack.param("COM_DISARM_LAND"):
                self._disarm("landed")
            elif not self._took_off and now - self._armed_at >= stack.param("COM_DISARM_PRFLT"):
                self._disarm("no takeoff after arming")
        else:
            if stack.mode.kind == LAND and self._took_off and landed_for >= 1.0:
                self._disarm("landed")
            elif (
                landed_for >= stack.param("DISARM_DELAY")
                and self._took_off is False
                and (now - self._armed_at >= stack.param("DISARM_DELAY"))
            ):
                self._disarm("disarm delay on the ground")

    def _disarm(self, why: str) -> None:
        stack = self.stack
        stack.armed = False
        stack.in_failsafe = False
        if stack.flavour.name == "px4" and stack.mode != self._mode_after_disarm:
            stack.mode = self._mode_after_disarm
            stack.event(f"mode {stack.mode.name} (disarmed)")
        stack.counters["disarms"] += 1
        stack.event(f"disarmed ({why})")

    def _arm(self) -> None:
        stack = self.stack
        stack.armed = True
        self._armed_at = stack.t_s
        self._took_off = False
        stack.event("armed")
        meas = stack.vehicle.measured
        self.hold.start(meas.pos_ned, meas.euler[2], self.hold.target_kind or HOLD)

    # --- commands ----------------------------------------------------------------------------

    def _cmd_arm(self, p: list[float]) -> CommandResult:
        stack = self.stack
        arm = whole(p[0]) == 1
        force = whole(p[1]) == 21196
        if not arm:
            if not stack.armed:
                return ACCEPTED, []
            if not stack.vehicle.landed and not force:
                return DENIED, []
            self._disarm("commanded")
            return ACCEPTED, []
        if stack.armed:
            return ACCEPTED, []
        # PX4 answers a refused arm with TEMPORARILY_REJECTED, ArduCopter with FAILED.
        refused = TEMPORARILY_REJECTED if stack.flavour.name == "px4" else FAILED
        if not stack.healthy and not force:
            stack.event("Arming denied: estimator not ready", M.MAV_SEVERITY_CRITICAL)
            return refused, []
        if stack.faults and stack.fault("refuse_arm") and not force:
            stack.counters["fault_refused_arm"] += 1
            text = (
                "Preflight Fail: ekf2 not ready"
                if refused != FAILED
                else "PreArm: EKF3 not started"
            )
            stack.event(text, M.MAV_SEVERITY_CRITICAL)
            return refused, []
        if stack.flavour.name == "px4":
            if stack.mode.kind == OFFBOARD and not self.setpoints.stream_active():
                # PX4's text, verbatim (Commander.cpp; the tab marks texts that also go out
                # as events, where the reason, "No offboard signal", is).
                stack.event(
                    "Arming denied: Resolve system health failures first\t",
                    M.MAV_SEVERITY_CRITICAL,
                )
                return refused, []
        elif stack.mode.name not in ARDUPILOT_ARMABLE and not force:
            stack.event(f"Arm: {stack.mode.name} mode not armable", M.MAV_SEVERITY_CRITICAL)
            return refused, []
        self._arm()
        return ACCEPTED, []

    def _cmd_set_mode(self, p: list[float]) -> CommandResult:
        if whole(p[0]) < 0 or not whole(p[0]) & CUSTOM:
            return DENIED, []
        flavour = self.stack.flavour
        if flavour.name == "px4":
            custom = (max(whole(p[1]), 0) << 16) | (max(whole(p[2]), 0) << 24)
        else:
            custom = whole(p[1])
        mode = flavour.mode_by_custom(custom)
        return self._request_mode(mode)

    def _request_mode(self, mode: Mode | None) -> CommandResult:
        stack = self.stack
        if mode is None:
            return (DENIED if stack.flavour.name == "px4" else FAILED), []
        if mode == stack.mode:
            return ACCEPTED, []
        if mode.kind in (OFFBOARD, GUIDED_KIND) and stack.fault("refuse_offboard"):
            stack.counters["fault_refused_mode"] += 1
            return DENIED, []
        if mode.kind == OFFBOARD and stack.armed and not self.setpoints.stream_active():
            stack.event("Switching to Offboard is currently not available", M.MAV_SEVERITY_CRITICAL)
            return TEMPORARILY_REJECTED, []
        if mode.kind == TAKEOFF and not stack.healthy:
            return TEMPORARILY_REJECTED, []
        self.set_mode(mode, "commanded")
        if mode.kind not in (LAND, RTL):
            self._mode_after_disarm = mode
        return ACCEPTED, []

    def _cmd_takeoff(self, p: list[float]) -> CommandResult:
        stack = self.stack
        if not stack.armed:
            return (TEMPORARILY_REJECTED if stack.flavour.name == "px4" else FAILED), []
        alt = p[6]
        if stack.flavour.name == "px4":
            rel = alt - stack.home.alt_m if math.isfinite(alt) else math.nan
            self._takeoff_alt_m = rel if math.isfinite(rel) and rel > 0.5 else 0.0
            return self._request_mode(stack.flavour.mode("TAKEOFF"))
        # ArduCopter: do_user_takeoff fails unless landed, in a mode with user takeoff, and
        # asked to climb.
        if stack.mode.name != "GUIDED" or not stack.vehicle.landed:
            return FAILED, []
        if not (math.isfinite(alt) and alt > 0.0):
            return FAILED, []
        self._takeoff_alt_m = alt
        meas = stack.vehicle.measured
        self.hold.start((meas.pos_ned[0], meas.pos_ned[1], -alt), meas.euler[2], TAKEOFF)
        self.setpoints.attitude = None
        return ACCEPTED, []

    def _cmd_land(self, p: list[float]) -> CommandResult:
        return self._request_mode(self.stack.flavour.mode(self.stack.flavour.land_mode))

    def _cmd_rtl(self, p: list[float]) -> CommandResult:
        return self._request_mode(self.stack.flavour.mode("RTL"))

    def on_set_mode(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """The SET_MODE message (deprecated, still sent by MAVProxy and pymavlink)."""
        stack = self.stack
        if msg.target_system != stack.sysid:
            stack.counters["not_for_me"] += 1
            return []
        result, _ = self._request_mode(stack.flavour.mode_by_custom(msg.custom_mode))
        if result != ACCEPTED:
            stack.counters["set_mode_refused"] += 1
        if stack.flavour.name == "ardupilot":
            # ArduPilot acknowledges SET_MODE with a COMMAND_ACK whose command is the message id.
            return [
                M.MAVLink_command_ack_message(
                    M.MAVLINK_MSG_ID_SET_MODE,
                    result,
                    0,
                    0,
                    msg.get_srcSystem(),
                    msg.get_srcComponent(),
                )
            ]
        return []
