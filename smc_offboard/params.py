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
