"""An ArduCopter-style attitude controller: AC_AttitudeControl_Multi as GUIDED flies a
SET_ATTITUDE_TARGET (`input_quaternion`, then `attitude_controller_run_quat`, then the rate PIDs).

The mock's ArduPilot flavour flies it (`onboard: atc`), with ArduCopter's defaults and SITL's
copter.parm yaw gains. Per axis:

1. input shaping: the attitude target moves toward the setpoint at the square-root
   controller's rate (gain 1/ATC_INPUT_TC, ATC_ACCEL_*_MAX), its rate changing by at most
   ATC_ACCEL_*_MAX dt a step (AC_AttitudeControl.cpp input_shaping_angle);
2. the angle loop: body rates from the error to that target through the square-root
   controller (ATC_ANG_*_P, half the acceleration limit, clamped as ArduCopter does), plus the
   target's own rate as feed-forward; the heading error is clipped to 45°;
3. the rate PIDs: target, error and D filters (ATC_RAT_*_FLTT/FLTE/FLTD), D on the error,
   I clamped to IMAX; run on the previous cycle's target, as Copter's loop order does;
4. the mixer: a unit of torque moves each rotor by f_max / 2 (AP_MotorsMatrix's ±0.5 factors),
   and the thrust is angle-boosted by 1 / cos(tilt), as GUIDED's thrust does
   (set_throttle_out with angle boost).

Left out: the thrust/heading split of the error (the full rotation's axis-angle is used), the
mixer's priorities (each rotor is clipped) and the 400 Hz loop (it runs at the onboard rate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard.control.filters import lowpass_alpha
from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.control.state import AttitudeReference
from smc_offboard.frames import (
    Quat,
    Vec3,
    euler_to_quat,
    quat_conjugate,
    quat_multiply,
    quat_to_matrix,
)
from smc_offboard.params import param
from smc_offboard.vehicle import VehicleParams

_DEG = math.pi / 180.0
# AC_AttitudeControl.h: the angle loop's acceleration limits are ATC_ACCEL_*_MAX / 2, clamped.
_RP_ACCEL_LIMITS = (40.0 * _DEG, 720.0 * _DEG)
_YAW_ACCEL_LIMITS = (10.0 * _DEG, 120.0 * _DEG)
_YAW_ERROR_MAX = 45.0 * _DEG


@dataclass(frozen=True)
class AtcAttitudeGains:
    """ArduCopter's defaults (AC_AttitudeControl, AC_AttitudeControl_Multi), yaw rate P and I
    as SITL's copter.parm sets them."""

    angle_p: tuple[float, float, float] = param(
        (4.5, 4.5, 4.5), "1/s", "ATC_ANG_RLL_P, ATC_ANG_PIT_P, ATC_ANG_YAW_P", lo=0.0
    )
    input_tc_s: float = param(0.15, "s", "ATC_INPUT_TC: input shaping time constant", lo=0.0)
    accel_max_radps2: tuple[float, float, float] = param(
        (1100.0 * _DEG, 1100.0 * _DEG, 270.0 * _DEG),
        "rad/s^2",
        "ATC_ACCEL_R_MAX, ATC_ACCEL_P_MAX, ATC_ACCEL_Y_MAX",
        lo=0.0,
    )
    rate_max_radps: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), "rad/s", "ATC_RATE_R_MAX, _P_MAX, _Y_MAX (0: no limit)", lo=0.0
    )
    rate_p: tuple[float, float, float] = param(
        (0.135, 0.135, 0.3), "1/(rad/s)", "ATC_RAT_RLL_P, ATC_RAT_PIT_P, ATC_RAT_YAW_P", lo=0.0
    )
    rate_i: tuple[float, float, float] = param((0.135, 0.135, 0.02), "1/rad", "ATC_RAT_*_I", lo=0.0)
    rate_d: tuple[float, float, float] = param(
        (0.0036, 0.0036, 0.0), "s/rad", "ATC_RAT_*_D", lo=0.0
    )
    rate_imax: tuple[float, float, float] = param((0.5, 0.5, 0.5), "1", "ATC_RAT_*_IMAX", lo=0)
    target_filter_hz: tuple[float, float, float] = param(
        (20.0, 20.0, 20.0), "Hz", "ATC_RAT_*_FLTT (0: off)", lo=0.0
    )
    error_filter_hz: tuple[float, float, float] = param(
        (0.0, 0.0, 2.5), "Hz", "ATC_RAT_*_FLTE (0: off)", lo=0.0
    )
    d_filter_hz: tuple[float, float, float] = param(
        (20.0, 20.0, 20.0), "Hz", "ATC_RAT_*_FLTD (0: off)", lo=0.0
    )
    angle_boost: bool = param(True, "", "ATC_ANGLE_BOOST: thrust / cos(tilt)")


