"""The cascade composed in the two splits of SPEC §6.

- `OffboardController` (the MAVLink client's part): X, Y and Z at the telemetry rate, out
  comes the attitude setpoint and τ1; τ̂1 is the previous command.
- `OnboardController` (the mock's part, the reference for an onboard port): φ, θ, ψ and the
  mixer at 250 Hz from an attitude setpoint and τ1.
- `PaperCascade`: the paper's split — X, Y at 100 Hz (`update_outer`), Z and attitude at
  250 Hz (`update_inner`), τ̂1 delayed by L.
- `OffboardCascade`: the offboard split in one process, on the same two-rate interface, so the
  simulator flies either split.
"""

from __future__ import annotations

from smc_offboard.control.altitude import AltitudeLaw
from smc_offboard.control.attitude import AttitudeLaw
from smc_offboard.control.gains import ControllerParams
from smc_offboard.control.loops import InnerLoop, OuterLoop
from smc_offboard.control.mixer import Forces, Mixer
from smc_offboard.control.position import PositionLaw
from smc_offboard.control.state import AttitudeReference, PositionReference, VehicleState
from smc_offboard.control.thrust import normalized_thrust
from smc_offboard.control.thrust_delay import ThrustDelay
from smc_offboard.frames import Vec3
from smc_offboard.vehicle import VehicleParams
from smc_offboard.xmath import Mask, Num, any_true, isfinite


class OnboardController:
    """Attitude STA + mixer: (Θ*, τ1) → rotor forces."""

    __slots__ = ("attitude", "forces", "mixer")

    def __init__(self, params: ControllerParams, vehicle: VehicleParams) -> None:
        self.attitude = AttitudeLaw(params.gains, params.limits, vehicle)
        self.mixer = Mixer(vehicle)
        hover = vehicle.weight_n / 4.0
        self.forces: Forces = (hover, hover, hover, hover)

    def update(
        self, euler: Vec3, rates_frd: Vec3, setpoint: AttitudeReference, thrust_n: float, dt: float
    ) -> Mask:
        """Compute `forces`; False (forces untouched) when the input is refused (a mask on a
        batch, as in `PositionLaw.update`)."""
        ok = isfinite(thrust_n) & (thrust_n <= 0.0)
        if not any_true(ok):
            return ok
        ok = ok & self.attitude.update(euler, rates_frd, setpoint, dt)
        if not any_true(ok):
            return ok
        t_roll, t_pitch, t_yaw = self.attitude.torque_nm
        self.forces = self.mixer.forces((thrust_n, t_roll, t_pitch, t_yaw))
        return ok

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """S4..S6 (φ, θ, ψ)."""
        return self.attitude.surface

    def reset(self) -> None:
        """Clear the attitude integrals."""
        self.attitude.reset()


