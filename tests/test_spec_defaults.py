"""SPEC conformance of defaults: one default for `integral_form`, the spec's leak (SPEC §5)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import yaml

from smc_offboard.config import bundled_configs_dir, default_scenario_path, load
from smc_offboard.control.gains import LEAK, CascadeGains, ControllerParams, StaGains
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.sim.scenario import Scenario

CHANNELS = ("z", "roll", "pitch", "yaw")


def test_every_sta_default_is_the_leak() -> None:
    assert StaGains().integral_form == LEAK
    cascade = CascadeGains()
    assert [getattr(cascade, c).integral_form for c in CHANNELS] == [LEAK] * 4
    assert ControllerParams().gains == cascade
    assert Scenario().controller.gains == cascade
    assert load(Scenario, default_scenario_path()).controller.gains == cascade


def _table_two_without_the_key(tmp_path: Path) -> Path:
    data = yaml.safe_load((bundled_configs_dir() / "gains" / "paper.yaml").read_text())
    for channel in CHANNELS:
        del data["gains"][channel]["integral_form"]
    path = tmp_path / "table_two.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_a_gains_file_without_integral_form_flies_table_two(tmp_path: Path) -> None:
    """The issue's case: Table II written out without the key flew Moreno–Osorio (3.845 m)."""
    path = _table_two_without_the_key(tmp_path)
    paper = load(ControllerParams, bundled_configs_dir() / "gains" / "paper.yaml")
    assert load(ControllerParams, path) == paper
    config, _ = load_fly_config(None, None)
    assert dataclasses.replace(config, controller=load(ControllerParams, path)) == config
