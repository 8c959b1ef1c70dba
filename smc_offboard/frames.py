"""Frame and attitude conversions (SPEC §1): the one place they live.

World NED, body FRD. Euler ZYX (yaw ψ, pitch θ, roll φ), `R = Rz(ψ) Ry(θ) Rx(φ)` maps body to
world. Quaternions are `q_wxyz = (w, x, y, z)`, body-to-NED, as MAVLink sends them. Body rates
`rates_frd = (p, q, r)` relate to Euler rates by `rates_frd = W euler_rates`.

Functions on tuples of floats: they sit on the hot path of the laws and the plant, where plain
floats are several times faster than small numpy arrays. Those the laws and the plant call
(`wrap_pi`, `quat_to_euler`, `euler_to_quat`, `body_rates_to_euler_rates`, the quaternion
products) are elementwise through `xmath`, so their components may also be arrays over a batch
of vehicles. `…_array` twins take whole runs at once as (n, k) arrays (logging, analysis).
"""

from __future__ import annotations

import math

import numpy as np

from smc_offboard import xmath
from smc_offboard.xmath import Num

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

_TWO_PI = 2.0 * math.pi


def wrap_pi(angle: Num) -> Num:
    """Wrap an angle to (-π, π] (SPEC §1: yaw errors); elementwise on arrays."""
    wrapped = xmath.fmod(angle + math.pi, _TWO_PI)
    return xmath.where(wrapped <= 0.0, wrapped + _TWO_PI, wrapped) - math.pi


def euler_to_quat(roll: float, pitch: float, yaw: float) -> Quat:
    """ZYX Euler angles (rad) to the body-to-NED quaternion (w, x, y, z)."""
    cr, sr = xmath.cos(0.5 * roll), xmath.sin(0.5 * roll)
    cp, sp = xmath.cos(0.5 * pitch), xmath.sin(0.5 * pitch)
    cy, sy = xmath.cos(0.5 * yaw), xmath.sin(0.5 * yaw)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def euler_to_quat_array(euler: np.ndarray) -> np.ndarray:
    """`euler_to_quat` over rows of (roll, pitch, yaw): an (n, 4) array of (w, x, y, z)."""
    half = 0.5 * np.asarray(euler, dtype=float)
    cr, sr = np.cos(half[:, 0]), np.sin(half[:, 0])
    cp, sp = np.cos(half[:, 1]), np.sin(half[:, 1])
    cy, sy = np.cos(half[:, 2]), np.sin(half[:, 2])
    return np.column_stack(
        (
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        )
    )