class OffboardController:
    """X, Y ERL + Z STA at one rate: state → attitude setpoint and τ1 (SPEC §6)."""

    __slots__ = ("altitude", "position", "setpoint", "thrust_max_n")

    def __init__(self, params: ControllerParams, vehicle: VehicleParams) -> None:
        self.position = PositionLaw(params.gains, params.limits, vehicle)
        self.altitude = AltitudeLaw(params.gains.z, params.limits, vehicle)
        self.thrust_max_n = vehicle.thrust_max_n
        self.setpoint = AttitudeReference((0.0, 0.0, 0.0))

    @property
    def thrust_n(self) -> float:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        return self.altitude.thrust_n

    @property
    def surfaces(self) -> tuple[float, float, float]:
        """S1..S3 (X, Y, Z)."""
        return self.position.surface_x, self.position.surface_y, self.altitude.surface

    def thrust_norm(self, thrust_max_n: float | None = None) -> float:
        """Thrust on the wire, clip(−τ1 / T_max, 0, 1) (SPEC §6)."""
        return normalized_thrust(self.altitude.thrust_n, thrust_max_n or self.thrust_max_n)

    def update(self, state: VehicleState, ref: PositionReference, dt: float) -> Mask:
        """Compute `setpoint` and `thrust_n`; False (outputs untouched) on refused input."""
        # τ̂1 is the previous command: offboard, L is one loop period (SPEC §4).
        thrust_hat = self.altitude.thrust_n
        ok = self.position.update(state, ref, thrust_hat, dt)
        if not any_true(ok):
            return ok
        ok = ok & self.altitude.update(state, ref, dt)
        if not any_true(ok):
            return ok
        self.setpoint = AttitudeReference((self.position.roll_sp, self.position.pitch_sp, ref.yaw))
        return ok

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover at the measured state: ϖ3 cleared, τ1 = hover thrust."""
        self.position.reset(state)
        self.altitude.reset(state)
        self.setpoint = AttitudeReference((state.euler[0], state.euler[1], state.euler[2]))


class PaperCascade:
    """The paper's split: outer X, Y (`update_outer`, every `outer_dt_s`), inner Z + attitude
    (`update_inner`)."""

    __slots__ = ("altitude", "inner", "outer_dt_s", "position", "thrust_delay")

    def __init__(
        self, params: ControllerParams, vehicle: VehicleParams, outer_dt_s: float = 0.01
    ) -> None:
        self.outer_dt_s = outer_dt_s
        self.position = PositionLaw(params.gains, params.limits, vehicle)
        self.altitude = AltitudeLaw(params.gains.z, params.limits, vehicle)
        self.inner = OnboardController(params, vehicle)
        self.thrust_delay = ThrustDelay(params.thrust_delay_s, -vehicle.weight_n)

    @property
    def forces(self) -> Forces:
        """The rotor force commands of the last inner update (N)."""
        return self.inner.forces

    @property
    def thrust_n(self) -> float:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        return self.altitude.thrust_n

    @property
    def tilt_setpoint(self) -> tuple[float, float]:
        """(φ*, θ*) from the outer loop."""
        return self.position.roll_sp, self.position.pitch_sp

    @property
    def surfaces(self) -> tuple[float, ...]:
        """The six sliding variables S1..S6 (X, Y, Z, φ, θ, ψ)."""
        return (
            self.position.surface_x,
            self.position.surface_y,
            self.altitude.surface,
            *self.inner.attitude.surface,
        )

    def update_outer(self, t: float, state: VehicleState, ref: PositionReference) -> Mask:
        """X, Y: roll_sp, pitch_sp from τ̂1 = τ1(t − L)."""
        return self.position.update(state, ref, self.thrust_delay.thrust_hat(t), self.outer_dt_s)

    def update_inner(
        self, t: float, state: VehicleState, ref: PositionReference, dt: float
    ) -> Mask:
        """Z and attitude: τ1, torques, rotor forces; φ*, θ* from the last outer update."""
        ok = self.altitude.update(state, ref, dt)
        if not any_true(ok):
            return ok
        thrust = self.altitude.thrust_n
        self.thrust_delay.push(t, thrust)
        setpoint = AttitudeReference(
            (self.position.roll_sp, self.position.pitch_sp, ref.yaw),
            (0.0, 0.0, ref.yaw_rate),
            (0.0, 0.0, ref.yaw_acc),
        )
        return ok & self.inner.update(state.euler, state.rates_frd, setpoint, thrust, dt)

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover at the measured state: integrals cleared, τ̂1 = hover thrust."""
        self.altitude.reset(state)
        self.inner.reset()
        self.thrust_delay.reset(self.altitude.thrust_n)
        self.position.reset(state)


class OffboardCascade:
    """The offboard split in one process: an outer loop (`OffboardController`, or any
    `OuterLoop`) at the outer rate feeding an inner loop (`OnboardController`, or any
    `InnerLoop`) at the inner rate, on `PaperCascade`'s interface.

    The onboard loop gets ψ* only (body rates are not fed forward, SPEC §8), so its Euler-rate
    and acceleration references are zero.
    """

    __slots__ = ("inner", "outer", "outer_dt_s", "thrust_gain")

    def __init__(
        self, outer: OuterLoop, inner: InnerLoop, outer_dt_s: float, thrust_gain: Num = 1.0
    ) -> None:
        self.outer = outer
        self.inner = inner
        self.outer_dt_s = outer_dt_s
        # τ1 of the outer loop's model, as the inner loop's vehicle feels it: an offboard
        # client normalizes its thrust by the hover thrust the vehicle publishes, so its
        # accelerations, not its newtons, reach the vehicle (inner weight / outer weight;
        # per member on a batch). 1.0 (a float) is the cascade of one controller.
        self.thrust_gain = thrust_gain

    @property
    def forces(self) -> Forces:
        """The rotor force commands of the last inner update (N)."""
        return self.inner.forces

    @property
    def thrust_n(self) -> float:
        """The commanded collective thrust τ1 (N, ≤ 0)."""
        return self.outer.thrust_n

    @property
    def tilt_setpoint(self) -> tuple[float, float]:
        """(φ*, θ*) from the outer loop."""
        euler = self.outer.setpoint.euler
        return euler[0], euler[1]

    @property
    def surfaces(self) -> tuple[float, ...]:
        """The six sliding variables S1..S6 (X, Y, Z, φ, θ, ψ); zeros for PID loops."""
        return (*self.outer.surfaces, *self.inner.surfaces)

    def update_outer(self, t: float, state: VehicleState, ref: PositionReference) -> Mask:
        """Position → attitude setpoint and τ1."""
        return self.outer.update(state, ref, self.outer_dt_s)

    def update_inner(
        self, t: float, state: VehicleState, ref: PositionReference, dt: float
    ) -> Mask:
        """Attitude and mixer from the last outer setpoint."""
        outer = self.outer
        gain = self.thrust_gain
        thrust = (
            outer.thrust_n if isinstance(gain, float) and gain == 1.0 else outer.thrust_n * gain
        )
        return self.inner.update(state.euler, state.rates_frd, outer.setpoint, thrust, dt)

    def reset(self, state: VehicleState) -> None:
        """Bumpless handover at the measured state."""
        self.outer.reset(state)
        self.inner.reset()
