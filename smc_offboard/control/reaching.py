"""Exponential reaching law of the outer channels X, Y (paper eq. 14, SPEC §5)."""

from __future__ import annotations

from smc_offboard.control.gains import ErlGains
from smc_offboard.xmath import Num, clip, exp, maximum, power, sign, where


def reaching_gain(surface: Num, gains: ErlGains) -> Num:
    """N(S) = δ0 + (1 − δ0) exp(−a |S|^p), in [δ0, 1]."""
    return gains.delta0 + (1.0 - gains.delta0) * exp(-gains.a * power(abs(surface), gains.p))


def switching(surface: Num, width: Num) -> Num:
    """sign(S) (eq. 16), or with a boundary layer of `width` > 0 the saturation
    clip(S / width, −1, 1), which trades the chattering of the sign for a band |S| ≤ width."""
    if isinstance(width, float) and width == 0.0:
        return sign(surface)
    layer = clip(surface / maximum(width, 1e-300), -1.0, 1.0)
    return where(width > 0.0, layer, sign(surface))


def switching_term(surface: Num, gains: ErlGains) -> Num:
    """(K1 / N(S)) sign(S) (or its boundary-layer saturation): the reaching law's
    discontinuous part (eq. 14, 16)."""
    return (gains.k1 / reaching_gain(surface, gains)) * switching(surface, gains.boundary_layer)


def reaching_law(surface: Num, gains: ErlGains) -> Num:
    """v = −(K1 / N(S)) sign(S) − K2 S: the reaching term of one ERL channel (eq. 14, 16)."""
    return -switching_term(surface, gains) - gains.k2 * surface
