"""Elementwise math on a float or on arrays with a batch axis.

The control laws, the mixer and the plant are written once against these functions, so the same
code steps one vehicle (plain floats, the fast path of the MAVLink loops and `simulate`) or N
vehicles at once (numpy arrays of shape (N,), the campaign engine). Transcendentals are numpy's
in both cases: libm's exp, asin, atan2, tan and pow differ from numpy's in the last place, and in
a sliding-mode loop one bit decides a sign, so a batch member would drift from the same run alone.
No state, no I/O.
"""

from __future__ import annotations

import math
from typing import Any, TypeVar

import numpy as np

ndarray = np.ndarray
Num = TypeVar("Num", float, np.ndarray)
Mask = Any  # a bool for one vehicle, a boolean array over a batch

_sin, _cos, _tan, _exp = np.sin, np.cos, np.tan, np.exp
_arcsin, _arctan2, _power, _hypot, _fmod = np.arcsin, np.arctan2, np.power, np.hypot, np.fmod


def _out(value: Any) -> Any:
    return value if isinstance(value, ndarray) else float(value)


def sin(x: Num) -> Num:
    """sin x."""
    return _out(_sin(x))


def cos(x: Num) -> Num:
    """cos x."""
    return _out(_cos(x))


def tan(x: Num) -> Num:
    """tan x."""
    return _out(_tan(x))


def exp(x: Num) -> Num:
    """eˣ."""
    return _out(_exp(x))


def asin(x: Num) -> Num:
    """asin x."""
    return _out(_arcsin(x))


def atan2(y: Num, x: Num) -> Num:
    """atan2(y, x)."""
    return _out(_arctan2(y, x))


def power(x: Num, p: Any) -> Num:
    """xᵖ."""
    return _out(_power(x, p))


def hypot(x: Num, y: Num) -> Num:
    """√(x² + y²) without overflow."""
    return _out(_hypot(x, y))


def fmod(x: Num, y: Any) -> Num:
    """The C fmod (exact in both libraries)."""
    return _out(_fmod(x, y))


def sqrt(x: Num) -> Num:
    """√x (correctly rounded in both libraries, so math's on floats)."""
    return np.sqrt(x) if isinstance(x, ndarray) else math.sqrt(x)


# The comparisons below run as Python conditionals on floats (the fast path); on arrays of more
# than one element `if` raises ValueError and the numpy form runs. A one-element array takes
# the float path, which gives the same values (elementwise, the same IEEE operations).


def clip(x: Num, lo: Any, hi: Any) -> Num:
    """x limited to [lo, hi]; NaN stays NaN."""
    try:
        return lo if x < lo else hi if x > hi else x
    except ValueError:
        return np.minimum(np.maximum(x, lo), hi)


def minimum(x: Num, y: Any) -> Num:
    """The smaller of x and y, elementwise."""
    try:
        return y if y < x else x
    except ValueError:
        return np.minimum(x, y)


def maximum(x: Num, y: Any) -> Num:
    """The larger of x and y, elementwise."""
    try:
        return y if y > x else x
    except ValueError:
        return np.maximum(x, y)


def sign(x: Num) -> Num:
    """sign with sign(0) = 0 (paper eq. 16)."""
    try:
        return 1.0 if x > 0.0 else -1.0 if x < 0.0 else 0.0
    except ValueError:
        return np.sign(x)


def where(condition: Any, a: Any, b: Any) -> Any:
    """a where `condition` holds, else b (both are evaluated)."""
    try:
        return a if condition else b
    except ValueError:
        return np.where(condition, a, b)


def isfinite(x: Any) -> Any:
    """Finite, elementwise: a bool for a float, a mask for an array."""
    return np.isfinite(x) if isinstance(x, ndarray) else math.isfinite(x)


def any_true(mask: Any) -> bool:
    """True when the flag is set, or any member's is."""
    return bool(mask.any()) if isinstance(mask, ndarray) else bool(mask)


def all_true(mask: Any) -> bool:
    """True when the flag is set, or every member's is."""
    return bool(mask.all()) if isinstance(mask, ndarray) else bool(mask)
