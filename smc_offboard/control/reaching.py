"""Exponential reaching law of the outer channels X, Y (paper eq. 14, SPEC §5)."""

from __future__ import annotations

from smc_offboard.control.gains import ErlGains
from smc_offboard.xmath import Num, exp, power, sign


def reaching_gain(surface: Num, gains: ErlGains) -> Num:
    """N(S) = δ0 + (1 − δ0) exp(−a |S|^p), in [δ0, 1]."""
    return gains.delta0 + (1.0 - gains.delta0) * exp(-gains.a * power(abs(surface), gains.p))


def reaching_law(surface: Num, gains: ErlGains) -> Num:
    """v = −(K1 / N(S)) sign(S) − K2 S: the reaching term of one ERL channel (eq. 14, 16)."""
    return -(gains.k1 / reaching_gain(surface, gains)) * sign(surface) - gains.k2 * surface
