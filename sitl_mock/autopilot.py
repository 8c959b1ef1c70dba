"""The mock's flight stack: PX4 or ArduCopter, as far as a MAVLink client can tell.

Transport-free: `handle(msg)` takes a decoded MAVLink message and returns the replies,
`step()` advances one plant step, `due()` returns the stream messages due now. The server
(`sitl_mock.server`) moves the bytes. All times are the simulated clock (`time_boot_ms`).

This module is the glue: the shared state (`sitl_mock.stack`) and one microservice per
module, each with its message handlers — `modes` (modes, arming, failsafes), `commands`
(COMMAND_LONG/INT and acks), `parameters` (PARAM_*), `setpoints` (SET_ATTITUDE_TARGET,
SET_POSITION_TARGET_LOCAL_NED), `streams` (intervals, requests, TIMESYNC) and `position_hold`
(the stack's own position loop).
"""

from __future__ import annotations

from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.commands import CommandServer
from sitl_mock.faults import Fault
from sitl_mock.flavours import Flavour, Mode
from sitl_mock.modes import Modes
from sitl_mock.parameters import ParameterServer
from sitl_mock.position_hold import PositionHold
from sitl_mock.setpoints import Setpoints
from sitl_mock.stack import Home, Stack
from sitl_mock.streams import Streams
from smc_offboard.control.state import AttitudeReference
from smc_offboard.sim.scenario import Scenario

Handler = Callable[[mavlink.MAVLink_message], list[mavlink.MAVLink_message]]


class Autopilot(Stack):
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
        super().__init__(
            flavour,
            scenario,
            onboard,
            sysid,
            compid,
            home,
            estimator_ready_s,
            faults,
            fault_repeat_s,
        )
        self.parameters = ParameterServer(self, onboard)
        estimate_steps = max(round(scenario.estimate_period_s / self.vehicle.plant.dt_s), 1)
        self.streams = Streams(self, self, estimate_steps)
        # What the onboard loop flies now: the attitude setpoint and normalized thrust.
        self.applied_setpoint = (AttitudeReference((0.0, 0.0, 0.0)), 0.0)
        # Each microservice acts on this shared state (`Stack`); the modes and the setpoints
        # also steer the position hold.
        self.position_hold = PositionHold(self, scenario, self._target_reached)
        self.setpoints = Setpoints(self, self.position_hold)
        self.modes = Modes(self, self.position_hold, self.setpoints)
        # fpe_trap None: as the flavour's SITL builds do; False: a flight-controller build.
        trap = flavour.fpe_trap if fpe_trap is None else fpe_trap
        self.commands = CommandServer(
            self, trap, {**self.modes.commands, **self.streams.commands}
        )
        self._handlers: dict[str, Handler] = {
            **self.commands.handlers,
            **self.modes.handlers,
            **self.setpoints.handlers,
            **self.parameters.handlers,
            **self.streams.handlers,
            "HEARTBEAT": self._on_heartbeat,
        }

    def _target_reached(self, kind: str) -> None:
        """The position hold reached a TAKEOFF or RTL target (the modes decide what next)."""
        self.modes.target_reached(kind)

    def set_mode(self, mode: Mode, why: str = "") -> None:
        """Enter `mode` and start its behaviour from the current state."""
        self.modes.set_mode(mode, why)

    # --- one plant step ----------------------------------------------------------------------

    def step(self) -> None:
        """Mode logic and failsafes at the onboard rate, then one plant step."""
        vehicle = self.vehicle
        if self.faults:
            self._airframe_faults()
        if vehicle.onboard_due:
            self.modes.failsafes()
            setpoint, thrust_norm = self.modes.command()
        else:
            setpoint, thrust_norm = self.applied_setpoint
        self.applied_setpoint = (setpoint, thrust_norm)
        if self.armed:
            vehicle.step(setpoint, -thrust_norm * vehicle.thrust_max_n)
        else:
            vehicle.step(None, 0.0)
        self.modes.landing_logic()

    def _airframe_faults(self) -> None:
        """The faults that act on the airframe: a gust, a weakened rotor."""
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

    # --- messages in and out -----------------------------------------------------------------

    def handle(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """React to one decoded message; returns the replies (acks, params, requested data)."""
        handler = self._handlers.get(msg.get_type())
        if handler is None:
            self.counters["ignored_messages"] += 1
            return []
        return handler(msg)

    def _on_heartbeat(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        self.counters["peer_heartbeats"] += 1
        return []

    def due(self) -> list[mavlink.MAVLink_message]:
        """Stream messages whose interval has come round, and any STATUSTEXTs."""
        return self.streams.due()

    def restart_clocks(self) -> None:
        """Restart the vehicle's disturbance and onboard clocks and every stream's schedule
        from now (the start of a lockstepped flight)."""
        self.vehicle.restart_clocks()
        self.restart_flight_clock()
        self.streams.restart()

    def landed_state(self) -> int:
        """MAV_LANDED_STATE of EXTENDED_SYS_STATE."""
        return self.modes.landed_state()
