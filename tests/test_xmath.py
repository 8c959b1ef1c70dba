"""xmath: a float and a batch member get the same bits from every function, floats never touch
numpy, and numpy's sin, cos, fmod and sqrt (which the batch path uses) are libm's to the bit on
this machine. If that last check fails here, batch members would drift from their single runs:
take libm's member by member for that function too (`xmath._each`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smc_offboard import xmath

_RNG = np.random.default_rng(20240611)
_N = 400_000
_SPECIAL = [0.0, -0.0, math.inf, -math.inf, math.nan, 5e-324, -5e-324, 1e308, -1e308]


def _angles() -> np.ndarray:
    """What sin and cos see: attitudes, yaw references of many laps, half angles, tiny values,
    and far arguments where range reduction is hardest."""
    return np.concatenate(
        [
            _RNG.uniform(-4.0, 4.0, _N),
            _RNG.uniform(-0.7, 0.7, _N),
            _RNG.normal(0.0, 1e-3, _N // 4),
            _RNG.uniform(-200.0, 200.0, _N // 2),
            _RNG.uniform(-1e9, 1e9, _N // 8),
            np.ldexp(_RNG.uniform(-1.0, 1.0, _N // 8), _RNG.integers(-1074, 1024, _N // 8)),
            np.arange(-64, 65) * (math.pi / 4.0),
            _SPECIAL,
        ]
    )


def _bits(values: np.ndarray) -> np.ndarray:
    """The IEEE bit patterns, every NaN folded into one."""
    values = np.where(np.isnan(values), math.nan, values)
    return np.ascontiguousarray(values).view(np.int64)


def _libm(f, *columns: np.ndarray) -> np.ndarray:
    def one(*args: float) -> float:
        try:
            return f(*args)
        except (ValueError, OverflowError):
            return math.nan  # compared only where numpy gives NaN too (see _agree)

    return np.array([one(*a) for a in zip(*(c.tolist() for c in columns))])


def _agree(numpy_values: np.ndarray, libm_values: np.ndarray) -> int:
    """How many results differ in any bit (an error in math is NaN, and counts as a match only
    where numpy gives NaN or ±inf)."""
    raised = np.isnan(libm_values) & ~np.isnan(numpy_values) & ~np.isinf(numpy_values)
    other = (_bits(numpy_values) != _bits(libm_values)) & ~np.isnan(libm_values)
    return int(np.count_nonzero(raised | other))


@pytest.mark.parametrize(
    ("name", "np_f", "math_f"),
    [("sin", np.sin, math.sin), ("cos", np.cos, math.cos)],
)
def test_numpy_sin_and_cos_are_libms_to_the_bit(name, np_f, math_f) -> None:
    x = _angles()
    with np.errstate(invalid="ignore"):
        assert _agree(np_f(x), _libm(math_f, x)) == 0, name
        strided = x[::3]  # a view, as the batch rows are
        assert _agree(np_f(strided), _libm(math_f, strided)) == 0, name


def test_numpy_fmod_and_sqrt_are_libms_to_the_bit() -> None:
    x = _angles()
    with np.errstate(invalid="ignore", divide="ignore"):
        for y in (2.0 * math.pi, 1.0, 0.0):
            assert (
                _agree(np.fmod(x + math.pi, y), _libm(math.fmod, x + math.pi, np.full_like(x, y)))
                == 0
            )
        magnitude = np.abs(x)
        assert _agree(np.sqrt(magnitude), _libm(math.sqrt, magnitude)) == 0


def _probes(name: str) -> tuple[np.ndarray, ...]:
    n = 50_000
    unit = np.concatenate([_RNG.uniform(-1.0, 1.0, n), [1.0, -1.0, 1.5, -2.0], _SPECIAL])
    wide = np.concatenate([_RNG.uniform(-5.0, 5.0, n), [800.0, -800.0, 1e300], _SPECIAL])
    m = len(wide)
    if name == "asin":
        return (unit,)
    if name in ("exp", "tan", "sin", "cos", "sqrt"):
        return (wide,)
    if name == "power":
        return np.abs(wide), np.resize([3.0, 2.0, 0.5, 1.7, -1.0, 0.0], m)
    if name == "fmod":
        return wide, np.resize([2.0 * math.pi, 1.0, 0.0, -3.0], m)
    return wide, _RNG.permutation(wide)  # atan2, hypot


@pytest.mark.parametrize(
    "name", ["sin", "cos", "tan", "exp", "asin", "atan2", "power", "hypot", "fmod", "sqrt"]
)
def test_a_float_and_a_batch_member_get_the_same_bits(name: str) -> None:
    f = getattr(xmath, name)
    columns = _probes(name)
    if name == "sqrt":
        columns = (np.abs(columns[0]),)
    with np.errstate(all="ignore"):
        batch = f(*columns)
        single = np.array([f(*member) for member in zip(*(c.tolist() for c in columns))])
    assert isinstance(batch, np.ndarray) and batch.shape == columns[0].shape
    assert np.array_equal(_bits(batch), _bits(single)), name
    # A shared scalar argument broadcasts against the batch.
    if len(columns) == 2:
        with np.errstate(all="ignore"):
            shared = f(columns[0], 0.75)
            alone = np.array([f(v, 0.75) for v in columns[0].tolist()])
        assert np.array_equal(_bits(shared), _bits(alone)), name


def test_the_batch_path_is_libms_member_by_member() -> None:
    x = _RNG.uniform(-1.0, 1.0, 10_000)
    assert xmath.asin(x).tolist() == [math.asin(v) for v in x.tolist()]
    assert xmath.exp(x).tolist() == [math.exp(v) for v in x.tolist()]
    assert xmath.atan2(x, 0.3).tolist() == [math.atan2(v, 0.3) for v in x.tolist()]
    assert xmath.power(np.abs(x), 3.0).tolist() == [math.pow(abs(v), 3.0) for v in x.tolist()]


def test_floats_never_reach_numpy(monkeypatch: pytest.MonkeyPatch) -> None:
    class NoNumpy:
        def __getattr__(self, name: str):
            raise AssertionError(f"numpy.{name} called on the float path")

    monkeypatch.setattr(xmath, "np", NoNumpy())
    x = 0.3
    results = [
        xmath.sin(x),
        xmath.cos(x),
        xmath.tan(x),
        xmath.exp(-x),
        xmath.asin(x),
        xmath.atan2(x, -0.7),
        xmath.power(x, 3.0),
        xmath.hypot(x, 0.4),
        xmath.fmod(x + math.pi, 2.0 * math.pi),
        xmath.sqrt(x),
        xmath.clip(x, 0.0, 0.2),
        xmath.minimum(x, 0.2),
        xmath.maximum(x, 0.2),
        xmath.sign(-x),
        xmath.where(x > 0.0, 1.0, 2.0),
    ]
    assert all(type(v) is float for v in results)
    assert xmath.isfinite(x) is True and xmath.any_true(True) and xmath.all_true(True)


def test_math_errors_become_numpys_special_values() -> None:
    with np.errstate(all="ignore"):
        assert math.isnan(xmath.sin(math.inf)) and math.isnan(xmath.asin(2.0))
        assert xmath.exp(1000.0) == math.inf and xmath.power(10.0, 400.0) == math.inf
        assert xmath.power(0.0, -1.0) == math.inf and math.isnan(xmath.fmod(1.0, 0.0))
        assert xmath.asin(np.array([2.0, 0.5]))[1] == math.asin(0.5)
