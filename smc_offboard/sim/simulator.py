"""The in-process reference simulation: either split of SPEC §6 around the plant, no MAVLink.

Composes the pure pieces in one loop — plant `step`, cascade `update_outer` / `update_inner`,
the trajectory — on a fixed plant step, with the loops at their own rates. Noise, disturbance and
reference are drawn or sampled for the whole run up front (vectorized), so the loop does scalar
work only. A run ends with an `ExitStatus`, never an exception.
"""

from __future__ import annotations

import copy
import enum
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from smc_offboard.control.cascade import OffboardCascade
from smc_offboard.control.loops import Cascade
from smc_offboard.control.state import PositionReference
from smc_offboard.controllers import controller, onboard_loop
from smc_offboard.frames import quat_to_euler
from smc_offboard.params import stack
from smc_offboard.sim.disturbances import DisturbanceSource
from smc_offboard.sim.metrics import Metrics, compute_metrics
from smc_offboard.sim.plant import Plant, PlantState, hover_state
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.sensors import measure, settling_error
from smc_offboard.trajectory import Curve, Trajectory, references
from smc_offboard.xmath import Mask, all_true, any_true, isfinite


class ExitStatus(str, enum.Enum):
    """How a run ended."""

    COMPLETED = "completed"
    DIVERGED = "diverged"
    NON_FINITE = "non_finite"
    REFUSED = "controller_refused"


@dataclass(frozen=True)
class Records:
    """True state and commands at each inner-loop tick."""

    t_s: np.ndarray
    pos_ned: np.ndarray
    pos_ref_ned: np.ndarray
    euler: np.ndarray
    euler_ref: np.ndarray
    forces_cmd: np.ndarray
    thrust_n: np.ndarray
    surfaces: np.ndarray


@dataclass(frozen=True)
class MemberResult:
    """Outcome of one run: how it ended and its SPEC §7 metrics."""

    exit_status: ExitStatus
    reason: str
    sim_time_s: float
    seed: int
    metrics: Metrics


@dataclass(frozen=True)
class SimResult(MemberResult):
    """Outcome of one run with its records."""

    records: Records


def _ratio(period_s: float, step_s: float, what: str) -> int:
    ratio = round(period_s / step_s)
    if ratio < 1 or abs(ratio * step_s - period_s) > 1e-9:
        raise ValueError(
            f"{what} period {period_s} s is not a whole number of plant steps ({step_s} s)"
        )
    return ratio


def build_cascade(scenario: Scenario, outer_dt_s: float, gains: Any = None) -> Cascade:
    """The controller a scenario names (`smc_offboard.controllers`), flying `gains` (default:
    the scenario's for it): the SMC in the paper's or the offboard split, any other in the
    offboard split (position outer, attitude inner).

    With `onboard: pid` or `atc` the outer loop flies, as `fly` does, over a stack's own
    attitude loop (PX4's, ArduCopter's) on `vehicle`, the outer law on `client_vehicle`."""
    spec = controller(scenario.controller_type)
    if gains is None:
        gains = spec.gains_of(scenario)
    if scenario.onboard == "own":
        return spec.cascade(gains, scenario.vehicle, scenario.rates.split, outer_dt_s)
    client, vehicle = scenario.client_vehicle, scenario.vehicle
    return OffboardCascade(
        spec.outer(gains, client),
        onboard_loop(scenario.onboard, scenario, vehicle),
        outer_dt_s,
        vehicle.weight_n / client.weight_n,
    )


def check_scenario(scenario: Scenario) -> list[tuple[str, str]]:
    """What makes a scenario unrunnable, as (key, message) pairs; empty when it can run."""
    problems = []
    dt = scenario.rates.plant_dt_s
    for key, hz in (
        ("rates.inner_hz", scenario.rates.inner_hz),
        ("rates.outer_hz", scenario.rates.outer_hz),
    ):
        try:
            _ratio(1.0 / hz, dt, key)
        except ValueError as exc:
            problems.append((key, str(exc)))
    try:
        scenario.trajectory.build()
    except ValueError as exc:
        problems.append(("trajectory", str(exc)))
    if scenario.onboard != "own" and scenario.rates.split == "paper":
        problems.append(
            ("onboard", f"a stack's onboard loop ({scenario.onboard}) needs rates.split offboard")
        )
    return problems


