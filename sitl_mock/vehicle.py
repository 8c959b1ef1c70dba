"""The mock's airframe: the plant, the ground, the sensors and the onboard attitude loop.

One `step()` is one plant step (2 ms). Every `steps_per_tick` steps (SPEC §6: 250 Hz) the
attitude controller (the SMC's inner loop, a PX4-style PID or the SE(3) attitude law) first
turns the current attitude setpoint and τ1 into rotor forces; the plant then advances under
the scenario's disturbances. The ground is the plane z = 0 (NED, home): a vehicle pressing on
it rests there, level, at its heading.
"""

from __future__ import annotations

import math

from smc_offboard.control.loops import InnerLoop
from smc_offboard.control.state import AttitudeReference, VehicleState
from smc_offboard.controllers import onboard_loop, onboard_loops
from smc_offboard.frames import quat_to_euler
from smc_offboard.sim.disturbances import DisturbanceSource
from smc_offboard.sim.plant import Plant, PlantState
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.sensors import measure, settling_error

_ZERO3 = (0.0, 0.0, 0.0)
_OFF = (0.0, 0.0, 0.0, 0.0)


class SimVehicle:
    """The simulated quadrotor with its onboard loop, on the ground at home when created."""

    def __init__(self, scenario: Scenario, onboard: str = "smc", seed: int | None = None) -> None:
        if onboard not in onboard_loops():
            raise ValueError(f"onboard controller must be one of {onboard_loops()}")
        rates = scenario.rates
        self.plant = Plant(scenario.plant.resolved(), rates.plant_dt_s, scenario.plant.thrust_scale)
        self.model = scenario.vehicle
        self.steps_per_tick = max(round(1.0 / (rates.inner_hz * rates.plant_dt_s)), 1)
        self.tick_s = self.steps_per_tick * rates.plant_dt_s
        self.onboard_kind = onboard
        # sta (also smc): the paper's super-twisting loop; pid: PX4's attitude and rate
        # controllers; atc: ArduCopter's AC_AttitudeControl; se3, or a registered controller's
        # name: that controller's own inner loop (smc_offboard.controllers.onboard_loop).
        self.onboard: InnerLoop = onboard_loop(onboard, scenario, self.model)
        self.disturbances = DisturbanceSource(
            scenario.disturbances, scenario.seed if seed is None else seed, rates.plant_dt_s
        )
        self.settling = settling_error(scenario.disturbances.noise)
        self.state = PlantState(_ZERO3, _ZERO3, (1.0, 0.0, 0.0, 0.0), _ZERO3, _OFF)
        self.step_index = 0
        self._origin = 0
        self.landed = True
        self.forces_cmd = _OFF
        self._noise: list[float] = [0.0] * 12
        self._euler: tuple[float, float, float] | None = None
        self._measured: VehicleState | None = None
        # Injected faults (sitl_mock.faults): an external force, and each rotor's thrust gain.
        self.gust_ned: tuple[float, float, float] | None = None
        self.rotor_gain: tuple[float, float, float, float] | None = None

    def retune(self, gains) -> None:
        """Fly the onboard loop with new gains from now (a parameter set over MAVLink); its
        state (integrals, filters, targets) carries on."""
        self.onboard.set_gains(gains)

    @property
    def measured(self) -> VehicleState:
        """What the sensors report now (true state plus this step's noise and the estimate's
        settling error), computed once per step when first asked for."""
        if self._measured is None:
            self._measured = measure(self.state, self._noise, self._euler)
        return self._measured

    @property
    def t_s(self) -> float:
        """Simulated time since boot."""
        return self.step_index * self.plant.dt_s

    @property
    def thrust_max_n(self) -> float:
        """T_max of the onboard model: the full-scale of normalized thrust (SPEC §6)."""
        return self.model.thrust_max_n

    def restart_clocks(self) -> None:
        """Restart noise, external forces and the onboard loop's phase here and now, so what
        follows depends only on the steps from this point (lockstep determinism)."""
        self._origin = self.step_index
        self.disturbances.restart()
        if self.settling is not None:
            self.settling.restart()

    @property
    def origin_step(self) -> int:
        """The step the clocks last restarted at (the onboard and estimator phases count
        from it)."""
        return self._origin

    @property
    def onboard_due(self) -> bool:
        """True when the next `step()` runs the onboard loop (every `steps_per_tick` steps)."""
        return (self.step_index - self._origin) % self.steps_per_tick == 0

    def step(self, setpoint: AttitudeReference | None, thrust_n: float) -> None:
        """One plant step; the onboard loop runs first when due. `setpoint` None stops the
        rotors."""
        if self.onboard_due:
            onboard = self.onboard
            meas = self.measured
            if setpoint is None:
                self.forces_cmd = _OFF
                onboard.reset()
            elif self.landed and -thrust_n < self.plant.vehicle.weight_n:
                # Resting on the ground: the rotors idle evenly and the attitude loop, with
                # nothing to act on, is held reset (as autopilots do while landed).
                idle = max(-thrust_n, 0.0) / 4.0
                self.forces_cmd = (idle, idle, idle, idle)
                onboard.reset()
            elif onboard.update(meas.euler, meas.rates_frd, setpoint, thrust_n, self.tick_s):
                self.forces_cmd = onboard.forces
        noise, wrench = self.disturbances.at(self.step_index - self._origin)
        force = (wrench[0], wrench[1], wrench[2])
        forces_cmd = self.forces_cmd
        if self.gust_ned is not None:
            force = (
                force[0] + self.gust_ned[0],
                force[1] + self.gust_ned[1],
                force[2] + self.gust_ned[2],
            )
        if self.rotor_gain is not None:
            forces_cmd = tuple([f * g for f, g in zip(forces_cmd, self.rotor_gain)])
        before = self.state
        state = self.plant.step(before, forces_cmd, force, (wrench[3], wrench[4], wrench[5]))
        self.step_index += 1
        self.state = state = self._ground(state, before)
        self._measured = None
        if self.settling is None:
            self._noise, self._euler = noise, None
        else:
            # Stepped with the plant, whoever reads `measured` and when: lockstep repeats.
            self._euler = quat_to_euler(state.q_wxyz)
            self._noise = self.settling.add(noise, self.t_s, self._euler[2], state.vel_ned)

    def _ground(self, state: PlantState, before: PlantState) -> PlantState:
        pos, vel = state.pos_ned, state.vel_ned
        if pos[2] < 0.0 or vel[2] < 0.0:
            self.landed = False
            return state
        if self.landed:
            # Resting on the ground: friction stops it sliding or turning.
            return PlantState(before.pos_ned, _ZERO3, before.q_wxyz, _ZERO3, state.rotor_forces)
        self.landed = True
        yaw = quat_to_euler(state.q_wxyz)[2]
        return PlantState(
            (pos[0], pos[1], 0.0),
            _ZERO3,
            (math.cos(0.5 * yaw), 0.0, 0.0, math.sin(0.5 * yaw)),
            _ZERO3,
            state.rotor_forces,
        )
