"""What the thrust-vector position loops (the PX4-style PID, the SE(3) baseline) share: the
specific force within the tilt bound, the thrust range, the frozen integral, and their outputs
on `OffboardController`'s interface (SPEC §6). Pure: no I/O, no clocks."""

from __future__ import annotations

from collections.abc import Sequence

from smc_offboard.control.state import AttitudeReference, VehicleState
from smc_offboard.control.thrust import normalized_thrust
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, Num, clip, cos, hypot, maximum, minimum, tan, where


def tilt_limited_force(
    acc: Sequence[Num], gravity: float, tilt_max_rad: Num
) -> tuple[Num, Num, Num, Mask]:
    """The specific force the rotors must produce, NED, `f = a − g e3` (hover: [0, 0, −g]),
    never pointing down, its horizontal part scaled into the tilt bound; and where it was."""
    fx, fy = acc[0], acc[1]
    fz = minimum(acc[2] - gravity, -1e-3)
    horizontal = hypot(fx, fy)
    max_horizontal = -fz * tan(tilt_max_rad)
    limited = horizontal > max_horizontal
    # ×1 exactly below the bound, so it costs nothing where it does not act.
    scale = max_horizontal / maximum(maximum(horizontal, max_horizontal), 1e-12)
    return fx * scale, fy * scale, fz, limited


def clip_thrust(thrust: Num, lo: Num, hi: Num) -> tuple[Num, Mask]:
    """`thrust` (N, ≥ 0) clipped to [lo, hi], and where it was."""
    return clip(thrust, lo, hi), (thrust < lo) | (thrust > hi)


def frozen_integral(
    integral: Sequence[Num], increments: Sequence[Num], saturated: Mask, limit: Num
) -> list[Num]:
    """Anti-windup: each integral grows by its increment, within ±limit, except where the
    command saturates (PX4's ARW)."""
    return [
        where(saturated, i, clip(i + step, -limit, limit)) for i, step in zip(integral, increments)
    ]


class ThrustVectorLaw:
    """The outputs of a thrust-vector position loop: attitude setpoint and τ1 (N, ≤ 0)."""

    __slots__ = ("_g", "_mass", "_thrust_n", "integral", "saturated", "setpoint", "thrust_max_n")

    def __init__(self, vehicle: VehicleParams) -> None:
        self._mass, self._g = vehicle.mass_kg, vehicle.gravity_mps2
        self.thrust_max_n = vehicle.thrust_max_n
        self.integral: list[Num] = [0.0, 0.0, 0.0]
        self.saturated: Mask = False
        self._thrust_n: Num = -vehicle.weight_n
        self.setpoint = AttitudeReference((0.0, 0.0, 0.0))

    @property
    def thrust_n(self) -> Num:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        return self._thrust_n

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """No sliding variables here: zeros, for records shaped like the SMC's."""
        return (0.0, 0.0, 0.0)

    def thrust_norm(self, thrust_max_n: float | None = None) -> Num:
        """Thrust on the wire, clip(−τ1 / T_max, 0, 1) (SPEC §6)."""
        return normalized_thrust(self._thrust_n, thrust_max_n or self.thrust_max_n)

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover: integrals cleared, hover thrust at the measured tilt."""
        self.integral = [0.0, 0.0, 0.0]
        self.saturated = False
        tilt = maximum(cos(state.euler[0]) * cos(state.euler[1]), 0.1)
        self._thrust_n = -self._mass * self._g / tilt
        self.setpoint = AttitudeReference((state.euler[0], state.euler[1], state.euler[2]))
