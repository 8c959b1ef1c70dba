"""The generated figures (docs/figures.json) that tests pin fresh runs against."""

from __future__ import annotations

import math
from functools import cache
from typing import Any

from smc_offboard.figures import store

# The runs are bit-for-bit repeatable. 1e-12 leaves room only for the last bits: part of the
# file was flown just before xmath took libm's functions on floats, which moved those figures
# by at most 6e-14 relative; a changed flight moves them by far more.
REL = 1e-12
KEYS = ("mean_position_error_m", "rms_position_error_m", "max_position_error_m", "chattering_p2p_n")


@cache
def generated() -> dict[str, Any]:
    return store.read()


def pinned(section: str, key: str) -> dict[str, Any]:
    """One entry of the generated file."""
    return generated()[section][key]


def assert_pinned(actual: dict[str, Any], expected: dict[str, Any]) -> None:
    """Every metric both have agrees to REL."""
    common = [k for k in KEYS if k in actual and k in expected]
    assert common
    for key in common:
        assert math.isclose(actual[key], expected[key], rel_tol=REL), (
            f"{key}: flown {actual[key]!r}, generated {expected[key]!r}"
        )
