"""The geometric tracking controller on SE(3) (Lee, Leok, McClamroch 2010), the third baseline.

Position: the force the rotors must produce, `F = m (ẍ* − kx e_x − kv e_v − ki ∫e_x − g e3)`
(NED, e3 down; `ki` 0 is Lee 2010 exactly, the integral is Goodarzi et al.'s addition), gives
the body z axis `b3* = −F / |F|` and the thrust `T = −F · b3` (its projection on the measured
body z); `b1*` comes from the reference yaw through `b2* = b3* × b1c / |b3* × b1c|`. The outer
loop sends `R* = [b1* b2* b3*]` as Euler angles and `τ1 = −T`, on `OffboardController`'s
interface (SPEC §6), with the tilt and thrust bounds every offboard loop keeps.

Attitude: `M = J (−kR e_R − kΩ e_Ω) + Ω × J Ω` with `e_R = ½ (R*ᵀ R − Rᵀ R*)^∨` and `e_Ω = Ω`
(no body-rate feed-forward crosses the offboard link, SPEC §8), then the mixer. Gains are in
acceleration units, as RotorPy's `SE3Control` writes them (its Crazyflie defaults are the
defaults here), so they carry over to any vehicle mass and inertia. Pure: no I/O, no clocks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.control.thrust_vector import (
    ThrustVectorLaw,
    clip_thrust,
    frozen_integral,
    tilt_limited_force,
)
from smc_offboard.frames import Vec3, euler_to_matrix
from smc_offboard.params import param
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import (
    Mask,
    Num,
    any_true,
    asin,
    atan2,
    clip,
    cos,
    isfinite,
    sin,
    sqrt,
)


@dataclass(frozen=True)
class Se3PositionGains:
    """The position part (RotorPy SE3Control's kp_pos, kd_pos) and the bounds it flies within."""

    kx_xy: float = param(6.5, "1/s^2", "position gain kx, X and Y", lo=0.0)
    kx_z: float = param(15.0, "1/s^2", "position gain kx, Z", lo=0.0)
    kv_xy: float = param(4.0, "1/s", "velocity gain kv, X and Y", lo=0.0)
    kv_z: float = param(9.0, "1/s", "velocity gain kv, Z", lo=0.0)
    ki_xy: float = param(0.0, "1/s^3", "position integral gain, X and Y; 0: Lee 2010", lo=0.0)
    ki_z: float = param(0.0, "1/s^3", "position integral gain, Z; 0: Lee 2010", lo=0.0)
    integral_limit: float = param(2.0, "m/s^2", "anti-windup: |ki ∫e| ≤ limit", lo=0.0)
    tilt_max_rad: float = param(math.radians(35.0), "rad", "tilt bound of b3*", lo=0.0, hi=1.5)
    thrust_min: float = param(0.12, "1", "thrust floor, fraction of T_max", lo=0.0, hi=1.0)
    thrust_max: float = param(1.0, "1", "thrust ceiling, fraction of T_max", lo=0.0, hi=1.0)


@dataclass(frozen=True)
class Se3AttitudeGains:
    """The attitude part (RotorPy SE3Control's kp_att, kd_att), per axis."""

    kr: tuple[float, float, float] = param((544.0, 544.0, 544.0), "1/s^2", "kR on e_R", lo=0.0)
    kw: tuple[float, float, float] = param((46.64, 46.64, 46.64), "1/s", "kΩ on e_Ω", lo=0.0)


@dataclass(frozen=True)
class Se3Params:
    """The whole geometric baseline: position and attitude."""

    position: Se3PositionGains = param(Se3PositionGains(), "", "position loop gains")
    attitude: Se3AttitudeGains = param(Se3AttitudeGains(), "", "attitude loop gains")


class Se3PositionController(ThrustVectorLaw):
    """State → attitude setpoint R* and τ1 (N, ≤ 0), like `OffboardController`."""

    __slots__ = ("gains",)

    def __init__(self, gains: Se3PositionGains, vehicle: VehicleParams) -> None:
        super().__init__(vehicle)
        self.gains = gains

    def update(self, state: VehicleState, ref: PositionReference, dt: float) -> Mask:
        """Compute `setpoint` and `thrust_n`; False (outputs untouched) on refused input (a mask
        on a batch, as in `PositionLaw.update`)."""
        ok = state.is_finite() & isfinite(dt) & (dt >= 0.0)
        if not any_true(ok):
            return ok
        g = self.gains
        pos, vel = state.pos_ned, state.vel_ned
        ex = [pos[i] - ref.pos_ned[i] for i in range(3)]
        ev = [vel[i] - ref.vel_ned[i] for i in range(3)]
        kx, kv = (g.kx_xy, g.kx_xy, g.kx_z), (g.kv_xy, g.kv_xy, g.kv_z)
        ki = (g.ki_xy, g.ki_xy, g.ki_z)
        acc = [ref.acc_ned[i] - kx[i] * ex[i] - kv[i] * ev[i] - self.integral[i] for i in range(3)]
        fx, fy, fz, tilt_limited = tilt_limited_force(acc, self._g, g.tilt_max_rad)
        norm = sqrt(fx * fx + fy * fy + fz * fz)
        b3x, b3y, b3z = -fx / norm, -fy / norm, -fz / norm
        r = euler_to_matrix(*state.euler)
        thrust, thrust_limited = clip_thrust(
            -self._mass * (fx * r[0][2] + fy * r[1][2] + fz * r[2][2]),
            g.thrust_min * self.thrust_max_n,
            g.thrust_max * self.thrust_max_n,
        )
        saturated = tilt_limited | thrust_limited
        self.saturated = saturated
        steps = [ki[i] * ex[i] * dt for i in range(3)]
        self.integral = frozen_integral(self.integral, steps, saturated, g.integral_limit)
        # b2* = b3* × b1c / |…|, b1c = [cψ*, sψ*, 0]; b1* = b2* × b3*.
        cy, sy = cos(ref.yaw), sin(ref.yaw)
        c2x, c2y, c2z = -b3z * sy, b3z * cy, b3x * sy - b3y * cy
        n2 = sqrt(c2x * c2x + c2y * c2y + c2z * c2z)
        b2x, b2y, b2z = c2x / n2, c2y / n2, c2z / n2
        b1x = b2y * b3z - b2z * b3y
        b1y = b2z * b3x - b2x * b3z
        b1z = b2x * b3y - b2y * b3x
        roll = atan2(b2z, b3z)
        pitch = asin(clip(-b1z, -1.0, 1.0))
        yaw = atan2(b1y, b1x)
        self.setpoint = AttitudeReference((roll, pitch, yaw))
        self._thrust_n = -thrust
        return ok


class Se3AttitudeController:
    """(R*, τ1) → rotor forces, on `OnboardController`'s interface."""

    __slots__ = ("_j", "forces", "gains", "mixer")

    def __init__(self, gains: Se3AttitudeGains, vehicle: VehicleParams) -> None:
        self.gains = gains
        self.mixer = Mixer(vehicle)
        self._j = (vehicle.jx, vehicle.jy, vehicle.jz)
        hover = vehicle.weight_n / 4.0
        self.forces: Forces = (hover, hover, hover, hover)

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables here: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)

    def update(
        self, euler: Vec3, rates_frd: Vec3, setpoint: AttitudeReference, thrust_n: Num, dt: float
    ) -> Mask:
        """Compute `forces`; False (forces untouched) on non-finite input, dt ≤ 0 or upward
        thrust (a mask on a batch, as in `PositionLaw.update`)."""
        sp = setpoint.euler
        check = euler[0] + euler[1] + euler[2] + rates_frd[0] + rates_frd[1] + rates_frd[2]
        check = check + sp[0] + sp[1] + sp[2] + thrust_n + dt
        ok = isfinite(check) & (dt > 0.0) & (thrust_n <= 0.0)
        if not any_true(ok):
            return ok
        (r0, r1, r2), (d0, d1, d2) = euler_to_matrix(*euler), euler_to_matrix(*sp)
        # e_R = ½ (E − Eᵀ)^∨ = ½ (E32 − E23, E13 − E31, E21 − E12), Eᵢⱼ = Σₖ R*ₖᵢ Rₖⱼ.
        e21 = d0[2] * r0[1] + d1[2] * r1[1] + d2[2] * r2[1]
        e12 = d0[1] * r0[2] + d1[1] * r1[2] + d2[1] * r2[2]
        e02 = d0[0] * r0[2] + d1[0] * r1[2] + d2[0] * r2[2]
        e20 = d0[2] * r0[0] + d1[2] * r1[0] + d2[2] * r2[0]
        e10 = d0[1] * r0[0] + d1[1] * r1[0] + d2[1] * r2[0]
        e01 = d0[0] * r0[1] + d1[0] * r1[1] + d2[0] * r2[1]
        err = (0.5 * (e21 - e12), 0.5 * (e02 - e20), 0.5 * (e10 - e01))
        g, j = self.gains, self._j
        p, q, w = rates_frd
        gyro = (
            q * j[2] * w - w * j[1] * q,
            w * j[0] * p - p * j[2] * w,
            p * j[1] * q - q * j[0] * p,
        )
        torque = [j[i] * (-g.kr[i] * err[i] - g.kw[i] * rates_frd[i]) + gyro[i] for i in range(3)]
        self.forces = self.mixer.forces((thrust_n, torque[0], torque[1], torque[2]))
        return ok

    def reset(self) -> None:
        """Nothing to clear: the attitude law has no memory."""
