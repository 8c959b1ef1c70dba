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
        "_damp",
        "_drag",
        "_drag2",
        "_f_max",
        "_g",
        "_inv_mass",
        "_jx",
        "_jxz",
        "_jy",
        "_jyx",
        "_jz",
        "_jzy",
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
        jx, jy, jz = self._jx, self._jy, self._jz = vehicle.jx, vehicle.jy, vehicle.jz
        self._jzy, self._jxz, self._jyx = jz - jy, jx - jz, jy - jx
        self._f_max = vehicle.rotor_force_max_n
        # Drag as −k/m v and damping as −k/J ω; None (not zeros) keeps the dragless plant's
        # arithmetic, and so its figures, bit for bit.
        kdv, kdw, kd2 = vehicle.drag_ns_m, vehicle.angular_drag_nms, vehicle.quadratic_drag_ns2_m2
        has_drag = xmath.any_true(kdv != 0.0) or xmath.any_true(kd2 != 0.0)
        self._drag = kdv * self._inv_mass if has_drag else None
        self._drag2 = kd2 * self._inv_mass
        self._damp = (kdw / jx, kdw / jy, kdw / jz) if xmath.any_true(kdw != 0.0) else None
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
        """One RK4 step of `m v̇ = R[0,0,τ1] + m g e3 − k_v v − k₂ v|v| + f_ext`,
        `J ω̇ = τ − ω×Jω − k_ω ω + τ_ext`.

        Without drag, v̇ and ẏ, y = (q, ω), depend on y alone, so the stages advance y and the
        stage velocities come in only through ṗ = v; drag adds −k_v/m of each stage's velocity."""
        f_max, scale, clip = self._f_max, self.thrust_scale, xmath.clip
        f1, f2, f3, f4 = forces_cmd
        cmd = (
            clip(scale * f1, 0.0, f_max),
            clip(scale * f2, 0.0, f_max),
            clip(scale * f3, 0.0, f_max),
            clip(scale * f4, 0.0, f_max),
        )
        wrench = self.mixer.wrench
        w_cmd, w_now = wrench(cmd), wrench(state.rotor_forces)
        a_half, a_full = self._alpha_half, self._alpha_full
        w_mid, w_end = _lag(w_cmd, w_now, a_half), _lag(w_cmd, w_now, a_full)
        inv_m = self._inv_mass
        acc_ext = (force_ext_ned[0] * inv_m, force_ext_ned[1] * inv_m, force_ext_ned[2] * inv_m)
        t_ext = torque_ext_frd

        h = self.dt_s
        half, h6 = 0.5 * h, h / 6.0
        y0 = (*state.q_wxyz, *state.rates_frd)
        deriv, drag = self._derivative, self._drag
        (vx, vy, vz), (px, py, pz) = state.vel_ned, state.pos_ned
        k1 = deriv(y0, y0, 0.0, w_now, acc_ext, t_ext)
        if drag is not None:
            k1 = _dragged(k1, drag, self._drag2, vx, vy, vz)
        # ṗ = v, so the position increment is h/6 Σ of the stage velocities v0 + c v̇.
        v2x, v2y, v2z = vx + half * k1[0], vy + half * k1[1], vz + half * k1[2]
        k2 = deriv(y0, k1, half, w_mid, acc_ext, t_ext)
        if drag is not None:
            k2 = _dragged(k2, drag, self._drag2, v2x, v2y, v2z)
        v3x, v3y, v3z = vx + half * k2[0], vy + half * k2[1], vz + half * k2[2]
        k3 = deriv(y0, k2, half, w_mid, acc_ext, t_ext)
        if drag is not None:
            k3 = _dragged(k3, drag, self._drag2, v3x, v3y, v3z)
        v4x, v4y, v4z = vx + h * k3[0], vy + h * k3[1], vz + h * k3[2]
        k4 = deriv(y0, k3, h, w_end, acc_ext, t_ext)
        if drag is not None:
            k4 = _dragged(k4, drag, self._drag2, v4x, v4y, v4z)
        x = [
            a + h6 * (b + 2.0 * (c + d) + e)
            for a, b, c, d, e in zip((vx, vy, vz, *y0), k1, k2, k3, k4)
        ]
        qw, qx, qy, qz = x[3], x[4], x[5], x[6]
        inv_norm = 1.0 / xmath.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
        return PlantState(
            (
                px + h6 * (vx + 2.0 * (v2x + v3x) + v4x),
                py + h6 * (vy + 2.0 * (v2y + v3y) + v4y),
                pz + h6 * (vz + 2.0 * (v2z + v3z) + v4z),
            ),
            (x[0], x[1], x[2]),
            (qw * inv_norm, qx * inv_norm, qy * inv_norm, qz * inv_norm),
            (x[7], x[8], x[9]),
            _lag(cmd, state.rotor_forces, a_full),
        )

    def _derivative(
        self,
        y0: Sequence[float],
        k: Sequence[float],
        c: float,
        wrench: Sequence[float],
        acc_ext: Vec3,
        torque: Vec3,
    ) -> tuple[float, ...]:
        """(v̇, q̇, ω̇) at the stage y0 + c k of y = (q, ω) (k a derivative, its ẏ from index 3;
        c = 0 gives y0), under `wrench`, f_ext / m = `acc_ext` and τ_ext = `torque`."""
        qw, qx, qy, qz, p, q, r = y0
        if c:
            qw, qx, qy, qz = qw + c * k[3], qx + c * k[4], qy + c * k[5], qz + c * k[6]
            p, q, r = p + c * k[7], q + c * k[8], r + c * k[9]
        thrust, t_roll, t_pitch, t_yaw = wrench
        # R e3 (third column of the body-to-NED rotation) carries the thrust along body z.
        a = thrust * self._inv_mass
        ax = a * 2.0 * (qx * qz + qw * qy) + acc_ext[0]
        ay = a * 2.0 * (qy * qz - qw * qx) + acc_ext[1]
        az = a * (1.0 - 2.0 * (qx * qx + qy * qy)) + self._g + acc_ext[2]
        # q̇ = ½ q ⊗ (0, ω)
        dqw = -0.5 * (qx * p + qy * q + qz * r)
        dqx = 0.5 * (qw * p + qy * r - qz * q)
        dqy = 0.5 * (qw * q + qz * p - qx * r)
        dqz = 0.5 * (qw * r + qx * q - qy * p)
        dp = (t_roll + torque[0] - self._jzy * q * r) / self._jx
        dq = (t_pitch + torque[1] - self._jxz * r * p) / self._jy
        dr = (t_yaw + torque[2] - self._jyx * p * q) / self._jz
        if self._damp is not None:
            dx, dy, dz = self._damp
            dp, dq, dr = dp - dx * p, dq - dy * q, dr - dz * r
        return (ax, ay, az, dqw, dqx, dqy, dqz, dp, dq, dr)


def _dragged(
    k: tuple[float, ...], drag: float, drag2: float, vx: float, vy: float, vz: float
) -> tuple[float, ...]:
    """A stage derivative with the drag −(k/m) v − (k₂/m) v|v| of that stage's velocity added
    to v̇."""
    return (
        k[0] - (drag + drag2 * abs(vx)) * vx,
        k[1] - (drag + drag2 * abs(vy)) * vy,
        k[2] - (drag + drag2 * abs(vz)) * vz,
        *k[3:],
    )


def _lag(target: Sequence[float], now: Sequence[float], alpha: float) -> Forces:
    """The first-order lag of four values from `now` toward `target`, decayed by `alpha`."""
    t1, t2, t3, t4 = target
    n1, n2, n3, n4 = now
    return (
        t1 + (n1 - t1) * alpha,
        t2 + (n2 - t2) * alpha,
        t3 + (n3 - t3) * alpha,
        t4 + (n4 - t4) * alpha,
    )
