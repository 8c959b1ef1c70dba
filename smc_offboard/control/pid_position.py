"""A PX4-style position cascade, the baseline the SMC is compared with (PX4 mc_pos_control).

Position P → velocity setpoint (+ feed-forward, limited) → velocity PID with anti-windup →
acceleration setpoint (+ feed-forward) → thrust vector → attitude setpoint (φ*, θ*, ψ*) and
collective thrust τ1, on `OffboardController`'s interface. Default gains are PX4's
(MPC_XY_P, MPC_XY_VEL_P_ACC/I_ACC/D_ACC, MPC_Z_P, MPC_Z_VEL_*_ACC, MPC_TILTMAX_AIR,
MPC_THR_MIN/MAX), which are in acceleration units, so they carry over to any vehicle mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard.control.pid_attitude import PidAttitudeGains
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.control.thrust_vector import (
    ThrustVectorLaw,
    clip_thrust,
    frozen_integral,
    tilt_limited_force,
)
from smc_offboard.params import param
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import (
    Mask,
    any_true,
    asin,
    atan2,
    clip,
    cos,
    hypot,
    isfinite,
    maximum,
    sin,
    sqrt,
)


@dataclass(frozen=True)
class PidPositionGains:
    """PX4 defaults (mc_pos_control)."""

    xy_p: float = param(0.95, "1/s", "MPC_XY_P: position → velocity", lo=0.0)
    z_p: float = param(1.0, "1/s", "MPC_Z_P", lo=0.0)
    xy_vel_p: float = param(1.8, "1/s", "MPC_XY_VEL_P_ACC", lo=0.0)
    xy_vel_i: float = param(0.4, "1/s^2", "MPC_XY_VEL_I_ACC", lo=0.0)
    xy_vel_d: float = param(0.2, "1", "MPC_XY_VEL_D_ACC", lo=0.0)
    z_vel_p: float = param(4.0, "1/s", "MPC_Z_VEL_P_ACC", lo=0.0)
    z_vel_i: float = param(2.0, "1/s^2", "MPC_Z_VEL_I_ACC", lo=0.0)
    z_vel_d: float = param(0.0, "1", "MPC_Z_VEL_D_ACC", lo=0.0)
    xy_vel_max: float = param(12.0, "m/s", "MPC_XY_VEL_MAX", lo=0.0)
    z_vel_max_up: float = param(3.0, "m/s", "MPC_Z_VEL_MAX_UP", lo=0.0)
    z_vel_max_down: float = param(1.0, "m/s", "MPC_Z_VEL_MAX_DN", lo=0.0)
    tilt_max_rad: float = param(math.radians(45.0), "rad", "MPC_TILTMAX_AIR", lo=0.0, hi=1.5)
    thrust_min: float = param(0.12, "1", "MPC_THR_MIN, fraction of T_max", lo=0.0, hi=1.0)
    thrust_max: float = param(1.0, "1", "MPC_THR_MAX, fraction of T_max", lo=0.0, hi=1.0)
    integral_limit: float = param(
        2.0, "m/s^2", "velocity integrator saturation (anti-windup)", lo=0.0
    )


@dataclass(frozen=True)
class PidParams:
    """The whole PX4-style baseline: position and attitude cascades."""

    position: PidPositionGains = param(PidPositionGains(), "", "mc_pos_control gains")
    attitude: PidAttitudeGains = param(PidAttitudeGains(), "", "mc_att/rate_control gains")


class PidPositionController(ThrustVectorLaw):
    """State → attitude setpoint and τ1 (N, ≤ 0), like `OffboardController`."""

    __slots__ = ("_prev_vel_err", "gains")

    def __init__(self, gains: PidPositionGains, vehicle: VehicleParams) -> None:
        super().__init__(vehicle)
        self.gains = gains
        self._prev_vel_err: tuple[float, float, float] | None = None

    def update(self, state: VehicleState, ref: PositionReference, dt: float) -> Mask:
        """Compute `setpoint` and `thrust_n`; False (outputs untouched) on refused input (a mask
        on a batch, as in `PositionLaw.update`)."""
        ok = state.is_finite() & isfinite(dt) & (dt >= 0.0)
        if not any_true(ok):
            return ok
        g = self.gains
        pos, vel = state.pos_ned, state.vel_ned
        vel_sp_x = ref.vel_ned[0] + g.xy_p * (ref.pos_ned[0] - pos[0])
        vel_sp_y = ref.vel_ned[1] + g.xy_p * (ref.pos_ned[1] - pos[1])
        vel_sp_z = ref.vel_ned[2] + g.z_p * (ref.pos_ned[2] - pos[2])
        speed = hypot(vel_sp_x, vel_sp_y)
        # ×1 exactly below the limit, so the limit costs nothing where it does not act.
        vel_scale = g.xy_vel_max / maximum(maximum(speed, g.xy_vel_max), 1e-12)
        vel_sp_x, vel_sp_y = vel_sp_x * vel_scale, vel_sp_y * vel_scale
        vel_sp_z = clip(vel_sp_z, -g.z_vel_max_up, g.z_vel_max_down)
        err = (vel_sp_x - vel[0], vel_sp_y - vel[1], vel_sp_z - vel[2])
        prev = self._prev_vel_err or err
        kp = (g.xy_vel_p, g.xy_vel_p, g.z_vel_p)
        ki = (g.xy_vel_i, g.xy_vel_i, g.z_vel_i)
        kd = (g.xy_vel_d, g.xy_vel_d, g.z_vel_d)
        d_err = [(e - p) / dt if dt > 0.0 else 0.0 * e for e, p in zip(err, prev)]
        acc = [
            ref.acc_ned[i] + kp[i] * err[i] + self.integral[i] + kd[i] * d_err[i] for i in range(3)
        ]
        fx, fy, fz, tilt_limited = tilt_limited_force(acc, self._g, g.tilt_max_rad)
        magnitude = sqrt(fx * fx + fy * fy + fz * fz)
        thrust, thrust_limited = clip_thrust(
            self._mass * magnitude,
            g.thrust_min * self.thrust_max_n,
            g.thrust_max * self.thrust_max_n,
        )
        saturated = tilt_limited | thrust_limited
        self.saturated = saturated
        steps = [ki[i] * err[i] * dt for i in range(3)]
        self.integral = frozen_integral(self.integral, steps, saturated, g.integral_limit)
        self._prev_vel_err = err
        # Body z (down) along −f; in the heading frame it is [sθ cφ, −sφ, cθ cφ].
        bx, by, bz = -fx / magnitude, -fy / magnitude, -fz / magnitude
        cy, sy = cos(ref.yaw), sin(ref.yaw)
        hx, hy = cy * bx + sy * by, -sy * bx + cy * by
        roll = asin(clip(-hy, -1.0, 1.0))
        pitch = atan2(hx, bz)
        self.setpoint = AttitudeReference((roll, pitch, ref.yaw))
        self._thrust_n = -thrust
        return ok

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover: integrators and the derivative's memory cleared, hover thrust at
        the measured tilt."""
        super().reset(state)
        self._prev_vel_err = None
