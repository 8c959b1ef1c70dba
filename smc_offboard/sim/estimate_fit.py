"""Fit the estimate's settling error (`NoiseParams.velocity_offset_frd_mps` and the keys after
it, `sensors.SettlingError`) to an estimator's logged errors against the simulator's truth.

Pure: arrays in, parameters out. `smc_offboard.dataflash` reads them off ArduPilot SITL's
dataflash logs (`smc-offboard fit-estimate`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from smc_offboard.sim.scenario import NoiseParams

# The fit leaves out the first seconds of each flight (the takeoff, where SITL's ground contact
# distorts the estimate) as the SPEC §7 metrics do.
SETTLE_S = 5.0


@dataclass(frozen=True)
class EstimateRecord:
    """One flight's horizontal estimate against the truth, at the log's estimate rate: time from
    the start of the mission (s), true heading (rad), true NED velocity (m/s), the estimate's
    position and velocity errors (m, m/s), its heading error (rad); arrays of shape (n,) or
    (n, 2)."""

    t_s: np.ndarray
    yaw_rad: np.ndarray
    vel_ned: np.ndarray
    pos_error_m: np.ndarray
    vel_error_mps: np.ndarray
    heading_error_rad: np.ndarray
    mission_s: float


@dataclass(frozen=True)
class SettlingFit:
    """The fitted keys (`NoiseParams` names and units) and how much of the errors they explain:
    `explained` is the share of the velocity error's variance, `residual_mps` the σ of what is
    left (per axis, N and E) and `residual_tau_s` its correlation time (the drift's keys)."""

    velocity_offset_frd_mps: tuple[float, float]
    offset_tau_s: float
    offset_from_acceleration_s: tuple[float, float]
    offset_from_velocity_per_s: tuple[float, float]
    drift_tau_s: float
    position_lag_s: float
    heading_offset_rad: float
    heading_bias_rad: float
    explained: float
    residual_mps: tuple[float, float]
    residual_tau_s: float


def _window(record: EstimateRecord) -> np.ndarray:
    """The samples fitted: from 5 s into the mission to its end."""
    return (record.t_s >= SETTLE_S) & (record.t_s < record.mission_s)


def _right(v: np.ndarray) -> np.ndarray:
    """Each horizontal NED vector turned 90° to its right: (x, y) → (−y, x)."""
    return np.column_stack([-v[:, 1], v[:, 0]])


def simulate(record: EstimateRecord, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The model's velocity and position errors along a record, from its first sample's errors;
    `x` = (b forward, b right, ln τ, ln τ_p, G along, G right, H right, ℓ_p): the settling error
    of `SettlingError` with `offset_from_velocity_per_s` along it left at 0."""
    b_forward, b_right, log_tau, log_leak, g_along, g_right, h_right, lag = x
    tau, leak = math.exp(log_tau), math.exp(log_leak)
    c, s = np.cos(record.yaw_rad), np.sin(record.yaw_rad)
    target = np.column_stack([c * b_forward - s * b_right, s * b_forward + c * b_right])
    vel = record.vel_ned
    dt = np.diff(record.t_s, prepend=record.t_s[0])
    # The acceleration over each interval as the mock takes it: the change of velocity.
    acc = np.diff(vel, axis=0, prepend=vel[:1]) / np.where(dt > 0.0, dt, 1.0)[:, None]
    push = g_along * acc + g_right * _right(acc) + h_right * _right(vel)
    ev = np.empty_like(vel)
    ep = np.empty_like(vel)
    ev[0] = record.vel_error_mps[0]
    ep[0] = record.pos_error_m[0] + lag * vel[0]
    # Exact over each sample interval for the decays (the log's 10 Hz is coarse against τ),
    # the push held over it.
    settle, forget = np.exp(-dt / tau), np.exp(-dt / leak)
    for i in range(1, len(dt)):
        drive = target[i] + push[i] * tau
        ev[i] = drive + (ev[i - 1] - drive) * settle[i]
        ep[i] = ev[i] * leak + (ep[i - 1] - ev[i] * leak) * forget[i]
    return ev, ep - lag * vel


def model_vector(noise: NoiseParams) -> np.ndarray:
    """`simulate`'s `x` of a scenario's noise keys (its settling error, as the mock flies it)."""
    if noise.offset_from_velocity_per_s[0] != 0.0:
        raise ValueError("offset_from_velocity_per_s along the velocity is not part of the fit")
    return np.array(
        [
            *noise.velocity_offset_frd_mps,
            math.log(noise.offset_tau_s),
            math.log(noise.drift_tau_s),
            *noise.offset_from_acceleration_s,
            noise.offset_from_velocity_per_s[1],
            noise.position_lag_s,
        ]
    )


def _left(record: EstimateRecord, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Over the fitted window: the velocity error the model `x` leaves, and the logged one."""
    fit = _window(record)
    ev, _ = simulate(record, x)
    return (record.vel_error_mps - ev)[fit], record.vel_error_mps[fit]


def _share(left: np.ndarray, logged: np.ndarray) -> float:
    """The share of the logged error's variance that what is left no longer holds."""
    return float(1.0 - np.sum(left**2) / np.sum((logged - logged.mean(axis=0)) ** 2))


def explained(record: EstimateRecord, x: np.ndarray) -> tuple[float, tuple[float, float]]:
    """How much of a record's velocity error the model `x` explains (share of the variance,
    5 s in to the mission's end) and the σ of what it leaves, per axis (N, E)."""
    left, logged = _left(record, x)
    return _share(left, logged), (float(left[:, 0].std()), float(left[:, 1].std()))


def _inconsistency(vel_error: np.ndarray, pos_error: np.ndarray, t_s: np.ndarray) -> np.ndarray:
    """The velocity error less the position error's rate: what a client following the estimate
    feels of it (a consistent estimate has none)."""
    return vel_error - np.gradient(pos_error, t_s, axis=0)


def _residuals(records: Sequence[EstimateRecord], x: np.ndarray) -> np.ndarray:
    parts = []
    for record in records:
        ev, ep = simulate(record, x)
        fit = _window(record)
        logged = _inconsistency(record.vel_error_mps, record.pos_error_m, record.t_s)
        model = _inconsistency(ev, ep, record.t_s)
        parts += [
            (record.vel_error_mps - ev)[fit].ravel(),
            (record.pos_error_m - ep)[fit].ravel(),
            (logged - model)[fit].ravel(),
        ]
    return np.concatenate(parts)


def correlation_time(x: np.ndarray, dt_s: float) -> float:
    """Lag at which the autocorrelation of `x` first falls below 1/e, seconds."""
    x = x - x.mean()
    r = np.correlate(x, x, "full")[len(x) - 1 :]
    below = np.flatnonzero(r < r[0] * math.exp(-1.0))
    return float(below[0] * dt_s) if len(below) else float(len(x) * dt_s)


def fit_settling(records: Sequence[EstimateRecord]) -> SettlingFit:
    """Least squares over the records' velocity errors, position errors and their
    inconsistency, from 5 s into each mission to its end."""
    if not records:
        raise ValueError("no flights to fit")
    x0 = np.array([0.0, 0.0, math.log(3.0), math.log(1.0), 0.0, 0.0, 0.0, 0.0])
    x = least_squares(lambda p: _residuals(records, p), x0).x
    pairs = [_left(record, x) for record in records]
    left = [pair[0] for pair in pairs]
    left_all, logged_all = np.vstack(left), np.vstack([pair[1] for pair in pairs])
    dt = float(np.median(np.diff(records[0].t_s)))
    times = [correlation_time(r[:, k], dt) for r in left for k in (0, 1)]
    heading = np.concatenate([r.heading_error_rad[_window(r)] for r in records])
    return SettlingFit(
        velocity_offset_frd_mps=(float(x[0]), float(x[1])),
        offset_tau_s=math.exp(x[2]),
        offset_from_acceleration_s=(float(x[4]), float(x[5])),
        offset_from_velocity_per_s=(0.0, float(x[6])),
        drift_tau_s=math.exp(x[3]),
        position_lag_s=float(x[7]),
        heading_offset_rad=float(heading.mean()),
        heading_bias_rad=float(heading.std()),
        explained=_share(left_all, logged_all),
        residual_mps=(float(left_all[:, 0].std()), float(left_all[:, 1].std())),
        residual_tau_s=float(np.median(times)),
    )