def sqrt_controller(error: float, p: float, accel_max: float, dt: float) -> float:
    """AP_Math control.cpp sqrt_controller: linear near zero, √(2 a |e|) far out, never more
    than the error in one step."""
    if accel_max <= 0.0:
        out = p * error
    elif p == 0.0:
        out = math.copysign(math.sqrt(2.0 * accel_max * abs(error)), error)
    else:
        linear = accel_max / (p * p)
        if abs(error) <= linear:
            out = p * error
        else:
            out = math.copysign(math.sqrt(2.0 * accel_max * (abs(error) - 0.5 * linear)), error)
    if dt > 0.0:
        bound = abs(error) / dt
        out = min(max(out, -bound), bound)
    return out


def _axis_angle(q: Quat) -> Vec3:
    """The rotation vector (axis × angle, rad) of a quaternion, the short way round."""
    w, x, y, z = q
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-12:
        return (2.0 * x, 2.0 * y, 2.0 * z)
    scale = 2.0 * math.atan2(norm, w) / norm
    return (x * scale, y * scale, z * scale)


def _rotated(q: Quat, v: Vec3) -> Vec3:
    """R(q) v."""
    r = quat_to_matrix(q)
    return (
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    )


def _advanced(q: Quat, rates: Vec3, dt: float) -> Quat:
    """q turned by the body rates over dt (AC_AttitudeControl update_attitude_target)."""
    half = 0.5 * dt
    dq = (1.0, rates[0] * half, rates[1] * half, rates[2] * half)
    w, x, y, z = quat_multiply(q, dq)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    return (w / norm, x / norm, y / norm, z / norm)