def quat_to_euler(q_wxyz: Quat) -> Vec3:
    """Body-to-NED quaternion (w, x, y, z) to ZYX Euler angles (roll, pitch, yaw), rad.

    Elementwise when the components are arrays (a batch of vehicles)."""
    w, x, y, z = q_wxyz
    roll = xmath.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = xmath.asin(xmath.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return roll, pitch, quat_yaw(q_wxyz)


def quat_yaw(q_wxyz: Quat) -> Num:
    """The yaw of `quat_to_euler`, alone."""
    w, x, y, z = q_wxyz
    return xmath.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quat_multiply(a: Quat, b: Quat) -> Quat:
    """Hamilton product a ⊗ b of (w, x, y, z) quaternions."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def quat_conjugate(q_wxyz: Quat) -> Quat:
    """The inverse rotation of a unit quaternion."""
    return q_wxyz[0], -q_wxyz[1], -q_wxyz[2], -q_wxyz[3]


def quat_to_matrix(q_wxyz: Quat) -> Mat3:
    """Rotation matrix R (body to NED) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q_wxyz
    return (
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def euler_to_matrix(roll: Num, pitch: Num, yaw: Num) -> Mat3:
    """R = Rz(ψ) Ry(θ) Rx(φ), body to NED (SPEC §1; the paper's R^T), elementwise over a
    batch."""
    cr, sr = xmath.cos(roll), xmath.sin(roll)
    cp, sp = xmath.cos(pitch), xmath.sin(pitch)
    cy, sy = xmath.cos(yaw), xmath.sin(yaw)
    return (
        (cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy),
        (cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy),
        (-sp, sr * cp, cr * cp),
    )


def matrix_to_quat(rot: Mat3) -> Quat:
    """Rotation matrix (body to NED) to a unit quaternion (w, x, y, z) with w ≥ 0."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rot
    trace = m00 + m11 + m22
    # Shepperd's method: divide by the largest of the four candidates for accuracy.
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = (0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        q = ((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        q = ((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        q = ((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)
    if q[0] < 0.0:
        q = (-q[0], -q[1], -q[2], -q[3])
    return q


def matrix_to_euler(rot: Mat3) -> Vec3:
    """Rotation matrix (body to NED) to ZYX Euler angles (roll, pitch, yaw)."""
    sin_pitch = -rot[2][0]
    pitch = math.asin(1.0 if sin_pitch > 1.0 else -1.0 if sin_pitch < -1.0 else sin_pitch)
    return math.atan2(rot[2][1], rot[2][2]), pitch, math.atan2(rot[1][0], rot[0][0])


def euler_rates_matrix(roll: float, pitch: float) -> Mat3:
    """W of `rates_frd = W euler_rates` (SPEC §1)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    return ((1.0, 0.0, -sp), (0.0, cr, cp * sr), (0.0, -sr, cp * cr))


def euler_rates_matrix_inv(roll: float, pitch: float) -> Mat3:
    """W⁻¹ of `euler_rates = W⁻¹ rates_frd`; singular at pitch = ±π/2."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, tp = math.cos(pitch), math.tan(pitch)
    return ((1.0, sr * tp, cr * tp), (0.0, cr, -sr), (0.0, sr / cp, cr / cp))


def body_rates_to_euler_rates(roll: float, pitch: float, rates_frd: Vec3) -> Vec3:
    """Euler rates (φ̇, θ̇, ψ̇) from body rates (p, q, r): W⁻¹ ω (SPEC §1)."""
    trig = (xmath.cos(roll), xmath.sin(roll), xmath.cos(pitch), xmath.sin(pitch))
    return euler_rates_from_trig(trig, rates_frd)


def euler_rates_from_trig(trig: tuple[Num, Num, Num, Num], rates_frd: Vec3) -> Vec3:
    """`body_rates_to_euler_rates` from (cos φ, sin φ, cos θ, sin θ), for a caller that has them."""
    cr, sr, cp, sp = trig
    p, q, r = rates_frd
    tp = sp / cp
    return p + (sr * q + cr * r) * tp, cr * q - sr * r, (sr * q + cr * r) / cp


def euler_rates_to_body_rates(roll: float, pitch: float, euler_rates: Vec3) -> Vec3:
    """Body rates (p, q, r) from Euler rates (φ̇, θ̇, ψ̇): W Θ̇ (SPEC §1)."""
    droll, dpitch, dyaw = euler_rates
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    return droll - sp * dyaw, cr * dpitch + cp * sr * dyaw, -sr * dpitch + cp * cr * dyaw


def ned_to_enu(vec_ned: Vec3) -> Vec3:
    """A world vector from NED (north, east, down) to ENU (east, north, up)."""
    return vec_ned[1], vec_ned[0], -vec_ned[2]


def enu_to_ned(vec_enu: Vec3) -> Vec3:
    """A world vector from ENU (east, north, up) to NED (north, east, down)."""
    return vec_enu[1], vec_enu[0], -vec_enu[2]


def frd_to_flu(vec_frd: Vec3) -> Vec3:
    """A body vector from FRD (forward, right, down) to FLU (forward, left, up)."""
    return vec_frd[0], -vec_frd[1], -vec_frd[2]


def flu_to_frd(vec_flu: Vec3) -> Vec3:
    """A body vector from FLU (forward, left, up) to FRD (forward, right, down)."""
    return vec_flu[0], -vec_flu[1], -vec_flu[2]
