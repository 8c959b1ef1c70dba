"""One flight from start to end, as `fly`, `smc_offboard.api.fly` and `demo` all run it: the
gains it flies, the session, the sequence (SPEC §8), the close."""

from __future__ import annotations

import os
from collections.abc import Callable

from smc_offboard.config import ConfigError
from smc_offboard.controllers import gains_path, with_gains
from smc_offboard.mavlink.session import Session
from smc_offboard.mavlink.signing import Signing
from smc_offboard.offboard.config import AUTOPILOT, FlyConfig
from smc_offboard.offboard.flight import Flight, open_session
from smc_offboard.offboard.recorders import FlightLog
from smc_offboard.trajectory import Trajectory

GainsArg = str | os.PathLike[str] | None


def flown_gains(config: FlyConfig, gains: GainsArg) -> tuple[FlyConfig, str]:
    """`config` flying the gains file `gains` (a path, or a bundled set's name: `paper`, …) on
    every autopilot, and that file's resolved path; without `gains`, `config` and "" (the flight
    then names the per-autopilot file it picks, if any). Raises `ConfigError` for a file that
    does not load, or gains given to the autopilot's own controller."""
    if not gains:
        return config, ""
    if config.controller_type == AUTOPILOT:
        raise ConfigError(None, "--gains", "the autopilot's own controller takes no gains file")
    path = gains_path(gains)
    # (`with_gains` drops the per-autopilot files: explicit gains win on every autopilot.)
    return with_gains(config, config.controller_type, path), str(path.resolve())


def run_flight(
    connect: str | Session,
    config: FlyConfig,
    trajectory: Trajectory,
    *,
    gains: GainsArg = None,
    autopilot: str = "auto",
    signing: Signing | None = None,
    set_guid_options: bool = False,
    lockstep: bool = False,
    interrupted: Callable[[], bool] = lambda: False,
    progress: Callable[[str], None] = lambda line: None,
    recorder: FlightLog | None = None,
) -> Flight:
    """Fly `trajectory` on the autopilot at `connect` (a `fly --connect` URL, or a `Session`
    already open, which this then owns); the flight flown (its `report`, its `mission`). The
    session is closed however the flight ends (the flight flushes the recorder).

    `gains` a gains file replacing the configuration's (`flown_gains`), named in the report;
    `lockstep`: the autopilot steps with our setpoints (the bundled mock's `--lockstep`), so
    the report judges timing on its clock. Never raises for a flight problem; bad input (the
    URL, the gains) raises `LinkError` or `ConfigError` before anything is sent."""
    try:
        config, gains_file = flown_gains(config, gains)
        if isinstance(connect, Session):
            session = connect
        else:
            session = open_session(connect, config, signing)
    except BaseException:
        if isinstance(connect, Session):
            connect.close()
        raise
    try:
        flight = Flight(
            session,
            config,
            trajectory,
            autopilot=autopilot,
            set_guid_options=set_guid_options,
            interrupted=interrupted,
            progress=progress,
            recorder=recorder,
        )
        flight.report.gains = gains_file
        flight.report.lockstep = lockstep
        if gains_file:
            progress(f"gains: {gains_file}")
        flight.run()
    finally:
        session.close()
    return flight
