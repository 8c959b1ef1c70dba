"""Vehicle parameters (paper Table I, SPEC §2). The controller's model and the plant each hold one;
they may differ (unmodelled dynamics, SPEC §3)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from smc_offboard.params import param

GRAVITY = 9.81


@dataclass(frozen=True)
class VehicleParams:
    """A quadrotor's rigid-body and rotor parameters, SI units."""

    mass_kg: float = param(4.0, "kg", "total mass m", lo=0.01, hi=1000.0)
    jx: float = param(0.111132, "kg m^2", "inertia about body x", lo=1e-6, hi=1000.0)
    jy: float = param(0.13282, "kg m^2", "inertia about body y", lo=1e-6, hi=1000.0)
    jz: float = param(0.249039, "kg m^2", "inertia about body z", lo=1e-6, hi=1000.0)
    l1_m: float = param(0.2, "m", "rotor x offset l1 (pitch arm), SPEC §2", lo=0.01, hi=10.0)
    l2_m: float = param(0.2, "m", "rotor y offset l2 (roll arm), SPEC §2", lo=0.01, hi=10.0)
    yaw_moment_m: float = param(
        1.0, "m", "yaw moment coefficient c of the mixer T (paper: 1)", lo=1e-4, hi=10.0
    )
    rotor_force_max_n: float = param(
        19.62, "N", "f_max per rotor (paper scenario: thrust-to-weight 2)", lo=0.01, hi=1e5
    )
    rotor_time_constant_s: float = param(
        0.02, "s", "first-order rotor lag; 0 = instantaneous", lo=0.0, hi=1.0
    )
    gravity_mps2: float = param(GRAVITY, "m/s^2", "gravity g", lo=0.0, hi=100.0)
    drag_ns_m: float = param(
        0.0, "N s/m", "linear drag: force −k v on the NED velocity (PX4 SIH: SIH_KDV)", lo=0.0
    )
    quadratic_drag_ns2_m2: float = param(
        0.0,
        "N s²/m²",
        "quadratic drag: force −k v|v| per NED axis (ArduPilot SITL's, per body axis)",
        lo=0,
    )
    angular_drag_nms: float = param(
        0.0, "N m s/rad", "angular damping: torque −k ω on the body rates (SIH_KDW)", lo=0.0
    )

    @property
    def weight_n(self) -> float:
        """m g, the hover thrust magnitude."""
        return self.mass_kg * self.gravity_mps2

    @property
    def thrust_max_n(self) -> float:
        """T_max = 4 f_max (SPEC §6)."""
        return 4.0 * self.rotor_force_max_n

    def scaled(self, mass: float = 1.0, inertia: float = 1.0) -> VehicleParams:
        """A copy with mass and inertia scaled (parameter mismatch studies)."""
        return dataclasses.replace(
            self,
            mass_kg=self.mass_kg * mass,
            jx=self.jx * inertia,
            jy=self.jy * inertia,
            jz=self.jz * inertia,
        )
