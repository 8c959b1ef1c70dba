"""Disturbances of SPEC §7, generated in vectorized blocks: measurement noise, external force and
torque (sine terms, a steady wind and a discrete gust). The simulator and the mock take blocks
as they go."""

from __future__ import annotations

import math

import numpy as np

from smc_offboard.sim.scenario import AXES, DisturbanceParams, SineTerm

# Noise columns the slow estimate errors add to: position, velocity (NED) and yaw (the
# drift adds to the position and velocity columns).
BIAS_COLUMNS = [0, 1, 2, 3, 4, 5, 8]


def sine_sum(terms: tuple[SineTerm, ...], t_s: np.ndarray) -> np.ndarray:
    """Σ offset + amplitude sin(ω t + phase) per axis, shape (n, 3)."""
    out = np.zeros((len(t_s), 3))
    for term in terms:
        axis = AXES.index(term.axis)
        wave = np.sin(term.omega_radps * t_s + term.phase_rad)
        out[:, axis] += term.offset + term.amplitude * wave
    return out


def steady_force(params: DisturbanceParams, t_s: np.ndarray) -> np.ndarray:
    """The wind force (constant, horizontal) plus the discrete gust, shape (n, 3), NED.

    The gust is the 1 − cos pulse of the airworthiness standards: peak `gust_n` at the middle of
    [gust_start_s, gust_start_s + gust_length_s], zero outside."""
    out = np.zeros((len(t_s), 3))
    if params.wind_n:
        heading = math.radians(params.wind_dir_deg)
        out[:, 0] += params.wind_n * math.cos(heading)
        out[:, 1] += params.wind_n * math.sin(heading)
    if params.gust_n and params.gust_length_s > 0.0:
        phase = (t_s - params.gust_start_s) / params.gust_length_s
        inside = (phase >= 0.0) & (phase <= 1.0)
        pulse = np.where(inside, 0.5 * params.gust_n * (1.0 - np.cos(2.0 * math.pi * phase)), 0.0)
        heading = math.radians(params.gust_dir_deg)
        out[:, 0] += pulse * math.cos(heading)
        out[:, 1] += pulse * math.sin(heading)
    return out


def estimate_error_filter():
    """scipy's `lfilter`, which the slow estimate errors run through. Imported on first use,
    not with the module: scipy.signal costs more than the rest of the mock's start-up, and a
    world without slow estimate errors never needs it. A caller timing a run imports it first,
    so the clock sees the run, not the import."""
    from scipy.signal import lfilter

    return lfilter


class DisturbanceSource:
    """Per plant step k (time k·dt from the source's origin): 12 noise values (position,
    velocity, Euler angles, body rates) and the external force (NED) and torque (FRD), held over
    the step and sampled at its midpoint. Blocks are drawn on demand, so the sequence depends
    only on the seed and k."""

    def __init__(self, params: DisturbanceParams, seed: int, dt_s: float, block: int = 4096):
        self.params = params
        self.seed = seed
        self.dt_s = dt_s
        self._block = block
        self._sigma = np.repeat(
            [
                params.noise.position_m,
                params.noise.velocity_mps,
                params.noise.angle_rad,
                params.noise.rate_radps,
            ],
            3,
        )
        noise = params.noise
        self._bias_sigma = np.array(
            [
                *noise.position_bias_m,
                *noise.velocity_bias_mps,
                noise.heading_bias_rad,
                *noise.drift_mps,
            ]
        )
        self._bias_decay = math.exp(-dt_s / noise.bias_tau_s)
        self._heading_offset = noise.heading_offset_rad
        self._drift_decay = math.exp(-dt_s / noise.drift_tau_s)
        if self._bias_sigma.any():
            self._lfilter = estimate_error_filter()
        self.restart()

    def restart(self) -> None:
        """Start again from step 0 with the same seed."""
        self._rng = np.random.default_rng(self.seed)
        # The slow estimate errors draw from a stream of their own, so the white noise is the
        # same with or without them; each process starts from its stationary distribution,
        # the drift's integral from zero.
        self._bias_rng = np.random.default_rng([self.seed, 1])
        self._bias = self._bias_rng.standard_normal(len(self._bias_sigma)) * self._bias_sigma
        self._drift = np.zeros(3)
        self._start = 0
        self._noise: list[list[float]] = []
        self._wrench: list[list[float]] = []

    def block_arrays(self, start: int, count: int) -> tuple[np.ndarray, np.ndarray]:
        """Noise, shape (count, 12), and wrench (force xyz, torque xyz), shape (count, 6), of
        steps start .. start+count-1.

        Blocks must be asked for in order, contiguously (the noise is one stream)."""
        noise = self._rng.standard_normal((count, 12)) * self._sigma
        if self._bias_sigma.any():
            noise[:, BIAS_COLUMNS] += self._bias_block(count)
        if self._heading_offset:
            noise[:, 8] += self._heading_offset
        t_mid = (np.arange(start, start + count) + 0.5) * self.dt_s
        force = sine_sum(self.params.force_n, t_mid) + steady_force(self.params, t_mid)
        return noise, np.hstack([force, sine_sum(self.params.torque_nm, t_mid)])

    def _bias_block(self, count: int) -> np.ndarray:
        """The next `count` steps of the slow errors, one column per BIAS_COLUMNS entry.

        Each process is e[k] = a e[k−1] + σ √(1 − a²) w[k], a = exp(−dt/τ); the drift's
        velocity v adds to the velocity and its leaky integral p[k] = b p[k−1] + dt v[k],
        b = exp(−dt/τ_drift), to the position."""
        a = self._bias_decay
        sigma = self._bias_sigma
        drive = self._bias_rng.standard_normal((count, len(sigma))) * (sigma * math.sqrt(1 - a * a))
        out, _ = self._lfilter([1.0], [1.0, -a], drive, axis=0, zi=(a * self._bias)[None, :])
        self._bias = out[-1].copy()
        errors = out[:, : len(BIAS_COLUMNS)]
        if sigma[len(BIAS_COLUMNS) :].any():
            velocity = out[:, len(BIAS_COLUMNS) :]
            b = self._drift_decay
            drift, _ = self._lfilter(
                [self.dt_s], [1.0, -b], velocity, axis=0, zi=(b * self._drift)[None, :]
            )
            self._drift = drift[-1].copy()
            errors = errors.copy()
            errors[:, 0:3] += drift
            errors[:, 3:6] += velocity
        return errors

    def block(self, start: int, count: int) -> tuple[list[list[float]], list[list[float]]]:
        """`block_arrays` as lists of rows of floats (for the scalar laws)."""
        noise, wrench = self.block_arrays(start, count)
        return noise.tolist(), wrench.tolist()

    def at(self, k: int) -> tuple[list[float], list[float]]:
        """Noise row and wrench row of step k (k never decreases between restarts)."""
        index = k - self._start
        if index >= len(self._noise):
            self._start = k
            self._noise, self._wrench = self.block(k, self._block)
            index = 0
        return self._noise[index], self._wrench[index]
