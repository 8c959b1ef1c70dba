"""The plant: the paper's "complete model" (eq. 1–2, SPEC §3), hosted by the simulator and the mock.

Rigid body in NED/FRD, quaternion attitude, RK4 at a fixed step. Rotor forces follow their
(saturated) commands through a first-order lag, solved exactly: because the wrench is linear in
the rotor forces, the RK4 stages use the exact lagged wrench at t, t + h/2 and t + h.
External force and torque are held over a step (the caller samples them at the midpoint).
Every component is a float, or an array over a batch of vehicles (through `xmath`); vehicle
parameters may be arrays too.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from smc_offboard import xmath
from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.frames import Quat, Vec3
from smc_offboard.vehicle import VehicleParams

_ZERO3 = (0.0, 0.0, 0.0)


class PlantState(NamedTuple):
    """True state of the vehicle; `rotor_forces` are the lagged forces actually produced (N)."""

    pos_ned: Vec3
    vel_ned: Vec3
    q_wxyz: Quat
    rates_frd: Vec3
    rotor_forces: Forces


def hover_state(vehicle: VehicleParams, pos_ned: Vec3 = _ZERO3, yaw: float = 0.0) -> PlantState:
    """At rest at `pos_ned`, level, heading `yaw`, rotors producing m g / 4 each."""
    hover = vehicle.weight_n / 4.0
    zero = 0.0 * hover
    return PlantState(
        tuple(pos_ned),
        (zero, zero, zero),
        (xmath.cos(0.5 * yaw), zero, zero, xmath.sin(0.5 * yaw)),
        (zero, zero, zero),
        (hover, hover, hover, hover),
    )


class Plant:
    """Steps a `PlantState` by `dt_s` under rotor commands and external force/torque."""

    __slots__ = (
        "_alpha_full",
        "_alpha_half",
        "_f_max",
        "_g",
        "_inv_mass",
        "_jx",
        "_jy",
        "_jz",
        "dt_s",
        "mixer",
        "thrust_scale",
        "vehicle",
    )

    def __init__(self, vehicle: VehicleParams, dt_s: float, thrust_scale: float = 1.0) -> None:
        if not 0.0 < dt_s <= 0.002 + 1e-12:
            raise ValueError(f"plant step must be in (0, 2 ms] (SPEC §3), got {dt_s} s")
        self.vehicle = vehicle
        self.dt_s = dt_s
        self.thrust_scale = thrust_scale
        self.mixer = Mixer(vehicle)
        self._inv_mass, self._g = 1.0 / vehicle.mass_kg, vehicle.gravity_mps2
        self._jx, self._jy, self._jz = vehicle.jx, vehicle.jy, vehicle.jz
        self._f_max = vehicle.rotor_force_max_n
        lag = vehicle.rotor_time_constant_s
        decay = xmath.exp(-0.5 * dt_s / xmath.maximum(lag, 1e-300))
        self._alpha_half = xmath.where(lag > 0.0, decay, 0.0)
        self._alpha_full = self._alpha_half * self._alpha_half

    def step(
        self,
        state: PlantState,
        forces_cmd: Forces,
        force_ext_ned: Vec3 = _ZERO3,
        torque_ext_frd: Vec3 = _ZERO3,
    ) -> PlantState:
        """One RK4 step of `m v̇ = R[0,0,τ1] + m g e3 + f_ext`, `J ω̇ = τ − ω×Jω + τ_ext`."""
        f_max, scale = self._f_max, self.thrust_scale
        cmd = [xmath.clip(scale * f, 0.0, f_max) for f in forces_cmd]
        wrench = self.mixer.wrench
        w_cmd = wrench(cmd)
        w_now = wrench(state.rotor_forces)
        a_half, a_full = self._alpha_half, self._alpha_full
        w_mid = [c + (n - c) * a_half for c, n in zip(w_cmd, w_now)]
        w_end = [c + (n - c) * a_full for c, n in zip(w_cmd, w_now)]
        rotor_forces = tuple([c + (n - c) * a_full for c, n in zip(cmd, state.rotor_forces)])

        h = self.dt_s
        x0 = (*state.vel_ned, *state.q_wxyz, *state.rates_frd)
        deriv = self._derivative
        k1 = deriv(x0, x0, 0.0, w_now, force_ext_ned, torque_ext_frd)
        k2 = deriv(x0, k1, 0.5 * h, w_mid, force_ext_ned, torque_ext_frd)
        k3 = deriv(x0, k2, 0.5 * h, w_mid, force_ext_ned, torque_ext_frd)
        k4 = deriv(x0, k3, h, w_end, force_ext_ned, torque_ext_frd)
        h6 = h / 6.0
        # ṗ = v, so the position increment is h/6 Σ of the stage velocities.
        v1, v2, v3, v4 = x0[:3], _stage(x0, k1, 0.5 * h), _stage(x0, k2, 0.5 * h), _stage(x0, k3, h)
        pos = state.pos_ned
        x = [a + h6 * (b + 2.0 * (c + d) + e) for a, b, c, d, e in zip(x0, k1, k2, k3, k4)]
        qw, qx, qy, qz = x[3], x[4], x[5], x[6]
        inv_norm = 1.0 / xmath.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        return PlantState(
            (
                pos[0] + h6 * (v1[0] + 2.0 * (v2[0] + v3[0]) + v4[0]),
                pos[1] + h6 * (v1[1] + 2.0 * (v2[1] + v3[1]) + v4[1]),
                pos[2] + h6 * (v1[2] + 2.0 * (v2[2] + v3[2]) + v4[2]),
            ),
            (x[0], x[1], x[2]),
            (qw * inv_norm, qx * inv_norm, qy * inv_norm, qz * inv_norm),
            (x[7], x[8], x[9]),
            rotor_forces,
        )

    def _derivative(
        self,
        x0: Sequence[float],
        k: Sequence[float],
        c: float,
        wrench: Sequence[float],
        force: Vec3,
        torque: Vec3,
    ) -> tuple[float, ...]:
        """ẋ at the stage x0 + c k, for x = (v, q, ω); c = 0 gives ẋ at x0."""
        vx, vy, vz, qw, qx, qy, qz, p, q, r = x0
        if c:
            dvx, dvy, dvz, dqw, dqx, dqy, dqz, dp, dq, dr = k
            vx, vy, vz = vx + c * dvx, vy + c * dvy, vz + c * dvz
            qw, qx, qy, qz = qw + c * dqw, qx + c * dqx, qy + c * dqy, qz + c * dqz
            p, q, r = p + c * dp, q + c * dq, r + c * dr
        thrust, t_roll, t_pitch, t_yaw = wrench
        inv_m = self._inv_mass
        # R e3 (third column of the body-to-NED rotation) carries the thrust along body z.
        a = thrust * inv_m
        ax = a * 2.0 * (qx * qz + qw * qy) + force[0] * inv_m
        ay = a * 2.0 * (qy * qz - qw * qx) + force[1] * inv_m
        az = a * (1.0 - 2.0 * (qx * qx + qy * qy)) + self._g + force[2] * inv_m
        # q̇ = ½ q ⊗ (0, ω)
        dqw = -0.5 * (qx * p + qy * q + qz * r)
        dqx = 0.5 * (qw * p + qy * r - qz * q)
        dqy = 0.5 * (qw * q + qz * p - qx * r)
        dqz = 0.5 * (qw * r + qx * q - qy * p)
        jx, jy, jz = self._jx, self._jy, self._jz
        dp = (t_roll + torque[0] - (jz - jy) * q * r) / jx
        dq = (t_pitch + torque[1] - (jx - jz) * r * p) / jy
        dr = (t_yaw + torque[2] - (jy - jx) * p * q) / jz
        return (ax, ay, az, dqw, dqx, dqy, dqz, dp, dq, dr)


def _stage(x0: Sequence[float], k: Sequence[float], c: float) -> Vec3:
    """The velocity part of the RK4 stage x0 + c k."""
    return (x0[0] + c * k[0], x0[1] + c * k[1], x0[2] + c * k[2])
