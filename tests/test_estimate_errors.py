"""The estimate's slow errors (NoiseParams: Gauss–Markov position, velocity and heading
errors, a heading offset, the drift of a consistent estimate) in the disturbance source, and
the settling error that the heading and the motion drive (`SettlingError`)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
import pytest

from sitl_mock.vehicle import SimVehicle
from smc_offboard.config import load, sitl_scenario_path
from smc_offboard.params import stack
from smc_offboard.sim.disturbances import DisturbanceSource
from smc_offboard.sim.scenario import DisturbanceParams, NoiseParams, Scenario
from smc_offboard.sim.sensors import settling_error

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


SETTLING = dataclasses.replace(
    QUIET,
    velocity_offset_frd_mps=(-0.02, 0.03),
    offset_tau_s=2.0,
    drift_tau_s=1.0,
)


def _settle(
    noise: NoiseParams,
    yaws: Sequence[float] | np.ndarray,
    vels: Sequence[Sequence[float]] | np.ndarray,
    dt: float = DT,
) -> np.ndarray:
    """Rows of `SettlingError.add` on zero noise, one per (yaw, NED velocity) step."""
    error = settling_error(noise)
    assert error is not None
    return np.array(
        [error.add([0.0] * 12, k * dt, yaw, vel) for k, (yaw, vel) in enumerate(zip(yaws, vels))]
    )


def test_the_settling_error_starts_settled_and_turns_with_the_heading() -> None:
    """At rest it is the offset turned to the heading (position: the leak times it); after a
    90° turn it moves to the turned offset with its time constant."""
    tau_steps = round(SETTLING.offset_tau_s / DT)
    yaws = [0.0] * 10 + [math.pi / 2] * (8 * tau_steps)
    rows = _settle(SETTLING, yaws, [(0.0, 0.0, 0.0)] * len(yaws))
    assert rows[0, [3, 4]] == pytest.approx([-0.02, 0.03])
    assert rows[0, [0, 1]] == pytest.approx([-0.02, 0.03])  # leak 1 s
    # Heading east: forward is east, right is south.
    turned = np.array([-0.03, -0.02])
    start = np.array([-0.02, 0.03])
    after_tau = rows[10 + tau_steps, [3, 4]]
    assert after_tau == pytest.approx(turned + (start - turned) * math.exp(-1.0), abs=2e-4)
    left = (start - turned) * math.exp(-(len(yaws) - 11) / tau_steps)
    assert rows[-1, [3, 4]] == pytest.approx(turned + left, abs=2e-6)
    assert rows[-1, [0, 1]] == pytest.approx(turned * SETTLING.drift_tau_s, abs=2e-4)
    assert not rows[:, [2, 5, 6, 7, 8, 9, 10, 11]].any()


def test_motion_pushes_the_settling_error_and_the_position_trails() -> None:
    """A change of velocity Δv leaves `offset_from_acceleration_s` times it (along and to the
    right), which settles away; a steady velocity holds τ times `offset_from_velocity_per_s`
    of it; the position trails by `position_lag_s` of the velocity."""
    noise = dataclasses.replace(
        QUIET,
        offset_from_acceleration_s=(0.02, -0.01),
        offset_from_velocity_per_s=(0.003, 0.004),
        offset_tau_s=2.0,
        position_lag_s=0.02,
    )
    steps = 20 * round(noise.offset_tau_s / DT)
    vels = [(0.0, 0.0, 0.0)] + [(1.0, 0.0, 0.0)] * steps  # a step to 1 m/s north
    rows = _settle(noise, [0.3] * len(vels), vels)
    # Right of north is east: the cross part (-0.01) goes to y.
    assert rows[1, [3, 4]] == pytest.approx([0.02, -0.01], abs=1e-5)
    steady = noise.offset_tau_s * np.array([0.003, 0.004])
    assert rows[-1, [3, 4]] == pytest.approx(steady, rel=1e-3)
    # p = e_p − ℓ v, e_p settled at τ_p e_v (drift_tau_s 2 s, QUIET's default).
    assert rows[-1, [0, 1]] == pytest.approx(steady * QUIET.drift_tau_s - [0.02, 0.0], rel=1e-3)


def test_the_settling_error_runs_a_batch_as_its_members() -> None:
    other = dataclasses.replace(SETTLING, velocity_offset_frd_mps=(0.01, -0.005))
    batch = settling_error(stack([SETTLING, other]))
    assert batch is not None
    yaws = np.linspace(0.0, 3.0, 500)
    vels = np.column_stack([np.sin(yaws), np.cos(2 * yaws), 0 * yaws])
    rows = []
    zeros = [np.zeros(2)] * 12
    for k in range(len(yaws)):
        both = np.repeat(vels[k][:, None], 2, axis=1)
        rows.append(np.array(batch.add(zeros, k * DT, np.full(2, yaws[k]), both)))
    assert not zeros[0].any()  # the noise row it was given is left as it was
    for member, noise in enumerate((SETTLING, other)):
        alone = _settle(noise, yaws, vels)
        assert np.array(rows)[:, :, member] == pytest.approx(alone, abs=1e-15)


def test_no_settling_error_without_its_keys() -> None:
    assert settling_error(NoiseParams()) is None
    assert settling_error(dataclasses.replace(QUIET, position_lag_s=0.01)) is not None


def test_the_arducopter_world_reports_its_settled_velocity_error_at_rest() -> None:
    """The mock's ArduCopter flavour, on the ground heading north: the estimate's velocity is
    the scenario's heading-fixed offset (plus its 5 mm/s drift)."""
    scenario = load(Scenario, sitl_scenario_path("ardupilot"))
    vehicle = SimVehicle(scenario, onboard="atc")
    vehicle.step(None, 0.0)
    forward, right = scenario.disturbances.noise.velocity_offset_frd_mps
    measured = vehicle.measured.vel_ned
    drift = scenario.disturbances.noise.drift_mps
    assert measured[0] == pytest.approx(forward, abs=2 * drift[0])
    assert measured[1] == pytest.approx(right, abs=2 * drift[1])
