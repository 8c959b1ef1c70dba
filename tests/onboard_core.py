"""The onboard C core (onboard/core/smc_inner.h) through ctypes: build, mirror, replay.

A helper of tests/test_onboard_core.py: compiles the core with the system C compiler into a
shared library, mirrors its structs, and replays golden vector records on it.
"""

from __future__ import annotations

import ctypes
import shutil
import subprocess
from ctypes import POINTER, Structure, byref, c_float, c_int
from pathlib import Path

import numpy as np

from smc_offboard import golden

ROOT = Path(__file__).resolve().parent.parent
CORE = ROOT / "onboard" / "core"
TESTS = ROOT / "onboard" / "tests"
VECTORS = TESTS / "vectors"
# Strict, float-only: -Wdouble-promotion catches a double sneaking into the float32 core.
WARNINGS = [
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wshadow",
    "-Wdouble-promotion",
    "-Wfloat-equal",
    "-Wmissing-declarations",
    "-Wcast-align",
    "-Wundef",
    "-Wconversion",
    "-Werror",
]

F3 = c_float * 3


class StaGains(Structure):
    _fields_ = [
        ("kp_per_s", c_float),
        ("k1", c_float),
        ("k2_per_s", c_float),
        ("k3", c_float),
        ("k4", c_float),
        ("integral_form", c_int),
        ("integral_limit", c_float),
        ("ki_per_s2", c_float),
        ("surface_integral_limit", c_float),
    ]


class Vehicle(Structure):
    _fields_ = [
        (name, c_float)
        for name in [
            "mass_kg",
            "jx_kgm2",
            "jy_kgm2",
            "jz_kgm2",
            "l1_m",
            "l2_m",
            "yaw_moment_m",
            "rotor_force_max_n",
            "gravity_mps2",
        ]
    ]


class Limits(Structure):
    _fields_ = [("thrust_min_n", c_float), ("envelope_tilt_rad", c_float)]


class Params(Structure):
    _fields_ = [
        ("vehicle", Vehicle),
        ("limits", Limits),
        ("z", StaGains),
        ("roll", StaGains),
        ("pitch", StaGains),
        ("yaw", StaGains),
    ]


class Channel(Structure):
    _fields_ = [
        ("varpi", c_float),
        ("surface_integral", c_float),
        ("seed_surface_integral", c_int),
        ("surface", c_float),
    ]


class State(Structure):
    _fields_ = [("pos_ned_m", F3), ("vel_ned_mps", F3), ("euler_rad", F3), ("rates_frd_radps", F3)]


class AltitudeRef(Structure):
    _fields_ = [("pos_down_m", c_float), ("vel_down_mps", c_float), ("acc_down_mps2", c_float)]


class AttitudeRef(Structure):
    _fields_ = [("euler_rad", F3), ("euler_rates_radps", F3), ("euler_accs_radps2", F3)]


class Inner(Structure):
    _fields_ = [
        ("params", Params),
        ("cos_envelope", c_float),
        ("inv_4l1_per_m", c_float),
        ("inv_4l2_per_m", c_float),
        ("inv_4c_per_m", c_float),
        ("z", Channel),
        ("roll", Channel),
        ("pitch", Channel),
        ("yaw", Channel),
        ("thrust_n", c_float),
        ("thrust_saturated", c_int),
        ("torque_frd_nm", F3),
        ("forces_n", c_float * 4),
    ]


STRUCTS = {
    "smc_sta_gains_t": StaGains,
    "smc_vehicle_t": Vehicle,
    "smc_limits_t": Limits,
    "smc_inner_params_t": Params,
    "smc_channel_t": Channel,
    "smc_vehicle_state_t": State,
    "smc_altitude_ref_t": AltitudeRef,
    "smc_attitude_ref_t": AttitudeRef,
    "smc_inner_t": Inner,
}


def compiler() -> str | None:
    """The system C compiler (cc, gcc or clang), or None."""
    for name in ("cc", "gcc", "clang"):
        if shutil.which(name):
            return name
    return None


