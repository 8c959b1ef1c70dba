"""Link-latency compensation: the measured state carried forward to when a setpoint made from it
takes effect (a telemetry frame is old when it arrives, and the answer is old when it lands).

Over the horizon the vehicle accelerates under gravity and the commanded collective thrust along
its current body z axis (SPEC §1, eq. 1 without drag and disturbances); attitude is carried by
the measured body rates. A sliding-mode outer loop switches on the sign of its surface, so a few
tens of milliseconds of uncompensated delay turn into a limit cycle.
"""

from __future__ import annotations

import math

from smc_offboard.control.state import VehicleState
from smc_offboard.frames import body_rates_to_euler_rates, wrap_pi


def predict(
    state: VehicleState, thrust_n: float, mass_kg: float, gravity: float, horizon_s: float
) -> VehicleState:
    """`state` advanced by `horizon_s` under thrust τ1 = `thrust_n` (N, ≤ 0, along body z)."""
    if horizon_s <= 0.0:
        return state
    h = horizon_s
    roll, pitch, yaw = state.euler
    # Third column of R (body z in NED) scaled by τ1 / m, plus gravity (NED, down positive).
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    k = thrust_n / mass_kg
    acc = (
        k * (cy * sp * cr + sy * sr),
        k * (sy * sp * cr - cy * sr),
        k * (cp * cr) + gravity,
    )
    (x, y, z), (vx, vy, vz) = state.pos_ned, state.vel_ned
    half = 0.5 * h * h
    pos = (x + vx * h + acc[0] * half, y + vy * h + acc[1] * half, z + vz * h + acc[2] * half)
    vel = (vx + acc[0] * h, vy + acc[1] * h, vz + acc[2] * h)
    droll, dpitch, dyaw = body_rates_to_euler_rates(roll, pitch, state.rates_frd)
    euler = (roll + droll * h, pitch + dpitch * h, wrap_pi(yaw + dyaw * h))
    return VehicleState(pos, vel, euler, state.rates_frd)