_CHUNK_STEPS = 1000


@dataclass(frozen=True)
class _Setup:
    """What a run (or a batch of runs) shares and what each member has of its own."""

    scenarios: tuple[Scenario, ...]
    seeds: tuple[int, ...]
    trajectories: tuple
    n_steps: tuple[int, ...]
    dt: float
    inner_every: int
    outer_every: int


def _setup(
    scenarios: Sequence[Scenario], seeds: Sequence[int | None], duration_s: float | None
) -> _Setup:
    first = scenarios[0]
    for i, sc in enumerate(scenarios[1:], 1):
        for what in ("rates", "controller_type", "onboard"):
            if getattr(sc, what) != getattr(first, what):
                raise ValueError(f"member {i}: {what} must be the same in every member of a batch")
    rates = first.rates
    dt = rates.plant_dt_s
    trajectories = tuple(sc.trajectory.build() for sc in scenarios)
    n_steps = []
    for sc, trajectory in zip(scenarios, trajectories):
        duration = (
            duration_s if duration_s is not None else (sc.duration_s or trajectory.duration_s)
        )
        n_steps.append(round(duration / dt))
    return _Setup(
        tuple(scenarios),
        tuple(sc.seed if seed is None else seed for sc, seed in zip(scenarios, seeds)),
        trajectories,
        tuple(n_steps),
        dt,
        _ratio(1.0 / rates.inner_hz, dt, "inner loop"),
        _ratio(1.0 / rates.outer_hz, dt, "outer loop"),
    )


def simulate(
    scenario: Scenario, seed: int | None = None, duration_s: float | None = None
) -> SimResult:
    """Fly `scenario` in-process; `seed` and `duration_s` override the scenario's.

    The scalar path: one vehicle on plain floats, with full records."""
    setup = _setup([scenario], [seed], duration_s)
    run = _Run(setup, batch=False)
    run.fly()
    status, reason, end_step = run.status[0], run.reason[0], run.end_step[0]
    records = _records(run.rows, setup.trajectories[0], setup.inner_every, setup.dt)
    metrics = compute_metrics(
        records.t_s,
        records.pos_ned,
        records.pos_ref_ned,
        records.euler[:, 2],
        records.euler_ref[:, 2],
        records.forces_cmd,
        scenario.metrics,
        scenario.vehicle.rotor_force_max_n,
    )
    return SimResult(status, reason, end_step * setup.dt, setup.seeds[0], metrics, records)


def simulate_batch(
    scenarios: Sequence[Scenario],
    seeds: Sequence[int | None] | None = None,
    duration_s: float | None = None,
) -> list[MemberResult]:
    """Fly N scenarios together, the laws and the plant stepping arrays over the batch axis.

    Members may differ in any numeric parameter of the vehicle, the plant, the gains and the
    limits, and in trajectory, disturbances, sensor delay, start offset, seed and length; rates
    and controller type are shared. Member i's result equals `simulate(scenarios[i], seeds[i])`
    (the same operations on the same numbers; members over ArduCopter's loop, `onboard: atc`,
    fly one by one on the scalar path). A member that diverges, goes non-finite or is
    refused by the laws is retired with its reason; the others fly on."""
    seeds = [None] * len(scenarios) if seeds is None else list(seeds)
    if len(seeds) != len(scenarios) or not scenarios:
        raise ValueError("simulate_batch needs one seed per scenario and at least one scenario")
    if any(sc.onboard == "atc" for sc in scenarios):
        # ArduCopter's loop steps floats only: its members fly one after another.
        return [_as_member(simulate(sc, seed, duration_s)) for sc, seed in zip(scenarios, seeds)]
    setup = _setup(scenarios, seeds, duration_s)
    run = _Run(setup, batch=True)
    with np.errstate(all="ignore"):
        run.fly()
    return [run.member_result(i) for i in range(len(scenarios))]


