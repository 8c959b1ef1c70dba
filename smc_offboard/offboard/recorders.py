"""What `fly` and `watch` need of a recorder (`--rerun`): `viz.flight_log.FlightRecorder` and
`viz.watch_log.WatchRecorder` implement these. Defined here, on the vehicle's side, so the
flight and the watcher import nothing of viz/."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.mavlink.session import Session
from smc_offboard.offboard.report import FlightReport


class FlightLog(Protocol):
    """Takes a row per answered frame; sends when it likes, never holding a frame up."""

    def reference_path(self, points: np.ndarray) -> None:
        """The mission's path, in NED (before the first frame)."""

    def frame(
        self,
        t_ms: int,
        state: VehicleState,
        ref: PositionReference,
        setpoint_euler: tuple[float, float, float],
        thrust_n: float,
        surfaces: tuple[float, ...],
    ) -> None:
        """One answered frame, right after its setpoint went out."""

    def step(
        self, t_ms: int, session: Session, report: FlightReport, latency_s: list[float]
    ) -> None:
        """After each frame: the link's state and the report so far."""

    def flush(self, session: Session, report: FlightReport, latency_s: list[float]) -> None:
        """The end of the flight: send everything now."""


class WatchLog(Protocol):
    """Takes what the watcher decodes, on the autopilot's clock (`t_s`)."""

    def position(self, t_s: float, pos_ned: tuple[float, ...], vel_ned: tuple[float, ...]) -> None:
        """A LOCAL_POSITION_NED."""

    def attitude(self, t_s: float, euler: tuple[float, float, float]) -> None:
        """An ATTITUDE (or ATTITUDE_QUATERNION, as Euler angles)."""

    def attitude_target(
        self, t_s: float, euler: tuple[float, float, float] | None, thrust_norm: float | None
    ) -> None:
        """An ATTITUDE_TARGET (None: ignored by its type_mask)."""

    def position_target(
        self, t_s: float, pos_ned: tuple[float | None, ...], vel_ned: tuple[float | None, ...]
    ) -> None:
        """A POSITION_TARGET_LOCAL_NED (None: ignored by its type_mask)."""

    def scalar(self, path: str, t_s: float, value: float) -> None:
        """One sample of a scalar series."""

    def event(self, t_s: float, text: str, severity: int = 6) -> None:
        """A line in the event log at MAV_SEVERITY `severity`."""

    def tick(self, t_s: float) -> None:
        """Called often: send when due."""

    def close(self) -> None:
        """The end of the watch: send what is left."""
