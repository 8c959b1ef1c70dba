"""The campaign sections' runs: the held-out validation, the robustness campaign and the
per-autopilot gains on held-out members of their pairing, per member, column-wise."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Sequence
from typing import Any

from smc_offboard.campaign.engine import Task, run_campaign, run_task
from smc_offboard.campaign.spec import Campaign, load_campaign
from smc_offboard.config import bundled_configs_dir
from smc_offboard.controllers import with_gains
from smc_offboard.figures.runs import ENTRANTS, entrant_scenario

MEMBER_METRICS = ("mean_position_error_m", "max_position_error_m", "chattering_p2p_n")


# Campaigns: held-out validation and the robustness campaign, per member.
VALIDATION_SETS = {
    "square": ("campaigns/validation_square.yaml", "held-out seeds, square"),
    "curves": ("campaigns/validation_curves.yaml", "held-out shapes, circle and figure-eight"),
    "wide": (
        "campaigns/validation_wide.yaml",
        "outside training: wider mass, inertia, wind, gusts, rotor lag; waypoints and curves",
    ),
}

VALIDATION_MEMBERS = 100

ROBUSTNESS = "campaigns/robustness.yaml"

ROBUSTNESS_MEMBERS = 1000


def entrant_campaign(path: str, name: str) -> Campaign:
    """A bundled campaign with entrant `name`'s gains in its base scenario."""
    campaign = load_campaign(bundled_configs_dir() / path)
    return dataclasses.replace(campaign, base=entrant_scenario(campaign.base, name))


def campaign_members(
    path: str, name: str, n: int, workers: int | None = None, members: Sequence[int] = ()
) -> dict[str, list]:
    """Members 0..n-1 (or `members`) of a campaign flown by entrant `name`, column-wise."""
    return flown_columns(
        entrant_campaign(path, name), ENTRANTS[name].controller_type, n, workers, members
    )


def flown_columns(
    campaign: Campaign,
    kind: str,
    n: int,
    workers: int | None = None,
    members: Sequence[int] = (),
) -> dict[str, list]:
    """Members 0..n-1 (or `members`) of `campaign` flown by controller `kind`, column-wise."""
    if members:
        rows = run_task(campaign, Task(kind, tuple(members)), None, 1.0)
    else:
        # One batch per worker: a batch's cost per step is mostly fixed, so bigger is faster.
        workers = workers or os.cpu_count() or 1
        rows = run_campaign(campaign, n, (kind,), workers=workers, batch_size=-(-n // workers))
    return {
        "member": [row["member"] for row in rows],
        "seed": [row["seed"] for row in rows],
        "failure": [row["failure"] for row in rows],
        **{key: [row[key] for row in rows] for key in MEMBER_METRICS},
    }


def campaign_figures(
    sets: dict[str, str], n: int, workers: int | None = None
) -> dict[str, dict[str, Any]]:
    """Per set and entrant: the members' figures."""
    return {
        f"{key}/{name}": campaign_members(path, name, n, workers)
        for key, path in sets.items()
        for name in ENTRANTS
    }


# The per-autopilot gains on held-out members of their pairing (docs/results/tuning.md):
# autopilot → (label, {set: (campaign, label)}, members).
PAIRING = {
    "px4": (
        "PX4 SIH",
        {
            "square": ("campaigns/px4_validation.yaml", "square, seeds 9100 on"),
            "curves": ("campaigns/px4_curves.yaml", "circles and figure-eights"),
        },
        100,
    ),
    "ardupilot": (
        "ArduCopter SITL",
        {
            "square": ("campaigns/ardupilot_validation.yaml", "square, seeds 9600 on"),
            "curves": ("campaigns/ardupilot_curves.yaml", "circles and figure-eights"),
        },
        20,
    ),
}


# entrant → (label, controller_type, gains file; None: the scenario's own, PX4's defaults)
PAIRING_ENTRANTS = {
    "default": ("SMC, `fly`'s default for it", "smc", "{autopilot}.yaml"),
    "tuned": ("SMC tuned on the paper model", "smc", "tuned.yaml"),
    "pid": ("PID outer loop, PX4 defaults", "pid", None),
}


def pairing_members(
    autopilot: str,
    key: str,
    entrant: str,
    workers: int | None = None,
    members: Sequence[int] = (),
) -> dict[str, list]:
    """A pairing validation set flown by one entrant, column-wise (`members`: only those)."""
    _, sets, n = PAIRING[autopilot]
    campaign = load_campaign(bundled_configs_dir() / sets[key][0])
    _, kind, gains = PAIRING_ENTRANTS[entrant]
    base = dataclasses.replace(campaign.base, controller_type=kind)
    if gains is not None:
        path = bundled_configs_dir() / "gains" / gains.format(autopilot=autopilot)
        base = with_gains(base, kind, path)
    return flown_columns(dataclasses.replace(campaign, base=base), kind, n, workers, members)


def pairing_figures(workers: int | None = None) -> dict[str, dict[str, Any]]:
    """Every autopilot × validation set × entrant."""
    return {
        f"{autopilot}/{key}/{entrant}": pairing_members(autopilot, key, entrant, workers)
        for autopilot, (_, sets, _) in PAIRING.items()
        for key in sets
        for entrant in PAIRING_ENTRANTS
    }
