"""Frames module against scipy's Rotation and against its own inverses (SPEC §1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from smc_offboard import frames

RNG = np.random.default_rng(7)
# ZYX angles away from gimbal lock: roll, yaw anywhere, |pitch| < 85°.
ANGLES = [
    (RNG.uniform(-math.pi, math.pi), RNG.uniform(-1.48, 1.48), RNG.uniform(-math.pi, math.pi))
    for _ in range(200)
]


def _scipy(roll: float, pitch: float, yaw: float) -> Rotation:
    return Rotation.from_euler("ZYX", [yaw, pitch, roll])


def _same_quat(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return np.allclose(a, b, atol=1e-12) or np.allclose(a, -b, atol=1e-12)


@pytest.mark.parametrize("roll,pitch,yaw", ANGLES)
def test_euler_conversions_match_scipy(roll: float, pitch: float, yaw: float) -> None:
    rot = _scipy(roll, pitch, yaw)
    x, y, z, w = rot.as_quat()
    q = frames.euler_to_quat(roll, pitch, yaw)
    assert _same_quat(q, (w, x, y, z))
    np.testing.assert_allclose(
        frames.euler_to_matrix(roll, pitch, yaw), rot.as_matrix(), atol=1e-12
    )
    np.testing.assert_allclose(frames.quat_to_matrix(q), rot.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(frames.quat_to_euler(q), (roll, pitch, yaw), atol=1e-9)
    matrix = frames.euler_to_matrix(roll, pitch, yaw)
    np.testing.assert_allclose(frames.matrix_to_euler(matrix), (roll, pitch, yaw), atol=1e-9)
    assert _same_quat(frames.matrix_to_quat(matrix), q)
    assert frames.matrix_to_quat(matrix)[0] >= 0.0


def test_random_rotations_round_trip_through_quaternions() -> None:
    for rot in Rotation.random(300, random_state=3):
        x, y, z, w = rot.as_quat()
        matrix = frames.quat_to_matrix((w, x, y, z))
        np.testing.assert_allclose(matrix, rot.as_matrix(), atol=1e-12)
        assert _same_quat(frames.matrix_to_quat(matrix), (w, x, y, z))
        yaw, pitch, roll = rot.as_euler("ZYX")
        np.testing.assert_allclose(
            frames.quat_to_euler((w, x, y, z)), (roll, pitch, yaw), atol=1e-7
        )


def test_known_rotation_body_x_to_east_at_yaw_90() -> None:
    # GIVEN yaw = 90° WHEN the body x axis is mapped to NED THEN it points east.
    matrix = np.array(frames.euler_to_matrix(0.0, 0.0, math.pi / 2))
    np.testing.assert_allclose(matrix @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    # Positive roll is right side down: body y (right) tilts toward +down.
    matrix = np.array(frames.euler_to_matrix(0.3, 0.0, 0.0))
    assert (matrix @ [0.0, 1.0, 0.0])[2] > 0.0
    # Positive pitch is nose up: body x tilts toward −down.
    matrix = np.array(frames.euler_to_matrix(0.0, 0.3, 0.0))
    assert (matrix @ [1.0, 0.0, 0.0])[2] < 0.0


@pytest.mark.parametrize("roll,pitch,yaw", ANGLES[:50])
def test_w_times_w_inverse_is_identity(roll: float, pitch: float, yaw: float) -> None:
    w = np.array(frames.euler_rates_matrix(roll, pitch))
    w_inv = np.array(frames.euler_rates_matrix_inv(roll, pitch))
    np.testing.assert_allclose(w @ w_inv, np.eye(3), atol=1e-9)
    rates = RNG.normal(size=3)
    euler_rates = frames.body_rates_to_euler_rates(roll, pitch, tuple(rates))
    np.testing.assert_allclose(euler_rates, w_inv @ rates, atol=1e-9)
    np.testing.assert_allclose(
        frames.euler_rates_to_body_rates(roll, pitch, euler_rates), rates, atol=1e-9
    )


@pytest.mark.parametrize("roll,pitch,yaw", ANGLES[:50])
def test_euler_rates_match_finite_difference(roll: float, pitch: float, yaw: float) -> None:
    # ω is the body rate: R(t + h) = R(t) exp(h [ω]×). The Euler angles' change over h
    # must equal W⁻¹ ω h.
    rates = RNG.normal(size=3)
    h = 1e-6
    rot = _scipy(roll, pitch, yaw) * Rotation.from_rotvec(rates * h)
    yaw2, pitch2, roll2 = rot.as_euler("ZYX")
    diff = np.array([frames.wrap_pi(roll2 - roll), pitch2 - pitch, frames.wrap_pi(yaw2 - yaw)])
    np.testing.assert_allclose(
        diff / h, frames.body_rates_to_euler_rates(roll, pitch, tuple(rates)), rtol=1e-4, atol=1e-4
    )


def test_wrap_pi_range_and_values() -> None:
    for angle in np.linspace(-20.0, 20.0, 4001):
        wrapped = frames.wrap_pi(float(angle))
        assert -math.pi < wrapped <= math.pi
        assert math.isclose(math.cos(wrapped), math.cos(angle), abs_tol=1e-9)
        assert math.isclose(math.sin(wrapped), math.sin(angle), abs_tol=1e-9)
    assert frames.wrap_pi(math.pi) == pytest.approx(math.pi)
    assert frames.wrap_pi(-math.pi) == pytest.approx(math.pi)
    assert frames.wrap_pi(3 * math.pi / 2) == pytest.approx(-math.pi / 2)


def test_ned_enu_and_frd_flu() -> None:
    assert frames.ned_to_enu((1.0, 2.0, 3.0)) == (2.0, 1.0, -3.0)
    assert frames.enu_to_ned(frames.ned_to_enu((1.0, 2.0, 3.0))) == (1.0, 2.0, 3.0)
    assert frames.frd_to_flu((1.0, 2.0, 3.0)) == (1.0, -2.0, -3.0)
    assert frames.flu_to_frd(frames.frd_to_flu((1.0, 2.0, 3.0))) == (1.0, 2.0, 3.0)


def test_euler_to_quat_array_matches_the_scalar_conversion() -> None:
    euler = np.random.default_rng(3).uniform(-1.5, 1.5, (200, 3))
    expected = np.array([frames.euler_to_quat(*row) for row in euler])
    np.testing.assert_allclose(frames.euler_to_quat_array(euler), expected, atol=1e-15)
