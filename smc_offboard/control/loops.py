"""What a controller's loops provide, as Protocols: the outer (position) loop a flight and the
simulator step at the telemetry rate, the inner (attitude) loop the simulator and the mock step
at the onboard rate (SPEC §6), and the two-rate cascade the simulator flies.

The built-in loops satisfy them as they are (`OffboardController`, `PidPositionController`,
`Se3PositionController`; `OnboardController`, `PidAttitudeController`, `Se3AttitudeController`,
`AtcAttitudeController`); a new controller implements these members and nothing else. Every
member steps one vehicle on floats; a loop that also steps a batch (arrays over the batch axis,
through `smc_offboard.xmath`) returns a mask where a single run returns a bool.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from smc_offboard.control.mixer import Forces
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.frames import Vec3
from smc_offboard.xmath import Mask, Num


@runtime_checkable
class OuterLoop(Protocol):
    """State and position reference → attitude setpoint and collective thrust τ1 (SPEC §6)."""

    setpoint: AttitudeReference

    @property
    def thrust_n(self) -> Num:
        """The commanded collective thrust τ1 (N, ≤ 0: FRD body z points down)."""
        ...

    @property
    def surfaces(self) -> tuple[Num, Num, Num]:
        """Three values for the records (the SMC's S1..S3; zeros for a loop without them)."""
        ...

    def thrust_norm(self, thrust_max_n: float | None = None) -> Num:
        """Thrust on the wire, clip(−τ1 / T_max, 0, 1), T_max the vehicle's without one."""
        ...

    def update(self, state: VehicleState, ref: PositionReference, dt: float) -> Mask:
        """Compute `setpoint` and `thrust_n`; False (outputs untouched) on input it refuses."""
        ...

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover at the measured state (integrals cleared, hover thrust)."""
        ...


@runtime_checkable
class InnerLoop(Protocol):
    """Attitude setpoint and τ1 → the four rotor forces (N), at the onboard rate."""

    forces: Forces

    @property
    def surfaces(self) -> tuple[Num, Num, Num]:
        """Three values for the records (the SMC's S4..S6; zeros for a loop without them)."""
        ...

    def update(
        self, euler: Vec3, rates_frd: Vec3, setpoint: AttitudeReference, thrust_n: Num, dt: float
    ) -> Mask:
        """Compute `forces`; False (forces untouched) on input it refuses."""
        ...

    def reset(self) -> None:
        """Clear the loop's memory (integrals, filters)."""
        ...


@runtime_checkable
class Cascade(Protocol):
    """Both loops on the simulator's two-rate interface (`OffboardCascade`, `PaperCascade`)."""

    @property
    def forces(self) -> Forces:
        """The rotor force commands of the last inner update (N)."""
        ...

    @property
    def thrust_n(self) -> Num:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        ...

    @property
    def tilt_setpoint(self) -> tuple[Num, Num]:
        """(φ*, θ*) from the outer loop."""
        ...

    @property
    def surfaces(self) -> tuple[Num, ...]:
        """Six values for the records (S1..S6)."""
        ...

    def update_outer(self, t: float, state: VehicleState, ref: PositionReference) -> Mask:
        """The outer loop's step, every outer period."""
        ...

    def update_inner(
        self, t: float, state: VehicleState, ref: PositionReference, dt: float
    ) -> Mask:
        """The inner loop's step, every inner period."""
        ...

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover at the measured state."""
        ...
