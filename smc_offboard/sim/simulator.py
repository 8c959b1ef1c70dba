"""The in-process reference simulation: either split of SPEC §6 around the plant, no MAVLink.

Composes the pure pieces in one loop — plant `step`, cascade `update_outer` / `update_inner`,
the trajectory — on a fixed plant step, with the loops at their own rates. Noise, disturbance and
reference are drawn or sampled for the whole run up front (vectorized), so the loop does scalar
work only. A run ends with an `ExitStatus`, never an exception.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from smc_offboard.control.cascade import OffboardCascade, PaperCascade
from smc_offboard.control.pid_attitude import PidAttitudeController
from smc_offboard.control.pid_position import PidPositionController
from smc_offboard.frames import quat_to_euler
from smc_offboard.sim.disturbances import DisturbanceSource
from smc_offboard.sim.metrics import Metrics, compute_metrics
from smc_offboard.sim.plant import Plant, hover_state
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.sensors import measure
from smc_offboard.trajectory import ReferenceSamples, references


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
class SimResult:
    """Outcome of one run."""

    exit_status: ExitStatus
    reason: str
    sim_time_s: float
    seed: int
    metrics: Metrics
    records: Records


def _ratio(period_s: float, step_s: float, what: str) -> int:
    ratio = round(period_s / step_s)
    if ratio < 1 or abs(ratio * step_s - period_s) > 1e-9:
        raise ValueError(
            f"{what} period {period_s} s is not a whole number of plant steps ({step_s} s)"
        )
    return ratio


def build_cascade(scenario: Scenario, outer_dt_s: float) -> PaperCascade | OffboardCascade:
    """The controller a scenario names: the SMC in the paper's or the offboard split, or the
    PX4-style PID cascade (position outer, attitude inner)."""
    vehicle = scenario.vehicle
    if scenario.controller_type == "pid":
        return OffboardCascade(
            PidPositionController(scenario.pid.position, vehicle),
            PidAttitudeController(scenario.pid.attitude, vehicle),
            outer_dt_s,
        )
    if scenario.rates.split == "paper":
        return PaperCascade(scenario.controller, vehicle)
    return OffboardCascade.smc(scenario.controller, vehicle, outer_dt_s)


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
    return problems


def simulate(
    scenario: Scenario, seed: int | None = None, duration_s: float | None = None
) -> SimResult:
    """Fly `scenario` in-process; `seed` and `duration_s` override the scenario's."""
    seed = scenario.seed if seed is None else seed
    trajectory = scenario.trajectory.build()
    duration = (
        duration_s if duration_s is not None else (scenario.duration_s or trajectory.duration_s)
    )
    rates = scenario.rates
    dt = rates.plant_dt_s
    inner_every = _ratio(1.0 / rates.inner_hz, dt, "inner loop")
    outer_every = _ratio(1.0 / rates.outer_hz, dt, "outer loop")
    inner_dt = inner_every * dt
    n_steps = round(duration / dt)

    plant = Plant(scenario.plant.resolved(), dt)
    cascade = build_cascade(scenario, outer_every * dt)

    t_steps = np.arange(n_steps) * dt
    ref_samples = trajectory.sample(t_steps)
    refs = references(ref_samples)
    noise_rows, dist = DisturbanceSource(scenario.disturbances, seed, dt).block(0, n_steps)

    state = hover_state(plant.vehicle, trajectory.start_ned, trajectory.start_yaw)
    cascade.reset(measure(state, [0.0] * 12))
    rec: list[tuple[float, ...]] = []
    append = rec.append
    max_err2 = scenario.max_position_error_m**2
    status, reason = ExitStatus.COMPLETED, ""
    k = 0
    for k in range(n_steps):
        outer = k % outer_every == 0
        inner = k % inner_every == 0
        if outer or inner:
            ref = refs[k]
            meas = measure(state, noise_rows[k])
            t = k * dt
            if outer and not cascade.update_outer(t, meas, ref):
                status, reason = ExitStatus.REFUSED, f"outer loop refused its input at t={t:.3f} s"
                break
            if inner:
                if not cascade.update_inner(t, meas, ref, inner_dt):
                    status = ExitStatus.REFUSED
                    reason = f"inner loop refused its input at t={t:.3f} s"
                    break
                pos, ref_pos = state.pos_ned, ref.pos_ned
                ex, ey, ez = pos[0] - ref_pos[0], pos[1] - ref_pos[1], pos[2] - ref_pos[2]
                err2 = ex * ex + ey * ey + ez * ez
                if not math.isfinite(err2):
                    status, reason = ExitStatus.NON_FINITE, f"non-finite state at t={t:.3f} s"
                    break
                if err2 > max_err2:
                    status = ExitStatus.DIVERGED
                    reason = (
                        f"position error {math.sqrt(err2):.2f} m exceeds "
                        f"{scenario.max_position_error_m} m at t={t:.3f} s"
                    )
                    break
                append(
                    (
                        t,
                        *pos,
                        *quat_to_euler(state.q_wxyz),
                        *cascade.tilt_setpoint,
                        ref.yaw,
                        *cascade.forces,
                        cascade.thrust_n,
                        *cascade.surfaces,
                    )
                )
        d = dist[k]
        state = plant.step(state, cascade.forces, (d[0], d[1], d[2]), (d[3], d[4], d[5]))
    else:
        k = n_steps
    records = _records(rec, ref_samples, inner_every)
    metrics = compute_metrics(
        records.t_s,
        records.pos_ned,
        records.pos_ref_ned,
        records.euler[:, 2],
        records.euler_ref[:, 2],
        records.forces_cmd,
        scenario.metrics,
    )
    return SimResult(status, reason, k * dt, seed, metrics, records)


def _records(rows: list[tuple[float, ...]], ref: ReferenceSamples, every: int) -> Records:
    data = np.array(rows, dtype=float).reshape(-1, 21)
    n = len(data)
    pos_ref = ref.pos_ned[::every][:n]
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
