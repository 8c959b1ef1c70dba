"""What the controller sees of the plant: its state as a `VehicleState`, plus noise."""

from __future__ import annotations

from smc_offboard.control.state import VehicleState
from smc_offboard.frames import Vec3, quat_to_euler
from smc_offboard.sim.plant import PlantState


def measure(state: PlantState, n: list[float], euler: Vec3 | None = None) -> VehicleState:
    """What the controller sees: the true state plus measurement noise `n` (12 values).

    `euler` is `quat_to_euler(state.q_wxyz)` when the caller has it already."""
    pos, vel, rates = state.pos_ned, state.vel_ned, state.rates_frd
    roll, pitch, yaw = quat_to_euler(state.q_wxyz) if euler is None else euler
    return VehicleState(
        (pos[0] + n[0], pos[1] + n[1], pos[2] + n[2]),
        (vel[0] + n[3], vel[1] + n[4], vel[2] + n[5]),
        (roll + n[6], pitch + n[7], yaw + n[8]),
        (rates[0] + n[9], rates[1] + n[10], rates[2] + n[11]),
    )
