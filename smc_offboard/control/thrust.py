"""Collective thrust on the wire (SPEC §6), shared by every outer loop. Pure: no I/O, no clocks."""

from __future__ import annotations

from smc_offboard.xmath import clip


def normalized_thrust(thrust_n: float, thrust_max_n: float) -> float:
    """Thrust on the wire, clip(−τ1 / T_max, 0, 1) (SPEC §6)."""
    return clip(-thrust_n / thrust_max_n, 0.0, 1.0)
