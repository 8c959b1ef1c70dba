"""The metrics of SPEC §7, from a run's records (numpy, vectorized)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from smc_offboard.sim.scenario import MetricParams


@dataclass(frozen=True)
class Metrics:
    """Tracking and chattering figures of one run (SPEC §7)."""

    mean_position_error_m: float
    rms_position_error_m: float
    max_position_error_m: float
    rms_yaw_error_rad: float
    chattering_p2p_n: float
    saturated_s: float = 0.0

    def as_dict(self) -> dict[str, float]:
        """The figures by name."""
        return asdict(self)


def wrap_pi_array(angle: np.ndarray) -> np.ndarray:
    """Wrap angles to (−π, π], elementwise."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def chattering_p2p(
    t_s: np.ndarray, forces: np.ndarray, window: tuple[float, float], average_s: float
) -> float:
    """Largest peak-to-peak over rotors of the force minus its centred moving average (N).

    `forces` has shape (n, 4), sampled uniformly at the inner-loop rate; the average uses
    the samples around each point (an odd count spanning `average_s`), truncated at the ends.
    """
    n = len(t_s)
    if n < 2:
        return 0.0
    dt = float(np.median(np.diff(t_s)))
    # floor, not round: 0.25 s / 4 ms is 62.5 and float noise must not pick 62 or 63 at random.
    half = max(math.floor(0.5 * average_s / dt + 1e-6), 0)
    cumsum = np.vstack([np.zeros((1, forces.shape[1])), np.cumsum(forces, axis=0)])
    idx = np.arange(n)
    lo, hi = np.clip(idx - half, 0, n), np.clip(idx + half + 1, 0, n)
    average = (cumsum[hi] - cumsum[lo]) / (hi - lo)[:, None]
    inside = (t_s >= window[0]) & (t_s <= window[1])
    if not inside.any():
        return 0.0
    residual = forces[inside] - average[inside]
    return float(np.max(residual.max(axis=0) - residual.min(axis=0)))


def compute_metrics(
    t_s: np.ndarray,
    pos_ned: np.ndarray,
    pos_ref_ned: np.ndarray,
    yaw: np.ndarray,
    yaw_ref: np.ndarray,
    forces: np.ndarray,
    params: MetricParams,
    force_max_n: float = math.inf,
) -> Metrics:
    """SPEC §7 metrics; errors after `params.start_s`, chattering over its window, and the time
    after `params.start_s` with some rotor command at 0 or `force_max_n` (saturated)."""
    after = t_s >= params.start_s
    error = np.linalg.norm(pos_ned[after] - pos_ref_ned[after], axis=1)
    yaw_err = wrap_pi_array(yaw[after] - yaw_ref[after])
    if error.size == 0:
        mean = rms = peak = rms_yaw = float("nan")
    else:
        mean, rms = float(error.mean()), float(np.sqrt(np.mean(error**2)))
        peak, rms_yaw = float(error.max()), float(np.sqrt(np.mean(yaw_err**2)))
    window = (params.chattering_start_s, params.chattering_end_s)
    chatter = chattering_p2p(t_s, forces, window, params.moving_average_s)
    late = forces[after]
    pinned = ((late <= 0.0) | (late >= force_max_n)).any(axis=1)
    dt = float(np.median(np.diff(t_s))) if len(t_s) > 1 else 0.0
    return Metrics(mean, rms, peak, rms_yaw, chatter, float(pinned.sum()) * dt)