class AtcAttitudeController:
    """(Θ*, τ1) → rotor forces, on `OnboardController`'s interface. Floats only (the mock's
    loop; the campaigns' batches do not fly it)."""

    __slots__ = (
        "_accel_limits",
        "_d_filtered",
        "_error_filtered",
        "_fresh",
        "_rate_target",
        "_target",
        "_target_filtered",
        "_target_rates",
        "_torque_max",
        "_vehicle",
        "forces",
        "gains",
        "integral",
        "mixer",
    )

    def __init__(self, gains: AtcAttitudeGains, vehicle: VehicleParams) -> None:
        self.mixer = Mixer(vehicle)
        self._vehicle = vehicle
        hover = vehicle.weight_n / 4.0
        self.forces: Forces = (hover, hover, hover, hover)
        self.set_gains(gains)
        self.reset()

    def set_gains(self, gains: AtcAttitudeGains) -> None:
        """Fly with `gains` from the next update on (a parameter set over MAVLink): the target,
        its rates and the PIDs keep their state."""
        vehicle = self._vehicle
        f_max = vehicle.rotor_force_max_n
        # A unit of torque output moves each rotor by half of full scale (AP_MotorsMatrix).
        self._torque_max = (
            2.0 * vehicle.l2_m * f_max,
            2.0 * vehicle.l1_m * f_max,
            2.0 * vehicle.yaw_moment_m * f_max,
        )
        # The angle loop's limits: half of ATC_ACCEL_*_MAX, clamped; none where that is 0.
        accel = gains.accel_max_radps2
        rp, yaw = _RP_ACCEL_LIMITS, _YAW_ACCEL_LIMITS
        self._accel_limits = (
            min(max(0.5 * accel[0], rp[0]), rp[1]) if accel[0] > 0.0 else 0.0,
            min(max(0.5 * accel[1], rp[0]), rp[1]) if accel[1] > 0.0 else 0.0,
            min(max(0.5 * accel[2], yaw[0]), yaw[1]) if accel[2] > 0.0 else 0.0,
        )
        self.gains = gains

    def reset(self) -> None:
        """Forget the target (the next update starts it at the vehicle's attitude) and the
        PIDs' memory."""
        self._target: Quat | None = None
        self._target_rates = [0.0, 0.0, 0.0]
        self._rate_target = [0.0, 0.0, 0.0]
        self._target_filtered: list[float] | None = None
        self._error_filtered = [0.0, 0.0, 0.0]
        self._d_filtered = [0.0, 0.0, 0.0]
        self.integral = [0.0, 0.0, 0.0]
        # AC_PID's reset: the first update seeds the filters and takes no derivative.
        self._fresh = True

    def update(
        self, euler: Vec3, rates_frd: Vec3, setpoint: AttitudeReference, thrust_n: float, dt: float
    ) -> bool:
        """Compute `forces`; False (forces untouched) on non-finite input or dt ≤ 0."""
        sp = setpoint.euler
        values = (*euler, *rates_frd, *sp, thrust_n, dt)
        if not all(map(math.isfinite, values)) or dt <= 0.0 or thrust_n > 0.0:
            return False
        torque = self._rate_loop(rates_frd, dt)
        self._attitude_loop(euler_to_quat(*euler), euler_to_quat(*sp), dt)
        thrust = thrust_n
        if self.gains.angle_boost:
            # get_throttle_boosted: 1 / cos(tilt), faded out past 84° (inverted_factor).
            tilt_cos = math.cos(euler[0]) * math.cos(euler[1])
            inverted = min(max(10.0 * tilt_cos, 0.0), 1.0)
            thrust = thrust_n * inverted / min(max(tilt_cos, 0.1), 1.0)
        self.forces = self.mixer.forces((thrust, *torque))
        return True

    def _rate_loop(self, rates_frd: Vec3, dt: float) -> Vec3:
        """The rate PIDs on the last cycle's body-rate target (AC_PID update_all)."""
        g = self.gains
        fresh = self._fresh
        self._fresh = False
        if self._target_filtered is None:
            self._target_filtered = list(self._rate_target)
        out = []
        for axis in range(3):
            tf = self._target_filtered[axis]
            tf += lowpass_alpha(g.target_filter_hz[axis], dt) * (self._rate_target[axis] - tf)
            self._target_filtered[axis] = tf
            error = tf - rates_frd[axis]
            if fresh:
                filtered, d = error, 0.0
            else:
                previous = self._error_filtered[axis]
                filtered = previous + lowpass_alpha(g.error_filter_hz[axis], dt) * (
                    error - previous
                )
                d = self._d_filtered[axis]
                d += lowpass_alpha(g.d_filter_hz[axis], dt) * ((filtered - previous) / dt - d)
            self._error_filtered[axis] = filtered
            self._d_filtered[axis] = d
            imax = g.rate_imax[axis]
            self.integral[axis] = min(
                max(self.integral[axis] + g.rate_i[axis] * filtered * dt, -imax), imax
            )
            u = g.rate_p[axis] * filtered + self.integral[axis] + g.rate_d[axis] * d
            out.append(self._torque_max[axis] * min(max(u, -1.0), 1.0))
        return (out[0], out[1], out[2])

    def _attitude_loop(self, q: Quat, q_sp: Quat, dt: float) -> None:
        """input_quaternion and attitude_controller_run_quat: the next body-rate target."""
        g = self.gains
        if self._target is None:
            self._target = q
        target = _advanced(self._target, self._target_rates, dt)
        # Input shaping toward the setpoint, per axis of the target frame.
        shaping = _axis_angle(quat_multiply(quat_conjugate(target), q_sp))
        p_shape = 1.0 / max(g.input_tc_s, 0.01)
        rates = []
        for axis in range(3):
            accel = g.accel_max_radps2[axis]
            desired = sqrt_controller(shaping[axis], p_shape, accel, dt)
            limit = g.rate_max_radps[axis]
            if limit > 0.0:
                desired = min(max(desired, -limit), limit)
            now = self._target_rates[axis]
            if accel > 0.0:
                desired = min(max(desired, now - accel * dt), now + accel * dt)
            rates.append(desired)
        self._target, self._target_rates = target, rates
        # The angle loop: the error from the body to the target, in body axes.
        to_target = quat_multiply(quat_conjugate(q), target)
        error = list(_axis_angle(to_target))
        error[2] = min(max(error[2], -_YAW_ERROR_MAX), _YAW_ERROR_MAX)
        feedforward = _rotated(to_target, (rates[0], rates[1], rates[2]))
        body = []
        for axis in range(3):
            # update_ang_vel_target_from_att_error, limited (ang_vel_limit), then the target's
            # rate as feed-forward.
            rate = sqrt_controller(error[axis], g.angle_p[axis], self._accel_limits[axis], dt)
            limit = g.rate_max_radps[axis]
            if limit > 0.0:
                rate = min(max(rate, -limit), limit)
            body.append(rate + feedforward[axis])
        self._rate_target = body

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables here: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)
