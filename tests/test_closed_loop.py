"""Closed loop on the SPEC §7 paper scenario, fixed seed (the issue's acceptance figures)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pinned import assert_pinned, pinned

from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, simulate


@pytest.fixture(scope="module")
def paper_result(paper_scenario: Scenario):
    return simulate(paper_scenario)


def test_paper_scenario_flies_the_generated_figures(paper_result) -> None:
    # docs/results/paper.md's 0.116 m, to the last bit (the paper's own threshold is 0.20 m).
    assert paper_result.exit_status is ExitStatus.COMPLETED, paper_result.reason
    assert paper_result.sim_time_s == pytest.approx(50.0)
    metrics = paper_result.metrics
    assert_pinned(metrics.as_dict(), pinned("paper", "paper_split"))
    assert metrics.rms_position_error_m >= metrics.mean_position_error_m
    assert metrics.max_position_error_m >= metrics.rms_position_error_m
    assert np.all(np.isfinite(paper_result.records.forces_cmd))


def test_the_square_is_actually_flown(paper_result) -> None:
    rec = paper_result.records
    # The vehicle visits every corner of the 4 m square and ends near home.
    for corner in [(4.0, 0.0), (4.0, 4.0), (0.0, 4.0)]:
        distance = np.linalg.norm(rec.pos_ned[:, :2] - corner, axis=1)
        assert distance.min() < 0.3
    assert np.linalg.norm(rec.pos_ned[-1, :2]) < 0.3
    assert np.degrees(rec.euler_ref[-1, 2]) == pytest.approx(270.0)


def test_same_seed_same_result_other_seed_other_noise(
    paper_scenario: Scenario, paper_result
) -> None:
    again = simulate(paper_scenario, duration_s=8.0)
    np.testing.assert_array_equal(
        again.records.pos_ned, paper_result.records.pos_ned[: len(again.records.t_s)]
    )
    other = simulate(paper_scenario, seed=2, duration_s=8.0)
    assert not np.array_equal(other.records.pos_ned, again.records.pos_ned)


def test_heavier_plant_still_completes(paper_scenario: Scenario) -> None:
    heavy = dataclasses.replace(
        paper_scenario, plant=dataclasses.replace(paper_scenario.plant, mass_scale=1.2)
    )
    result = simulate(heavy)
    assert result.exit_status is ExitStatus.COMPLETED, result.reason
    # docs/results/paper.md's "20 % heavier … completes at 0.143 m", to its printed digits.
    assert result.metrics.mean_position_error_m == pytest.approx(0.143, abs=5e-4)


def test_offboard_split_flies_the_square(paper_scenario: Scenario) -> None:
    offboard = dataclasses.replace(
        paper_scenario, rates=dataclasses.replace(paper_scenario.rates, split="offboard")
    )
    result = simulate(offboard)
    assert result.exit_status is ExitStatus.COMPLETED, result.reason
    assert_pinned(result.metrics.as_dict(), pinned("paper", "offboard_split"))


def test_divergence_ends_the_run_with_a_reason(paper_scenario: Scenario) -> None:
    # A rotor limit far below hover: the vehicle falls and the run says so.
    weak = dataclasses.replace(paper_scenario.plant.vehicle, rotor_force_max_n=2.0)
    scenario = dataclasses.replace(
        paper_scenario,
        plant=dataclasses.replace(paper_scenario.plant, vehicle=weak),
        max_position_error_m=5.0,
    )
    result = simulate(scenario)
    assert result.exit_status is ExitStatus.DIVERGED
    assert "exceeds 5.0 m" in result.reason
    assert result.sim_time_s < 5.0