def _as_member(result: SimResult) -> MemberResult:
    return MemberResult(
        result.exit_status, result.reason, result.sim_time_s, result.seed, result.metrics
    )


class _Run:
    """The loop of SPEC §6 around the plant for one vehicle (floats) or a batch (arrays)."""

    def __init__(self, setup: _Setup, batch: bool) -> None:
        self.setup = setup
        self.batch = batch
        scenarios = setup.scenarios
        n = len(scenarios)
        join = stack if batch else (lambda objs: objs[0])
        first = scenarios[0]
        model = copy.copy(first)
        # The stacks' loops (onboard: pid, atc) read `pid` and `atc`.
        for name in ("vehicle", "client_vehicle", "pid", "atc"):
            object.__setattr__(model, name, join([getattr(sc, name) for sc in scenarios]))
        spec = controller(first.controller_type)
        gains = join([spec.gains_of(sc) for sc in scenarios])
        self.plant = Plant(
            join([sc.plant.resolved() for sc in scenarios]),
            setup.dt,
            join([sc.plant.thrust_scale for sc in scenarios]),
        )
        self.cascade = build_cascade(model, setup.outer_every * setup.dt, gains)
        self.sources = [
            DisturbanceSource(sc.disturbances, seed, setup.dt)
            for sc, seed in zip(scenarios, setup.seeds)
        ]
        self.settling = settling_error(join([sc.disturbances.noise for sc in scenarios]))
        self.max_err2 = join([sc.max_position_error_m**2 for sc in scenarios])
        starts = [
            tuple(a + b for a, b in zip(tr.start_ned, sc.initial_offset_ned))
            for tr, sc in zip(setup.trajectories, scenarios)
        ]
        start_ned = tuple(join([p[i] for p in starts]) for i in range(3))
        start_yaw = join([tr.start_yaw for tr in setup.trajectories])
        self.state = hover_state(self.plant.vehicle, start_ned, start_yaw)
        self.delays = [round(sc.sensor_delay_s / setup.dt) for sc in scenarios]
        self.status = [ExitStatus.COMPLETED] * n
        self.reason = [""] * n
        self.end_step = list(setup.n_steps)
        self.end_tick = [_ticks(steps, setup.inner_every) for steps in setup.n_steps]
        self.active = np.ones(n, dtype=bool)
        self.n_active = n
        self.rows: list[tuple[float, ...]] = []
        n_ticks = max(self.end_tick)
        # Per inner tick and member: position, yaw, yaw reference, rotor commands.
        self.compact = np.zeros((n_ticks, 9, n)) if batch else None

    def _retire(self, bad: Mask, k: int, status: ExitStatus, why: Callable[[int], str]) -> None:
        newly = np.logical_and(np.broadcast_to(bad, self.active.shape), self.active)
        tick = _ticks(k, self.setup.inner_every)
        for i in np.flatnonzero(newly):
            self.status[i], self.reason[i] = status, why(i)
            self.end_step[i], self.end_tick[i] = k, tick
            self.active[i] = False
            self.n_active -= 1

    def _chunk(self, start: int, count: int) -> tuple[list, list, list]:
        """Noise, wrench and references of steps start .. start+count-1."""
        t = np.arange(start, start + count) * self.setup.dt
        blocks = [source.block_arrays(start, count) for source in self.sources]
        samples = [trajectory.sample(t) for trajectory in self.setup.trajectories]
        if not self.batch:
            noise, wrench = blocks[0]
            return noise.tolist(), wrench.tolist(), references(samples[0])
        noise = np.ascontiguousarray(np.stack([b[0] for b in blocks], axis=2))
        wrench = np.ascontiguousarray(np.stack([b[1] for b in blocks], axis=2))
        table = np.stack(
            [
                np.column_stack((r.pos_ned, r.vel_ned, r.acc_ned, r.yaw, r.yaw_rate, r.yaw_acc))
                for r in samples
            ],
            axis=2,
        )
        refs = [
            PositionReference(
                (row[0], row[1], row[2]),
                (row[3], row[4], row[5]),
                (row[6], row[7], row[8]),
                row[9],
                row[10],
                row[11],
            )
            for row in table
        ]
        return list(noise), list(wrench), refs

    def fly(self) -> None:
        setup, cascade, plant = self.setup, self.cascade, self.plant
        dt, inner_every, outer_every = setup.dt, setup.inner_every, setup.outer_every
        inner_dt = inner_every * dt
        delay = _DelayLine(self.delays, self.batch) if max(self.delays) > 0 else None
        state = self.state
        settling = self.settling
        cascade.reset(measure(state, [0.0] * 12))
        append, compact = self.rows.append, self.compact
        max_err2 = self.max_err2
        n_max, scenarios = max(setup.n_steps), setup.scenarios
        ends = sorted(set(setup.n_steps))
        noise = wrench = refs = []
        chunk_start = 0
        tick = 0
        for k in range(n_max):
            if k == ends[0]:
                # Members whose run ends here are complete; they keep being stepped, unread.
                done = [i for i, steps in enumerate(setup.n_steps) if steps == k]
                self.n_active -= int(np.count_nonzero(self.active[done]))
                self.active[done] = False
                ends.pop(0)
            j = k - chunk_start
            if j == len(refs):
                chunk_start, j = k, 0
                noise, wrench, refs = self._chunk(k, min(_CHUNK_STEPS, n_max - k))
            if delay is not None:
                delay.push(state)
            outer = k % outer_every == 0
            inner = k % inner_every == 0
            if outer or inner:
                ref = refs[j]
                # The true attitude, for the records and (without a delay) the sensors.
                euler = quat_to_euler(state.q_wxyz)
                t = k * dt
                seen = state if delay is None else delay.get()
                if settling is None:
                    meas = measure(seen, noise[j], euler if delay is None else None)
                else:
                    seen_euler = euler if delay is None else quat_to_euler(seen.q_wxyz)
                    row = settling.add(noise[j], t, seen_euler[2], seen.vel_ned)
                    meas = measure(seen, row, seen_euler)
                if outer:
                    ok = cascade.update_outer(t, meas, ref)
                    if not all_true(ok):
                        self._retire(
                            np.logical_not(ok),
                            k,
                            ExitStatus.REFUSED,
                            lambda i, t=t: f"outer loop refused its input at t={t:.3f} s",
                        )
                if inner:
                    ok = cascade.update_inner(t, meas, ref, inner_dt)
                    if not all_true(ok):
                        self._retire(
                            np.logical_not(ok),
                            k,
                            ExitStatus.REFUSED,
                            lambda i, t=t: f"inner loop refused its input at t={t:.3f} s",
                        )
                    pos, ref_pos = state.pos_ned, ref.pos_ned
                    ex, ey, ez = pos[0] - ref_pos[0], pos[1] - ref_pos[1], pos[2] - ref_pos[2]
                    err2 = ex * ex + ey * ey + ez * ez
                    finite = isfinite(err2)
                    if not all_true(finite):
                        self._retire(
                            np.logical_not(finite),
                            k,
                            ExitStatus.NON_FINITE,
                            lambda i, t=t: f"non-finite state at t={t:.3f} s",
                        )
                    far = err2 > max_err2
                    if any_true(far):
                        self._retire(
                            far,
                            k,
                            ExitStatus.DIVERGED,
                            lambda i, t=t, err2=err2: (
                                f"position error {math.sqrt(_member(err2, i)):.2f} m exceeds "
                                f"{scenarios[i].max_position_error_m} m at t={t:.3f} s"
                            ),
                        )
                    if not self.n_active:
                        break
                    forces = cascade.forces
                    if compact is None:
                        append(
                            (
                                t,
                                *pos,
                                *euler,
                                *cascade.tilt_setpoint,
                                ref.yaw,
                                *forces,
                                cascade.thrust_n,
                                *cascade.surfaces,
                            )
                        )
                    else:
                        row = compact[tick]
                        row[0], row[1], row[2] = pos
                        row[3], row[4] = euler[2], ref.yaw
                        row[5], row[6], row[7], row[8] = forces
                    tick += 1
            d = wrench[j]
            state = plant.step(state, cascade.forces, (d[0], d[1], d[2]), (d[3], d[4], d[5]))
        self.state = state

    def member_result(self, i: int) -> MemberResult:
        """Member i's outcome and SPEC §7 metrics, from the batch's compact records."""
        setup, sc = self.setup, self.setup.scenarios[i]
        n = self.end_tick[i]
        every, dt = setup.inner_every, setup.dt
        t = np.arange(0, n * every, every) * dt
        data = np.ascontiguousarray(self.compact[:n, :, i])
        pos_ref = setup.trajectories[i].sample(t).pos_ned
        metrics = compute_metrics(
            t,
            data[:, 0:3],
            pos_ref,
            data[:, 3],
            data[:, 4],
            np.ascontiguousarray(data[:, 5:9]),
            sc.metrics,
            sc.vehicle.rotor_force_max_n,
        )
        return MemberResult(
            self.status[i], self.reason[i], self.end_step[i] * dt, setup.seeds[i], metrics
        )


