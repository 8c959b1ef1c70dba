"""The sliding surface S = ė + Kp e (paper eq. 12); eq. 16's sign is `xmath.sign`."""

from __future__ import annotations

from smc_offboard.frames import wrap_pi
from smc_offboard.xmath import Num


def surface(error: Num, error_rate: Num, kp: Num) -> Num:
    """S = ė + Kp e (eq. 12)."""
    return error_rate + kp * error


def yaw_error(yaw: Num, yaw_ref: Num) -> Num:
    """e_ψ = ψ − ψ*, wrapped to (−π, π] (SPEC §1, §5)."""
    return wrap_pi(yaw - yaw_ref)