def build_library(out_dir: Path) -> ctypes.CDLL:
    """Compile the core into OUT_DIR/libsmc_inner.so and load it with its prototypes."""
    lib_path = out_dir / "libsmc_inner.so"
    cmd = [compiler(), "-std=c99", "-O2", "-shared", "-fPIC", *WARNINGS,
           str(CORE / "smc_inner.c"), "-o", str(lib_path), "-lm"]  # fmt: skip
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    lib = ctypes.CDLL(str(lib_path))
    P, S, A, Z = POINTER(Inner), POINTER(State), POINTER(AttitudeRef), POINTER(AltitudeRef)
    pf = POINTER(c_float)
    prototypes = {
        "smc_inner_init": (c_int, [P, POINTER(Params)]),
        "smc_inner_set_params": (c_int, [P, POINTER(Params)]),
        "smc_inner_reset": (None, [P, S]),
        "smc_altitude_reset": (None, [P, c_float, c_float]),
        "smc_attitude_reset": (None, [P]),
        "smc_attitude_reset_axis": (None, [P, c_int]),
        "smc_attitude_reset_to_torque": (c_int, [P, pf, pf, A, pf, ctypes.c_uint]),
        "smc_altitude_update": (c_int, [P, S, Z, c_float]),
        "smc_attitude_update": (c_int, [P, pf, pf, A, c_float]),
        "smc_onboard_update": (c_int, [P, pf, pf, A, c_float, c_float]),
        "smc_inner_update": (c_int, [P, S, Z, A, c_float]),
        "smc_mixer_forces": (None, [P, c_float, pf, pf]),
        "smc_euler_rates_from_body_rates": (None, [pf, pf, pf]),
    }
    for name, (restype, argtypes) in prototypes.items():
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = restype, argtypes
    return lib


