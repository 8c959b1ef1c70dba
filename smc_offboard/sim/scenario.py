"""What a simulated run is: vehicle, controller, plant, reference, disturbances (SPEC §7)."""

from __future__ import annotations

from dataclasses import dataclass

from smc_offboard.control.atc_attitude import AtcAttitudeGains
from smc_offboard.control.gains import ControllerParams
from smc_offboard.control.pid_position import PidParams
from smc_offboard.control.se3 import Se3Params
from smc_offboard.controllers import ControllerGains, ControllerNames
from smc_offboard.params import param
from smc_offboard.trajectory import TrajectoryParams
from smc_offboard.vehicle import VehicleParams

AXES = ("x", "y", "z")


@dataclass(frozen=True)
class NoiseParams:
    """Gaussian measurement noise, one σ per measured quantity (SPEC §7 set "paper")."""

    position_m: float = param(0.01, "m", "σ on each NED position component", lo=0.0)
    velocity_mps: float = param(0.01, "m/s", "σ on each NED velocity component", lo=0.0)
    angle_rad: float = param(0.002, "rad", "σ on each Euler angle", lo=0.0)
    rate_radps: float = param(0.005, "rad/s", "σ on each body rate", lo=0.0)
    position_bias_m: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), "m", "σ of the estimate's slow position error, NED (Gauss–Markov)", lo=0
    )
    velocity_bias_mps: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), "m/s", "σ of the estimate's slow velocity error, NED (Gauss–Markov)", lo=0
    )
    heading_bias_rad: float = param(0.0, "rad", "σ of the estimate's slow heading error", lo=0.0)
    heading_offset_rad: float = param(0.0, "rad", "the heading estimate's constant error")
    drift_mps: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0),
        "m/s",
        "σ of the estimate's slow velocity error that its position error integrates (the two "
        "agree, so a client sees a smooth estimate off the truth), NED (Gauss–Markov)",
        lo=0,
    )
    drift_tau_s: float = param(
        2.0,
        "s",
        "the position error forgets the drift (and the settling error) it integrated with this "
        "time constant",
        lo=1e-3,
    )
    bias_tau_s: float = param(
        10.0, "s", "correlation time of those slow errors (first-order Gauss–Markov)", lo=1e-3
    )
    velocity_offset_frd_mps: tuple[float, float] = param(
        (0.0, 0.0),
        "m/s",
        "the horizontal velocity error the estimate settles to in the heading's frame (forward, "
        "right), turning with the vehicle; its position error integrates it as it does the drift",
    )
    offset_tau_s: float = param(
        3.0, "s", "time constant that velocity error settles and follows the heading with", lo=1e-3
    )
    offset_from_acceleration_s: tuple[float, float] = param(
        (0.0, 0.0),
        "s",
        "what the true horizontal acceleration adds to that velocity error's rate, along it and "
        "90° to its right (a change of velocity Δv leaves this times Δv, then settles)",
    )
    offset_from_velocity_per_s: tuple[float, float] = param(
        (0.0, 0.0),
        "1/s",
        "what the true horizontal velocity adds to that velocity error's rate, along it and 90° "
        "to its right",
    )
    position_lag_s: float = param(
        0.0, "s", "the horizontal position estimate trails the truth by this times the velocity"
    )


@dataclass(frozen=True)
class SineTerm:
    """One term `offset + amplitude sin(omega t + phase)` on one axis of a force or torque."""

    axis: str = param(
        "x", "", "axis the term acts on (NED for force, FRD for torque)", choices=AXES
    )
    offset: float = param(0.0, "N or N m", "constant part")
    amplitude: float = param(0.0, "N or N m", "sine amplitude")
    omega_radps: float = param(0.0, "rad/s", "angular frequency", lo=0.0)
    phase_rad: float = param(0.0, "rad", "phase; π/2 makes a cosine")


@dataclass(frozen=True)
class DisturbanceParams:
    """Measurement noise and external force (NED) and torque (FRD) as sums of sine terms."""

    noise: NoiseParams = param(NoiseParams(), "", "measurement noise")
    force_n: tuple[SineTerm, ...] = param((), "N", "external force terms, NED")
    torque_nm: tuple[SineTerm, ...] = param((), "N m", "external torque terms, body FRD")
    wind_n: float = param(0.0, "N", "steady horizontal wind force", lo=0.0)
    wind_dir_deg: float = param(0.0, "deg", "direction the wind force points, from north")
    gust_n: float = param(0.0, "N", "peak of a 1 − cos horizontal gust", lo=0.0)
    gust_start_s: float = param(20.0, "s", "gust start", lo=0.0)
    gust_length_s: float = param(2.0, "s", "gust length", lo=0.0)
    gust_dir_deg: float = param(90.0, "deg", "direction the gust force points, from north")


