"""Documented parameters: every configuration key carries its unit, default and valid range.

Parameter dataclasses use `param(...)` for their fields; the YAML loader (`smc_offboard.config`)
reads the metadata to validate and to name the key on error. Pure data: no I/O here.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np


def param(
    default: Any,
    unit: str,
    doc: str,
    lo: float = -math.inf,
    hi: float = math.inf,
    choices: tuple[str, ...] | None = None,
) -> Any:
    """A dataclass field with its unit, valid closed range [lo, hi] (or choices) and doc."""
    meta = {"unit": unit, "doc": doc, "lo": lo, "hi": hi, "choices": choices}
    if isinstance(default, (list, dict)) or dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=lambda: default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def check_ranges(obj: Any) -> None:
    """Raise ValueError if a numeric field of the dataclass `obj` is outside its `param` range
    (for objects built in code rather than loaded from YAML)."""
    for f in dataclasses.fields(obj):
        lo, hi = f.metadata.get("lo", -math.inf), f.metadata.get("hi", math.inf)
        value = getattr(obj, f.name)
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if number and not lo <= value <= hi:
            raise ValueError(f"{f.name}={value:g} is outside [{lo:g}, {hi:g}]")


def stack(objs: Sequence[Any], path: str = "") -> Any:
    """One parameter object for a batch: each numeric field that differs between `objs` becomes
    an array over the batch (shape (N,)), nested dataclasses and tuples field by field, and
    fields equal in all members stay as they are. A non-numeric field that differs raises
    ValueError naming it. No validation runs: the members are already valid."""
    first = objs[0]
    if dataclasses.is_dataclass(first) and not isinstance(first, type):
        out = copy.copy(first)
        for f in dataclasses.fields(first):
            values = [getattr(o, f.name) for o in objs]
            key = f"{path}.{f.name}" if path else f.name
            object.__setattr__(out, f.name, stack(values, key))
        return out
    if all(value == first for value in objs[1:]):
        return first
    if isinstance(first, tuple) and all(
        isinstance(v, tuple) and len(v) == len(first) for v in objs
    ):
        return tuple(stack([v[i] for v in objs], f"{path}[{i}]") for i in range(len(first)))
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in objs):
        return np.array(objs, dtype=float)
    raise ValueError(f"{path or 'value'} must be the same in every member of a batch")
