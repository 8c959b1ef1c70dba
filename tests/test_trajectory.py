"""Reference trajectories (SPEC §7): the paper square, hover, waypoints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smc_offboard.trajectory import Curve, Segment, Trajectory, hover, paper_square


def test_paper_square_corners_and_yaw_schedule() -> None:
    traj = paper_square()
    assert traj.duration_s == pytest.approx(50.0)
    times = [0.0, 5.0, 15.0, 25.0, 35.0, 45.0, 50.0, 60.0]
    corners = [(0, 0), (0, 0), (4, 0), (4, 4), (0, 4), (0, 0), (0, 0), (0, 0)]
    samples = traj.sample(times)
    np.testing.assert_allclose(samples.pos_ned[:, :2], corners, atol=1e-12)
    np.testing.assert_allclose(samples.pos_ned[:, 2], -2.0)
    # At rest at every corner.
    np.testing.assert_allclose(samples.vel_ned, 0.0, atol=1e-12)
    np.testing.assert_allclose(samples.acc_ned, 0.0, atol=1e-12)
    yaw = traj.sample([4.0, 10.0, 17.0, 27.0, 37.0, 47.0]).yaw
    np.testing.assert_allclose(np.degrees(yaw), [0, 0, 90, 180, 270, 270], atol=1e-9)
    # The turn on side 2 is a 2 s quintic at the side's start: halfway at 16 s.
    assert math.degrees(traj.at(16.0).yaw) == pytest.approx(45.0)
    assert traj.at(16.0).yaw_rate == pytest.approx(1.875 * (math.pi / 2) / 2.0)


def test_quintic_side_peak_velocity_and_midpoint() -> None:
    ref = paper_square().at(10.0)  # middle of side 1
    assert ref.pos_ned[0] == pytest.approx(2.0)
    assert ref.vel_ned[0] == pytest.approx(1.875 * 4.0 / 10.0)
    assert ref.acc_ned[0] == pytest.approx(0.0, abs=1e-12)


def test_derivatives_match_finite_differences() -> None:
    traj = paper_square()
    t = np.linspace(0.0, 52.0, 5201)
    h = 1e-5
    s, s_plus, s_minus = traj.sample(t), traj.sample(t + h), traj.sample(t - h)
    np.testing.assert_allclose((s_plus.pos_ned - s_minus.pos_ned) / (2 * h), s.vel_ned, atol=1e-5)
    np.testing.assert_allclose((s_plus.vel_ned - s_minus.vel_ned) / (2 * h), s.acc_ned, atol=1e-4)
    np.testing.assert_allclose((s_plus.yaw - s_minus.yaw) / (2 * h), s.yaw_rate, atol=1e-5)
    np.testing.assert_allclose((s_plus.yaw_rate - s_minus.yaw_rate) / (2 * h), s.yaw_acc, atol=1e-4)


def test_hover_is_constant() -> None:
    samples = hover((1.0, 2.0, -3.0), 10.0, yaw=0.5).sample(np.linspace(0, 20, 101))
    np.testing.assert_allclose(samples.pos_ned, np.tile([1.0, 2.0, -3.0], (101, 1)))
    np.testing.assert_allclose(samples.yaw, 0.5)
    assert not samples.vel_ned.any() and not samples.acc_ned.any()


def test_waypoints_and_bad_segments() -> None:
    traj = Trajectory(
        (0, 0, -1), 0.0, [Segment((0, 0, -3), 4.0, 0.0), Segment((2, 0, -3), 2.0, 1.0, 1.0)]
    )
    assert traj.at(4.0).pos_ned == pytest.approx((0, 0, -3))
    assert traj.at(6.0).pos_ned == pytest.approx((2, 0, -3))
    assert traj.at(5.0).yaw == pytest.approx(1.0)
    with pytest.raises(ValueError, match="duration_s"):
        Trajectory((0, 0, 0), 0.0, [Segment((1, 0, 0), 0.0, 0.0)])
    with pytest.raises(ValueError, match="yaw_duration_s"):
        Trajectory((0, 0, 0), 0.0, [Segment((1, 0, 0), 1.0, 0.0, 2.0)])


@pytest.mark.parametrize("kind", ["circle", "figure_eight"])
def test_curves_start_and_end_at_rest_at_the_start_and_their_derivatives_agree(kind: str) -> None:
    curve = Curve(kind, (1.0, -1.0, -2.0), 2.0, 20.0, laps=2, ramp_s=5.0)
    assert curve.duration_s == pytest.approx(5.0 + 2 * 20.0 + 5.0 + 5.0)
    t = np.arange(0.0, curve.duration_s, 0.001)
    ref = curve.sample(t)
    for samples in (ref.pos_ned[0], ref.pos_ned[-1]):
        assert samples == pytest.approx([1.0, -1.0, -2.0], abs=1e-9)
    assert np.abs(ref.vel_ned[[0, -1]]).max() == 0.0
    for axis in (0, 1):
        vel = np.gradient(ref.pos_ned[:, axis], t)
        acc = np.gradient(ref.vel_ned[:, axis], t)
        assert np.abs(vel - ref.vel_ned[:, axis])[2:-2].max() < 1e-6
        assert np.abs(acc - ref.acc_ned[:, axis])[2:-2].max() < 1e-6
    assert np.abs(ref.vel_ned[:, 2]).max() == 0.0
    # At full speed the circle's speed is 2π R / period.
    mid = (t > 20.0) & (t < 30.0)
    speed = np.hypot(ref.vel_ned[mid, 0], ref.vel_ned[mid, 1])
    if kind == "circle":
        assert speed == pytest.approx(2 * np.pi * 2.0 / 20.0)


def test_curves_refuse_a_ramp_longer_than_their_laps() -> None:
    with pytest.raises(ValueError, match="ramp_s"):
        Curve("circle", (0.0, 0.0, -2.0), 2.0, 4.0, laps=1, ramp_s=5.0)