class _DelayLine:
    """The plant states of the last max(delays) + 1 steps, so each member reads its own age."""

    def __init__(self, delays: list[int], batch: bool) -> None:
        self.size = max(delays) + 1
        self.delays = np.array(delays)
        self.members = np.arange(len(delays))
        self.history: list[PlantState] = []
        self.ring = np.zeros((self.size, 17, len(delays))) if batch else None
        self.pushed = 0

    def push(self, state: PlantState) -> None:
        if self.ring is None:
            self.history.append(state)
            if len(self.history) > self.size:
                self.history.pop(0)
        else:
            slot = self.ring[self.pushed % self.size]
            c = 0
            for part in state:
                for value in part:
                    slot[c] = value
                    c += 1
        self.pushed += 1

    def get(self) -> PlantState:
        # Until `delay` steps have passed, the first state stands in (the vehicle was at rest).
        last = self.pushed - 1
        if self.ring is None:
            return self.history[max(last - int(self.delays[0]), 0) - max(last + 1 - self.size, 0)]
        slots = np.maximum(last - self.delays, 0) % self.size
        picked = self.ring[slots, :, self.members].T
        return PlantState(
            tuple(picked[0:3]),
            tuple(picked[3:6]),
            tuple(picked[6:10]),
            tuple(picked[10:13]),
            tuple(picked[13:17]),
        )


def _member(value: Any, i: int) -> float:
    return float(value[i]) if isinstance(value, np.ndarray) else float(value)


def _ticks(steps: int, every: int) -> int:
    """How many inner ticks fall in steps 0 .. steps−1."""
    return -(-steps // every)


def _records(
    rows: list[tuple[float, ...]], trajectory: Trajectory | Curve, every: int, dt: float
) -> Records:
    data = np.array(rows, dtype=float).reshape(-1, 21)
    n = len(data)
    pos_ref = trajectory.sample(np.arange(0, n * every, every) * dt).pos_ned
    return Records(
        t_s=data[:, 0],
        pos_ned=data[:, 1:4],
        pos_ref_ned=pos_ref,
        euler=data[:, 4:7],
        euler_ref=data[:, 7:10],
        forces_cmd=data[:, 10:14],
        thrust_n=data[:, 14],
        surfaces=data[:, 15:21],
    )
