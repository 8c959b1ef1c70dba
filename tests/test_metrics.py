"""SPEC §7 metrics on signals with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from smc_offboard.sim.metrics import chattering_p2p, compute_metrics, wrap_pi_array
from smc_offboard.sim.scenario import MetricParams


def test_chattering_of_a_fast_square_wave_on_a_slow_ramp() -> None:
    t = np.arange(0, 50, 0.004)
    slow = 10.0 + 0.05 * t  # removed by the moving average
    wave = 0.4 * np.sign(np.sin(2 * np.pi * 25.0 * t + 0.1))
    forces = np.column_stack([slow, slow + wave, slow, slow + 0.5 * wave])
    assert chattering_p2p(t, forces, (5.0, 45.0), 0.5) == pytest.approx(0.8, abs=0.02)
    # Smooth signals chatter nothing.
    assert chattering_p2p(t, np.column_stack([slow] * 4), (5.0, 45.0), 0.5) < 1e-9


def test_chattering_only_counts_the_window() -> None:
    t = np.arange(0, 50, 0.004)
    forces = np.full((len(t), 4), 10.0)
    forces[(t > 2.0) & (t < 2.1), 0] = 20.0  # a kick before the square starts
    assert chattering_p2p(t, forces, (5.0, 45.0), 0.5) < 1e-9
    assert chattering_p2p(t, forces, (0.0, 45.0), 0.5) > 5.0


def test_position_and_yaw_errors() -> None:
    t = np.arange(0, 20, 0.004)
    ref = np.zeros((len(t), 3))
    pos = ref.copy()
    pos[:, 0] = np.where(t >= 5.0, 0.3, 5.0)  # big error before start_s is ignored
    pos[:, 1] = np.where(t >= 5.0, 0.4, 0.0)
    yaw_ref = np.full(len(t), np.pi - 0.01)
    yaw = np.full(len(t), -np.pi + 0.01)  # 0.02 rad apart across the wrap
    metrics = compute_metrics(
        t,
        pos,
        ref,
        yaw,
        yaw_ref,
        np.full((len(t), 4), 9.81),
        MetricParams(start_s=5.0, chattering_end_s=20.0),
    )
    assert metrics.mean_position_error_m == pytest.approx(0.5)
    assert metrics.rms_position_error_m == pytest.approx(0.5)
    assert metrics.max_position_error_m == pytest.approx(0.5)
    assert metrics.rms_yaw_error_rad == pytest.approx(0.02)
    assert metrics.chattering_p2p_n == pytest.approx(0.0, abs=1e-9)


def test_wrap_pi_array() -> None:
    angles = np.array([0.0, np.pi, -np.pi, 3 * np.pi / 2, -3 * np.pi / 2, 7.0])
    wrapped = wrap_pi_array(angles)
    assert np.all(wrapped > -np.pi) and np.all(wrapped <= np.pi)
    np.testing.assert_allclose(np.exp(1j * wrapped), np.exp(1j * angles))


def test_saturated_time_counts_ticks_with_a_rotor_at_a_limit_after_start() -> None:
    t = np.arange(0, 20, 0.004)
    forces = np.full((len(t), 4), 9.81)
    forces[(t >= 2.0) & (t < 3.0), 0] = 0.0  # before start_s: not counted
    forces[(t >= 6.0) & (t < 7.0), 1] = 19.62  # 1 s at f_max
    forces[(t >= 8.0) & (t < 8.5), 2] = 0.0  # 0.5 s at zero
    zeros = np.zeros((len(t), 3))
    metrics = compute_metrics(
        t, zeros, zeros, t * 0, t * 0, forces, MetricParams(start_s=5.0), force_max_n=19.62
    )
    assert metrics.saturated_s == pytest.approx(1.5, abs=0.005)
