"""The scenario a command flies: a checked file, a campaign's member, `--set KEY=VALUE`."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from smc_offboard.config import ConfigError, load
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import check_scenario


def load_scenario(path: Path) -> Scenario:
    """Load and check a scenario; problems are `ConfigError`s naming the file and key."""
    scenario = load(Scenario, path)
    for key, message in check_scenario(scenario):
        raise ConfigError(path, key, message)
    return scenario


def scenario_for(config: Path, seed: int | None) -> Scenario:
    """The scenario a file describes; for a campaign file (one with `draws`), its member `seed`
    (default: the campaign's first member)."""
    from smc_offboard.campaign.spec import is_campaign, load_campaign

    if not is_campaign(config):
        return load_scenario(config)
    campaign = load_campaign(config)
    scenario, _ = campaign.member(campaign.seed if seed is None else seed)
    return scenario


def set_key(scenario: Scenario, item: str) -> Scenario:
    """`scenario` with `--set KEY=VALUE` applied (VALUE in YAML syntax, validated as in a file)."""
    import yaml

    from smc_offboard.campaign.spec import replace_key
    from smc_offboard.config import convert, field_at

    key, sep, text = item.partition("=")
    if not sep or not key:
        raise ConfigError(None, "--set", f"expected KEY=VALUE, got {item!r}")
    tp, meta = field_at(Scenario, key, None, f"--set {key}")
    if dataclasses.is_dataclass(tp):
        raise ConfigError(None, f"--set {key}", f"{key!r} is a group of keys; set its members")
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(None, f"--set {key}", f"not a YAML value: {exc}") from None
    return replace_key(scenario, key, convert(tp, raw, meta, None, f"--set {key}"))
