"""The mock's flight stack: modes, arming, commands and acks, parameters, failsafes, streams.

Transport-free: `handle(msg)` takes a decoded MAVLink message and returns the replies,
`step()` advances one plant step, `due()` returns the stream messages due now. The server
(`sitl_mock.server`) moves the bytes. All times are the simulated clock (`time_boot_ms`).
"""

from __future__ import annotations

import math
import struct
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock import onboard_params
from sitl_mock.faults import Fault
from sitl_mock.flavours import (
    ARDUPILOT_ARMABLE,
    ARMED,
    CUSTOM,
    GUIDED_KIND,
    HOLD,
    LAND,
    OFFBOARD,
    RTL,
    TAKEOFF,
    Flavour,
    Mode,
    Param,
)
from sitl_mock.telemetry import BUILDERS, DATA_STREAM_GROUPS, FRAME_MESSAGES, POSITION_MESSAGES
from sitl_mock.vehicle import SimVehicle
from smc_offboard.control.cascade import OffboardController
from smc_offboard.control.pid_position import PidPositionController
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.frames import quat_to_euler
from smc_offboard.sim.scenario import Scenario

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
TEMPORARILY_REJECTED = M.MAV_RESULT_TEMPORARILY_REJECTED
DENIED = M.MAV_RESULT_DENIED
UNSUPPORTED = M.MAV_RESULT_UNSUPPORTED
FAILED = M.MAV_RESULT_FAILED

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
GUID_OPTIONS_THRUST_AS_THRUST = 8
HOVER_THRUST_PARAMS = ("MPC_THR_HOVER", "MOT_THST_HOVER")
# SET_ATTITUDE_TARGET type_mask bits
IGNORE_THRUST = 64
IGNORE_ATTITUDE = 128
# SET_POSITION_TARGET_LOCAL_NED type_mask bits
POSITION_IGNORED = 0b111
IGNORE_VELOCITY = 0b111 << 3
IGNORE_ACCELERATION = 0b111 << 6
IGNORE_YAW = 1 << 10


class FloatingPointTrap(Exception):  # noqa: N818 - named for what SITL reports
    """A NaN reached a conversion or comparison that a SITL build traps: ArduPilot SITL prints
    "ERROR: Floating point exception - aborting" and the process dies."""


@dataclass(frozen=True)
class Home:
    """Where the vehicle boots: the NED origin, on the ground."""

    lat_deg: float = 47.397742
    lon_deg: float = 8.545594
    alt_m: float = 488.0