@dataclass(frozen=True)
class PlantParams:
    """The simulated vehicle, which may differ from the controller's model (SPEC §3)."""

    vehicle: VehicleParams = param(VehicleParams(), "", "plant vehicle parameters")
    mass_scale: float = param(1.0, "1", "plant mass = scale × vehicle mass", lo=0.1, hi=10.0)
    inertia_scale: float = param(
        1.0, "1", "plant inertia = scale × vehicle inertia", lo=0.1, hi=10.0
    )
    thrust_scale: float = param(
        1.0,
        "1",
        "rotor force produced = scale × command (a hover-thrust estimate off by this ratio)",
        lo=0.1,
        hi=10.0,
    )

    def resolved(self) -> VehicleParams:
        """The plant's vehicle with the scales applied."""
        return self.vehicle.scaled(self.mass_scale, self.inertia_scale)


@dataclass(frozen=True)
class RateParams:
    """Loop rates and split of the in-process simulation (SPEC §5–6): outer 100 Hz, inner 250 Hz.

    Split "paper": X, Y outer; Z and attitude inner. "offboard": X, Y, Z outer (the MAVLink
    client's part); attitude inner (the autopilot's part).
    """

    outer_hz: float = param(100.0, "Hz", "X, Y loop rate", lo=1.0, hi=5000.0)
    inner_hz: float = param(250.0, "Hz", "Z and attitude loop rate", lo=1.0, hi=5000.0)
    plant_dt_s: float = param(0.002, "s", "plant integration step (≤ 2 ms)", lo=1e-5, hi=0.002)
    split: str = param(
        "paper", "", "which loops run at the outer rate (SPEC §6)", choices=("paper", "offboard")
    )


@dataclass(frozen=True)
class MetricParams:
    """Where the SPEC §7 metrics are taken."""

    start_s: float = param(5.0, "s", "errors are computed after this time", lo=0.0)
    chattering_start_s: float = param(5.0, "s", "chattering window start (the square)", lo=0.0)
    chattering_end_s: float = param(45.0, "s", "chattering window end", lo=0.0)
    moving_average_s: float = param(0.5, "s", "centred moving average of the rotor forces", lo=0.0)


@dataclass(frozen=True)
class Scenario:
    """One simulated run: the controller's model and gains against a plant and a reference."""

    vehicle: VehicleParams = param(VehicleParams(), "", "the controller's vehicle model")
    controller_type: str = param(
        "smc",
        "",
        "the sliding-mode cascade, the PX4-style PID, the geometric SE(3) controller or one "
        "registered in smc_offboard.controllers",
        choices=ControllerNames(),
    )
    controller: ControllerParams = param(ControllerParams(), "", "SMC gains and limits")
    pid: PidParams = param(PidParams(), "", "PID baseline gains (PX4 defaults)")
    se3: Se3Params = param(Se3Params(), "", "SE(3) baseline gains (RotorPy's defaults)")
    gains: ControllerGains = param(
        ControllerGains(), "", "gains of registered controllers without a key of their own"
    )
    onboard: str = param(
        "own",
        "",
        "the attitude loop under the outer one: own (the controller's), pid (PX4's "
        "mc_att_control + mc_rate_control) or atc (ArduCopter's AC_AttitudeControl)",
        choices=("own", "pid", "atc"),
    )
    client_vehicle: VehicleParams = param(
        VehicleParams(), "", "with onboard pid / atc: the outer loop's model (fly's `vehicle`)"
    )
    atc: AtcAttitudeGains = param(
        AtcAttitudeGains(), "", "ArduCopter-style attitude loop (the mock's onboard atc)"
    )
    plant: PlantParams = param(PlantParams(), "", "the simulated vehicle")
    trajectory: TrajectoryParams = param(TrajectoryParams(), "", "the reference")
    disturbances: DisturbanceParams = param(DisturbanceParams(), "", "noise, force, torque")
    rates: RateParams = param(RateParams(), "", "loop rates")
    metrics: MetricParams = param(MetricParams(), "", "metric windows")
    seed: int = param(1, "", "seed of the noise generator", lo=0)
    sensor_delay_s: float = param(
        0.0, "s", "the controller sees the state this old (whole plant steps)", lo=0.0, hi=1.0
    )
    estimate_period_s: float = param(
        0.0,
        "s",
        "the mock publishes its position estimate every this often (whole plant steps; PX4 on "
        "SIH: EKF2's 8 ms) and sends LOCAL_POSITION_NED at the first publication at or after "
        "it is due; 0: every plant step",
        lo=0.0,
        hi=1.0,
    )
    initial_offset_ned: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), "m", "the vehicle starts this far from the trajectory's start, NED"
    )
    duration_s: float = param(0.0, "s", "run length; 0 = the trajectory's duration", lo=0.0)
    max_position_error_m: float = param(
        20.0, "m", "error beyond this ends a run as diverged", lo=0.0
    )
