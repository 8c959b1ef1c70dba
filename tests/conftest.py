"""Shared fixtures: the bundled paper configuration, flights against the mock."""

from __future__ import annotations

import pytest
from flight_helpers import CONFIG, SQUARE, flying  # noqa: F401 - a fixture for every module

from smc_offboard.config import default_scenario_path, load
from smc_offboard.offboard.demo import run_demo
from smc_offboard.sim.scenario import Scenario


@pytest.fixture(scope="session")
def paper_scenario() -> Scenario:
    """The SPEC §7 paper scenario from configs/."""
    return load(Scenario, default_scenario_path())


@pytest.fixture(scope="session")
def px4_demo():
    """The fault-free paper square over UDP against the PX4 mock, lockstep (once per run)."""
    return run_demo(CONFIG, SQUARE, autopilot="px4", scenario=default_scenario_path())
