"""Elementwise math on a float or on arrays with a batch axis.

The control laws, the mixer and the plant are written once against these functions, so the same
code steps one vehicle (plain floats, the fast path of the MAVLink loops and `simulate`) or N
vehicles at once (numpy arrays of shape (N,), the campaign engine). A batch member must equal
the same run alone to the last bit (in a sliding-mode loop one bit decides a sign), so both
paths give libm's results:

- floats never reach numpy: a numpy transcendental costs ten times math's, and on a CPU with
  AVX-512 one such call slows the whole core by about a third for a millisecond or more;
- arrays take numpy's sin, cos, fmod and sqrt, which agree with libm's to the bit
  (`tests/test_xmath.py` checks this machine on a large probe set), and libm's exp, asin,
  atan2, tan, pow and hypot member by member: numpy's SIMD versions of those differ from libm
  in the last place.

Where math raises (a domain error, an overflow) a float gets the IEEE special value numpy
returns. No state, no I/O.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from itertools import repeat
from typing import Any, TypeVar

import numpy as np

ndarray = np.ndarray
Num = TypeVar("Num", float, np.ndarray)
Mask = Any  # a bool for one vehicle, a boolean array over a batch

_m_sin, _m_cos, _m_tan, _m_exp, _m_asin = math.sin, math.cos, math.tan, math.exp, math.asin
_m_atan2, _m_pow, _m_hypot, _m_fmod = math.atan2, math.pow, math.hypot, math.fmod
_m_sqrt, _m_isfinite = math.sqrt, math.isfinite
_MATH_ERRORS = (ValueError, OverflowError)


def _special(np_f: np.ufunc, *args: Any) -> float:
    """numpy's value where math raises: NaN, ±inf or 0, the same in every IEEE library."""
    return float(np_f(*args))


def _each(f: Callable[..., float], np_f: np.ufunc, *args: Any) -> ndarray:
    """libm's `f` on each member of a batch (arrays broadcast, scalars shared)."""
    shapes = {a.shape for a in args if isinstance(a, ndarray)}
    if len(shapes) == 1 and len(shape := shapes.pop()) == 1:
        columns = [a.tolist() if isinstance(a, ndarray) else repeat(a) for a in args]
    else:
        arrays = np.broadcast_arrays(*args)
        shape = arrays[0].shape
        columns = [a.ravel().tolist() for a in arrays]
    try:
        values = list(map(f, *columns))
    except _MATH_ERRORS:
        values = [_checked(f, np_f, *member) for member in zip(*columns)]
    return np.array(values).reshape(shape)


def _checked(f: Callable[..., float], np_f: np.ufunc, *args: float) -> float:
    try:
        return f(*args)
    except _MATH_ERRORS:
        return _special(np_f, *args)


def sin(x: Num) -> Num:
    """sin x."""
    if isinstance(x, ndarray):
        return np.sin(x)
    try:
        return _m_sin(x)
    except ValueError:  # ±inf
        return _special(np.sin, x)


def cos(x: Num) -> Num:
    """cos x."""
    if isinstance(x, ndarray):
        return np.cos(x)
    try:
        return _m_cos(x)
    except ValueError:
        return _special(np.cos, x)


def tan(x: Num) -> Num:
    """tan x."""
    if isinstance(x, ndarray):
        return _each(_m_tan, np.tan, x)
    try:
        return _m_tan(x)
    except ValueError:
        return _special(np.tan, x)


def exp(x: Num) -> Num:
    """eˣ."""
    if isinstance(x, ndarray):
        return _each(_m_exp, np.exp, x)
    try:
        return _m_exp(x)
    except OverflowError:
        return _special(np.exp, x)


def asin(x: Num) -> Num:
    """asin x."""
    if isinstance(x, ndarray):
        return _each(_m_asin, np.arcsin, x)
    try:
        return _m_asin(x)
    except ValueError:  # |x| > 1
        return _special(np.arcsin, x)


def atan2(y: Num, x: Num) -> Num:
    """atan2(y, x)."""
    if isinstance(y, ndarray) or isinstance(x, ndarray):
        return _each(_m_atan2, np.arctan2, y, x)
    return _m_atan2(y, x)


def power(x: Num, p: Any) -> Num:
    """xᵖ."""
    if isinstance(x, ndarray) or isinstance(p, ndarray):
        return _each(_m_pow, np.power, x, p)
    try:
        return _m_pow(x, p)
    except _MATH_ERRORS:
        return _special(np.power, x, p)


def hypot(x: Num, y: Num) -> Num:
    """√(x² + y²) without overflow."""
    if isinstance(x, ndarray) or isinstance(y, ndarray):
        return _each(_m_hypot, np.hypot, x, y)
    return _m_hypot(x, y)


def fmod(x: Num, y: Any) -> Num:
    """The C fmod (exact in both libraries)."""
    if isinstance(x, ndarray) or isinstance(y, ndarray):
        return np.fmod(x, y)
    try:
        return _m_fmod(x, y)
    except ValueError:  # x infinite or y zero
        return _special(np.fmod, x, y)


def sqrt(x: Num) -> Num:
    """√x (correctly rounded in both libraries)."""
    return np.sqrt(x) if isinstance(x, ndarray) else _m_sqrt(x)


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
    return np.isfinite(x) if isinstance(x, ndarray) else _m_isfinite(x)


def any_true(mask: Any) -> bool:
    """True when the flag is set, or any member's is."""
    return bool(mask.any()) if isinstance(mask, ndarray) else bool(mask)


def all_true(mask: Any) -> bool:
    """True when the flag is set, or every member's is."""
    return bool(mask.all()) if isinstance(mask, ndarray) else bool(mask)
