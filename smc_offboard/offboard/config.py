"""Configuration of `smc-offboard fly`: the controller's model and gains, link timing, thrust
mapping, geofence, mission and what to do when things go wrong."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

from smc_offboard.config import ConfigError, bundled_configs_dir, load
from smc_offboard.control.gains import ControllerParams
from smc_offboard.control.pid_position import PidParams
from smc_offboard.control.se3 import Se3Params
from smc_offboard.controllers import ControllerGains, ControllerNames
from smc_offboard.params import param
from smc_offboard.trajectory import Trajectory, TrajectoryParams
from smc_offboard.vehicle import VehicleParams

HOLD, LAND = "hold", "land"
# controller_type for flying the reference through the autopilot's own position controller
AUTOPILOT = "autopilot"


@dataclass(frozen=True)
class LinkParams:
    """Identity on the link and every timeout of the flight sequence."""

    sysid: int = param(245, "", "our MAVLink system id", lo=1, hi=255)
    compid: int = param(191, "", "our component id (191: onboard computer)", lo=1, hi=255)
    heartbeat_timeout_s: float = param(10.0, "s", "wait for the autopilot's heartbeat", lo=0.1)
    telemetry_hz: float = param(
        100.0, "Hz", "requested LOCAL_POSITION_NED and ATTITUDE rate", lo=1.0, hi=1000.0
    )
    min_telemetry_hz: float = param(
        50.0, "Hz", "refuse to fly below this measured rate", lo=1.0, hi=1000.0
    )
    rate_check_s: float = param(
        1.0, "s", "autopilot time over which rates are measured", lo=0.1, hi=60.0
    )
    estimator_timeout_s: float = param(60.0, "s", "wait for a valid position estimate", lo=0.0)
    stale_timeout_s: float = param(
        0.2, "s", "no fresh position for this long: failsafe", lo=0.01, hi=10.0
    )
    invalid_limit: int = param(
        5, "", "consecutive invalid telemetry frames before failsafe", lo=1, hi=1000
    )
    glitch_gate_m: float = param(
        1.0,
        "m",
        "a position this far from the last valid frame's p + v dt (widened by the acceleration "
        "bound) is a glitch",
        lo=0.01,
    )
    glitch_gate_mps: float = param(
        2.0,
        "m/s",
        "a velocity this far from the last valid one (widened likewise) is a glitch",
        lo=0.01,
    )
    glitch_accel_mps2: float = param(
        20.0, "m/s²", "acceleration bound that widens the gates with time", lo=0.0
    )
    latency_s: float = param(
        0.0,
        "s",
        "round-trip link latency to compensate: each frame is predicted this far ahead, and "
        "the reference read there (0: off)",
        lo=0.0,
        hi=1.0,
    )
    command_timeout_s: float = param(1.0, "s", "ACK wait per try", lo=0.05, hi=30.0)
    arm_timeout_s: float = param(
        30.0,
        "s",
        "keep asking to arm while the autopilot refuses (preflight checks still running)",
        lo=0.0,
        hi=600.0,
    )
    command_retries: int = param(3, "", "resends of an unacknowledged command", lo=0, hi=20)
    mode_timeout_s: float = param(
        3.0, "s", "wait for the heartbeat to confirm a mode", lo=0.1, hi=60.0
    )
    prestream_s: float = param(
        1.0, "s", "setpoints streamed before the offboard switch", lo=1.0, hi=10.0
    )
    land_timeout_s: float = param(60.0, "s", "wait for touchdown and disarm after landing", lo=1.0)


@dataclass(frozen=True)
class GeofenceParams:
    """Leaving this volume around home stops the controller (failsafe)."""

    radius_m: float = param(30.0, "m", "horizontal distance from home", lo=0.1)
    max_altitude_m: float = param(15.0, "m", "height above home", lo=0.1)


@dataclass(frozen=True)
class AutopilotGains:
    """The SMC's gains file for each autopilot, flown instead of `controller` when the heartbeat
    (or --autopilot) names it and no --gains is given (empty: fly `controller`)."""

    px4: str = param("", "", "gains YAML for PX4, relative to this file")
    ardupilot: str = param("", "", "gains YAML for ArduPilot, relative to this file")

    def for_autopilot(self, flavour: str) -> str:
        """The gains file for `flavour` (px4, ardupilot), or ""."""
        return {"px4": self.px4, "ardupilot": self.ardupilot}.get(flavour, "")


@dataclass(frozen=True)
class FlyConfig:
    """Everything `fly` needs besides the link URL."""

    vehicle: VehicleParams = param(VehicleParams(), "", "the controller's vehicle model")
    controller_type: str = param(
        "smc",
        "",
        "outer loop: the sliding-mode law, the PX4-style PID position cascade, the geometric "
        "SE(3) controller, one registered in smc_offboard.controllers, or none: the reference "
        "as position targets to the autopilot's own position controller",
        choices=ControllerNames(extra=(AUTOPILOT,)),
    )
    controller: ControllerParams = param(ControllerParams(), "", "gains and limits (Table II)")
    autopilot_gains: AutopilotGains = param(
        AutopilotGains(), "", "per-autopilot SMC gains files, flown instead of `controller`"
    )
    pid: PidParams = param(PidParams(), "", "PID baseline gains (PX4 defaults)")
    se3: Se3Params = param(Se3Params(), "", "SE(3) baseline gains (RotorPy's defaults)")
    gains: ControllerGains = param(
        ControllerGains(), "", "gains of registered controllers without a key of their own"
    )
    link: LinkParams = param(LinkParams(), "", "link identity and timeouts")
    geofence: GeofenceParams = param(GeofenceParams(), "", "the allowed volume")
    mission: TrajectoryParams = param(TrajectoryParams(), "", "the trajectory (SPEC §7 square)")
    takeoff_s: float = param(5.0, "s", "climb from the ground to the trajectory's start", lo=0.5)
    descend_s: float = param(5.0, "s", "descent from the trajectory's end to land height", lo=0.5)
    land_height_m: float = param(
        0.3, "m", "height where the autopilot's LAND takes over", lo=0.0, hi=5.0
    )
    hover_thrust: float = param(
        0.0,
        "1",
        "normalized hover thrust; T_max = m g / hover_thrust (0: the vehicle's own, "
        "MPC_THR_HOVER or MOT_THST_HOVER; 4 f_max if it gives none)",
        lo=0.0,
        hi=1.0,
    )
    idle_thrust: float = param(
        0.05, "1", "normalized thrust streamed on the ground", lo=0.0, hi=0.3
    )
    ardupilot_mode: str = param(
        "GUIDED_NOGPS",
        "",
        "ArduCopter mode for attitude setpoints",
        choices=("GUIDED_NOGPS", "GUIDED"),
    )
    interrupt_action: str = param(
        HOLD, "", "Ctrl-C / SIGTERM leaves the vehicle in", choices=(HOLD, LAND)
    )
    failsafe_action: str = param(
        HOLD, "", "where a safety stop leaves the vehicle", choices=(HOLD, LAND)
    )

    def thrust_max_n(self, hover_thrust: float | None = None) -> float:
        """T_max of SPEC §6: m g / hover thrust (`hover_thrust`, else the configured one),
        or 4 f_max without either."""
        hover = hover_thrust or self.hover_thrust
        if hover > 0.0:
            return self.vehicle.weight_n / hover
        return self.vehicle.thrust_max_n


def default_fly_config_path() -> Path:
    """The bundled `fly` configuration."""
    return bundled_configs_dir() / "fly" / "default.yaml"


def load_fly_config(path: str | None, mission: str | None) -> tuple[FlyConfig, Trajectory]:
    """The fly configuration and the trajectory `--mission` names (built in, or a YAML file
    with the keys of a scenario's `trajectory`)."""
    file = Path(path) if path else default_fly_config_path()
    config = load(FlyConfig, file)
    resolved = {}
    for flavour in ("px4", "ardupilot"):
        name = config.autopilot_gains.for_autopilot(flavour)
        if name:
            gains = file.parent / name
            try:
                load(ControllerParams, gains)
            except ConfigError as exc:
                raise ConfigError(file, f"autopilot_gains.{flavour}", str(exc)) from None
            resolved[flavour] = str(gains.resolve())
    config = dataclasses.replace(
        config, autopilot_gains=dataclasses.replace(config.autopilot_gains, **resolved)
    )
    params = config.mission
    if mission in ("paper_square", "hover"):
        params = dataclasses.replace(params, kind=mission)
    elif mission:
        params = load(TrajectoryParams, Path(mission))
    try:
        trajectory = params.build()
    except ValueError as exc:
        raise ConfigError(mission or path, "mission", str(exc)) from None
    return dataclasses.replace(config, mission=params), trajectory
