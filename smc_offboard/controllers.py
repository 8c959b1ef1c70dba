"""The controllers a run can fly and where each keeps its gains: one name per controller.

A scenario (`simulate`, `campaign`, `tune`) and a fly configuration (`fly`, `demo`, the mock)
carry every controller's gains side by side; `controller_type` says which one flies. A gains
file is the gains of one controller, so `--gains FILE` goes to the one that flies; a bare
name (`--gains paper`) is a bundled set of configs/gains/.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import Any, TypeVar

from smc_offboard.config import bundled_file, load
from smc_offboard.control.gains import ControllerParams
from smc_offboard.control.pid_position import PidParams
from smc_offboard.control.se3 import Se3Params

T = TypeVar("T")

# controller_type → (the field of Scenario / FlyConfig holding its gains, their type)
GAINS_FIELD: dict[str, tuple[str, type]] = {
    "smc": ("controller", ControllerParams),
    "pid": ("pid", PidParams),
    "se3": ("se3", Se3Params),
}
CONTROLLER_TYPES = tuple(GAINS_FIELD)


def gains_path(name: str | os.PathLike[str]) -> Path:
    """A gains file, or the bundled set a bare name names (`paper`, `tuned`, `px4`, …)."""
    return bundled_file(name, "gains", "gains", "set")


def load_gains(controller_type: str, path: str | os.PathLike[str]) -> Any:
    """The gains file at `path` (or the bundled set it names), read as `controller_type`'s
    gains (errors name file and key)."""
    return load(GAINS_FIELD[controller_type][1], gains_path(path))


def with_gains(obj: T, controller_type: str, path: str | os.PathLike[str]) -> T:
    """`obj` (a Scenario or FlyConfig) with `controller_type`'s gains read from `path`; a fly
    configuration then flies them on every autopilot (its per-autopilot SMC gains are dropped)."""
    field = GAINS_FIELD[controller_type][0]
    changes: dict[str, Any] = {field: load_gains(controller_type, path)}
    if controller_type == "smc" and hasattr(obj, "autopilot_gains"):
        changes["autopilot_gains"] = dataclasses.replace(obj.autopilot_gains, px4="", ardupilot="")
    return dataclasses.replace(obj, **changes)
