"""A PX4-style attitude controller: quaternion attitude P → body-rate PID → torque → mixer.

The alternative onboard loop of the mock (`onboard: pid`), with the structure and default gains of
PX4's mc_att_control (MC_ROLL_P …) and mc_rate_control (MC_ROLLRATE_P/I/D, MC_RR_INT_LIM …).
PX4's rate loop outputs a normalized torque in [−1, 1]; a unit of it moves each rotor by
`mix_per_rotor` × f_max (PX4's normalized allocation of an X quad: 1/√2 for roll and pitch, 1 for
yaw), so the gains carry over as they are.

Where PX4 goes further than the baseline cascade of `simulate`, a gain switches it on (the
mock's PX4 SITL scenario, configs/scenarios/px4_sih.yaml, sets PX4's defaults): the yaw
weighting of the attitude error (MC_YAW_WEIGHT, AttitudeControl.cpp), the gyro's 2nd-order low-pass
(IMU_GYRO_CUTOFF) and the D term on the low-passed angular acceleration (IMU_DGYRO_CUTOFF),
and the integral's fade for large rate errors (rate_control.cpp). The defaults leave them off:
full attitude error, raw rates, no fade, a half-f_max mix (the campaigns' cascade).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard import xmath
from smc_offboard.control.filters import LowPass2, lowpass_alpha
from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.control.state import AttitudeReference
from smc_offboard.frames import Quat, Vec3, euler_to_quat, quat_conjugate, quat_multiply
from smc_offboard.params import param
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, Num, any_true, clip, isfinite, where


@dataclass(frozen=True)
class PidAttitudeGains:
    """PX4 defaults (mc_att_control, mc_rate_control)."""

    attitude_p: tuple[float, float, float] = param(
        (6.5, 6.5, 2.8), "1/s", "MC_ROLL_P, MC_PITCH_P, MC_YAW_P", lo=0.0
    )
    rate_max_radps: tuple[float, float, float] = param(
        (math.radians(220.0), math.radians(220.0), math.radians(200.0)),
        "rad/s",
        "MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX",
        lo=0.0,
    )
    rate_p: tuple[float, float, float] = param((0.15, 0.15, 0.2), "1/(rad/s)", "MC_*RATE_P", lo=0)
    rate_i: tuple[float, float, float] = param((0.2, 0.2, 0.1), "1/rad", "MC_*RATE_I", lo=0.0)
    rate_d: tuple[float, float, float] = param((0.003, 0.003, 0.0), "s/rad", "MC_*RATE_D", lo=0)
    integral_limit: tuple[float, float, float] = param(
        (0.3, 0.3, 0.3), "1", "MC_RR_INT_LIM, MC_PR_INT_LIM, MC_YR_INT_LIM", lo=0.0
    )
    yaw_weight: float = param(
        1.0, "1", "MC_YAW_WEIGHT: yaw's share of the attitude error (1: full attitude)", lo=0, hi=1
    )
    gyro_cutoff_hz: float = param(
        0.0, "Hz", "IMU_GYRO_CUTOFF: 2nd-order low-pass of the rates (0: off)", lo=0.0
    )
    dgyro_cutoff_hz: float = param(
        0.0, "Hz", "IMU_DGYRO_CUTOFF: 1st-order low-pass of the D term (0: off)", lo=0.0
    )
    integral_fade_radps: float = param(
        0.0,
        "rad/s",
        "the I term grows by 1 − (e/this)² of a rate error e (PX4: 400°/s; 0: off)",
        lo=0.0,
    )
    mix_per_rotor: tuple[float, float, float] = param(
        (0.5, 0.5, 0.5),
        "1",
        "rotor force change, in f_max, per unit torque (PX4: .707, .707, 1)",
        lo=0.0,
    )


class PidAttitudeController:
    """(Θ*, τ1) → rotor forces, on `OnboardController`'s interface."""

    __slots__ = (
        "_accel",
        "_dgyro",
        "_gyro",
        "_prev_rates",
        "_torque_max",
        "_vehicle",
        "forces",
        "gains",
        "integral",
        "mixer",
    )

    def __init__(self, gains: PidAttitudeGains, vehicle: VehicleParams) -> None:
        self.mixer = Mixer(vehicle)
        self._vehicle = vehicle
        self.integral: list[Num] = [0.0, 0.0, 0.0]
        self._prev_rates: Vec3 | None = None
        self._gyro: LowPass2 | None = None
        self._accel: list[Num] = [0.0, 0.0, 0.0]
        hover = vehicle.weight_n / 4.0
        self.forces: Forces = (hover, hover, hover, hover)
        self.set_gains(gains)

    def set_gains(self, gains: PidAttitudeGains) -> None:
        """Fly with `gains` from the next update on (a parameter set over MAVLink): the rate
        integrals, the derivative and the filters keep their state (a gyro filter whose cutoff
        changed starts afresh)."""
        for name in ("yaw_weight", "gyro_cutoff_hz", "dgyro_cutoff_hz", "integral_fade_radps"):
            if not isinstance(getattr(gains, name), (int, float)):
                raise ValueError(f"{name} must be the same in every member of a batch")
        vehicle = self._vehicle
        f_max = vehicle.rotor_force_max_n
        mix = gains.mix_per_rotor
        self._torque_max = (
            4.0 * mix[0] * vehicle.l2_m * f_max,
            4.0 * mix[1] * vehicle.l1_m * f_max,
            4.0 * mix[2] * vehicle.yaw_moment_m * f_max,
        )
        cutoff = gains.gyro_cutoff_hz
        if cutoff <= 0.0:
            self._gyro = None
        elif self._gyro is None or self._gyro.cutoff_hz != cutoff:
            self._gyro = LowPass2(cutoff)
        self._dgyro = gains.dgyro_cutoff_hz
        self.gains = gains

    def update(
        self, euler: Vec3, rates_frd: Vec3, setpoint: AttitudeReference, thrust_n: Num, dt: float
    ) -> Mask:
        """Compute `forces`; False (forces untouched) on non-finite input or dt ≤ 0 (a mask on
        a batch, as in `PositionLaw.update`)."""
        check = euler[0] + euler[1] + euler[2] + rates_frd[0] + rates_frd[1] + rates_frd[2]
        sp = setpoint.euler
        check = check + sp[0] + sp[1] + sp[2] + thrust_n + dt
        ok = isfinite(check) & (dt > 0.0) & (thrust_n <= 0.0)
        if not any_true(ok):
            return ok
        g = self.gains
        q = euler_to_quat(*euler)
        q_sp = euler_to_quat(*sp)
        attitude_p = g.attitude_p
        if g.yaw_weight < 1.0:
            q_sp = _yaw_weighted(q, q_sp, g.yaw_weight)
            # AttitudeControl.cpp: MC_YAW_P / MC_YAW_WEIGHT, undivided at a weight of zero.
            if g.yaw_weight > 1e-4:
                attitude_p = (attitude_p[0], attitude_p[1], attitude_p[2] / g.yaw_weight)
        err = quat_multiply(quat_conjugate(q), q_sp)
        sgn = where(err[0] >= 0.0, 1.0, -1.0)
        if self._gyro is not None:
            rates_frd = self._gyro.apply(rates_frd, dt)
        prev = self._prev_rates or rates_frd
        torque = []
        integral = []
        accel = []
        alpha = lowpass_alpha(self._dgyro, dt)
        fade = g.integral_fade_radps
        for axis in range(3):
            limit = g.rate_max_radps[axis]
            rate_sp = clip(2.0 * sgn * err[axis + 1] * attitude_p[axis], -limit, limit)
            rate_err = rate_sp - rates_frd[axis]
            # Derivative on the measurement, as PX4 does, so setpoint steps do not kick.
            if alpha < 1.0:
                raw = (rates_frd[axis] - prev[axis]) / dt
                rate_accel = self._accel[axis] + alpha * (raw - self._accel[axis])
                accel.append(rate_accel)
                d_term = -g.rate_d[axis] * rate_accel
            else:
                accel.append(0.0)
                d_term = -g.rate_d[axis] * (rates_frd[axis] - prev[axis]) / dt
            u = g.rate_p[axis] * rate_err + self.integral[axis] + d_term
            lim = g.integral_limit[axis]
            grow = g.rate_i[axis] * rate_err * dt
            if fade > 0.0:
                grow = grow * xmath.maximum(1.0 - (rate_err / fade) ** 2, 0.0)
            integral.append(clip(self.integral[axis] + grow, -lim, lim))
            torque.append(self._torque_max[axis] * clip(u, -1.0, 1.0))
        self.integral = integral
        self._accel = accel
        self._prev_rates = rates_frd
        self.forces = self.mixer.forces((thrust_n, torque[0], torque[1], torque[2]))
        return ok

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables in a PID: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)

    def reset(self) -> None:
        """Clear the rate integrals, the filters and the derivative memory."""
        self.integral = [0.0, 0.0, 0.0]
        self._prev_rates = None
        self._accel = [0.0, 0.0, 0.0]
        if self._gyro is not None:
            self._gyro = LowPass2(self._gyro.cutoff_hz)


