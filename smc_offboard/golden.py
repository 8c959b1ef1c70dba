"""Golden vectors of the inner law (SPEC §4–5) for the onboard C core (`onboard/core/`).

The Python laws are the reference: a `PaperCascade` (Z, attitude, mixer: `update_inner`) flies
the paper square in closed loop around the plant, or is driven through scripted edge cases
(clips, refusals, resets, yaw wrap), and every call into its inner part is written as a record:
the operation, its inputs and the outputs after it. A C replay of the records on
`smc_inner.h` must give the same torques, thrust and rotor forces within float32 rounding and
the same refusals (`tests/test_onboard_core.py`, `onboard/tests/test_golden.c`).

So that float32 rounding of the C side is the only difference, whatever crosses into the
inner law is representable in float32 before the reference sees it: the gains and the vehicle
model, the measured state, the references, dt, and the attitude setpoint where the outer loop
hands it to the onboard part.

File format (little-endian): the 8 bytes `SMCGOLD1`; uint32 version, record count, floats per
record (`RECORD_FLOATS`), parameter floats (`PARAM_FLOATS`); the parameters as float32; the
records as float32. Layouts: `PARAM_LAYOUT`, `RECORD_LAYOUT`.
"""

from __future__ import annotations

import dataclasses
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from smc_offboard.config import bundled_configs_dir, load
from smc_offboard.control.cascade import OnboardController, PaperCascade
from smc_offboard.control.gains import LEAK, MORENO_OSORIO, ControllerParams, StaGains
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.frames import Vec3
from smc_offboard.sim.disturbances import DisturbanceSource
from smc_offboard.sim.plant import Plant, hover_state
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.sensors import measure
from smc_offboard.trajectory import references
from smc_offboard.vehicle import VehicleParams

MAGIC = b"SMCGOLD1"
VERSION = 1

# Operations, each a call of the reference (and of its C counterpart in smc_inner.h).
OP_RESET = 1  # PaperCascade.reset (its inner part)      smc_inner_reset
OP_INNER = 2  # PaperCascade.update_inner                 smc_inner_update
OP_ALTITUDE = 3  # AltitudeLaw.update                     smc_altitude_update
OP_ONBOARD = 4  # OnboardController.update                smc_onboard_update
OP_RESET_ATTITUDE = 5  # OnboardController.reset          smc_attitude_reset

RECORD_LAYOUT = (
    ("op", 1),
    ("dt_s", 1),
    ("pos_ned_m", 3),
    ("vel_ned_mps", 3),
    ("euler_rad", 3),
    ("rates_frd_radps", 3),
    ("altitude_ref", 3),  # pos_down_m, vel_down_mps, acc_down_mps2
    ("attitude_ref_euler_rad", 3),
    ("attitude_ref_euler_rates_radps", 3),
    ("attitude_ref_euler_accs_radps2", 3),
    ("thrust_in_n", 1),  # OP_ONBOARD's τ1
    # expected, after the operation
    ("ok", 1),
    ("thrust_n", 1),
    ("torque_frd_nm", 3),
    ("forces_n", 4),
    ("surfaces", 4),  # S of Z, φ, θ, ψ (diagnostics)
)
RECORD_FLOATS = sum(n for _, n in RECORD_LAYOUT)
CHANNEL_FIELDS = ("kp", "k1", "k2", "k3", "k4", "integral_form", "integral_limit", "ki")
CHANNEL_FIELDS += ("surface_integral_limit",)
VEHICLE_FIELDS = ("mass_kg", "jx", "jy", "jz", "l1_m", "l2_m", "yaw_moment_m")
VEHICLE_FIELDS += ("rotor_force_max_n", "gravity_mps2")
PARAM_LAYOUT = (
    *(f"vehicle.{name}" for name in VEHICLE_FIELDS),
    "limits.thrust_min_n",
    "limits.envelope_tilt_rad",
    *(f"{ch}.{name}" for ch in ("z", "roll", "pitch", "yaw") for name in CHANNEL_FIELDS),
)
PARAM_FLOATS = len(PARAM_LAYOUT)
RECORD_FIELDS: dict[str, slice] = {}  # a record's column group by name
_at = 0
for _name, _n in RECORD_LAYOUT:
    RECORD_FIELDS[_name] = slice(_at, _at + _n)
    _at += _n
del _at, _name, _n

