"""Filters the stacks' attitude loops share: the first-order low-pass factor (PX4's
AlphaFilter, ArduPilot's calc_lowpass_alpha_dt) and PX4's 2nd-order Butterworth
(LowPassFilter2p)."""

from __future__ import annotations

import math

from smc_offboard.frames import Vec3
from smc_offboard.xmath import Num


def lowpass_alpha(cutoff_hz: float, dt: float) -> float:
    """dt / (dt + 1 / (2π f_c)): the factor of a first-order low-pass sampled every dt; 1 (no
    filter) at a zero cutoff."""
    if cutoff_hz <= 0.0:
        return 1.0
    return dt / (dt + 1.0 / (2.0 * math.pi * cutoff_hz))


class LowPass2:
    """PX4's LowPassFilter2p (2nd-order Butterworth, direct form II) on three axes, its
    coefficients for the sample period it is given; starts at the first sample, settled."""

    __slots__ = ("_coeffs", "_d1", "_d2", "_dt", "cutoff_hz")

    def __init__(self, cutoff_hz: float) -> None:
        self.cutoff_hz = cutoff_hz
        self._dt = 0.0
        self._coeffs = (1.0, 0.0, 0.0, 0.0, 0.0)
        self._d1: list[Num] | None = None
        self._d2: list[Num] = [0.0, 0.0, 0.0]

    def apply(self, x: Vec3, dt: float) -> Vec3:
        """Filter one sample."""
        if dt != self._dt:
            self._dt = dt
            if self.cutoff_hz >= 0.5 / dt:
                # At or past Nyquist PX4's filter passes the samples through.
                self._coeffs = (1.0, 0.0, 0.0, 0.0, 0.0)
                self._d1 = None
                return x
            ohm = math.tan(math.pi * self.cutoff_hz * dt)
            c = 1.0 + 2.0 * math.cos(math.pi / 4.0) * ohm + ohm * ohm
            b0 = ohm * ohm / c
            a1 = 2.0 * (ohm * ohm - 1.0) / c
            a2 = (1.0 - 2.0 * math.cos(math.pi / 4.0) * ohm + ohm * ohm) / c
            self._coeffs = (b0, 2.0 * b0, b0, a1, a2)
        b0, b1, b2, a1, a2 = self._coeffs
        if b0 == 1.0 and b1 == 0.0:
            return x
        if self._d1 is None:
            settled = [v / (b0 + b1 + b2) for v in x]
            self._d1, self._d2 = settled, list(settled)
        out = []
        for axis in range(3):
            d1, d2 = self._d1[axis], self._d2[axis]
            d0 = x[axis] - d1 * a1 - d2 * a2
            out.append(d0 * b0 + d1 * b1 + d2 * b2)
            self._d2[axis], self._d1[axis] = d1, d0
        return (out[0], out[1], out[2])