def _yaw_weighted(q: Quat, q_sp: Quat, weight: float) -> Quat:
    """PX4's setpoint with yaw's share of the error scaled by `weight` (AttitudeControl.cpp):
    the reduced setpoint (q tilted the shortest way onto the setpoint's thrust axis), then
    `weight` of the remaining rotation about it."""
    ez = _body_z(q)
    ez_sp = _body_z(q_sp)
    dot = ez[0] * ez_sp[0] + ez[1] * ez_sp[1] + ez[2] * ez_sp[2]
    cross = (
        ez[1] * ez_sp[2] - ez[2] * ez_sp[1],
        ez[2] * ez_sp[0] - ez[0] * ez_sp[2],
        ez[0] * ez_sp[1] - ez[1] * ez_sp[0],
    )
    # The shortest rotation from ez to ez_sp: the half-way quaternion (1 + ez·ez_sp, ez × ez_sp).
    # Upside down from the setpoint (no shortest rotation), PX4 takes the full setpoint.
    w = 1.0 + dot
    norm = xmath.sqrt(w * w + cross[0] ** 2 + cross[1] ** 2 + cross[2] ** 2)
    flipped = norm < 1e-5
    norm = where(flipped, 1.0, norm)
    tilt = (w / norm, cross[0] / norm, cross[1] / norm, cross[2] / norm)
    reduced = quat_multiply(tilt, q)
    mix = quat_multiply(quat_conjugate(reduced), q_sp)
    sgn = where(mix[0] >= 0.0, 1.0, -1.0)
    mix0, mix3 = clip(sgn * mix[0], -1.0, 1.0), clip(sgn * mix[3], -1.0, 1.0)
    acos0 = xmath.atan2(xmath.sqrt(1.0 - mix0 * mix0), mix0)
    yaw_part = (xmath.cos(weight * acos0), 0.0, 0.0, xmath.sin(weight * xmath.asin(mix3)))
    weighted = quat_multiply(reduced, yaw_part)
    return tuple(where(flipped, b, a) for a, b in zip(weighted, q_sp))


def _body_z(q: Quat) -> Vec3:
    """The body z axis in NED: the third column of R(q)."""
    w, x, y, z = q
    return (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))