INNER_DT_S = float(np.float32(0.004))  # 250 Hz (SPEC §5), as float32
COMMITTED_DURATION_S = 8.0  # the closed-loop runs under onboard/tests/vectors/: 2 001 updates

# The integral-surface case: the tuned gains with Ki in every inner channel (none of the
# shipped files uses the inner channels' integral surface). Ki ≤ Kp²/4 keeps s² + Kp s + Ki
# real-rooted.
INTEGRAL_KI = {"z": 0.15, "roll": 10.0, "pitch": 10.0, "yaw": 4.0}
INTEGRAL_FORMS = {LEAK: 0.0, MORENO_OSORIO: 1.0}  # smc_integral_form_t


_PACK = {n: struct.Struct(f"{n}f") for n in (1, 3)}


def f32(x: float) -> float:
    """x rounded to the nearest float32 (as a Python float)."""
    try:
        return _PACK[1].unpack(_PACK[1].pack(x))[0]
    except OverflowError:  # beyond float32's range: infinite, as a C cast makes it
        return float(np.float32(x))


def _f32_tuple(values: Sequence[float]) -> tuple[float, ...]:
    packer = _PACK.get(len(values))
    try:
        return packer.unpack(packer.pack(*values)) if packer else tuple(map(f32, values))
    except OverflowError:
        return tuple(map(f32, values))


def _f32_fields(obj: Any) -> Any:
    """A frozen parameter dataclass with every float field, nested ones too, rounded."""
    changes = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            changes[f.name] = _f32_fields(value)
        elif isinstance(value, float):
            changes[f.name] = f32(value)
    return dataclasses.replace(obj, **changes)


def gain_sets() -> dict[str, ControllerParams]:
    """The three gain sets of the vectors: Table II (leak), tuned (Moreno–Osorio), and the
    tuned gains with the integral surface in Z, φ, θ, ψ."""
    gains_dir = bundled_configs_dir() / "gains"
    paper = load(ControllerParams, gains_dir / "paper.yaml")
    tuned = load(ControllerParams, gains_dir / "tuned.yaml")
    with_ki = {
        name: dataclasses.replace(getattr(tuned.gains, name), ki=ki)
        for name, ki in INTEGRAL_KI.items()
    }
    integral = dataclasses.replace(tuned, gains=dataclasses.replace(tuned.gains, **with_ki))
    return {"paper": paper, "tuned": tuned, "integral": integral}


def paper_scenario() -> Scenario:
    """SPEC §7's scenario (configs/scenarios/paper.yaml)."""
    return load(Scenario, bundled_configs_dir() / "scenarios" / "paper.yaml")


@dataclass(frozen=True)
class Vectors:
    """One vector file: the parameters both sides run with (float32-exact) and the records."""

    name: str
    params: ControllerParams
    vehicle: VehicleParams
    records: np.ndarray  # (n, RECORD_FLOATS) float32


def param_floats(params: ControllerParams, vehicle: VehicleParams) -> np.ndarray:
    """The parameter block of a vector file, in `PARAM_LAYOUT` order."""
    values = [getattr(vehicle, name) for name in VEHICLE_FIELDS]
    values += [params.limits.thrust_min_n, params.limits.envelope_tilt_rad]
    for channel in ("z", "roll", "pitch", "yaw"):
        gains: StaGains = getattr(params.gains, channel)
        for name in CHANNEL_FIELDS:
            value = getattr(gains, name)
            values.append(INTEGRAL_FORMS[value] if name == "integral_form" else value)
    return np.asarray(values, dtype=np.float32)


def write_vectors(path: Path, vectors: Vectors) -> None:
    """Write one vector file (format in the module docstring)."""
    records = np.ascontiguousarray(vectors.records, dtype="<f4")
    header = MAGIC + struct.pack("<4I", VERSION, len(records), RECORD_FLOATS, PARAM_FLOATS)
    path.write_bytes(
        header
        + param_floats(vectors.params, vectors.vehicle).astype("<f4").tobytes()
        + records.tobytes()
    )


