"""The sliding surface S = ė + Kp e (paper eq. 12) and the sign of eq. 16."""

from __future__ import annotations

from smc_offboard.frames import wrap_pi


def sign(value: float) -> float:
    """sign(0) = 0 (eq. 16)."""
    return 1.0 if value > 0.0 else -1.0 if value < 0.0 else 0.0


def surface(error: float, error_rate: float, kp: float) -> float:
    """S = ė + Kp e (eq. 12)."""
    return error_rate + kp * error


def yaw_error(yaw: float, yaw_ref: float) -> float:
    """e_ψ = ψ − ψ*, wrapped to (−π, π] (SPEC §1, §5)."""
    return wrap_pi(yaw - yaw_ref)
