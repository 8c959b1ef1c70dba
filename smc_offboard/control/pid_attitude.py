"""A PX4-style attitude controller: quaternion attitude P → body-rate PID → torque → mixer.

The alternative onboard loop of the mock (`onboard: pid`), with the structure and default gains of
PX4's mc_att_control (MC_ROLL_P …) and mc_rate_control (MC_ROLLRATE_P/I/D, MC_RR_INT_LIM …).
PX4's rate loop outputs a normalized torque in [−1, 1]; here 1 is the axis' full authority,
`2 l f_max` of torque for roll and pitch and `2 c f_max` for yaw, so the gains carry over as
they are. PX4's yaw weighting of the attitude error is not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.control.state import AttitudeReference
from smc_offboard.frames import Vec3, euler_to_quat, quat_conjugate, quat_multiply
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


class PidAttitudeController:
    """(Θ*, τ1) → rotor forces, on `OnboardController`'s interface."""

    __slots__ = ("_prev_rates", "_torque_max", "forces", "gains", "integral", "mixer")

    def __init__(self, gains: PidAttitudeGains, vehicle: VehicleParams) -> None:
        self.gains = gains
        self.mixer = Mixer(vehicle)
        f_max = vehicle.rotor_force_max_n
        self._torque_max = (
            2.0 * vehicle.l2_m * f_max,
            2.0 * vehicle.l1_m * f_max,
            2.0 * vehicle.yaw_moment_m * f_max,
        )
        self.integral: list[Num] = [0.0, 0.0, 0.0]
        self._prev_rates: Vec3 | None = None
        hover = vehicle.weight_n / 4.0
        self.forces: Forces = (hover, hover, hover, hover)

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
        err = quat_multiply(quat_conjugate(q), q_sp)
        sgn = where(err[0] >= 0.0, 1.0, -1.0)
        torque = []
        integral = []
        prev = self._prev_rates or rates_frd
        for axis in range(3):
            limit = g.rate_max_radps[axis]
            rate_sp = clip(2.0 * sgn * err[axis + 1] * g.attitude_p[axis], -limit, limit)
            rate_err = rate_sp - rates_frd[axis]
            # Derivative on the measurement, as PX4 does, so setpoint steps do not kick.
            d_term = -g.rate_d[axis] * (rates_frd[axis] - prev[axis]) / dt
            u = g.rate_p[axis] * rate_err + self.integral[axis] + d_term
            lim = g.integral_limit[axis]
            integral.append(clip(self.integral[axis] + g.rate_i[axis] * rate_err * dt, -lim, lim))
            torque.append(self._torque_max[axis] * clip(u, -1.0, 1.0))
        self.integral = integral
        self._prev_rates = rates_frd
        self.forces = self.mixer.forces((thrust_n, torque[0], torque[1], torque[2]))
        return ok

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables in a PID: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)

    def reset(self) -> None:
        """Clear the rate integrals and the derivative memory."""
        self.integral = [0.0, 0.0, 0.0]
        self._prev_rates = None