def read_records(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(parameters, records) of a vector file, as float32 arrays."""
    data = Path(path).read_bytes()
    if data[:8] != MAGIC or len(data) < 24 or len(data) % 4:
        raise ValueError(f"{path}: not a golden vector file")
    version, n, per_record, n_params = struct.unpack_from("<4I", data, 8)
    if (version, per_record, n_params) != (VERSION, RECORD_FLOATS, PARAM_FLOATS):
        raise ValueError(f"{path}: format {version}/{per_record}/{n_params} is not this one")
    body = np.frombuffer(data, dtype="<f4", offset=24)
    if body.size != n_params + n * per_record:
        raise ValueError(f"{path}: {body.size} floats, expected {n_params + n * per_record}")
    return body[:n_params].copy(), body[n_params:].reshape(n, per_record).copy()


class _Float32Boundary:
    """Stands in for the cascade's `OnboardController`: the attitude setpoint the outer loop
    hands over crosses into float32 here (as it does into the onboard core), and is kept for
    the record. Everything else is the wrapped controller's."""

    __slots__ = ("inner", "setpoint")

    def __init__(self, inner: OnboardController) -> None:
        self.inner = inner
        self.setpoint = AttitudeReference((0.0, 0.0, 0.0))

    def update(
        self, euler: Vec3, rates_frd: Vec3, setpoint: AttitudeReference, thrust_n: float, dt: float
    ) -> Any:
        """OnboardController.update with the setpoint rounded to float32."""
        self.setpoint = AttitudeReference(*(_f32_tuple(v) for v in setpoint))
        return self.inner.update(euler, rates_frd, self.setpoint, thrust_n, dt)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


def _state32(state: VehicleState) -> VehicleState:
    return VehicleState(*(_f32_tuple(v) for v in state))


def _ref32(ref: PositionReference) -> PositionReference:
    return PositionReference(
        _f32_tuple(ref.pos_ned),
        _f32_tuple(ref.vel_ned),
        _f32_tuple(ref.acc_ned),
        f32(ref.yaw),
        f32(ref.yaw_rate),
        f32(ref.yaw_acc),
    )


_ZERO_STATE = VehicleState((0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3)
_ZERO_POS_REF = PositionReference((0.0,) * 3, (0.0,) * 3, (0.0,) * 3, 0.0, 0.0, 0.0)


class Recorder:
    """Drives a reference cascade and records each inner-law call with its outputs."""

    def __init__(
        self,
        params: ControllerParams,
        vehicle: VehicleParams,
        outer_dt_s: float,
        observer: Callable[[PaperCascade], None] | None = None,
    ) -> None:
        self.observer = observer
        self.params = _f32_fields(params)
        self.vehicle = _f32_fields(vehicle)
        self.cascade = PaperCascade(self.params, self.vehicle, outer_dt_s)
        self.boundary = _Float32Boundary(self.cascade.inner)
        self.cascade.inner = self.boundary
        self.rows: list[list[float]] = []

    def _record(
        self,
        op: int,
        ok: Any,
        dt: float = 0.0,
        state: VehicleState = _ZERO_STATE,
        ref: PositionReference = _ZERO_POS_REF,
        setpoint: AttitudeReference | None = None,
        thrust_in: float = 0.0,
    ) -> bool:
        c = self.cascade
        sp = setpoint or AttitudeReference((0.0, 0.0, 0.0))
        row = [float(op), dt]
        for vec in state:
            row += vec
        row += (ref.pos_ned[2], ref.vel_ned[2], ref.acc_ned[2])
        for vec in sp:
            row += vec
        row += [thrust_in, 1.0 if ok else 0.0, c.altitude.thrust_n]
        row += c.inner.attitude.torque_nm
        row += c.inner.forces
        row += [c.altitude.surface, *c.inner.attitude.surface]
        self.rows.append(row)
        if self.observer is not None:
            self.observer(c)
        return bool(ok)

    def reset(self, state: VehicleState) -> None:
        """OP_RESET at `state` (the whole cascade resets; the record is its inner part)."""
        state = _state32(state)
        self.cascade.reset(state)
        self._record(OP_RESET, True, state=state)

    def outer(self, t: float, state: VehicleState, ref: PositionReference) -> None:
        """The outer loop (not recorded): it sets the attitude setpoint of later OP_INNERs."""
        self.cascade.update_outer(t, _state32(state), _ref32(ref))

    def inner(self, t: float, state: VehicleState, ref: PositionReference, dt: float) -> bool:
        """OP_INNER: Z, then attitude and mixer from the outer loop's setpoint."""
        state, ref, dt = _state32(state), _ref32(ref), f32(dt)
        self.boundary.setpoint = AttitudeReference((0.0, 0.0, 0.0))
        ok = self.cascade.update_inner(t, state, ref, dt)
        return self._record(OP_INNER, ok, dt, state, ref, self.boundary.setpoint)

    def altitude(self, state: VehicleState, ref: PositionReference, dt: float) -> bool:
        """OP_ALTITUDE: Z alone."""
        state, ref, dt = _state32(state), _ref32(ref), f32(dt)
        ok = self.cascade.altitude.update(state, ref, dt)
        return self._record(OP_ALTITUDE, ok, dt, state, ref)

    def onboard(
        self,
        euler: Sequence[float],
        rates_frd: Sequence[float],
        setpoint: AttitudeReference,
        thrust_n: float,
        dt: float,
    ) -> bool:
        """OP_ONBOARD: attitude and mixer from a given τ1 (SPEC §6's onboard part)."""
        euler, rates, dt, thrust = _f32_tuple(euler), _f32_tuple(rates_frd), f32(dt), f32(thrust_n)
        setpoint = AttitudeReference(*(_f32_tuple(v) for v in setpoint))
        ok = self.boundary.update(euler, rates, setpoint, thrust, dt)
        state = VehicleState((0.0,) * 3, (0.0,) * 3, euler, rates)
        return self._record(OP_ONBOARD, ok, dt, state, setpoint=setpoint, thrust_in=thrust)

    def reset_attitude(self) -> None:
        """OP_RESET_ATTITUDE."""
        self.cascade.inner.reset()
        self._record(OP_RESET_ATTITUDE, True)

    def vectors(self, name: str) -> Vectors:
        """The records so far as a vector set."""
        records = np.asarray(self.rows, dtype=np.float64).astype(np.float32)
        return Vectors(name, self.params, self.vehicle, records)


def closed_loop_vectors(
    name: str, params: ControllerParams, duration_s: float | None = None
) -> Vectors:
    """The paper square (SPEC §7: noise, the sinusoidal force, 20 ms rotor lag, seed 1) flown
    in closed loop by the paper's split, every inner update recorded (250 Hz; 12 500 updates
    over the 50 s square). `duration_s` cuts it short."""
    scenario = paper_scenario()
    rates = scenario.rates
    dt = rates.plant_dt_s
    inner_every = round(1.0 / (rates.inner_hz * dt))
    outer_every = round(1.0 / (rates.outer_hz * dt))
    trajectory = scenario.trajectory.build()
    n_steps = round((duration_s or trajectory.duration_s) / dt)
    rec = Recorder(params, scenario.vehicle, outer_every * dt)
    plant = Plant(scenario.plant.resolved(), dt, scenario.plant.thrust_scale)
    source = DisturbanceSource(scenario.disturbances, scenario.seed, dt)
    refs = references(trajectory.sample(np.arange(n_steps) * dt))
    state = hover_state(plant.vehicle, trajectory.start_ned, trajectory.start_yaw)
    rec.reset(measure(state, [0.0] * 12))
    cascade = rec.cascade
    for k in range(n_steps):
        noise, wrench = source.at(k)
        if k % outer_every == 0 or k % inner_every == 0:
            meas, t = measure(state, noise), k * dt
            if k % outer_every == 0:
                rec.outer(t, meas, refs[k])
            if k % inner_every == 0 and not rec.inner(t, meas, refs[k], INNER_DT_S):
                raise RuntimeError(f"{name}: the reference refused its input at t={t:.3f} s")
        state = plant.step(state, cascade.forces, tuple(wrench[:3]), tuple(wrench[3:]))
    return rec.vectors(f"{name}_square")


def _level(pos_ned=(0.0, 0.0, -2.0), euler=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0), vel=None):
    return VehicleState(tuple(pos_ned), tuple(vel or (0.0, 0.0, 0.0)), tuple(euler), tuple(rates))


def _hold(pos_ned=(0.0, 0.0, -2.0), yaw: float = 0.0, vel=(0.0, 0.0, 0.0), acc=(0.0, 0.0, 0.0)):
    return PositionReference(tuple(pos_ned), tuple(vel), tuple(acc), yaw, 0.0, 0.0)


def _wander(rng: np.random.Generator, k: int, scale: float = 1.0) -> tuple:
    """A scripted, smooth-plus-noisy motion: (pos, vel, euler, rates) at step k."""
    t = k * INNER_DT_S
    noise = rng.standard_normal(12) * np.repeat([0.01, 0.01, 0.002, 0.005], 3)
    pos = (0.1 * np.sin(0.7 * t), -0.1 * np.sin(0.5 * t), -2.0 + 0.2 * np.sin(1.1 * t))
    vel = (0.07 * np.cos(0.7 * t), -0.05 * np.cos(0.5 * t), 0.22 * np.cos(1.1 * t))
    euler = (0.15 * np.sin(2.0 * t), -0.1 * np.sin(1.3 * t + 0.4), 0.3 * np.sin(0.6 * t))
    rates = (0.3 * np.cos(2.0 * t), -0.13 * np.cos(1.3 * t + 0.4), 0.18 * np.cos(0.6 * t))
    parts = [np.asarray(v) * scale for v in (pos, vel, euler, rates)]
    parts[0] = parts[0] + np.array([0.0, 0.0, -2.0 * (1.0 - scale)])
    flat = np.concatenate(parts) + noise
    return tuple(flat[0:3]), tuple(flat[3:6]), tuple(flat[6:9]), tuple(flat[9:12])


def edge_vectors(
    name: str,
    params: ControllerParams,
    observer: Callable[[PaperCascade], None] | None = None,
) -> Vectors:
    """Scripted sequences on one reference cascade: tracking with the outer loop, the thrust
    clips both ways (and the integral surface frozen there), ϖ's and ∫e's limits, rotor forces
    clipped at 0 and f_max, every refusal rule (Z refusing everything, the attitude refusing
    after Z ran), dt = 0, resets mid-flight (whole and attitude only, at a tilt), the yaw error
    across the wrap (a setpoint at 180°, at 270° unwrapped, two turns up), and attitude
    references with rate and acceleration feed-forward. `observer` sees the cascade after
    each record (the records do not hold the laws' memory)."""
    scenario = paper_scenario()
    rec = Recorder(params, scenario.vehicle, 0.01, observer)
    rng = np.random.default_rng(17)
    dt = INNER_DT_S
    nan, inf = float("nan"), float("inf")

    # Tracking through the paper split, outer loop included, from a reset at a tilt.
    rec.reset(_level(euler=(0.05, -0.03, 0.2)))
    target = _hold((0.5, -0.4, -2.3), yaw=0.6)
    for k in range(300):
        pos, vel, euler, rates = _wander(rng, k)
        state = VehicleState(pos, vel, euler, rates)
        if k % 2 == 0:
            rec.outer(k * dt, state, target)
        rec.inner(k * dt, state, target, dt)

    # Thrust clipped at −4 f_max (far below the reference), then at −thrust_min (far above),
    # then back; ϖ3 and ∫e grow to their limits on the way.
    for k in range(120):
        _, vel, euler, rates = _wander(rng, k)
        rec.altitude(_level((0.0, 0.0, 28.0), euler, rates, vel), _hold(), dt)
    for k in range(120):
        _, vel, euler, rates = _wander(rng, k)
        rec.altitude(_level((0.0, 0.0, -32.0), euler, rates, vel), _hold(), dt)
    for k in range(60):
        pos, vel, euler, rates = _wander(rng, k)
        rec.altitude(VehicleState(pos, vel, euler, rates), _hold(), dt)

    # Z's integral surface seeded at its limit after a reset (1 m above the reference and
    # descending at 5 m/s), and held there: Ki e keeps pushing it outwards.
    rec.reset(_level((0.0, 0.0, -3.0), vel=(0.0, 0.0, 5.0)))
    for k in range(40):
        _, _, euler, rates = _wander(rng, k)
        rec.altitude(_level((0.0, 0.0, -3.0), euler, rates, (0.0, 0.0, 5.0)), _hold(), dt)

    # Large attitude errors: ϖ4..ϖ6 to their limits, rotors clipped at f_max and at 0.
    setpoint = AttitudeReference((-0.5, 0.4, 1.0))
    for k in range(200):
        _, _, euler, rates = _wander(rng, k)
        euler = (euler[0] + 0.6, euler[1] - 0.5, euler[2] - 1.2)
        rates = (rates[0] + 4.0, rates[1] - 3.0, rates[2] + 2.0)
        rec.onboard(euler, rates, setpoint, -70.0 if k < 100 else -6.0, dt)

    # Every refusal, each followed by a valid call (the state must be untouched).
    rec.reset(_level())
    ok_state = _level()
    for k in range(20):
        pos, vel, euler, rates = _wander(rng, k)
        rec.inner(k * dt, VehicleState(pos, vel, euler, rates), _hold(yaw=0.1), dt)
    bad_states = [
        _level((nan, 0.0, -2.0)),
        _level(vel=(0.0, inf, 0.0)),
        _level(euler=(0.0, nan, 0.0)),
        _level(rates=(0.0, 0.0, -inf)),
        _level(euler=(1.4, 0.0, 0.0)),  # beyond the 75° envelope
        _level(euler=(1.1, -1.0, 0.0)),  # tilt acos(cφ cθ) ≈ 75.8°
    ]
    for bad in bad_states:
        rec.inner(0.0, bad, _hold(), dt)
        rec.inner(0.0, ok_state, _hold(yaw=0.1), dt)
    bad_refs = [
        _hold((0.0, 0.0, nan)),
        _hold(vel=(0.0, 0.0, inf)),
        _hold(acc=(0.0, 0.0, nan)),
        _hold(yaw=nan),  # Z runs, the attitude refuses (its setpoint)
        PositionReference((0.0, 0.0, -2.0), (0.0,) * 3, (0.0,) * 3, 0.0, inf, 0.0),
    ]
    for bad in bad_refs:
        rec.inner(0.0, _level((0.0, 0.0, -1.9)), bad, dt)  # off the reference: Z moves
        rec.inner(0.0, ok_state, _hold(yaw=0.1), dt)
    for bad_dt in (-dt, nan, inf, 0.0):
        rec.inner(0.0, ok_state, _hold(yaw=0.1), bad_dt)
        rec.inner(0.0, ok_state, _hold(yaw=0.1), dt)
    level_sp = AttitudeReference((0.02, -0.01, 0.1))
    for thrust in (1.0, nan, -inf, 0.0, -5.0):
        rec.onboard((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), level_sp, thrust, dt)
    bad_onboard = [
        ((nan, 0.0, 0.0), (0.0, 0.0, 0.0), level_sp),
        ((0.0, 0.0, 0.0), (inf, 0.0, 0.0), level_sp),
        ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), AttitudeReference((0.0, 0.0, 0.0), (nan, 0.0, 0.0))),
        ((0.0, 0.0, 0.0), (0.0,) * 3, AttitudeReference((0.0,) * 3, (0.0,) * 3, (0.0, 0.0, inf))),
        ((0.0, -1.35, 0.0), (0.0, 0.0, 0.0), level_sp),
    ]
    for euler, rates, sp in bad_onboard:
        rec.onboard(euler, rates, sp, -39.0, dt)
        rec.onboard((0.01, 0.0, 0.05), (0.0, 0.0, 0.0), level_sp, -39.0, dt)
    rec.altitude(_level(), _hold((0.0, 0.0, nan)), dt)
    rec.altitude(_level(), _hold(), -dt)
    rec.altitude(_level(), _hold(), dt)

    # Resets mid-flight: after the integrals have built up, whole at a tilt, then attitude only.
    for k in range(100):
        pos, vel, euler, rates = _wander(rng, k, 2.0)
        rec.inner(k * dt, VehicleState(pos, vel, euler, rates), _hold((0.0, 0.0, -2.5)), dt)
    rec.reset(_level(euler=(0.3, -0.2, 1.0), vel=(0.5, 0.0, -0.3)))
    for k in range(100):
        pos, vel, euler, rates = _wander(rng, k, 2.0)
        rec.inner(k * dt, VehicleState(pos, vel, euler, rates), _hold((0.0, 0.0, -2.5)), dt)
    rec.reset_attitude()
    for k in range(50):
        _, _, euler, rates = _wander(rng, k, 2.0)
        rec.onboard(euler, rates, AttitudeReference((0.1, 0.0, 0.3)), -40.0, dt)

    # The yaw error across the wrap: the measured yaw (wrapped to (−π, π]) sweeps through 180°
    # against setpoints at 179.4°, at 270° unwrapped, at −177° and two turns up.
    for yaw_sp, centre in ((3.13, 3.14159), (4.71238898, -1.5708), (-3.09, 3.09), (13.0, 0.4336)):
        rec.reset_attitude()
        for k in range(120):
            _, _, euler, rates = _wander(rng, k, 0.3)
            yaw = centre + 0.3 * np.sin(0.05 * k) + float(euler[2])
            yaw = (yaw + np.pi) % (2.0 * np.pi) - np.pi
            rec.onboard(
                (euler[0], euler[1], yaw), rates, AttitudeReference((0.0, 0.0, yaw_sp)), -39.0, dt
            )

    # Attitude references with rate and acceleration feed-forward on every axis (what an
    # autopilot's attitude target provides), interleaved with Z (the offboard split's pattern).
    rec.reset(_level())
    for k in range(150):
        pos, vel, euler, rates = _wander(rng, k)
        t = k * dt
        sp = AttitudeReference(
            (0.1 * np.sin(2.0 * t), -0.08 * np.sin(1.3 * t), 0.2 * np.sin(0.6 * t)),
            (0.2 * np.cos(2.0 * t), -0.104 * np.cos(1.3 * t), 0.12 * np.cos(0.6 * t)),
            (-0.4 * np.sin(2.0 * t), 0.135 * np.sin(1.3 * t), -0.072 * np.sin(0.6 * t)),
        )
        rec.altitude(VehicleState(pos, vel, euler, rates), _hold(), dt)
        rec.onboard(euler, rates, sp, rec.cascade.altitude.thrust_n, dt)
    return rec.vectors(f"{name}_edges")


