"""`watch --rerun`: what a vehicle reports, on `fly`'s dashboard. Rows are appended per message
and sent in batches (one `send_columns` per series per batch), about once a second.

Where things go (the `time_boot` timeline is the autopilot's clock; messages without a time
stamp take the last one seen):

- `world/vehicle` (pose from LOCAL_POSITION_NED and ATTITUDE), its thrust arrow (the
  normalized thrust of ATTITUDE_TARGET, one metre at half thrust: the vehicle's hover thrust is
  not known to a watcher), `world/flown_path`, `world/target` (POSITION_TARGET_LOCAL_NED);
- `position/{x,y,z}/{measured,reference}`, `velocity/…` and `attitude/{roll,pitch,yaw}/…`, the
  references being the setpoints the autopilot reports it tracks (POSITION_TARGET_LOCAL_NED,
  ATTITUDE_TARGET), and `thrust/setpoint_norm`;
- `battery/…` (SYS_STATUS; `battery/{id}/…` from BATTERY_STATUS), `estimator/…`
  (ESTIMATOR_STATUS, EKF_STATUS_REPORT, GPS_RAW_INT, SYS_STATUS health), `link/…` (once a
  second) and `events` (mode and arming changes, STATUSTEXT with its severity).
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import rerun as rr

from smc_offboard.frames import euler_to_quat_array
from smc_offboard.viz import layout
from smc_offboard.viz.log import FLOWN_COLOR, log_path, log_scene, scalar_jobs
from smc_offboard.viz.recording import open_recording

BATCH_S = 1.0
# Normalized thrust → arrow length: one metre at half thrust.
ARROW_M_PER_THRUST = 2.0
# MAV_SEVERITY (0 emergency … 7 debug) → Rerun's text log levels.
LEVELS = ("CRITICAL", "CRITICAL", "CRITICAL", "ERROR", "WARN", "INFO", "INFO", "DEBUG")


class WatchRecorder:
    """Collects what the watcher decodes; `flush()` sends it (the watcher calls `tick` often)."""

    def __init__(self, rec: rr.RecordingStream, arm_x_m: float = 0.2, arm_y_m: float = 0.2):
        self.rec = rec
        log_scene(rec, arm_x_m, arm_y_m)
        self._pose: list[tuple[float, ...]] = []  # t, x, y, z, roll, pitch, yaw, thrust
        self._target_points: list[tuple[float, float, float, float]] = []
        self._series: dict[str, list[tuple[float, float]]] = defaultdict(list)
        self._events: list[tuple[float, str, str]] = []
        self._euler: tuple[float, float, float] | None = None
        self._thrust_norm = math.nan
        self._last_point: np.ndarray | None = None
        self._pieces = 0
        self._last_flush_t: float | None = None
        self.rows = 0

    # --- what the watcher feeds -------------------------------------------------------------

    def position(self, t_s: float, pos_ned: tuple[float, ...], vel_ned: tuple[float, ...]) -> None:
        """A LOCAL_POSITION_NED: the series, and a pose row with the latest attitude."""
        for k, axis in enumerate(layout.AXES):
            self.scalar(layout.position(axis, "measured"), t_s, pos_ned[k])
            self.scalar(f"velocity/{axis}/measured", t_s, vel_ned[k])
        if self._euler is not None:
            self._pose.append((t_s, *pos_ned, *self._euler, self._thrust_norm))

    def attitude(self, t_s: float, euler: tuple[float, float, float]) -> None:
        """An ATTITUDE (or ATTITUDE_QUATERNION, as Euler angles)."""
        self._euler = euler
        for k, angle in enumerate(layout.EULER):
            self.scalar(layout.attitude(angle, "measured"), t_s, euler[k])

    def attitude_target(
        self, t_s: float, euler: tuple[float, float, float] | None, thrust_norm: float | None
    ) -> None:
        """An ATTITUDE_TARGET: the attitude and thrust the autopilot tracks (None: ignored)."""
        if euler is not None:
            for k, angle in enumerate(layout.EULER):
                self.scalar(layout.attitude(angle, "reference"), t_s, euler[k])
        if thrust_norm is not None:
            self._thrust_norm = thrust_norm
            self.scalar("thrust/setpoint_norm", t_s, thrust_norm)

    def position_target(
        self,
        t_s: float,
        pos_ned: tuple[float | None, ...],
        vel_ned: tuple[float | None, ...],
    ) -> None:
        """A POSITION_TARGET_LOCAL_NED; None where its type_mask says the value is ignored."""
        for k, axis in enumerate(layout.AXES):
            if pos_ned[k] is not None:
                self.scalar(layout.position(axis, "reference"), t_s, pos_ned[k])
            if vel_ned[k] is not None:
                self.scalar(f"velocity/{axis}/reference", t_s, vel_ned[k])
        if all(v is not None for v in pos_ned):
            self._target_points.append((t_s, *pos_ned))

    def scalar(self, path: str, t_s: float, value: float) -> None:
        """One sample of a scalar series."""
        self._series[path].append((t_s, value))
        self.rows += 1

    def event(self, t_s: float, text: str, severity: int = 6) -> None:
        """A line in the event log at MAV_SEVERITY `severity`."""
        self._events.append((t_s, text, LEVELS[min(max(severity, 0), len(LEVELS) - 1)]))

    # --- sending ------------------------------------------------------------------------------

    def tick(self, t_s: float) -> None:
        """Flush when a batch's worth of autopilot time has gone by."""
        if self._last_flush_t is None or t_s < self._last_flush_t:
            self._last_flush_t = t_s  # the first frame, or the vehicle rebooted
        elif t_s - self._last_flush_t >= BATCH_S:
            self.flush()
            self._last_flush_t = t_s

    def flush(self) -> None:
        """Send everything collected so far."""
        rec = self.rec
        if self._pose:
            data = np.array(self._pose, dtype=float)
            self._pose = []
            t, pos, euler, thrust = data[:, 0], data[:, 1:4], data[:, 4:7], data[:, 7]
            index = [rr.TimeColumn(layout.TIMELINE, duration=t)]
            rec.send_columns(
                layout.VEHICLE,
                indexes=index,
                columns=rr.Transform3D.columns(
                    translation=pos, quaternion=euler_to_quat_array(euler)[:, [1, 2, 3, 0]]
                ),
            )
            arrows = np.zeros((len(t), 3))
            arrows[:, 2] = -ARROW_M_PER_THRUST * np.nan_to_num(thrust)  # up: body −z, FRD
            rec.send_columns(
                f"{layout.VEHICLE}/thrust",
                indexes=index,
                columns=rr.Arrows3D.columns(vectors=arrows, origins=np.zeros_like(arrows)),
            )
            # The flown path a piece per batch, each joined to the last.
            piece = np.vstack([self._last_point, pos]) if self._last_point is not None else pos
            log_path(rec, f"flown_path/{self._pieces}", piece, FLOWN_COLOR)
            self._pieces += 1
            self._last_point = pos[-1]
        if self._target_points:
            data = np.array(self._target_points, dtype=float)
            self._target_points = []
            rec.send_columns(
                f"{layout.WORLD}/target",
                indexes=[rr.TimeColumn(layout.TIMELINE, duration=data[:, 0])],
                columns=rr.Points3D.columns(positions=data[:, 1:4]),
            )
        for path, samples in self._series.items():
            if samples:
                data = np.array(samples, dtype=float)
                for job in scalar_jobs(rec, data[:, 0], {path: data[:, 1]}):
                    job()
        self._series = defaultdict(list)
        if self._events:
            t = np.array([e[0] for e in self._events])
            rec.send_columns(
                "events",
                indexes=[rr.TimeColumn(layout.TIMELINE, duration=t)],
                columns=rr.TextLog.columns(
                    text=[e[1] for e in self._events], level=[e[2] for e in self._events]
                ),
            )
            self._events = []

    def close(self) -> None:
        """Send what is left and close the recording (a file gets its footer)."""
        self.flush()
        self.rec.flush()
        self.rec.disconnect()


def open_watch_recorder(spec: str) -> tuple[WatchRecorder, str]:
    """`watch`'s recorder for a `--rerun` spec (with the watch dashboard), and where the
    recording goes, in words."""
    rec, where = open_recording(spec, watch=True)
    return WatchRecorder(rec), where
