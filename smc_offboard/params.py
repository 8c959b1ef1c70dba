"""Documented parameters: every configuration key carries its unit, default and valid range.

Parameter dataclasses use `param(...)` for their fields; the YAML loader (`smc_offboard.config`)
reads the metadata to validate and to name the key on error. Pure data: no I/O here.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any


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
