"""Attitude law: φ, θ, ψ super-twisting → body torques via G_att⁻¹ (paper eq. 8–10, 14–17)."""

from __future__ import annotations

from smc_offboard.control.gains import CascadeGains, Limits
from smc_offboard.control.sta import SuperTwisting
from smc_offboard.control.state import AttitudeReference
from smc_offboard.control.surface import ErrorIntegral, surface, yaw_error
from smc_offboard.frames import Vec3, euler_rates_from_trig
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, any_true, cos, isfinite, sin


class AttitudeLaw:
    """`Θ̈_cmd = Θ̈* − Kp ė + v`, `τ = G_att⁻¹ Θ̈_cmd` with `G_att = W⁻¹ diag(1/J)`.

    So `G_att⁻¹ = diag(J) W`: the corrected eq. 10 (the paper's g46, g56 and τψ/Jy are typos,
    SPEC §4). Euler rates come from body rates through W⁻¹ (SPEC §1); the yaw error is wrapped.
    Refuses (False, state untouched) on non-finite input or a tilt acos(cφ cθ) beyond the
    envelope (which also keeps W, singular at θ = ±π/2, invertible). With Ki > 0 a channel's
    surface is the integral one (`ErrorIntegral`; torques are not clipped here, so only its
    limit bounds it).
    The portable onboard reference: `update()` and `reset()` only (ArduPilot AC_CustomControl).
    """

    __slots__ = (
        "_cos_envelope",
        "_integrals",
        "_jx",
        "_jy",
        "_jz",
        "_kp",
        "pitch_sta",
        "roll_sta",
        "surface",
        "torque_nm",
        "yaw_sta",
    )

    def __init__(self, gains: CascadeGains, limits: Limits, vehicle: VehicleParams) -> None:
        self.roll_sta = SuperTwisting(gains.roll)
        self.pitch_sta = SuperTwisting(gains.pitch)
        self.yaw_sta = SuperTwisting(gains.yaw)
        self._kp = (gains.roll.kp, gains.pitch.kp, gains.yaw.kp)
        channels = (gains.roll, gains.pitch, gains.yaw)
        self._integrals = (
            tuple(ErrorIntegral(g.ki, g.surface_integral_limit) for g in channels)
            if any(any_true(g.ki > 0.0) for g in channels)
            else None
        )
        self._jx, self._jy, self._jz = vehicle.jx, vehicle.jy, vehicle.jz
        self._cos_envelope = cos(limits.envelope_tilt_rad)
        self.surface: Vec3 = (0.0, 0.0, 0.0)
        self.torque_nm: Vec3 = (0.0, 0.0, 0.0)

    def update(self, euler: Vec3, rates_frd: Vec3, ref: AttitudeReference, dt: float) -> Mask:
        """Compute torque_nm (τφ, τθ, τψ); False on refused input (a mask on a batch, as in
        `PositionLaw.update`)."""
        roll, pitch, yaw = euler
        check = roll + pitch + yaw + rates_frd[0] + rates_frd[1] + rates_frd[2] + dt
        for vec in ref:
            check += vec[0] + vec[1] + vec[2]
        cr, s_r = cos(roll), sin(roll)
        cp, s_p = cos(pitch), sin(pitch)
        ok = isfinite(check) & (cr * cp >= self._cos_envelope) & (dt >= 0.0)
        if not any_true(ok):
            return ok
        droll, dpitch, dyaw = euler_rates_from_trig((cr, s_r, cp, s_p), rates_frd)
        (roll_sp, pitch_sp, yaw_sp), rates_sp, accs_sp = ref
        kr, kq, ky = self._kp
        er, ep, ey = roll - roll_sp, pitch - pitch_sp, yaw_error(yaw, yaw_sp)
        der, dep, dey = droll - rates_sp[0], dpitch - rates_sp[1], dyaw - rates_sp[2]
        acc_r, acc_p, acc_y = accs_sp[0] - kr * der, accs_sp[1] - kq * dep, accs_sp[2] - ky * dey
        if self._integrals is None:
            sr, sp, sy = surface(er, der, kr), surface(ep, dep, kq), surface(ey, dey, ky)
        else:
            ir, ip, iy = self._integrals
            sr = surface(er, der, kr, ir.start(er, der, kr))
            sp = surface(ep, dep, kq, ip.start(ep, dep, kq))
            sy = surface(ey, dey, ky, iy.start(ey, dey, ky))
            acc_r = acc_r - ir.ki * er
            acc_p = acc_p - ip.ki * ep
            acc_y = acc_y - iy.ki * ey
            ir.advance(er, sr, False, dt)
            ip.advance(ep, sp, False, dt)
            iy.advance(ey, sy, False, dt)
        acc_r = acc_r + self.roll_sta.update(sr, dt)
        acc_p = acc_p + self.pitch_sta.update(sp, dt)
        acc_y = acc_y + self.yaw_sta.update(sy, dt)
        self.torque_nm = (
            self._jx * (acc_r - s_p * acc_y),
            self._jy * (cr * acc_p + cp * s_r * acc_y),
            self._jz * (-s_r * acc_p + cp * cr * acc_y),
        )
        self.surface = (sr, sp, sy)
        return ok

    def reset(self) -> None:
        """Bumpless handover: clear the three integrals ϖ4..ϖ6; torque output zero."""
        self.roll_sta.reset()
        self.pitch_sta.reset()
        self.yaw_sta.reset()
        for integral in self._integrals or ():
            integral.reset()
        self.surface = (0.0, 0.0, 0.0)
        self.torque_nm = (0.0, 0.0, 0.0)
