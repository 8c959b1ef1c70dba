"""Flying and watching from a script: what `smc-offboard fly` and `watch` do, as functions.

    from smc_offboard.api import fly, watch

    report = fly("udpin:127.0.0.1:14540", mission="hover")     # PX4 SITL's offboard port
    print(report.status, report.mean_position_error_m)
    if report.exit_code:                                       # 1 safety stop, 3 link …
        raise SystemExit(report.reason)

`fly` runs the whole sequence of `smc-offboard fly` (SPEC §8: heartbeat, rates, estimator,
arm, stream, OFFBOARD or GUIDED_NOGPS, mission, LAND, disarm) and never raises for a flight
problem: the `FlightReport` says what happened and how it ended (`exit_code`, `status`,
`reason`). Bad input (a URL, a configuration file, a key) raises `LinkError`, `ConfigError` or
`SigningError`. The building blocks are public too: `offboard.config.load_fly_config`,
`offboard.run.run_flight` (what `fly` and `demo` run), `offboard.flight.Flight`,
`offboard.watch.Watcher`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

from smc_offboard.config import ConfigError, load
from smc_offboard.mavlink.signing import Signing, SigningError
from smc_offboard.offboard.config import FlyConfig, load_fly_config
from smc_offboard.offboard.report import FlightReport
from smc_offboard.offboard.run import flown_gains, run_flight
from smc_offboard.offboard.watch import Watcher, open_watch_link
from smc_offboard.offboard.watch_report import WatchReport
from smc_offboard.trajectory import Trajectory, TrajectoryParams

__all__ = ["FlightReport", "WatchReport", "fly", "load_fly_config", "watch"]


def _with_mission(config: FlyConfig, mission: str | Path | None) -> tuple[FlyConfig, Trajectory]:
    """`config` flying `mission` (as `load_fly_config` reads `--mission`)."""
    params = config.mission
    if str(mission) in ("paper_square", "hover"):
        params = dataclasses.replace(params, kind=str(mission))
    elif mission is not None:
        params = load(TrajectoryParams, Path(mission))
    try:
        trajectory = params.build()
    except ValueError as exc:
        raise ConfigError(str(mission), "mission", str(exc)) from None
    return dataclasses.replace(config, mission=params), trajectory


def _signing(key: bytes | None, require_signed: bool) -> Signing | None:
    if key is None:
        if require_signed:
            raise SigningError("require_signed needs a signing key")
        return None
    return Signing(key, require_signed=require_signed)


def fly(
    connect: str,
    mission: str | Path | None = None,
    *,
    config: str | Path | FlyConfig | None = None,
    gains: str | Path | None = None,
    autopilot: str = "auto",
    controller: str | None = None,
    signing_key: bytes | None = None,
    require_signed: bool = False,
    set_guid_options: bool = False,
    lockstep: bool = False,
    rerun: str | None = None,
    progress: Callable[[str], None] = lambda line: None,
    interrupted: Callable[[], bool] = lambda: False,
) -> FlightReport:
    """Fly `mission` (paper_square, hover, a trajectory YAML; default: the configuration's) on
    the autopilot at `connect` (any `fly --connect` URL) and return the report.

    `config` a fly YAML or a `FlyConfig` (with `mission` None, its own mission is flown);
    `gains` a gains YAML (or a bundled set's name: `paper` is Table II) of the controller that
    flies, replacing the configuration's on every autopilot, as `fly --gains` (the report's
    `gains` names the file flown); `controller` smc, pid, se3 or autopilot; `signing_key` the
    32-byte MAVLink 2 key; `lockstep`: the autopilot steps with our setpoints (the bundled
    mock's lockstep), so timing is judged on its clock; `rerun` a `--rerun` spec; `progress`
    gets each progress line; `interrupted()` returning True leaves the vehicle safe, as Ctrl-C
    does.
    """
    if isinstance(config, FlyConfig):
        base, trajectory = _with_mission(config, mission)
    else:
        base, trajectory = load_fly_config(
            str(config) if config is not None else None,
            str(mission) if mission is not None else None,
        )
    if controller:
        base = dataclasses.replace(base, controller_type=controller)
    flown_gains(base, gains)  # (bad input raises before the recording opens)
    signing = _signing(signing_key, require_signed)
    recorder = None
    if rerun is not None:
        from smc_offboard.viz.flight_log import open_flight_recorder

        recorder, _ = open_flight_recorder(rerun, base.vehicle)
    return run_flight(
        connect,
        base,
        trajectory,
        gains=gains,
        autopilot=autopilot,
        signing=signing,
        set_guid_options=set_guid_options,
        lockstep=lockstep,
        interrupted=interrupted,
        progress=progress,
        recorder=recorder,
    ).report


def watch(
    connect: str,
    *,
    duration_s: float | None = None,
    stop: Callable[[], bool] = lambda: False,
    rerun: str | None = None,
    system: int | None = None,
    request_rates_hz: float | None = None,
    signing_key: bytes | None = None,
    require_signed: bool = False,
    progress: Callable[[str], None] = lambda line: None,
) -> WatchReport:
    """Watch the vehicle at `connect` passively (`smc_offboard.offboard.watch`) until `stop()`
    holds or `duration_s` has passed; with `rerun`, on the dashboard."""
    recorder = None
    if rerun is not None:
        from smc_offboard.viz.watch_log import open_watch_recorder

        recorder, _ = open_watch_recorder(rerun)
    link = open_watch_link(connect, _signing(signing_key, require_signed))
    try:
        watcher = Watcher(
            link,
            recorder,
            system=system,
            request_rates_hz=request_rates_hz,
            progress=progress,
        )
        return watcher.run(stop, duration_s)
    finally:
        link.close()