def coverage(param_values: np.ndarray, records: np.ndarray) -> dict[str, int]:
    """How many records of a vector file exercise each edge (what a test asserts on)."""
    f_max = float(param_values[PARAM_LAYOUT.index("vehicle.rotor_force_max_n")])
    lo, hi = -4.0 * f_max, -float(param_values[PARAM_LAYOUT.index("limits.thrust_min_n")])

    def col(name: str) -> np.ndarray:
        return records[:, RECORD_FIELDS[name]].astype(np.float64)

    op, ok, dt = col("op")[:, 0], col("ok")[:, 0] > 0.5, col("dt_s")[:, 0]
    thrust, forces = col("thrust_n")[:, 0], col("forces_n")
    # Z ran when τ1 moved: a refused OP_INNER that moved it was refused by the attitude.
    z_moved = np.concatenate([[False], thrust[1:] != thrust[:-1]])
    updates = (op == OP_INNER) | (op == OP_ALTITUDE) | (op == OP_ONBOARD)
    z_ok = ((op == OP_INNER) | (op == OP_ALTITUDE)) & ok
    attitude = ((op == OP_INNER) | (op == OP_ONBOARD)) & ok
    yaw_error = col("euler_rad")[:, 2] - col("attitude_ref_euler_rad")[:, 2]
    return {
        "records": len(op),
        "refused": int(np.sum(~ok)),
        "refused_after_z": int(np.sum((op == OP_INNER) & ~ok & z_moved)),
        "thrust_clipped_low": int(np.sum(z_ok & (thrust <= f32(lo)))),
        "thrust_clipped_high": int(np.sum(z_ok & (thrust >= f32(hi)))),
        "rotor_at_zero": int(np.sum(attitude[:, None] & (forces <= 0.0))),
        "rotor_at_max": int(np.sum(attitude[:, None] & (forces >= f32(f_max)))),
        "yaw_wrapped": int(np.sum(attitude & (np.abs(yaw_error) > np.pi))),
        "dt_zero": int(np.sum(updates & ok & (dt == 0.0))),
        "resets": int(np.sum((op == OP_RESET) | (op == OP_RESET_ATTITUDE))),
    }


def generate(
    sets: dict[str, ControllerParams] | None = None,
    duration_s: float | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[Vectors]:
    """Every vector set: per gain set, the closed-loop square (`duration_s` of it; all of it
    by default) and the edge cases."""
    out = []
    for name, params in (sets or gain_sets()).items():
        for vectors in (closed_loop_vectors(name, params, duration_s), edge_vectors(name, params)):
            out.append(vectors)
            if progress:
                progress(f"{vectors.name}: {len(vectors.records)} records")
    return out


def write_golden(
    out_dir: Path, duration_s: float | None = None, progress: Callable[[str], None] | None = None
) -> list[Path]:
    """Write every vector set to `out_dir` (NAME.smcv) with `index.txt` listing them, one a
    line, for the C test."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for vectors in generate(duration_s=duration_s, progress=progress):
        path = out_dir / f"{vectors.name}.smcv"
        write_vectors(path, vectors)
        paths.append(path)
    (out_dir / "index.txt").write_text("".join(f"{p.name}\n" for p in paths), encoding="utf-8")
    return paths
