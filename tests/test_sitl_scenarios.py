"""The real SITLs' scenarios (configs/scenarios/px4_sih.yaml, arducopter_sitl.yaml): `fly`'s
outer loop over the stack's own attitude loop, in-process, with the client's thrust reaching
the vehicle through the hover-thrust normalization."""

from __future__ import annotations

import dataclasses

import pytest

from smc_offboard.config import bundled_configs_dir, load
from smc_offboard.control.atc_attitude import AtcAttitudeController
from smc_offboard.control.pid_attitude import PidAttitudeController
from smc_offboard.control.state import VehicleState, hover_reference
from smc_offboard.sim.scenario import (
    DisturbanceParams,
    NoiseParams,
    RateParams,
    Scenario,
)
from smc_offboard.sim.simulator import ExitStatus, build_cascade, check_scenario, simulate
from smc_offboard.trajectory import TrajectoryParams

SCENARIOS = bundled_configs_dir() / "scenarios"
STACKS = {
    "px4_sih.yaml": (PidAttitudeController, 1.0),
    "arducopter_sitl.yaml": (AtcAttitudeController, 3.0),
}


@pytest.mark.parametrize("name", list(STACKS))
def test_the_outer_loop_flies_the_client_model_over_the_stacks_loop(name: str) -> None:
    scenario = load(Scenario, SCENARIOS / name)
    inner, mass = STACKS[name]
    cascade = build_cascade(scenario, 0.01)
    assert isinstance(cascade.inner, inner)
    assert cascade.outer.thrust_max_n == scenario.client_vehicle.thrust_max_n
    assert cascade.thrust_gain == pytest.approx(mass / scenario.client_vehicle.mass_kg)
    assert check_scenario(scenario) == []
    paper_split = dataclasses.replace(scenario, rates=RateParams())
    assert [key for key, _ in check_scenario(paper_split)] == ["onboard"]


@pytest.mark.parametrize("name", list(STACKS))
def test_at_hover_the_stacks_loop_gets_its_vehicles_weight(name: str) -> None:
    """The client's τ1 for its own model's hover (4 kg) reaches the stack's loop as the stack's
    vehicle's weight (m_vehicle / m_client of it), so the rotors share that weight."""
    scenario = load(Scenario, SCENARIOS / name)
    cascade = build_cascade(scenario, 0.01)
    still = VehicleState((0.0, 0.0, -2.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    cascade.reset(still)
    assert cascade.update_outer(0.0, still, hover_reference((0.0, 0.0, -2.0)))
    assert cascade.update_inner(0.0, still, hover_reference((0.0, 0.0, -2.0)), 0.004)
    assert -cascade.outer.thrust_n == pytest.approx(scenario.client_vehicle.weight_n, rel=1e-3)
    assert sum(cascade.forces) == pytest.approx(scenario.vehicle.weight_n, rel=1e-3)


@pytest.mark.parametrize("name", list(STACKS))
def test_a_quiet_hover_holds(name: str) -> None:
    scenario = load(Scenario, SCENARIOS / name)
    quiet = dataclasses.replace(
        scenario,
        disturbances=DisturbanceParams(noise=NoiseParams(0.0, 0.0, 0.0, 0.0)),
        trajectory=TrajectoryParams(kind="hover", hover_s=10.0),
        controller=load(Scenario, SCENARIOS / "paper_tuned.yaml").controller,
    )
    result = simulate(quiet)
    assert result.exit_status is ExitStatus.COMPLETED
    assert result.metrics.max_position_error_m < 0.05


def test_a_batch_over_px4s_loop_flies_each_member_as_its_single_run() -> None:
    from smc_offboard.sim.simulator import simulate_batch

    scenario = load(Scenario, SCENARIOS / "px4_sih.yaml")
    members = [dataclasses.replace(scenario, seed=seed) for seed in (3, 4)]
    batch = simulate_batch(members, duration_s=8.0)
    for member, result in zip(members, batch):
        single = simulate(member, duration_s=8.0)
        assert result.metrics.mean_position_error_m == single.metrics.mean_position_error_m


def test_a_batch_over_arducopters_loop_flies_its_members_one_by_one() -> None:
    from smc_offboard.sim.simulator import simulate_batch

    scenario = load(Scenario, SCENARIOS / "arducopter_sitl.yaml")
    members = [dataclasses.replace(scenario, seed=seed) for seed in (3, 4)]
    batch = simulate_batch(members, duration_s=8.0)
    singles = [simulate(member, duration_s=8.0).metrics for member in members]
    assert [r.metrics for r in batch] == singles
    assert singles[0] != singles[1]  # the seeds differ, so the members do
