"""The onboard C core (onboard/core/smc_inner.h) against the Python inner law, its reference.

`smc-offboard golden` writes the vectors (smc_offboard/golden.py); the core is compiled with the
system C compiler and driven through ctypes record by record; the C test program
(onboard/tests/test_golden.c) replays them on its own. A record passes when thrust, the torque
vector and the rotor-force vector agree within 1e-4 relative (denominator: the reference's
largest component of the vector in that record, or 0.01 N m / 0.01 N if larger; see
tests/onboard_core.py) and the C core refuses exactly where the reference did.
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
from pathlib import Path

import numpy as np
import onboard_core as oc
import pytest

from smc_offboard import golden
from smc_offboard.cli import main

pytestmark = pytest.mark.skipif(oc.compiler() is None, reason="no C compiler")

SQUARE_S = 30.0
NAMES = [f"{s}_{kind}" for s in ("paper", "tuned", "integral") for kind in ("square", "edges")]


@pytest.fixture(scope="module")
def build_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("onboard_build")


@pytest.fixture(scope="module")
def lib(build_dir: Path):
    return oc.build_library(build_dir)


@pytest.fixture(scope="module")
def fresh_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The vectors as the command writes them, the square cut to 30 s (7 501 updates: the
    hover, sides 1–3, the turns to 90° and 180° and the yaw wrap there) to keep this quick;
    the whole 50 s is the command's default."""
    out = tmp_path_factory.mktemp("golden")
    assert main(["golden", "--out", str(out), "--duration", str(SQUARE_S)]) == 0
    return out


def _read(directory: Path, name: str) -> tuple[np.ndarray, np.ndarray]:
    return golden.read_records(directory / f"{name}.smcv")


def _ok(records: np.ndarray) -> np.ndarray:
    return records[:, golden.RECORD_FIELDS["ok"].start] > 0.5


def test_the_command_writes_every_vector_set_and_an_index(fresh_dir: Path) -> None:
    listed = (fresh_dir / "index.txt").read_text(encoding="utf-8").split()
    assert sorted(listed) == sorted(f"{name}.smcv" for name in NAMES)
    for name in NAMES:
        _, records = _read(fresh_dir, name)
        # The square: 250 Hz plus the reset; about two thousand edge-case calls besides.
        assert len(records) == (7_501 if name.endswith("square") else 1_948)
        assert records.dtype == np.float32 and records.shape[1] == golden.RECORD_FLOATS


def test_ctypes_mirrors_the_header_layout(build_dir: Path) -> None:
    # Every struct's size and every field's offset: the replay writes into these.
    assert oc.c_layout(build_dir) == oc.ctypes_layout()


def test_core_is_float_only_c99_and_cxx11_with_libm_alone(build_dir: Path) -> None:
    # GIVEN the strict flags (-Wdouble-promotion: no double arithmetic) WHEN compiled as C99
    # and as C++11 (ArduPilot compiles its libraries as gnu++11 and gnu11/c11)
    obj = build_dir / "smc_inner.o"
    src = str(oc.CORE / "smc_inner.c")
    subprocess.run(
        [oc.compiler(), "-std=c99", "-O2", *oc.WARNINGS, "-c", src, "-o", str(obj)], check=True
    )
    cxx = shutil.which("c++") or shutil.which("g++") or shutil.which("clang++")
    if cxx:
        flags = [f for f in oc.WARNINGS if f != "-Wmissing-declarations"]
        subprocess.run(
            [
                cxx,
                "-x",
                "c++",
                "-std=gnu++11",
                "-O2",
                *flags,
                "-c",
                src,
                "-o",
                str(build_dir / "smc_inner_cxx.o"),
            ],
            check=True,
        )
    if not shutil.which("nm"):
        pytest.skip("no nm to list the object's symbols")
    # THEN it defines no data (no globals, no statics) and needs nothing beyond libm
    listing = subprocess.run(["nm", str(obj)], check=True, capture_output=True, text=True).stdout
    symbols = [line.split()[-2:] for line in listing.splitlines() if line.strip()]
    undefined = {name for kind, name in symbols if kind == "U"}
    assert undefined <= {"sinf", "cosf", "sincosf", "sqrtf", "fmodf", "fabsf"}, undefined
    data = [name for kind, name in symbols if kind in "BDGSbdgsC"]
    assert not data, data


