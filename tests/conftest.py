"""Shared fixtures: the bundled paper configuration."""

from __future__ import annotations

import pytest

from smc_offboard.config import default_scenario_path, load
from smc_offboard.sim.scenario import Scenario


@pytest.fixture(scope="session")
def paper_scenario() -> Scenario:
    """The SPEC §7 paper scenario from configs/."""
    return load(Scenario, default_scenario_path())
