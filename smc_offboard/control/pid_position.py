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

from smc_offboard.control.cascade import normalized_thrust
from smc_offboard.control.pid_attitude import PidAttitudeGains
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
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
    minimum,
    sin,
    sqrt,
    tan,
    where,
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


class PidPositionController:
    """State → attitude setpoint and τ1 (N, ≤ 0), like `OffboardController`."""

    __slots__ = (
        "_g",
        "_mass",
        "_prev_vel_err",
        "_thrust_max_n",
        "_thrust_n",
        "gains",
        "integral",
        "saturated",
        "setpoint",
        "thrust_max_n",
    )

    def __init__(self, gains: PidPositionGains, vehicle: VehicleParams) -> None:
        self.gains = gains
        self._mass, self._g = vehicle.mass_kg, vehicle.gravity_mps2
        self.thrust_max_n = vehicle.thrust_max_n
        self.integral = [0.0, 0.0, 0.0]
        self.saturated = False
        self._prev_vel_err: tuple[float, float, float] | None = None
        self._thrust_n = -vehicle.weight_n
        self.setpoint = AttitudeReference((0.0, 0.0, 0.0))

    @property
    def thrust_n(self) -> float:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        return self._thrust_n

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables in a PID: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)

    def thrust_norm(self, thrust_max_n: float | None = None) -> float:
        """Thrust on the wire, clip(−τ1 / T_max, 0, 1) (SPEC §6)."""
        return normalized_thrust(self._thrust_n, thrust_max_n or self.thrust_max_n)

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
        # Specific force the rotors must produce, NED: f = a − g e3 (hover: [0, 0, −g]).
        fx, fy = acc[0], acc[1]
        fz = minimum(acc[2] - self._g, -1e-3)  # never ask for thrust pointing down
        horizontal = hypot(fx, fy)
        max_horizontal = -fz * tan(g.tilt_max_rad)
        tilt_limited = horizontal > max_horizontal
        tilt_scale = max_horizontal / maximum(maximum(horizontal, max_horizontal), 1e-12)
        fx, fy = fx * tilt_scale, fy * tilt_scale
        magnitude = sqrt(fx * fx + fy * fy + fz * fz)
        thrust = self._mass * magnitude
        lo, hi = g.thrust_min * self.thrust_max_n, g.thrust_max * self.thrust_max_n
        thrust_limited = (thrust < lo) | (thrust > hi)
        thrust = clip(thrust, lo, hi)
        # Anti-windup: integrate only while the command is not saturated (PX4's ARW).
        saturated = tilt_limited | thrust_limited
        self.saturated = saturated
        limit = g.integral_limit
        self.integral = [
            where(
                saturated,
                self.integral[i],
                clip(self.integral[i] + ki[i] * err[i] * dt, -limit, limit),
            )
            for i in range(3)
        ]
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
        """Bumpless handover: integrators cleared, hover thrust at the measured tilt."""
        self.integral = [0.0, 0.0, 0.0]
        self._prev_vel_err = None
        self.saturated = False
        tilt = maximum(cos(state.euler[0]) * cos(state.euler[1]), 0.1)
        self._thrust_n = -self._mass * self._g / tilt
        self.setpoint = AttitudeReference((state.euler[0], state.euler[1], state.euler[2]))
