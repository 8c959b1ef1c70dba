"""Mixer T and its inverse (paper eq. 3–4, SPEC §2), with per-rotor saturation [0, f_max]."""

from __future__ import annotations

from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import clip

Forces = tuple[float, float, float, float]
Wrench = tuple[float, float, float, float]


class Mixer:
    """`[τ1, τφ, τθ, τψ] = T f` for rotors 1 front-left, 2 front-right, 3 rear-right, 4 rear-left.

    T = [[−1, −1, −1, −1], [l2, −l2, −l2, l2], [l1, l1, −l1, −l1], [−c, c, −c, c]].
    """

    __slots__ = ("_c", "_f_max", "_l1", "_l2", "_q1", "_q2", "_qc")

    def __init__(self, vehicle: VehicleParams) -> None:
        self._l1, self._l2, self._c = vehicle.l1_m, vehicle.l2_m, vehicle.yaw_moment_m
        self._q1 = 0.25 / vehicle.l1_m
        self._q2 = 0.25 / vehicle.l2_m
        self._qc = 0.25 / vehicle.yaw_moment_m
        self._f_max = vehicle.rotor_force_max_n

    def wrench(self, forces: Forces) -> Wrench:
        """T f: collective thrust τ1 (≤ 0) and body torques from rotor forces."""
        f1, f2, f3, f4 = forces
        return (
            -(f1 + f2 + f3 + f4),
            self._l2 * (f1 - f2 - f3 + f4),
            self._l1 * (f1 + f2 - f3 - f4),
            self._c * (-f1 + f2 - f3 + f4),
        )

    def forces_unclipped(self, wrench: Wrench) -> Forces:
        """T⁻¹ [τ1, τ]: rotor forces before saturation."""
        thrust, t_roll, t_pitch, t_yaw = wrench
        base = -0.25 * thrust
        r, p, y = t_roll * self._q2, t_pitch * self._q1, t_yaw * self._qc
        return (base + r + p - y, base - r + p + y, base - r - p - y, base + r - p + y)

    def forces(self, wrench: Wrench) -> Forces:
        """T⁻¹ [τ1, τ], each rotor clipped to [0, f_max]."""
        f_max = self._f_max
        f1, f2, f3, f4 = self.forces_unclipped(wrench)
        return (
            clip(f1, 0.0, f_max),
            clip(f2, 0.0, f_max),
            clip(f3, 0.0, f_max),
            clip(f4, 0.0, f_max),
        )
