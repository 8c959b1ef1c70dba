"""`fly --rerun`: the flight's frames, with the link's health and the mode changes, a batch per
second of autopilot time. The control loop appends a row per frame; a batch's sends are then
spread one per frame, after that frame's setpoint has gone, so no frame waits for a whole batch."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable

import numpy as np
import rerun as rr

from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.mavlink.session import Session
from smc_offboard.offboard.report import FlightReport
from smc_offboard.viz import layout
from smc_offboard.viz.log import (
    FLOWN_COLOR,
    REFERENCE_COLOR,
    log_path,
    log_scalars,
    log_scene,
    pose_jobs,
    run_series,
    scalar_jobs,
)
from smc_offboard.viz.recording import open_recording

BATCH_MS = 1000


class FlightRecorder:
    """Collects one row per answered frame; sends them in batches, a piece at a time (a
    `offboard.recorders.FlightLog`)."""

    def __init__(self, rec: rr.RecordingStream, vehicle) -> None:
        self.rec = rec
        self.weight_n = vehicle.weight_n
        log_scene(rec, vehicle.l1_m, vehicle.l2_m)
        self._rows: list[tuple] = []
        self._jobs: deque[Callable[[], None]] = deque()
        self._last_point: np.ndarray | None = None
        self._pieces = 0
        self._batch_start_ms: int | None = None
        self._modes_logged = 0
        self._counters_at_batch: dict[str, int] = {}

    def rotor_forces(self, t_s: np.ndarray, forces: np.ndarray) -> None:
        """The four rotor forces over time (`demo`: the mock's ground truth)."""
        series = {f"thrust/{rotor}": forces[:, k] for k, rotor in enumerate(layout.ROTORS)}
        log_scalars(self.rec, t_s, series)
        self.rec.flush()

    def reference_path(self, points: np.ndarray) -> None:
        """The mission's path, in NED."""
        log_path(self.rec, "reference_path", points, REFERENCE_COLOR)

    def frame(
        self,
        t_ms: int,
        state: VehicleState,
        ref: PositionReference,
        setpoint_euler: tuple[float, float, float],
        thrust_n: float,
        surfaces: tuple[float, ...],
    ) -> None:
        """One answered frame: an append, and one pending send if there is one."""
        self._rows.append(
            (t_ms, *state.pos_ned, *ref.pos_ned, *state.euler, *setpoint_euler, thrust_n, *surfaces)
        )
        if self._jobs:
            self._jobs.popleft()()

    def step(
        self, t_ms: int, session: Session, report: FlightReport, latency_s: list[float]
    ) -> None:
        """At a batch's end (a second of autopilot time), queue its sends. `report` is the
        flight's `FlightReport` (setpoints sent and invalid frames so far)."""
        if self._batch_start_ms is None:
            self._batch_start_ms = t_ms
        if t_ms - self._batch_start_ms >= BATCH_MS:
            self._queue_batch(session, report, latency_s)

    def flush(self, session: Session, report: FlightReport, latency_s: list[float]) -> None:
        """Queue what is left and send everything now (the end of the flight)."""
        self._queue_batch(session, report, latency_s)
        while self._jobs:
            self._jobs.popleft()()
        self.rec.flush()

    def _queue_batch(self, session: Session, report: FlightReport, latency_s: list[float]) -> None:
        rec, jobs = self.rec, self._jobs
        rows = self._rows
        if rows:
            data = np.array(rows, dtype=float)
            t = data[:, 0] / 1000.0
            pos, ref, euler, euler_sp = data[:, 1:4], data[:, 4:7], data[:, 7:10], data[:, 10:13]
            thrust, surfaces = data[:, 13], data[:, 14:]
            jobs.extend(pose_jobs(rec, t, pos, euler, thrust, ref, self.weight_n))
            jobs.extend(
                scalar_jobs(rec, t, run_series(pos, ref, euler, euler_sp, thrust, surfaces))
            )
            # The flown path a piece per batch, each joined to the last: what is sent grows
            # with the flight, not with its square.
            piece = np.vstack([self._last_point, pos]) if self._last_point is not None else pos
            name = f"flown_path/{self._pieces}"
            jobs.append(lambda: log_path(rec, name, piece, FLOWN_COLOR))
            self._pieces += 1
            self._last_point = pos[-1]
            health = self._link_health(session, t, report, latency_s[-len(rows) :])
            jobs.append(lambda: log_scalars(rec, t[-1:], health))
            self._rows = []
        for t_ms, mode, armed in session.stats.mode_changes[self._modes_logged :]:
            text = f"mode {mode}, {'armed' if armed else 'disarmed'}"
            jobs.append(lambda t_ms=t_ms, text=text: self._event(t_ms, text))
        self._modes_logged = len(session.stats.mode_changes)
        self._batch_start_ms = None

    def _event(self, t_ms: int, text: str) -> None:
        self.rec.set_time(layout.TIMELINE, duration=t_ms / 1000.0)
        self.rec.log("events", rr.TextLog(text))

    def _link_health(
        self, session: Session, t: np.ndarray, report: FlightReport, latency_s: list[float]
    ) -> dict[str, np.ndarray]:
        span = max(t[-1] - t[0], 1e-3) if len(t) > 1 else math.nan
        counters = {
            **session.stats.counters,
            **session.link.decoder.counters,
            "setpoints": report.setpoints_sent,
            "invalid_frames": report.invalid_frames,
        }
        before = self._counters_at_batch

        def per_s(key: str) -> float:
            return (counters.get(key, 0) - before.get(key, 0)) / span

        health = {
            "link/position_hz": per_s("position_frames"),
            "link/attitude_hz": per_s("attitude_frames"),
            "link/setpoint_hz": per_s("setpoints"),
            "link/invalid_frames_per_s": per_s("invalid_frames"),
            "link/bad_frames_per_s": per_s("bad_frames"),
            "link/late_or_duplicate_per_s": per_s("late_position_frames")
            + per_s("duplicate_frames"),
            "link/latency_p50_us": float(np.median(latency_s)) * 1e6 if latency_s else math.nan,
        }
        self._counters_at_batch = counters
        return {path: np.array([value]) for path, value in health.items()}


def open_flight_recorder(spec: str, vehicle) -> tuple[FlightRecorder, str]:
    """`fly`'s recorder for a `--rerun` spec (with the link's dashboard), and where the
    recording goes, in words."""
    rec, where = open_recording(spec, link=True)
    return FlightRecorder(rec, vehicle), where
