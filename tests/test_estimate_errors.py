"""The estimate's slow errors (NoiseParams: Gauss–Markov position, velocity and heading
errors, a heading offset, the drift of a consistent estimate) in the disturbance source."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smc_offboard.sim.disturbances import DisturbanceSource
from smc_offboard.sim.scenario import DisturbanceParams, NoiseParams

DT = 0.002
QUIET = NoiseParams(position_m=0.0, velocity_mps=0.0, angle_rad=0.0, rate_radps=0.0)


def _noise(noise: NoiseParams, steps: int, seed: int = 5, block: int = 4096) -> np.ndarray:
    source = DisturbanceSource(DisturbanceParams(noise=noise), seed, DT)
    return np.vstack(
        [source.block_arrays(k, min(block, steps - k))[0] for k in range(0, steps, block)]
    )


def test_gauss_markov_errors_have_their_sigma_and_correlation_time() -> None:
    noise = dataclasses.replace(
        QUIET, position_bias_m=(0.2, 0.1, 0.3), heading_bias_rad=0.05, bias_tau_s=0.5
    )
    n = _noise(noise, 500_000)  # 1000 s: 2000 correlation times
    assert n[:, [0, 1, 2, 8]].std(0) == pytest.approx([0.2, 0.1, 0.3, 0.05], rel=0.05)
    lag = round(0.5 / DT)
    r = np.corrcoef(n[:-lag, 0], n[lag:, 0])[0, 1]
    assert r == pytest.approx(math.exp(-1.0), abs=0.05)
    assert not n[:, [3, 4, 5, 6, 7, 9, 10, 11]].any()


def test_errors_do_not_depend_on_block_size_and_leave_white_noise_alone() -> None:
    slow = dataclasses.replace(
        NoiseParams(),
        velocity_bias_mps=(0.1, 0.1, 0.1),
        heading_offset_rad=0.03,
        drift_mps=(0.1, 0, 0),
    )
    a, b = _noise(slow, 20_000, block=4096), _noise(slow, 20_000, block=777)
    assert np.array_equal(a, b)
    white = _noise(NoiseParams(), 20_000)
    untouched = [6, 7, 9, 10, 11]
    assert np.array_equal(a[:, untouched], white[:, untouched])
    assert np.allclose(a[:, 8] - white[:, 8], 0.03)


def test_a_consistent_estimate_drifts_by_its_velocity_error() -> None:
    """The drift's position error is its velocity error integrated (with a leak): Δp ≈ ∫ e_v dt
    over a time short against the leak."""
    noise = dataclasses.replace(QUIET, drift_mps=(0.1, 0.0, 0.0), drift_tau_s=1e5)
    n = _noise(noise, 10_000)
    integral = np.cumsum(n[:, 3]) * DT
    assert n[:, 0] == pytest.approx(integral, abs=2e-3)
    assert np.ptp(n[:, 0]) > 0.02
