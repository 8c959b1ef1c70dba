"""Altitude law: Z super-twisting → collective thrust τ1 (paper eq. 7, 14–17; SPEC §5)."""

from __future__ import annotations

from smc_offboard.control.gains import Limits, StaGains
from smc_offboard.control.sta import SuperTwisting
from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.control.surface import ErrorIntegral, surface
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, any_true, clip, cos, isfinite, maximum


class AltitudeLaw:
    """`z̈_cmd = z̈* − Kp ė + v`, `τ1 = m (z̈_cmd − g) / (cφ cθ)` clipped to [−4 f_max, −τ1_min].

    τ1 ≤ 0 points along body −z (SPEC §1); hover is τ1 ≈ −m g. Refuses (returns False, state
    untouched) on any non-finite input or tilt beyond the envelope, where 1/(cφ cθ) blows up.
    With Ki > 0 the surface is the integral one (`ErrorIntegral`, frozen while τ1 is clipped).
    """

    __slots__ = (
        "_cos_envelope",
        "_g",
        "_integrate",
        "_kp",
        "_mass",
        "_thrust_hi",
        "_thrust_lo",
        "integral",
        "saturated",
        "sta",
        "surface",
        "thrust_n",
    )

    def __init__(self, gains: StaGains, limits: Limits, vehicle: VehicleParams) -> None:
        self.sta = SuperTwisting(gains)
        self._kp = gains.kp
        self.integral = ErrorIntegral(gains.ki, gains.surface_integral_limit)
        self._integrate = any_true(gains.ki > 0.0)
        self._mass = vehicle.mass_kg
        self._g = vehicle.gravity_mps2
        self._thrust_lo = -vehicle.thrust_max_n
        self._thrust_hi = -limits.thrust_min_n
        self._cos_envelope = cos(limits.envelope_tilt_rad)
        self.surface = 0.0
        self.thrust_n = -vehicle.weight_n
        self.saturated = False

    def update(self, state: VehicleState, ref: PositionReference, dt: float) -> Mask:
        """Compute thrust_n (τ1, N); False on refused input (a mask on a batch, as in
        `PositionLaw.update`)."""
        roll, pitch = state.euler[0], state.euler[1]
        tilt_cos = cos(roll) * cos(pitch)
        ez = state.pos_ned[2] - ref.pos_ned[2]
        dez = state.vel_ned[2] - ref.vel_ned[2]
        acc_ref = ref.acc_ned[2]
        ok = (
            state.is_finite()
            & isfinite(ref.pos_ned[2] + ref.vel_ned[2] + acc_ref + dt)
            & (tilt_cos >= self._cos_envelope)
            & (dt >= 0.0)
        )
        if not any_true(ok):
            return ok
        kp = self._kp
        if self._integrate:
            s = surface(ez, dez, kp, self.integral.start(ez, dez, kp))
            acc_cmd = acc_ref - kp * dez - self.integral.ki * ez + self.sta.update(s, dt)
        else:
            s = surface(ez, dez, kp)
            acc_cmd = acc_ref - kp * dez + self.sta.update(s, dt)
        thrust = self._mass * (acc_cmd - self._g) / tilt_cos
        lo, hi = self._thrust_lo, self._thrust_hi
        self.saturated = (thrust < lo) | (thrust > hi)
        if self._integrate:
            self.integral.advance(ez, s, self.saturated, dt)
        self.thrust_n = clip(thrust, lo, hi)
        self.surface = s
        return ok

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover: clear ϖ, restart the integral so that S starts at zero; the
        thrust output becomes the hover thrust at this tilt."""
        self.sta.reset()
        self.integral.reset()
        roll, pitch = state.euler[0], state.euler[1]
        tilt_cos = maximum(cos(roll) * cos(pitch), self._cos_envelope)
        self.thrust_n = -self._mass * self._g / tilt_cos
        self.surface = 0.0
        self.saturated = False
