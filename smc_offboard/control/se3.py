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

from smc_offboard.control.cascade import normalized_thrust
from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.frames import Vec3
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


def rotation(euler: Vec3) -> tuple[Num, ...]:
    """R (body → NED) of ZYX Euler angles, row-major R11 … R33 (SPEC §1), elementwise."""
    cr, sr = cos(euler[0]), sin(euler[0])
    cp, sp = cos(euler[1]), sin(euler[1])
    cy, sy = cos(euler[2]), sin(euler[2])
    return (
        cp * cy,
        sr * sp * cy - cr * sy,
        cr * sp * cy + sr * sy,
        cp * sy,
        sr * sp * sy + cr * cy,
        cr * sp * sy - sr * cy,
        -sp,
        sr * cp,
        cr * cp,
    )


class Se3PositionController:
    """State → attitude setpoint R* and τ1 (N, ≤ 0), like `OffboardController`."""

    __slots__ = (
        "_g",
        "_mass",
        "_thrust_n",
        "gains",
        "integral",
        "saturated",
        "setpoint",
        "thrust_max_n",
    )

    def __init__(self, gains: Se3PositionGains, vehicle: VehicleParams) -> None:
        self.gains = gains
        self._mass, self._g = vehicle.mass_kg, vehicle.gravity_mps2
        self.thrust_max_n = vehicle.thrust_max_n
        self.integral: list[Num] = [0.0, 0.0, 0.0]
        self.saturated: Mask = False
        self._thrust_n: Num = -vehicle.weight_n
        self.setpoint = AttitudeReference((0.0, 0.0, 0.0))

    @property
    def thrust_n(self) -> Num:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        return self._thrust_n

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables here: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)

    def thrust_norm(self, thrust_max_n: float | None = None) -> Num:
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
        ex = [pos[i] - ref.pos_ned[i] for i in range(3)]
        ev = [vel[i] - ref.vel_ned[i] for i in range(3)]
        kx, kv = (g.kx_xy, g.kx_xy, g.kx_z), (g.kv_xy, g.kv_xy, g.kv_z)
        ki = (g.ki_xy, g.ki_xy, g.ki_z)
        acc = [ref.acc_ned[i] - kx[i] * ex[i] - kv[i] * ev[i] - self.integral[i] for i in range(3)]
        # Specific force the rotors must produce, NED (hover: [0, 0, −g]); never downwards.
        fx, fy = acc[0], acc[1]
        fz = minimum(acc[2] - self._g, -1e-3)
        horizontal = hypot(fx, fy)
        max_horizontal = -fz * tan(g.tilt_max_rad)
        tilt_limited = horizontal > max_horizontal
        scale = max_horizontal / maximum(maximum(horizontal, max_horizontal), 1e-12)
        fx, fy = fx * scale, fy * scale
        norm = sqrt(fx * fx + fy * fy + fz * fz)
        b3x, b3y, b3z = -fx / norm, -fy / norm, -fz / norm
        r = rotation(state.euler)
        thrust = -self._mass * (fx * r[2] + fy * r[5] + fz * r[8])
        lo, hi = g.thrust_min * self.thrust_max_n, g.thrust_max * self.thrust_max_n
        thrust_limited = (thrust < lo) | (thrust > hi)
        thrust = clip(thrust, lo, hi)
        saturated = tilt_limited | thrust_limited
        self.saturated = saturated
        limit = g.integral_limit
        self.integral = [
            where(
                saturated,
                self.integral[i],
                clip(self.integral[i] + ki[i] * ex[i] * dt, -limit, limit),
            )
            for i in range(3)
        ]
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

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover: integral cleared, hover thrust at the measured tilt."""
        self.integral = [0.0, 0.0, 0.0]
        self.saturated = False
        tilt = maximum(cos(state.euler[0]) * cos(state.euler[1]), 0.1)
        self._thrust_n = -self._mass * self._g / tilt
        self.setpoint = AttitudeReference((state.euler[0], state.euler[1], state.euler[2]))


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
        r, d = rotation(euler), rotation(sp)
        # E = R*ᵀ R, e_R = ½ (E − Eᵀ)^∨ = ½ (E32 − E23, E13 − E31, E21 − E12).
        e = [
            d[i] * r[j] + d[i + 3] * r[j + 3] + d[i + 6] * r[j + 6]
            for i in range(3)
            for j in range(3)
        ]
        err = (0.5 * (e[7] - e[5]), 0.5 * (e[2] - e[6]), 0.5 * (e[3] - e[1]))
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