def c_layout(out_dir: Path) -> dict[str, int]:
    """sizeof of every struct of the header and offsetof of each of its fields ("struct" and
    "struct.field"), as the C compiler lays them out."""
    src = out_dir / "layout.c"
    lines = [
        "#include <stddef.h>",
        "#include <stdio.h>",
        '#include "smc_inner.h"',
        "int main(void) {",
    ]
    for name, cls in STRUCTS.items():
        lines.append(f'  printf("{name} %u\\n", (unsigned)sizeof({name}));')
        for field, _ in cls._fields_:
            lines.append(f'  printf("{name}.{field} %u\\n", (unsigned)offsetof({name}, {field}));')
    lines += ["  return 0;", "}"]
    src.write_text("\n".join(lines) + "\n", encoding="utf-8")
    exe = out_dir / "layout"
    subprocess.run([compiler(), "-std=c99", f"-I{CORE}", str(src), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return {key: int(value) for key, value in (line.split() for line in out.splitlines())}


def ctypes_layout() -> dict[str, int]:
    """The same figures for the ctypes mirror."""
    layout = {}
    for name, cls in STRUCTS.items():
        layout[name] = ctypes.sizeof(cls)
        for field, _ in cls._fields_:
            layout[f"{name}.{field}"] = getattr(cls, field).offset
    return layout


def params_from_floats(values: np.ndarray) -> Params:
    """The C parameter struct from a vector file's parameter block (`golden.PARAM_LAYOUT`)."""
    v = [float(x) for x in values]
    p = Params()
    p.vehicle = Vehicle(*v[:9])
    p.limits = Limits(v[9], v[10])
    for i, channel in enumerate(("z", "roll", "pitch", "yaw")):
        g = v[11 + 9 * i : 20 + 9 * i]
        setattr(p, channel, StaGains(g[0], g[1], g[2], g[3], g[4], int(g[5]), g[6], g[7], g[8]))
    return p


def _offset(name: str) -> int:
    """Byte offset of a record field."""
    return 4 * golden.RECORD_FIELDS[name].start


_STATE_AT = _offset("pos_ned_m")
_ZREF_AT = _offset("altitude_ref")
_AREF_AT = _offset("attitude_ref_euler_rad")


def replay(lib: ctypes.CDLL, param_values: np.ndarray, records: np.ndarray) -> tuple:
    """Run the records on a fresh C controller: (status per record, outputs per record as
    [thrust_n, τφ, τθ, τψ, f1..f4]), the C side's answer to each operation."""
    ctrl = Inner()
    params = params_from_floats(param_values)
    if lib.smc_inner_init(byref(ctrl), byref(params)) != 0:
        raise ValueError("smc_inner_init refused the vector file's parameters")
    state, zref, aref = State(), AltitudeRef(), AttitudeRef()
    rows = np.ascontiguousarray(records, dtype=np.float32)
    base = rows.ctypes.data
    stride = rows.strides[0]
    status = np.zeros(len(rows), dtype=np.int32)
    out = np.zeros((len(rows), 8), dtype=np.float32)
    ops = rows[:, 0].astype(int)
    dts, thrusts = rows[:, 1].tolist(), rows[:, _offset("thrust_in_n") // 4].tolist()
    ctrl_p = byref(ctrl)
    for i, op in enumerate(ops):
        row = base + i * stride
        ctypes.memmove(byref(state), row + _STATE_AT, ctypes.sizeof(State))
        ctypes.memmove(byref(zref), row + _ZREF_AT, ctypes.sizeof(AltitudeRef))
        ctypes.memmove(byref(aref), row + _AREF_AT, ctypes.sizeof(AttitudeRef))
        dt = dts[i]
        if op == golden.OP_RESET:
            lib.smc_inner_reset(ctrl_p, byref(state))
        elif op == golden.OP_INNER:
            status[i] = lib.smc_inner_update(ctrl_p, byref(state), byref(zref), byref(aref), dt)
        elif op == golden.OP_ALTITUDE:
            status[i] = lib.smc_altitude_update(ctrl_p, byref(state), byref(zref), dt)
        elif op == golden.OP_ONBOARD:
            status[i] = lib.smc_onboard_update(
                ctrl_p, state.euler_rad, state.rates_frd_radps, byref(aref), thrusts[i], dt
            )
        elif op == golden.OP_RESET_ATTITUDE:
            lib.smc_attitude_reset(ctrl_p)
        else:
            raise ValueError(f"record {i}: unknown operation {op}")
        out[i, 0] = ctrl.thrust_n
        out[i, 1:4] = ctrl.torque_frd_nm
        out[i, 4:8] = ctrl.forces_n
    return status, out


# A record's relative error is max_i |c_i − ref_i| / max(max_i |ref_i|, floor) for each of the
# thrust (a scalar), the torque vector and the rotor-force vector. Near zero a float32 error is
# absolute, hence the floor: 0.01 N m is 1e-3 of the paper quadrotor's roll authority
# (2 f_max l = 7.8 N m), below one PWM step of it. Within a vector, a small component computed
# from large terms carries their rounding (yaw torque from ±20 N m pitch and yaw terms), hence
# the vector's largest component (normwise, as in numerical analysis).
TORQUE_FLOOR_NM = 1e-2
FORCE_FLOOR_N = 1e-2  # rotor forces and τ1 (|τ1| ≥ thrust_min_n = 2 N never needs it)
TOLERANCE = 1e-4


def _normwise(c: np.ndarray, r: np.ndarray, floor: float) -> np.ndarray:
    den = np.maximum(np.max(np.abs(r), axis=1), floor)
    return np.max(np.abs(c - r), axis=1) / den


def record_errors(records: np.ndarray, out: np.ndarray) -> dict[str, np.ndarray]:
    """Per record: the relative errors of thrust, torques and forces of a replay (above), and
    the torques' componentwise figure max_i |Δτ_i| / max(|τ_i|, floor) for information."""
    at = _offset("thrust_n") // 4
    ref = records[:, at : at + 8].astype(np.float64)
    c = out.astype(np.float64)
    torque_parts = np.abs(c[:, 1:4] - ref[:, 1:4]) / np.maximum(np.abs(ref[:, 1:4]), 1e-2)
    return {
        "thrust": _normwise(c[:, :1], ref[:, :1], FORCE_FLOOR_N),
        "torque": _normwise(c[:, 1:4], ref[:, 1:4], TORQUE_FLOOR_NM),
        "forces": _normwise(c[:, 4:8], ref[:, 4:8], FORCE_FLOOR_N),
        "torque_componentwise": np.max(torque_parts, axis=1),
    }


def max_errors(records: np.ndarray, out: np.ndarray) -> dict[str, float]:
    """The largest of each `record_errors` figure."""
    return {k: float(np.max(v, initial=0.0)) for k, v in record_errors(records, out).items()}
