"""Disturbances of SPEC §7, generated in vectorized blocks: measurement noise, external force and
torque. The simulator takes one block for a whole run; the mock takes blocks as it goes."""

from __future__ import annotations

import numpy as np

from smc_offboard.sim.scenario import AXES, DisturbanceParams, SineTerm


def sine_sum(terms: tuple[SineTerm, ...], t_s: np.ndarray) -> np.ndarray:
    """Σ offset + amplitude sin(ω t + phase) per axis, shape (n, 3)."""
    out = np.zeros((len(t_s), 3))
    for term in terms:
        axis = AXES.index(term.axis)
        wave = np.sin(term.omega_radps * t_s + term.phase_rad)
        out[:, axis] += term.offset + term.amplitude * wave
    return out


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
        self.restart()

    def restart(self) -> None:
        """Start again from step 0 with the same seed."""
        self._rng = np.random.default_rng(self.seed)
        self._start = 0
        self._noise: list[list[float]] = []
        self._wrench: list[list[float]] = []

    def block(self, start: int, count: int) -> tuple[list[list[float]], list[list[float]]]:
        """Noise rows and wrench rows (force xyz, torque xyz) of steps start .. start+count-1.

        Blocks must be asked for in order, contiguously (the noise is one stream)."""
        noise = (self._rng.standard_normal((count, 12)) * self._sigma).tolist()
        t_mid = (np.arange(start, start + count) + 0.5) * self.dt_s
        wrench = np.hstack(
            [sine_sum(self.params.force_n, t_mid), sine_sum(self.params.torque_nm, t_mid)]
        ).tolist()
        return noise, wrench

    def at(self, k: int) -> tuple[list[float], list[float]]:
        """Noise row and wrench row of step k (k never decreases between restarts)."""
        index = k - self._start
        if index >= len(self._noise):
            self._start = k
            self._noise, self._wrench = self.block(k, self._block)
            index = 0
        return self._noise[index], self._wrench[index]