@pytest.mark.parametrize("name", NAMES)
def test_the_core_matches_the_python_reference(lib, fresh_dir: Path, name: str) -> None:
    params, records = _read(fresh_dir, name)
    status, out = oc.replay(lib, params, records)
    # Refusals identical, record by record.
    np.testing.assert_array_equal(status == 0, _ok(records))
    errors = oc.max_errors(records, out)
    print(
        f"{name}: {len(records)} records, max relative error "
        + ", ".join(f"{k} {v:.2e}" for k, v in errors.items())
    )
    assert errors["thrust"] <= oc.TOLERANCE
    assert errors["torque"] <= oc.TOLERANCE
    assert errors["forces"] <= oc.TOLERANCE


@pytest.mark.parametrize("name", NAMES)
def test_the_committed_vectors_are_the_current_reference(fresh_dir: Path, name: str) -> None:
    # The files under onboard/tests/vectors/ are `smc-offboard golden --duration 8`: the same
    # edge cases, and the first 8 s of the same squares. Out of date after a change to the
    # laws: regenerate them with `smc-offboard golden --out onboard/tests/vectors --duration 8`.
    params, records = _read(oc.VECTORS, name)
    fresh_params, fresh = _read(fresh_dir, name)
    np.testing.assert_array_equal(params, fresh_params)
    np.testing.assert_allclose(records, fresh[: len(records)], rtol=1e-6, atol=1e-9)
    committed_updates = round(golden.COMMITTED_DURATION_S / golden.INNER_DT_S)
    assert len(records) == (committed_updates + 1 if name.endswith("square") else len(fresh))


@pytest.mark.parametrize("gains", ["paper", "tuned", "integral"])
def test_the_edge_vectors_exercise_every_edge(fresh_dir: Path, gains: str) -> None:
    cov = golden.coverage(*_read(fresh_dir, f"{gains}_edges"))
    # 24 refusals: 6 bad states, 5 bad references, 3 bad dt, 3 bad thrusts, 5 bad onboard
    # inputs, 2 bad Z calls; two of them refused by the attitude after Z ran.
    assert cov["refused"] == 24
    assert cov["refused_after_z"] == 2
    for edge in (
        "thrust_clipped_low",
        "thrust_clipped_high",
        "rotor_at_zero",
        "rotor_at_max",
        "yaw_wrapped",
        "dt_zero",
    ):
        assert cov[edge] > 0, edge
    assert cov["resets"] >= 8
    square = golden.coverage(*_read(fresh_dir, f"{gains}_square"))
    assert square["refused"] == 0
    assert square["yaw_wrapped"] > 100  # the 180° side: the measured yaw flips across ±π


@pytest.mark.parametrize("gains", ["tuned", "integral"])
def test_the_edge_vectors_drive_the_integrals_to_their_limits(gains: str) -> None:
    # The records do not hold the laws' memory: count on the reference while it runs.
    counts = {"varpi": 0, "surface_integral": 0}

    def observe(cascade) -> None:
        attitude = cascade.inner.attitude
        for sta in (cascade.altitude.sta, attitude.roll_sta, attitude.pitch_sta, attitude.yaw_sta):
            counts["varpi"] += abs(sta.integral) >= sta.gains.integral_limit
        integrals = [cascade.altitude.integral, *(attitude._integrals or ())]
        limit = cascade.altitude.sta.gains.surface_integral_limit  # 3, the same in every channel
        counts["surface_integral"] += sum(i.ki > 0.0 and abs(i.value) >= limit for i in integrals)

    golden.edge_vectors(gains, golden.gain_sets()[gains], observer=observe)
    # Moreno–Osorio lets ϖ grow with S to its limit (the leak of Table II holds it at K3/K4).
    assert counts["varpi"] > 0
    if gains == "integral":
        assert counts["surface_integral"] > 0


def _mutated(params: np.ndarray, key: str, value: float) -> np.ndarray:
    out = params.copy()
    out[golden.PARAM_LAYOUT.index(key)] = value
    return out


