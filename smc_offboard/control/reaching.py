"""Exponential reaching law of the outer channels X, Y (paper eq. 14, SPEC §5)."""

from __future__ import annotations

import math

from smc_offboard.control.gains import ErlGains


def reaching_gain(surface: float, gains: ErlGains) -> float:
    """N(S) = δ0 + (1 − δ0) exp(−a |S|^p), in [δ0, 1]."""
    return gains.delta0 + (1.0 - gains.delta0) * math.exp(-gains.a * abs(surface) ** gains.p)


def reaching_law(surface: float, gains: ErlGains) -> float:
    """v = −(K1 / N(S)) sign(S) − K2 S: the reaching term of one ERL channel (eq. 14, 16)."""
    if surface == 0.0:
        return 0.0
    switching = gains.k1 / reaching_gain(surface, gains)
    return (-switching if surface > 0.0 else switching) - gains.k2 * surface
