"""What the laws read: the measured vehicle state and the references (SPEC §1, §4)."""

from __future__ import annotations

from typing import NamedTuple

from smc_offboard.frames import Vec3
from smc_offboard.xmath import Mask, isfinite


class VehicleState(NamedTuple):
    """Measured state. `euler` is (roll, pitch, yaw) ZYX in rad; `rates_frd` are body rates.

    Components are floats, or arrays over a batch of vehicles."""

    pos_ned: Vec3
    vel_ned: Vec3
    euler: Vec3
    rates_frd: Vec3

    def is_finite(self) -> Mask:
        """True when every component is a finite number (a mask over a batch)."""
        (a, b, c), (d, e, f), (g, h, i), (j, k, m) = self
        return isfinite(a + b + c + d + e + f + g + h + i + j + k + m)


class PositionReference(NamedTuple):
    """χ1* for the outer loop and Z: position, its derivatives, and yaw with its derivatives."""

    pos_ned: Vec3
    vel_ned: Vec3
    acc_ned: Vec3
    yaw: float
    yaw_rate: float
    yaw_acc: float


class AttitudeReference(NamedTuple):
    """Θ* for the inner loop with its Euler-rate and Euler-acceleration references."""

    euler: Vec3
    euler_rates: Vec3 = (0.0, 0.0, 0.0)
    euler_accs: Vec3 = (0.0, 0.0, 0.0)


def hover_reference(pos_ned: Vec3, yaw: float = 0.0) -> PositionReference:
    """A reference that holds `pos_ned` and `yaw` at rest."""
    zero = (0.0, 0.0, 0.0)
    return PositionReference(tuple(pos_ned), zero, zero, yaw, 0.0, 0.0)
