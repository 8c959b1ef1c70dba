"""Outer position law: X, Y exponential reaching law → φ*, θ* (paper eq. 5–6, 14, 17; SPEC §5)."""

from __future__ import annotations

from smc_offboard.control.gains import CascadeGains, Limits
from smc_offboard.control.reaching import reaching_law
from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.control.surface import ErrorIntegral, surface
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, Num, any_true, asin, clip, cos, isfinite, sin, where


class PositionLaw:
    """Maps the horizontal tracking error to the attitude setpoint (roll_sp, pitch_sp).

    `[ẍ, ÿ]_cmd = [ẍ, ÿ]* − Kp ė + v`, `[u1a, u1b] = (m / τ̂1) M(ψ) [ẍ, ÿ]_cmd`,
    `φ* = asin(u1b)`, `θ* = asin(u1a / cos φ*)` — the paper's formula swaps the names of u's
    components (SPEC §5). Both asin arguments are clipped to ±sin(tilt_max). With τ̂1 < 0 a
    northward acceleration needs a nose-down (negative) pitch. With Ki > 0 each channel's
    surface is the integral one, S = ė + Kp e + Ki ∫e, and its command gains −Ki e; the
    integrals (`ErrorIntegral`) are the only state, frozen while the tilt clip is active.
    """

    __slots__ = (
        "_floor",
        "_gx",
        "_gy",
        "_integrate",
        "_mass",
        "_sin_tilt",
        "_weight",
        "acc_cmd",
        "integral_x",
        "integral_y",
        "pitch_sp",
        "roll_sp",
        "surface_x",
        "surface_y",
    )

    def __init__(self, gains: CascadeGains, limits: Limits, vehicle: VehicleParams) -> None:
        self._gx, self._gy = gains.x, gains.y
        self._mass = vehicle.mass_kg
        self._weight = vehicle.weight_n
        self._sin_tilt = sin(limits.tilt_max_rad)
        self._floor = limits.thrust_hat_floor_n
        self.roll_sp = 0.0
        self.pitch_sp = 0.0
        self.surface_x = 0.0
        self.surface_y = 0.0
        self.acc_cmd = (0.0, 0.0)
        gx, gy = gains.x, gains.y
        self.integral_x = ErrorIntegral(gx.ki, gx.surface_integral_limit)
        self.integral_y = ErrorIntegral(gy.ki, gy.surface_integral_limit)
        self._integrate = any_true(gx.ki > 0.0) or any_true(gy.ki > 0.0)

    def update(
        self, state: VehicleState, ref: PositionReference, thrust_hat: Num, dt: float
    ) -> Mask:
        """Compute roll_sp, pitch_sp; False (outputs untouched) on non-finite input. `dt` is
        the loop period, the integrals' step.

        On a batch the result is a mask, and outputs are untouched only when every member is
        refused; a refused member's outputs are meaningless (the caller retires it)."""
        ok = state.is_finite() & _finite_ref(ref) & isfinite(thrust_hat + dt)
        if not any_true(ok):
            return ok
        gx, gy = self._gx, self._gy
        ex = state.pos_ned[0] - ref.pos_ned[0]
        ey = state.pos_ned[1] - ref.pos_ned[1]
        dex = state.vel_ned[0] - ref.vel_ned[0]
        dey = state.vel_ned[1] - ref.vel_ned[1]
        # Eq. 12's surface (Ki = 0) skips the integrals' bookkeeping: this is the hot path.
        if self._integrate:
            sx = surface(ex, dex, gx.kp, self.integral_x.start(ex, dex, gx.kp))
            sy = surface(ey, dey, gy.kp, self.integral_y.start(ey, dey, gy.kp))
            ax = ref.acc_ned[0] - gx.kp * dex - gx.ki * ex + reaching_law(sx, gx)
            ay = ref.acc_ned[1] - gy.kp * dey - gy.ki * ey + reaching_law(sy, gy)
        else:
            sx = surface(ex, dex, gx.kp)
            sy = surface(ey, dey, gy.kp)
            ax = ref.acc_ned[0] - gx.kp * dex + reaching_law(sx, gx)
            ay = ref.acc_ned[1] - gy.kp * dey + reaching_law(sy, gy)
        thrust_hat = where(thrust_hat > -self._floor, -self._weight, thrust_hat)
        yaw = state.euler[2]
        cy, sy_ = cos(yaw), sin(yaw)
        scale = self._mass / thrust_hat
        # M(ψ) = [[cψ, sψ], [sψ, −cψ]] is its own inverse (SPEC §4).
        u1a = scale * (cy * ax + sy_ * ay)
        u1b = scale * (sy_ * ax - cy * ay)
        lim = self._sin_tilt
        roll_sp = asin(clip(u1b, -lim, lim))
        pitch_arg = u1a / cos(roll_sp)
        self.roll_sp = roll_sp
        self.pitch_sp = asin(clip(pitch_arg, -lim, lim))
        if self._integrate:
            saturated = (abs(u1b) > lim) | (abs(pitch_arg) > lim)
            self.integral_x.advance(ex, sx, saturated, dt)
            self.integral_y.advance(ey, sy, saturated, dt)
        self.surface_x = sx
        self.surface_y = sy
        self.acc_cmd = (ax, ay)
        return ok

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover: the setpoint holds the measured tilt until the next update, and
        the integrals restart so that S starts at zero."""
        self.roll_sp, self.pitch_sp = state.euler[0], state.euler[1]
        self.integral_x.reset()
        self.integral_y.reset()
        self.surface_x = self.surface_y = 0.0
        self.acc_cmd = (0.0, 0.0)


def _finite_ref(ref: PositionReference) -> Mask:
    (px, py, pz), (vx, vy, vz), (ax, ay, az) = ref.pos_ned, ref.vel_ned, ref.acc_ned
    return isfinite(
        px + py + pz + vx + vy + vz + ax + ay + az + ref.yaw + ref.yaw_rate + ref.yaw_acc
    )
