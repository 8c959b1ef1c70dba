"""The controllers a run can fly and where each keeps its gains: one name per controller.

A scenario (`simulate`, `campaign`, `tune`) and a fly configuration (`fly`, `demo`, the mock)
carry every controller's gains side by side; `controller_type` says which one flies. A gains
file is the gains of one controller, so `--gains FILE` goes to the one that flies.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Any, TypeVar

from smc_offboard.config import load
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


def load_gains(controller_type: str, path: str | os.PathLike[str]) -> Any:
    """The gains file at `path`, read as `controller_type`'s gains (errors name file and key)."""
    return load(GAINS_FIELD[controller_type][1], path)


def with_gains(obj: T, controller_type: str, path: str | os.PathLike[str]) -> T:
    """`obj` (a Scenario or FlyConfig) with `controller_type`'s gains read from `path`."""
    field = GAINS_FIELD[controller_type][0]
    return dataclasses.replace(obj, **{field: load_gains(controller_type, path)})
