"""The stack's own position controller: hold, takeoff, land and RTL targets, position targets
from a client, and ArduCopter's climb-rate reading of the thrust.

PX4's mc_pos_control at its defaults on a PX4 SITL scenario (`onboard: pid`), else the SMC
outer loop. Its output is the attitude setpoint and normalized thrust the onboard loop flies.
"""

from __future__ import annotations

from collections.abc import Callable

from sitl_mock.flavours import HOLD, LAND, RTL, TAKEOFF
from sitl_mock.stack import Stack
from smc_offboard.control.loops import OuterLoop
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.controllers import controller
from smc_offboard.sim.scenario import Scenario

_ZERO3 = (0.0, 0.0, 0.0)


class PositionHold:
    """Flies toward the current target (`start`) at bounded speed; `on_reached(kind)` is called
    when a TAKEOFF or RTL target is reached."""

    def __init__(self, stack: Stack, scenario: Scenario, on_reached: Callable[[str], None]) -> None:
        self.stack = stack
        self.on_reached = on_reached
        vehicle = stack.vehicle
        px4_loops = scenario.onboard == "pid" and stack.flavour.name == "px4"
        spec = controller("pid" if px4_loops else "smc")
        # (On ArduCopter it is the SMC's, whose altitude law `climb_rate_thrust` flies.)
        self.controller: OuterLoop = spec.outer(spec.gains_of(scenario), vehicle.model)
        self.target: PositionReference | None = None
        self.target_kind = ""
        # The reference that moves toward the target (bounded speed), NED m.
        self.ref_pos: list[float] = []
        # ArduCopter's altitude law's target while it reads thrust as a climb rate, NED m.
        self.climb_target_z: float | None = None

    def start(self, pos, yaw: float, kind: str) -> None:
        """Fly to `pos` at heading `yaw` as a `kind` target, from the measured state."""
        measured = self.stack.vehicle.measured
        self.target = PositionReference(tuple(pos), _ZERO3, _ZERO3, yaw, 0.0, 0.0)
        self.target_kind = kind
        self.ref_pos = list(measured.pos_ned)
        self.controller.reset(measured)

    def control(
        self, meas: VehicleState, target: PositionReference
    ) -> tuple[AttitudeReference, float]:
        """The stack's own position controller on a position target. ArduCopter's GUIDED stays
        on the ground until a takeoff (ModeGuided::pos_control_run: landed → ground idle)."""
        stack = self.stack
        if stack.vehicle.landed and stack.flavour.name == "ardupilot":
            if self.target_kind != TAKEOFF:
                return AttitudeReference((0.0, 0.0, meas.euler[2])), 0.0
            return self.hold(meas)
        if not self.controller.update(meas, target, stack.vehicle.tick_s):
            return AttitudeReference((0.0, 0.0, target.yaw)), 0.5
        return self.controller.setpoint, self.controller.thrust_norm()

    def climb_rate_thrust(self, thrust_norm: float, meas: VehicleState) -> float:
        """ArduCopter without GUID_OPTIONS bit 3: thrust 0.5 holds altitude, 1 climbs at
        WPNAV_SPEED_UP, 0 descends at WPNAV_SPEED_DN; an altitude law flies that rate."""
        stack = self.stack
        up = stack.param("WPNAV_SPEED_UP") / 100.0
        down = stack.param("WPNAV_SPEED_DN") / 100.0
        demand = (thrust_norm - 0.5) * 2.0
        climb = demand * (up if demand >= 0.0 else down)
        dt = stack.vehicle.tick_s
        z = self.climb_target_z if self.climb_target_z is not None else meas.pos_ned[2]
        z -= climb * dt
        self.climb_target_z = z
        ref = PositionReference((0.0, 0.0, z), (0.0, 0.0, -climb), _ZERO3, 0.0, 0.0, 0.0)
        altitude = self.controller.altitude
        if not altitude.update(meas, ref, dt):
            return 0.5
        return min(max(-altitude.thrust_n / stack.vehicle.thrust_max_n, 0.0), 1.0)

    def hold(self, meas: VehicleState) -> tuple[AttitudeReference, float]:
        """The built-in modes: the outer loop flies toward the mode's target at bounded speed
        (takeoff climbs, land descends until touchdown)."""
        target = self.target
        if target is None:
            self.start(meas.pos_ned, meas.euler[2], HOLD)
            target = self.target
        dt = self.stack.vehicle.tick_s
        kind = self.target_kind
        ref_pos = self.ref_pos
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
                self.on_reached(kind)
        ref = PositionReference(tuple(ref_pos), vel, _ZERO3, target.yaw, 0.0, 0.0)
        if not self.controller.update(meas, ref, dt):
            return AttitudeReference((0.0, 0.0, target.yaw)), 0.5
        return self.controller.setpoint, self.controller.thrust_norm()

    def _land_speed(self) -> float:
        if self.stack.flavour.name == "px4":
            return self.stack.param("MPC_LAND_SPEED")
        return self.stack.param("LAND_SPEED") / 100.0

    def _climb_speed(self) -> float:
        if self.stack.flavour.name == "px4":
            return self.stack.param("MPC_TKO_SPEED")
        return self.stack.param("WPNAV_SPEED_UP") / 100.0
