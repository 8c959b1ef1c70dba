"""`fly --rerun`: the flight's frames, buffered and sent a batch per second of autopilot time, with
the link's health and the mode changes. The control loop only appends to lists."""

from __future__ import annotations

import math

import numpy as np
import rerun as rr

from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.mavlink.session import Session
from smc_offboard.viz import layout
from smc_offboard.viz.log import (
    FLOWN_COLOR,
    REFERENCE_COLOR,
    log_path,
    log_poses,
    log_scalars,
    log_scene,
    run_series,
)

BATCH_MS = 1000


class FlightRecorder:
    """Collects one row per answered frame and sends them in batches."""

    def __init__(self, rec: rr.RecordingStream, vehicle) -> None:
        self.rec = rec
        self.weight_n = vehicle.weight_n
        log_scene(rec, vehicle.l1_m, vehicle.l2_m)
        self._rows: list[tuple] = []
        self._last_point: np.ndarray | None = None
        self._pieces = 0
        self._batch_start_ms: int | None = None
        self._modes_logged = 0
        self._counters_at_batch: dict[str, int] = {}
        self._setpoints_at_batch = 0

    def rotor_forces(self, truth_csv) -> None:
        """The four rotor forces from a mock's truth log (the autopilot's side of `demo`)."""
        data = np.atleast_2d(
            np.genfromtxt(truth_csv, delimiter=",", skip_header=1, usecols=range(20))
        )
        if data.shape[0] < 2:
            return
        t = data[:, 1] / 1000.0
        log_scalars(
            self.rec,
            t,
            {f"thrust/{rotor}": data[:, 15 + k] for k, rotor in enumerate(layout.ROTORS)},
        )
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
        """One answered frame (cheap: an append)."""
        self._rows.append(
            (t_ms, *state.pos_ned, *ref.pos_ned, *state.euler, *setpoint_euler, thrust_n, *surfaces)
        )

    def flush_due(self, t_ms: int) -> bool:
        """Whether a batch's worth of autopilot time has passed."""
        if self._batch_start_ms is None:
            self._batch_start_ms = t_ms
        return t_ms - self._batch_start_ms >= BATCH_MS

    def flush(self, session: Session, setpoints_sent: int, latency_s: list[float]) -> None:
        """Send the rows so far, the link's health over them, and new mode changes."""
        rec = self.rec
        rows = self._rows
        if rows:
            data = np.array(rows, dtype=float)
            t = data[:, 0] / 1000.0
            pos, ref, euler, euler_sp = data[:, 1:4], data[:, 4:7], data[:, 7:10], data[:, 10:13]
            thrust, surfaces = data[:, 13], data[:, 14:]
            log_poses(rec, t, pos, euler, thrust, ref, self.weight_n)
            log_scalars(rec, t, run_series(pos, ref, euler, euler_sp, thrust, surfaces))
            # The flown path a piece per batch, each joined to the last: the data sent grows
            # with the flight, not with its square.
            piece = np.vstack([self._last_point, pos]) if self._last_point is not None else pos
            log_path(rec, f"flown_path/{self._pieces}", piece, FLOWN_COLOR)
            self._pieces += 1
            self._last_point = pos[-1]
            self._link_health(session, t, setpoints_sent, latency_s[-len(rows) :])
            self._rows = []
        for t_ms, mode, armed in session.stats.mode_changes[self._modes_logged :]:
            rec.set_time(layout.TIMELINE, duration=t_ms / 1000.0)
            rec.log("events", rr.TextLog(f"mode {mode}, {'armed' if armed else 'disarmed'}"))
        self._modes_logged = len(session.stats.mode_changes)
        self._batch_start_ms = None

    def _link_health(
        self, session: Session, t: np.ndarray, setpoints_sent: int, latency_s: list[float]
    ) -> None:
        span = max(t[-1] - t[0], 1e-3) if len(t) > 1 else math.nan
        counters = {**session.stats.counters, **session.link.decoder.counters}
        before = self._counters_at_batch

        def per_s(key: str) -> float:
            return (counters.get(key, 0) - before.get(key, 0)) / span

        health = {
            "link/position_hz": per_s("position_frames"),
            "link/attitude_hz": per_s("attitude_frames"),
            "link/setpoint_hz": (setpoints_sent - self._setpoints_at_batch) / span,
            "link/bad_frames_per_s": per_s("bad_frames"),
            "link/late_or_duplicate_per_s": per_s("late_position_frames")
            + per_s("duplicate_frames"),
            "link/latency_p50_us": float(np.median(latency_s)) * 1e6 if latency_s else math.nan,
        }
        self._counters_at_batch = counters
        self._setpoints_at_batch = setpoints_sent
        index = [rr.TimeColumn(layout.TIMELINE, duration=[t[-1]])]
        for path, value in health.items():
            self.rec.send_columns(path, indexes=index, columns=rr.Scalars.columns(scalars=[value]))