@pytest.mark.parametrize(
    ("name", "key", "value"),
    [
        ("tuned_square", "roll.integral_form", 0.0),  # the leak instead of Moreno–Osorio
        ("paper_square", "pitch.integral_form", 1.0),  # Moreno–Osorio instead of the leak
        ("integral_square", "roll.ki", 0.0),  # eq. 12's surface instead of the integral one
        ("tuned_edges", "z.integral_limit", 40.0),  # ϖ's clip
        ("integral_edges", "z.surface_integral_limit", 2.5),  # ∫e's clip
        ("paper_edges", "limits.thrust_min_n", 2.5),  # τ1's clip
    ],
)
def test_the_comparison_fails_on_a_different_law(lib, name: str, key: str, value: float) -> None:
    # The vectors tell the integral forms, the surfaces and every clip apart: a core run with
    # one of them changed misses the tolerance by orders of magnitude.
    params, records = _read(oc.VECTORS, name)
    _, out = oc.replay(lib, _mutated(params, key, value), records)
    errors = oc.max_errors(records, out)
    assert max(errors["thrust"], errors["torque"]) > 100 * oc.TOLERANCE, errors


def test_the_comparison_fails_on_a_different_envelope(lib) -> None:
    # The refusal rules: an 80° envelope accepts the 75.8° tilt the reference refused.
    params, records = _read(oc.VECTORS, "paper_edges")
    status, _ = oc.replay(lib, _mutated(params, "limits.envelope_tilt_rad", 1.396), records)
    assert np.sum((status == 0) != _ok(records)) > 0


def test_the_c_test_program_passes_without_python(build_dir: Path, fresh_dir: Path) -> None:
    exe = build_dir / "test_golden"
    subprocess.run(
        [
            oc.compiler(),
            "-std=c99",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            f"-I{oc.CORE}",
            str(oc.CORE / "smc_inner.c"),
            str(oc.TESTS / "test_golden.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
    )
    for args in ([], [str(fresh_dir)]):  # the committed vectors (next to the source), the fresh
        run = subprocess.run([str(exe), *args], capture_output=True, text=True, check=False)
        print(run.stdout)
        assert run.returncode == 0, run.stdout
        assert sum(f"{name}.smcv" in run.stdout for name in NAMES) == 6
        assert run.stdout.strip().splitlines()[-1].startswith("OK: 0 failure(s)")


def test_vector_files_round_trip_and_bad_files_are_refused(tmp_path: Path) -> None:
    params = golden.gain_sets()["paper"]
    vehicle = golden.paper_scenario().vehicle
    records = np.arange(3 * golden.RECORD_FLOATS, dtype=np.float32).reshape(3, -1)
    vectors = golden.Vectors("x", params, vehicle, records)
    path = tmp_path / "x.smcv"
    golden.write_vectors(path, vectors)
    values, back = golden.read_records(path)
    np.testing.assert_array_equal(back, records)
    assert values[golden.PARAM_LAYOUT.index("roll.k2")] == np.float32(7.5)
    assert values[golden.PARAM_LAYOUT.index("yaw.integral_form")] == 0.0  # leak
    path.write_bytes(path.read_bytes()[:-4])
    with pytest.raises(ValueError, match="floats"):
        golden.read_records(path)
    path.write_bytes(b"NOTGOLD!" + bytes(16))
    with pytest.raises(ValueError, match="not a golden"):
        golden.read_records(path)


def test_the_integral_case_uses_the_integral_surface_in_every_inner_channel() -> None:
    sets = golden.gain_sets()
    for channel, ki in golden.INTEGRAL_KI.items():
        gains = getattr(sets["integral"].gains, channel)
        assert gains.ki == ki > 0.0
        assert gains.ki <= gains.kp**2 / 4.0  # s² + Kp s + Ki keeps real roots
        assert dataclasses.replace(gains, ki=0.0) == getattr(sets["tuned"].gains, channel)
    assert sets["paper"].gains.roll.integral_form == "leak"
    assert sets["tuned"].gains.roll.integral_form == "moreno_osorio"