class Autopilot:
    """PX4 or ArduCopter, as far as a MAVLink client can tell, around a `SimVehicle`."""

    def __init__(
        self,
        flavour: Flavour,
        scenario: Scenario,
        onboard: str = "smc",
        sysid: int = 1,
        compid: int = 1,
        home: Home = Home(),
        estimator_ready_s: float = 2.0,
        faults: tuple[Fault, ...] = (),
        fault_repeat_s: float = 0.0,
        fpe_trap: bool | None = None,
    ) -> None:
        self.flavour = flavour
        # None: as the flavour's SITL builds do; False: a flight-controller build
        self.fpe_trap = flavour.fpe_trap if fpe_trap is None else fpe_trap
        self.vehicle = SimVehicle(scenario, onboard)
        self.faults = faults
        self.fault_repeat_s = fault_repeat_s
        self._clock_origin_s = 0.0
        self.sysid, self.compid = sysid, compid
        self.home = home
        self.estimator_ready_s = estimator_ready_s
        self.params: dict[str, Param] = {p.name: p for p in flavour.params}
        # The hover thrust the stack publishes is its airframe's (as a tuned or learned
        # MPC_THR_HOVER / MOT_THST_HOVER is).
        hover = self.vehicle.model.weight_n / self.vehicle.thrust_max_n
        for name in HOVER_THRUST_PARAMS:
            if name in self.params:
                self.params[name] = Param(name, hover, self.params[name].param_type)
        # The onboard loop's gains, by the stack's names, when it is that stack's loop.
        self._onboard_params = (
            onboard_params.TABLES[onboard]
            if (flavour.name, onboard) in (("px4", "pid"), ("ardupilot", "atc"))
            else {}
        )
        if self._onboard_params:
            for p in onboard_params.params_of(onboard, self.vehicle.onboard.gains):
                self.params[p.name] = p
        self._param_order = [p.name for p in flavour.params] + list(self._onboard_params)
        dt = self.vehicle.plant.dt_s
        self._estimate_steps = max(round(scenario.estimate_period_s / dt), 1)
        self.mode: Mode = flavour.mode(flavour.initial_mode)
        # PX4 goes back to the last mode the user chose that allows arming once it disarms
        # (UserModeIntention::onDisarm; LAND and RTL prevent arming): after an offboard
        # flight that landed, the heartbeat shows OFFBOARD again.
        self._mode_after_disarm = self.mode
        self.armed = False
        self.counters: Counter[str] = Counter()
        self.events: list[tuple[float, str]] = []
        self._statustext: list[tuple[int, str]] = []
        self._intervals: dict[int, float] = dict(flavour.default_streams)
        self._next_due: dict[int, float] = {}
        self._earliest_due = 0.0
        self._frozen_position: mavlink.MAVLink_message | None = None
        self._requested: list[int] = []
        self._setpoint_times: deque[float] = deque(maxlen=8)
        self._setpoint: AttitudeReference | None = None
        self._position_setpoint: PositionReference | None = None
        self._setpoint_thrust_norm = 0.0
        self.applied_setpoint = (AttitudeReference((0.0, 0.0, 0.0)), 0.0)
        self._guided_timed_out = False
        # The stack's own position controller (hold, takeoff, land, position targets): PX4's
        # mc_pos_control at its defaults on a PX4 SITL scenario, else the SMC outer loop.
        self._position: OffboardController | PidPositionController
        if scenario.onboard == "pid" and flavour.name == "px4":
            self._position = PidPositionController(scenario.pid.position, self.vehicle.model)
        else:
            self._position = OffboardController(scenario.controller, self.vehicle.model)
        self._target: PositionReference | None = None
        self._target_kind = ""
        self._landed_since: float | None = 0.0
        self._armed_at = 0.0
        self._took_off = False
        self._takeoff_alt_m = 0.0
        self._climb_target_z: float | None = None
        self.in_failsafe = False

    # --- clock and state ---------------------------------------------------------------------

    @property
    def t_s(self) -> float:
        """The simulated clock."""
        return self.vehicle.t_s

    @property
    def time_boot_ms(self) -> int:
        """The simulated clock in ms, as every message carries it."""
        return int(self.vehicle.step_index * self.vehicle.plant.dt_s * 1000.0 + 1e-6)

    @property
    def flight_t_s(self) -> float:
        """Time on the flight clock (from the last clock restart), where faults are timed."""
        return self.t_s - self._clock_origin_s

    def fault(self, kind: str) -> bool:
        """Whether a fault of `kind` is active now."""
        return self.active_fault(kind) is not None

    def active_fault(self, kind: str) -> Fault | None:
        """The first fault of `kind` active now, if any."""
        t = self.flight_t_s
        if self.fault_repeat_s:
            t %= self.fault_repeat_s
        for f in self.faults:
            if f.kind == kind and f.active(t):
                return f
        return None

    @property
    def healthy(self) -> bool:
        """Estimator converged: position valid and pre-arm checks pass."""
        return self.t_s >= self.estimator_ready_s

    def param(self, name: str) -> float:
        """A parameter's current value."""
        return self.params[name].value

    def _event(self, text: str, severity: int = M.MAV_SEVERITY_INFO) -> None:
        self.events.append((self.t_s, text))
        self._statustext.append((severity, text))

    # --- modes -------------------------------------------------------------------------------

    def set_mode(self, mode: Mode, why: str = "") -> None:
        """Enter `mode` and start its behaviour from the current state."""
        if mode == self.mode:
            return
        self.mode = mode
        self.in_failsafe = why in ("offboard loss",)
        self._event(f"mode {mode.name}" + (f" ({why})" if why else ""))
        meas = self.vehicle.measured
        pos = meas.pos_ned
        yaw = meas.euler[2]
        self._guided_timed_out = False
        self._climb_target_z = None
        if mode.kind not in (OFFBOARD, GUIDED_KIND):
            self._position_setpoint = None
        if mode.kind == TAKEOFF:
            alt = self._takeoff_alt_m or self.param("MIS_TAKEOFF_ALT")
            self._start_target((pos[0], pos[1], -alt), yaw, TAKEOFF)
        elif mode.kind == LAND:
            self._start_target((pos[0], pos[1], pos[2]), yaw, LAND)
        elif mode.kind == RTL:
            self._start_target((0.0, 0.0, min(pos[2], -2.0)), yaw, RTL)
        else:
            self._start_target(pos, yaw, HOLD)

    def _start_target(self, pos, yaw: float, kind: str) -> None:
        zero = (0.0, 0.0, 0.0)
        self._target = PositionReference(tuple(pos), zero, zero, yaw, 0.0, 0.0)
        self._target_kind = kind
        self._ref_pos = list(self.vehicle.measured.pos_ned)
        self._position.reset(self.vehicle.measured)

    def _stream_active(self) -> bool:
        """Setpoints are arriving faster than 2 Hz: the last one is under 0.5 s old (PX4's
        offboard signal check; one fresh setpoint suffices, as MAVSDK's start() relies on)."""
        times = self._setpoint_times
        return bool(times) and self.t_s - times[-1] < 0.5

    # --- one plant step ----------------------------------------------------------------------

    def step(self) -> None:
        """Mode logic and failsafes at the onboard rate, then one plant step."""
        vehicle = self.vehicle
        if self.faults:
            self._airframe_faults()
        if vehicle.onboard_due:
            self._failsafes()
            setpoint, thrust_norm = self._command()
        else:
            setpoint, thrust_norm = self.applied_setpoint
        self.applied_setpoint = (setpoint, thrust_norm)
        if self.armed:
            vehicle.step(setpoint, -thrust_norm * vehicle.thrust_max_n)
        else:
            vehicle.step(None, 0.0)
        self._landing_logic()

    def _airframe_faults(self) -> None:
        vehicle = self.vehicle
        gust = self.active_fault("gust")
        vehicle.gust_ned = gust.value if gust else None
        loss = self.active_fault("rotor_loss")
        if loss:
            rotor, fraction = loss.value
            gain = [1.0, 1.0, 1.0, 1.0]
            gain[int(rotor) - 1] = 1.0 - fraction
            vehicle.rotor_gain = tuple(gain)
        else:
            vehicle.rotor_gain = None

    def _failsafes(self) -> None:
        now = self.t_s
        last = self._setpoint_times[-1] if self._setpoint_times else -math.inf
        if self.mode.kind == OFFBOARD and now - last > self.param("COM_OF_LOSS_T"):
            action = int(self.param("COM_OBL_RC_ACT"))
            target = self.flavour.land_mode if action == 4 else self.flavour.hold_mode
            self.counters["failsafe_offboard_loss"] += 1
            self._event("Failsafe: offboard signal lost", M.MAV_SEVERITY_CRITICAL)
            self.set_mode(self.flavour.mode(target), "offboard loss")
        if (
            self.mode.kind == GUIDED_KIND
            and self._setpoint is not None
            and not self._guided_timed_out
            and now - last > self.param("GUID_TIMEOUT")
        ):
            self._guided_timed_out = True
            self.in_failsafe = True
            self.counters["failsafe_guided_timeout"] += 1
            self._event("Guided: attitude target timeout, levelling", M.MAV_SEVERITY_WARNING)
            self._climb_target_z = self.vehicle.measured.pos_ned[2]

    def _command(self) -> tuple[AttitudeReference, float]:
        """The attitude setpoint and normalized thrust the onboard loop flies now."""
        meas = self.vehicle.measured
        kind = self.mode.kind
        target = self._position_setpoint
        if target is not None and (kind == OFFBOARD or self.mode.name == "GUIDED"):
            return self._position_control(meas, target)
        external = kind == OFFBOARD or (kind == GUIDED_KIND and self._setpoint is not None)
        if external and not self._guided_timed_out and self._setpoint is not None:
            if self.flavour.name == "ardupilot" and not self._thrust_is_thrust():
                return self._setpoint, self._climb_rate_thrust(self._setpoint_thrust_norm, meas)
            return self._setpoint, self._setpoint_thrust_norm
        if kind == GUIDED_KIND and self._guided_timed_out:
            level = AttitudeReference((0.0, 0.0, self._setpoint.euler[2]))
            return level, self._climb_rate_thrust(0.5, meas)
        if self.vehicle.landed and self._target_kind != TAKEOFF:
            return AttitudeReference((0.0, 0.0, meas.euler[2])), 0.0
        return self._position_hold(meas)

    def _position_control(
        self, meas: VehicleState, target: PositionReference
    ) -> tuple[AttitudeReference, float]:
        """The stack's own position controller on a position target. ArduCopter's GUIDED stays
        on the ground until a takeoff (ModeGuided::pos_control_run: landed → ground idle)."""
        if self.vehicle.landed and self.flavour.name == "ardupilot":
            if self._target_kind != TAKEOFF:
                return AttitudeReference((0.0, 0.0, meas.euler[2])), 0.0
            return self._position_hold(meas)
        if not self._position.update(meas, target, self.vehicle.tick_s):
            return AttitudeReference((0.0, 0.0, target.yaw)), 0.5
        return self._position.setpoint, self._position.thrust_norm()

    def _thrust_is_thrust(self) -> bool:
        return int(self.param("GUID_OPTIONS")) & GUID_OPTIONS_THRUST_AS_THRUST != 0

    def _climb_rate_thrust(self, thrust_norm: float, meas: VehicleState) -> float:
        """ArduCopter without GUID_OPTIONS bit 3: thrust 0.5 holds altitude, 1 climbs at
        WPNAV_SPEED_UP, 0 descends at WPNAV_SPEED_DN; an altitude law flies that rate."""
        up = self.param("WPNAV_SPEED_UP") / 100.0
        down = self.param("WPNAV_SPEED_DN") / 100.0
        demand = (thrust_norm - 0.5) * 2.0
        climb = demand * (up if demand >= 0.0 else down)
        dt = self.vehicle.tick_s
        z = self._climb_target_z if self._climb_target_z is not None else meas.pos_ned[2]
        z -= climb * dt
        self._climb_target_z = z
        zero = (0.0, 0.0, 0.0)
        ref = PositionReference((0.0, 0.0, z), (0.0, 0.0, -climb), zero, 0.0, 0.0, 0.0)
        altitude = self._position.altitude
        if not altitude.update(meas, ref, dt):
            return 0.5
        return min(max(-altitude.thrust_n / self.vehicle.thrust_max_n, 0.0), 1.0)

    def _position_hold(self, meas: VehicleState) -> tuple[AttitudeReference, float]:
        """The built-in modes: the SMC outer loop flies toward the mode's target at bounded
        speed (takeoff climbs, land descends until touchdown)."""
        target = self._target
        if target is None:
            self._start_target(meas.pos_ned, meas.euler[2], HOLD)
            target = self._target
        dt = self.vehicle.tick_s
        kind = self._target_kind
        ref_pos = self._ref_pos
        if kind == LAND:
            speed = self._land_speed()
            ref_pos[2] = ref_pos[2] + speed * dt
            vel = (0.0, 0.0, speed)
            ref_pos[0], ref_pos[1] = target.pos_ned[0], target.pos_ned[1]
        else:
            speed = self._climb_speed() if kind == TAKEOFF else 1.0
            vel_list = []
            for axis in range(3):
                delta = target.pos_ned[axis] - ref_pos[axis]
                move = max(-speed * dt, min(speed * dt, delta))
                ref_pos[axis] += move
                vel_list.append(move / dt)
            vel = tuple(vel_list)
            if kind in (TAKEOFF, RTL) and all(
                abs(target.pos_ned[i] - meas.pos_ned[i]) < 0.3 for i in range(3)
            ):
                self._target_reached(kind)
        zero = (0.0, 0.0, 0.0)
        ref = PositionReference(tuple(ref_pos), vel, zero, target.yaw, 0.0, 0.0)
        if not self._position.update(meas, ref, dt):
            return AttitudeReference((0.0, 0.0, target.yaw)), 0.5
        return self._position.setpoint, self._position.thrust_norm()

    def _land_speed(self) -> float:
        if self.flavour.name == "px4":
            return self.param("MPC_LAND_SPEED")
        return self.param("LAND_SPEED") / 100.0

    def _climb_speed(self) -> float:
        if self.flavour.name == "px4":
            return self.param("MPC_TKO_SPEED")
        return self.param("WPNAV_SPEED_UP") / 100.0

    def _target_reached(self, kind: str) -> None:
        if kind == TAKEOFF:
            self._took_off = True
            target = self._target
            if self.flavour.takeoff_mode and self.mode.kind == TAKEOFF:
                self.set_mode(self.flavour.mode(self.flavour.hold_mode), "takeoff complete")
            # Hold at the takeoff altitude, not wherever the climb was when it was judged done.
            self._start_target(target.pos_ned, target.yaw, HOLD)
        elif kind == RTL:
            self._target_kind = LAND
            self._ref_pos = list(self.vehicle.measured.pos_ned)

    def _landing_logic(self) -> None:
        """Landed state, and the automatic disarms of each autopilot."""
        vehicle = self.vehicle
        now = self.t_s
        if not vehicle.landed:
            self._landed_since = None
            self._took_off = self._took_off or vehicle.state.pos_ned[2] < -0.5
            return
        if self._landed_since is None:
            self._landed_since = now
        if not self.armed:
            return
        landed_for = now - self._landed_since
        if self.flavour.name == "px4":
            if self._took_off and landed_for >= self.param("COM_DISARM_LAND"):
                self._disarm("landed")
            elif not self._took_off and now - self._armed_at >= self.param("COM_DISARM_PRFLT"):
                self._disarm("no takeoff after arming")
        else:
            if self.mode.kind == LAND and self._took_off and landed_for >= 1.0:
                self._disarm("landed")
            elif (
                landed_for >= self.param("DISARM_DELAY")
                and self._took_off is False
                and (now - self._armed_at >= self.param("DISARM_DELAY"))
            ):
                self._disarm("disarm delay on the ground")

    def _disarm(self, why: str) -> None:
        self.armed = False
        self.in_failsafe = False
        if self.flavour.name == "px4" and self.mode != self._mode_after_disarm:
            self.mode = self._mode_after_disarm
            self._event(f"mode {self.mode.name} (disarmed)")
        self.counters["disarms"] += 1
        self._event(f"disarmed ({why})")

    def _arm(self) -> None:
        self.armed = True
        self._armed_at = self.t_s
        self._took_off = False
        self._event("armed")
        meas = self.vehicle.measured
        self._start_target(meas.pos_ned, meas.euler[2], self._target_kind or HOLD)

    # --- messages in -------------------------------------------------------------------------

    def handle(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """React to one decoded message; returns the replies (acks, params, requested data)."""
        kind = msg.get_type()
        handler = self._HANDLERS.get(kind)
        if handler is None:
            self.counters["ignored_messages"] += 1
            return []
        return handler(self, msg)

    def _for_me(self, msg: mavlink.MAVLink_message) -> bool:
        """Addressed to this system (component 0 or ours); others are counted and ignored."""
        target_system = getattr(msg, "target_system", self.sysid)
        target_component = getattr(msg, "target_component", 0)
        if target_system not in (self.sysid, 0) or target_component not in (0, self.compid):
            self.counters["not_for_me"] += 1
            return False
        return True

    def _on_command(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        if not self._for_me(msg) or msg.target_system == 0:
            return []
        params = [msg.param1, msg.param2, msg.param3, msg.param4]
        if msg.get_type() == "COMMAND_INT":
            params += [msg.x, msg.y, msg.z]
        else:
            params += [msg.param5, msg.param6, msg.param7]
        self.counters["commands"] += 1
        refusal = self._check_params(msg.command, params)
        if refusal is None:
            result, extra = self._command_long(msg.command, params)
        else:
            result, extra = refusal, []
        ack = M.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
        return [ack, *extra]

    def _check_params(self, command: int, p: list[float]) -> int | None:
        """The flavour's refusal of the params (`CommandRule`), or None; a NaN where a SITL
        build traps raises `FloatingPointTrap`."""
        rule = self.flavour.command_rules.get(command)
        if rule is None:
            return None
        if self.fpe_trap:
            for i in rule.reads:
                if math.isnan(p[i - 1]):
                    self.counters["fpe_traps"] += 1
                    raise FloatingPointTrap(
                        f"Floating point exception: NaN in param{i} of command {command}"
                    )
        for i in rule.reserved:
            value = p[i - 1]
            if value != 0.0 and not (rule.nan_is_unset and math.isnan(value)):
                self.counters["reserved_params_refused"] += 1
                return rule.refusal
        return None

    def _command_long(self, command: int, p: list[float]) -> tuple[int, list]:
        handler = self._COMMANDS.get(command)
        if handler is None:
            self.counters["unsupported_commands"] += 1
            return UNSUPPORTED, []
        return handler(self, p)

    def _cmd_arm(self, p: list[float]) -> tuple[int, list]:
        arm = _whole(p[0]) == 1
        force = _whole(p[1]) == 21196
        if not arm:
            if not self.armed:
                return ACCEPTED, []
            if not self.vehicle.landed and not force:
                return DENIED, []
            self._disarm("commanded")
            return ACCEPTED, []
        if self.armed:
            return ACCEPTED, []
        # PX4 answers a refused arm with TEMPORARILY_REJECTED, ArduCopter with FAILED.
        refused = TEMPORARILY_REJECTED if self.flavour.name == "px4" else FAILED
        if not self.healthy and not force:
            self._event("Arming denied: estimator not ready", M.MAV_SEVERITY_CRITICAL)
            return refused, []
        if self.faults and self.fault("refuse_arm") and not force:
            self.counters["fault_refused_arm"] += 1
            text = (
                "Preflight Fail: ekf2 not ready"
                if refused != FAILED
                else "PreArm: EKF3 not started"
            )
            self._event(text, M.MAV_SEVERITY_CRITICAL)
            return refused, []
        if self.flavour.name == "px4":
            if self.mode.kind == OFFBOARD and not self._stream_active():
                self._event("Arming denied: no offboard signal", M.MAV_SEVERITY_CRITICAL)
                return refused, []
        elif self.mode.name not in ARDUPILOT_ARMABLE and not force:
            self._event(f"Arm: {self.mode.name} mode not armable", M.MAV_SEVERITY_CRITICAL)
            return refused, []
        self._arm()
        return ACCEPTED, []

    def _cmd_set_mode(self, p: list[float]) -> tuple[int, list]:
        if _whole(p[0]) < 0 or not _whole(p[0]) & CUSTOM:
            return DENIED, []
        if self.flavour.name == "px4":
            custom = (max(_whole(p[1]), 0) << 16) | (max(_whole(p[2]), 0) << 24)
        else:
            custom = _whole(p[1])
        mode = self.flavour.mode_by_custom(custom)
        return self._request_mode(mode)

    def _request_mode(self, mode: Mode | None) -> tuple[int, list]:
        if mode is None:
            return (DENIED if self.flavour.name == "px4" else FAILED), []
        if mode == self.mode:
            return ACCEPTED, []
        if mode.kind in (OFFBOARD, GUIDED_KIND) and self.fault("refuse_offboard"):
            self.counters["fault_refused_mode"] += 1
            return DENIED, []
        if mode.kind == OFFBOARD and self.armed and not self._stream_active():
            self._event("Switching to Offboard is currently not available", M.MAV_SEVERITY_CRITICAL)
            return TEMPORARILY_REJECTED, []
        if mode.kind == TAKEOFF and not self.healthy:
            return TEMPORARILY_REJECTED, []
        self.set_mode(mode, "commanded")
        if mode.kind not in (LAND, RTL):
            self._mode_after_disarm = mode
        return ACCEPTED, []

    def _cmd_takeoff(self, p: list[float]) -> tuple[int, list]:
        if not self.armed:
            return (TEMPORARILY_REJECTED if self.flavour.name == "px4" else FAILED), []
        alt = p[6]
        if self.flavour.name == "px4":
            rel = alt - self.home.alt_m if math.isfinite(alt) else math.nan
            self._takeoff_alt_m = rel if math.isfinite(rel) and rel > 0.5 else 0.0
            return self._request_mode(self.flavour.mode("TAKEOFF"))
        # ArduCopter: do_user_takeoff fails unless landed, in a mode with user takeoff, and
        # asked to climb.
        if self.mode.name != "GUIDED" or not self.vehicle.landed:
            return FAILED, []
        if not (math.isfinite(alt) and alt > 0.0):
            return FAILED, []
        self._takeoff_alt_m = alt
        meas = self.vehicle.measured
        self._start_target((meas.pos_ned[0], meas.pos_ned[1], -alt), meas.euler[2], TAKEOFF)
        self._setpoint = None
        return ACCEPTED, []

    def _cmd_land(self, p: list[float]) -> tuple[int, list]:
        return self._request_mode(self.flavour.mode(self.flavour.land_mode))

    def _cmd_rtl(self, p: list[float]) -> tuple[int, list]:
        return self._request_mode(self.flavour.mode("RTL"))

    def _cmd_message_interval(self, p: list[float]) -> tuple[int, list]:
        msg_id, interval_us = _whole(p[0]), p[1]
        if msg_id not in BUILDERS or not math.isfinite(interval_us):
            return DENIED if msg_id in BUILDERS else UNSUPPORTED, []
        if interval_us < 0:
            self._intervals.pop(msg_id, None)
        elif interval_us == 0:
            default = self.flavour.default_streams.get(msg_id)
            if default is None:
                self._intervals.pop(msg_id, None)
            else:
                self._intervals[msg_id] = default
                self._next_due[msg_id] = self.t_s
        else:
            self._intervals[msg_id] = interval_us * 1e-6
            self._next_due[msg_id] = self.t_s
        self._earliest_due = 0.0
        return ACCEPTED, []

    def _cmd_get_message_interval(self, p: list[float]) -> tuple[int, list]:
        msg_id = _whole(p[0])
        interval = self._intervals.get(msg_id)
        value = -1 if interval is None else round(interval * 1e6)
        return ACCEPTED, [M.MAVLink_message_interval_message(msg_id, value)]

    def _cmd_request_message(self, p: list[float]) -> tuple[int, list]:
        msg_id = _whole(p[0])
        if msg_id == M.MAVLINK_MSG_ID_PARAM_VALUE or msg_id not in BUILDERS:
            return UNSUPPORTED, []
        if (
            msg_id
            in (
                M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
                M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
                M.MAVLINK_MSG_ID_HOME_POSITION,
            )
            and not self.healthy
        ):
            return TEMPORARILY_REJECTED, []
        return ACCEPTED, [BUILDERS[msg_id](self)]

    def _cmd_capabilities(self, p: list[float]) -> tuple[int, list]:
        return ACCEPTED, [BUILDERS[M.MAVLINK_MSG_ID_AUTOPILOT_VERSION](self)]

    _COMMANDS: ClassVar[dict[int, Callable]] = {
        M.MAV_CMD_COMPONENT_ARM_DISARM: _cmd_arm,
        M.MAV_CMD_DO_SET_MODE: _cmd_set_mode,
        M.MAV_CMD_NAV_TAKEOFF: _cmd_takeoff,
        M.MAV_CMD_NAV_LAND: _cmd_land,
        M.MAV_CMD_NAV_RETURN_TO_LAUNCH: _cmd_rtl,
        M.MAV_CMD_SET_MESSAGE_INTERVAL: _cmd_message_interval,
        M.MAV_CMD_GET_MESSAGE_INTERVAL: _cmd_get_message_interval,
        M.MAV_CMD_REQUEST_MESSAGE: _cmd_request_message,
        M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: _cmd_capabilities,
    }

    def _on_set_mode(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        if msg.target_system != self.sysid:
            self.counters["not_for_me"] += 1
            return []
        result, _ = self._request_mode(self.flavour.mode_by_custom(msg.custom_mode))
        if result != ACCEPTED:
            self.counters["set_mode_refused"] += 1
        if self.flavour.name == "ardupilot":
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

    def _on_attitude_target(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        if not self._for_me(msg) or msg.target_system == 0:
            return []
        q = tuple(msg.q)
        thrust = msg.thrust
        if msg.type_mask & IGNORE_ATTITUDE:
            self.counters["setpoint_unsupported"] += 1
            return []
        norm = math.sqrt(sum(v * v for v in q)) if all(math.isfinite(v) for v in q) else math.nan
        ignore_thrust = bool(msg.type_mask & IGNORE_THRUST)
        if not math.isfinite(norm) or (not ignore_thrust and not math.isfinite(thrust)):
            self.counters["setpoint_non_finite"] += 1
            return []
        if not ignore_thrust and not 0.0 <= thrust <= 1.0:
            self.counters["setpoint_out_of_range"] += 1
            return []
        if self.flavour.name == "ardupilot":
            if self.mode.kind != GUIDED_KIND:
                self.counters["setpoint_wrong_mode"] += 1
                return []
            if ignore_thrust:
                self.counters["setpoint_unsupported"] += 1
                return []
            if abs(norm * norm - 1.0) >= 1e-3:
                self.counters["setpoint_bad_quaternion"] += 1
                return []
        elif norm < 0.5:
            self.counters["setpoint_bad_quaternion"] += 1
            return []
        q = tuple(v / norm for v in q)
        self.counters["setpoints"] += 1
        self._setpoint_times.append(self.t_s)
        self._setpoint = AttitudeReference(quat_to_euler(q))
        self._position_setpoint = None
        if not ignore_thrust:
            self._setpoint_thrust_norm = thrust
        if self._guided_timed_out:
            self._guided_timed_out = self.in_failsafe = False
        return []

    def _on_position_target(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """A position, velocity, acceleration and yaw target for the stack's own position
        controller (PX4 offboard position control; ArduCopter GUIDED, not GUIDED_NOGPS)."""
        if not self._for_me(msg) or msg.target_system == 0:
            return []
        if msg.coordinate_frame != M.MAV_FRAME_LOCAL_NED or msg.type_mask & POSITION_IGNORED:
            self.counters["position_target_unsupported"] += 1
            return []
        values = (msg.x, msg.y, msg.z, msg.vx, msg.vy, msg.vz, msg.afx, msg.afy, msg.afz)
        yaw = msg.yaw if not msg.type_mask & IGNORE_YAW else self.vehicle.measured.euler[2]
        if not all(math.isfinite(v) for v in (*values, yaw)):
            self.counters["setpoint_non_finite"] += 1
            return []
        if self.flavour.name == "ardupilot" and self.mode.name != "GUIDED":
            self.counters["setpoint_wrong_mode"] += 1
            return []
        zero = (0.0, 0.0, 0.0)
        vel = zero if msg.type_mask & IGNORE_VELOCITY else values[3:6]
        acc = zero if msg.type_mask & IGNORE_ACCELERATION else values[6:9]
        target = PositionReference(values[:3], vel, acc, yaw, 0.0, 0.0)
        if self._position_setpoint is None:
            self._position.reset(self.vehicle.measured)
        self._position_setpoint = target
        self._setpoint = None
        self.counters["position_targets"] += 1
        self._setpoint_times.append(self.t_s)
        return []

    def _on_param_request_list(self, msg) -> list[mavlink.MAVLink_message]:
        if not self._for_me(msg):
            return []
        return [self._param_value(name) for name in self._param_order]

    def _on_param_request_read(self, msg) -> list[mavlink.MAVLink_message]:
        if not self._for_me(msg):
            return []
        if msg.param_index >= 0:
            if msg.param_index >= len(self._param_order):
                return []
            return [self._param_value(self._param_order[msg.param_index])]
        name = _param_name(msg.param_id)
        if name not in self.params:
            self.counters["unknown_params"] += 1
            return []
        return [self._param_value(name)]

    def _on_param_set(self, msg) -> list[mavlink.MAVLink_message]:
        if not self._for_me(msg):
            return []
        name = _param_name(msg.param_id)
        current = self.params.get(name)
        if current is None:
            self.counters["unknown_params"] += 1
            return []
        value = self._decode_param(current.param_type, msg.param_value)
        if not math.isfinite(value):
            self.counters["bad_param_values"] += 1
            return [self._param_value(name)]
        if current.param_type != M.MAV_PARAM_TYPE_REAL32:
            value = round(value)
        if name in self._onboard_params:
            kind = self.vehicle.onboard_kind
            try:
                gains = onboard_params.with_param(kind, self.vehicle.onboard.gains, name, value)
            except ValueError:
                self.counters["bad_param_values"] += 1
                return [self._param_value(name)]
            self.vehicle.retune(gains)
        self.params[name] = Param(name, value, current.param_type)
        return [self._param_value(name)]

    def _param_value(self, name: str) -> mavlink.MAVLink_message:
        param = self.params[name]
        return M.MAVLink_param_value_message(
            name.encode(),
            self._encode_param(param),
            param.param_type,
            len(self._param_order),
            self._param_order.index(name),
        )

    def _encode_param(self, param: Param) -> float:
        if param.param_type == M.MAV_PARAM_TYPE_REAL32 or self.flavour.name != "px4":
            return float(param.value)
        # PX4 sends integers bytewise: the int32's bytes in the float field.
        return struct.unpack("<f", struct.pack("<i", int(param.value)))[0]

    def _decode_param(self, param_type: int, value: float) -> float:
        if param_type == M.MAV_PARAM_TYPE_REAL32 or self.flavour.name != "px4":
            return value
        return float(struct.unpack("<i", struct.pack("<f", value))[0])

    def _on_timesync(self, msg) -> list[mavlink.MAVLink_message]:
        if msg.tc1 != 0:
            return []
        return [M.MAVLink_timesync_message(self.time_boot_ms * 1_000_000, msg.ts1)]

    def _on_request_data_stream(self, msg) -> list[mavlink.MAVLink_message]:
        """ArduPilot's legacy stream request (MAVProxy uses it): stream groups at a rate."""
        if not self._for_me(msg):
            return []
        groups = DATA_STREAM_GROUPS.get(msg.req_stream_id, ())
        if msg.req_stream_id == M.MAV_DATA_STREAM_ALL:
            groups = tuple(i for ids in DATA_STREAM_GROUPS.values() for i in ids)
        for msg_id in groups:
            if msg.start_stop and msg.req_message_rate > 0:
                self._intervals[msg_id] = 1.0 / msg.req_message_rate
                self._next_due[msg_id] = self.t_s
            elif not msg.start_stop:
                self._intervals.pop(msg_id, None)
        self._earliest_due = 0.0
        return []

    def _on_heartbeat(self, msg) -> list[mavlink.MAVLink_message]:
        self.counters["peer_heartbeats"] += 1
        return []

    _HANDLERS: ClassVar[dict[str, Callable]] = {
        "COMMAND_LONG": _on_command,
        "COMMAND_INT": _on_command,
        "SET_MODE": _on_set_mode,
        "SET_ATTITUDE_TARGET": _on_attitude_target,
        "SET_POSITION_TARGET_LOCAL_NED": _on_position_target,
        "PARAM_REQUEST_LIST": _on_param_request_list,
        "PARAM_REQUEST_READ": _on_param_request_read,
        "PARAM_SET": _on_param_set,
        "TIMESYNC": _on_timesync,
        "REQUEST_DATA_STREAM": _on_request_data_stream,
        "HEARTBEAT": _on_heartbeat,
    }

    # --- messages out ------------------------------------------------------------------------

    def due(self) -> list[mavlink.MAVLink_message]:
        """Stream messages whose interval has come round, and any STATUSTEXTs."""
        now = self.t_s + 1e-9
        out: list[mavlink.MAVLink_message] = []
        if now < self._earliest_due and not self._statustext:
            return out
        frame = []
        fresh_estimate = (
            self._estimate_steps == 1
            or (self.vehicle.step_index - self.vehicle.origin_step) % self._estimate_steps == 0
        )
        for msg_id, interval in self._intervals.items():
            next_due = self._next_due.get(msg_id, 0.0)
            if now < next_due:
                continue
            if msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED and not fresh_estimate:
                continue  # due, but it waits for the estimator's next publication
            self._next_due[msg_id] = max(next_due + interval, now - 1e-9)
            if msg_id in POSITION_MESSAGES and not self.healthy:
                continue
            if msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED and self.faults:
                if self.fault("position_blackout"):
                    self.counters["fault_position_withheld"] += 1
                    continue
                if self.fault("nan_position"):
                    self.counters["fault_nan_position"] += 1
                    nan = math.nan
                    frame.append(
                        M.MAVLink_local_position_ned_message(
                            self.time_boot_ms, nan, nan, nan, nan, nan, nan
                        )
                    )
                    continue
                if self.fault("frozen_position") and self._frozen_position is not None:
                    # A stuck estimator: the same values again, with a fresh timestamp.
                    self.counters["fault_frozen_position"] += 1
                    held = self._frozen_position
                    frame.append(
                        M.MAVLink_local_position_ned_message(
                            self.time_boot_ms, held.x, held.y, held.z, held.vx, held.vy, held.vz
                        )
                    )
                    continue
            msg = BUILDERS[msg_id](self)
            if msg_id == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
                self._frozen_position = msg
                spike = self.active_fault("spike_position") if self.faults else None
                if spike:
                    self.counters["fault_spike_position"] += 1
                    msg = M.MAVLink_local_position_ned_message(
                        msg.time_boot_ms,
                        msg.x + spike.value[0],
                        msg.y,
                        msg.z,
                        msg.vx,
                        msg.vy,
                        msg.vz,
                    )
            (frame if msg_id in FRAME_MESSAGES else out).append(msg)
        self._earliest_due = (
            min(self._next_due.get(i, 0.0) for i in self._intervals)
            if self._intervals
            else math.inf
        )
        for severity, text in self._statustext:
            out.append(M.MAVLink_statustext_message(severity, text.encode()[:50]))
        self._statustext.clear()
        # The step's frame goes last, LOCAL_POSITION_NED at the very end: it closes the step
        # (the lockstep barrier), so a client pacing on it has seen everything of this step —
        # its attitude, and a heartbeat's mode — before it answers.
        frame.sort(key=lambda m: m.get_msgId() == M.MAVLINK_MSG_ID_LOCAL_POSITION_NED)
        return out + frame

    def restart_clocks(self) -> None:
        """Restart the vehicle's disturbance and onboard clocks and every stream's schedule
        from now (the start of a lockstepped flight)."""
        self.vehicle.restart_clocks()
        now = self.t_s
        self._clock_origin_s = now
        self._next_due = dict.fromkeys(self._intervals, now)
        self._earliest_due = 0.0

    def landed_state(self) -> int:
        """MAV_LANDED_STATE of EXTENDED_SYS_STATE."""
        if self.vehicle.landed:
            return M.MAV_LANDED_STATE_ON_GROUND
        if self.mode.kind == TAKEOFF or self._target_kind == TAKEOFF:
            return M.MAV_LANDED_STATE_TAKEOFF
        if self.mode.kind == LAND or self._target_kind == LAND:
            return M.MAV_LANDED_STATE_LANDING
        return M.MAV_LANDED_STATE_IN_AIR

    def base_mode(self) -> int:
        """HEARTBEAT base_mode: custom mode enabled, the mode's flags, armed."""
        return CUSTOM | self.mode.base_flags | (ARMED if self.armed else 0)

    def global_position(self) -> tuple[int, int, int, int]:
        """lat, lon (degE7), altitude AMSL and above home (mm) of the measured position."""
        pos = self.vehicle.measured.pos_ned
        lat0 = math.radians(self.home.lat_deg)
        lat = self.home.lat_deg + math.degrees(pos[0] / EARTH_RADIUS_M)
        lon = self.home.lon_deg + math.degrees(pos[1] / (EARTH_RADIUS_M * math.cos(lat0)))
        return (
            round(lat * 1e7),
            round(lon * 1e7),
            round((self.home.alt_m - pos[2]) * 1000),
            round(-pos[2] * 1000),
        )


def _whole(value: float) -> int:
    """A command parameter as an integer; NaN (unused, as clients send it) and ±inf are −1."""
    return round(value) if math.isfinite(value) else -1


def _param_name(param_id: str | bytes) -> str:
    if isinstance(param_id, bytes):
        param_id = param_id.decode("ascii", "replace")
    return param_id.rstrip("\x00")
