"""Columns of a run into a recording, in batches (`send_columns`): one call per series per batch,
never one per value. Shared by the in-process simulation (one batch at the end, run at once) and
`fly` (a batch a second, its sends spread over the frames that follow)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import rerun as rr

from smc_offboard.frames import euler_to_quat_array
from smc_offboard.viz import layout

REFERENCE_COLOR = (150, 150, 150)
FLOWN_COLOR = (230, 160, 40)


def log_scene(rec: rr.RecordingStream, arm_x_m: float, arm_y_m: float) -> None:
    """The static part: NED view coordinates and the airframe (arms, in FRD, body frame)."""
    rec.log(layout.WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
    rotors = (
        [(arm_x_m, arm_y_m, 0.0), (-arm_x_m, -arm_y_m, 0.0)],
        [
            (arm_x_m, -arm_y_m, 0.0),
            (-arm_x_m, arm_y_m, 0.0),
        ],
    )
    rec.log(
        f"{layout.VEHICLE}/airframe",
        rr.LineStrips3D(rotors, colors=[(230, 80, 60), (60, 120, 230)], radii=0.01),
        static=True,
    )


def log_path(rec: rr.RecordingStream, name: str, points: np.ndarray, color) -> None:
    """A whole path as one static line (the reference, or the flown path)."""
    rec.log(
        f"{layout.WORLD}/{name}", rr.LineStrips3D([points], colors=[color], radii=0.01), static=True
    )


def pose_jobs(
    rec: rr.RecordingStream,
    t_s: np.ndarray,
    pos_ned: np.ndarray,
    euler: np.ndarray,
    thrust_n: np.ndarray,
    target_ned: np.ndarray,
    weight_n: float,
) -> list[Callable[[], None]]:
    """The vehicle's pose over time, its thrust arrow (body −z, one metre at hover thrust) and
    the current target: one send each, to run now or spread out."""
    index = [rr.TimeColumn(layout.TIMELINE, duration=t_s)]
    arrows = np.zeros((len(t_s), 3))
    arrows[:, 2] = np.asarray(thrust_n) / weight_n  # τ1 ≤ 0: up, in FRD
    return [
        lambda: rec.send_columns(
            layout.VEHICLE,
            indexes=index,
            columns=rr.Transform3D.columns(
                translation=pos_ned, quaternion=euler_to_quat_array(euler)[:, [1, 2, 3, 0]]
            ),
        ),
        lambda: rec.send_columns(
            f"{layout.VEHICLE}/thrust",
            indexes=index,
            columns=rr.Arrows3D.columns(vectors=arrows, origins=np.zeros_like(arrows)),
        ),
        lambda: rec.send_columns(
            f"{layout.WORLD}/target",
            indexes=index,
            columns=rr.Points3D.columns(positions=target_ned),
        ),
    ]


def scalar_jobs(
    rec: rr.RecordingStream, t_s: np.ndarray, series: Mapping[str, np.ndarray]
) -> list[Callable[[], None]]:
    """Each series (entity path → values at `t_s`) as one column: one send each."""
    index = [rr.TimeColumn(layout.TIMELINE, duration=t_s)]
    return [
        lambda path=path, values=values: rec.send_columns(
            path, indexes=index, columns=rr.Scalars.columns(scalars=values)
        )
        for path, values in series.items()
    ]


def log_scalars(rec: rr.RecordingStream, t_s: np.ndarray, series: Mapping[str, np.ndarray]) -> None:
    """Each series as one column, now."""
    for job in scalar_jobs(rec, t_s, series):
        job()


def run_series(
    pos_ned: np.ndarray,
    pos_ref_ned: np.ndarray,
    euler: np.ndarray,
    euler_ref: np.ndarray,
    thrust_n: np.ndarray,
    surfaces: np.ndarray,
    forces: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """The time series of the figure groups, by entity path."""
    series: dict[str, np.ndarray] = {}
    for k, axis in enumerate(layout.AXES):
        series[layout.position(axis, "measured")] = pos_ned[:, k]
        series[layout.position(axis, "reference")] = pos_ref_ned[:, k]
    for k, angle in enumerate(layout.EULER):
        series[layout.attitude(angle, "measured")] = euler[:, k]
        series[layout.attitude(angle, "reference")] = euler_ref[:, k]
    if forces is not None:
        for k, rotor in enumerate(layout.ROTORS):
            series[f"thrust/{rotor}"] = forces[:, k]
    series["thrust/collective"] = -np.asarray(thrust_n)
    for k in range(surfaces.shape[1]):
        series[f"surfaces/{layout.SURFACES[k]}"] = surfaces[:, k]
    series["error/position_norm"] = np.linalg.norm(pos_ned - pos_ref_ned, axis=1)
    return series


def log_simulation(rec: rr.RecordingStream, records, vehicle, trajectory) -> None:
    """An in-process run (`simulator.Records`), all of it in one batch."""
    log_scene(rec, vehicle.l1_m, vehicle.l2_m)
    times = np.linspace(0.0, trajectory.duration_s, 1000)
    log_path(rec, "reference_path", trajectory.sample(times).pos_ned, REFERENCE_COLOR)
    log_path(rec, "flown_path", records.pos_ned, FLOWN_COLOR)
    for job in pose_jobs(
        rec,
        records.t_s,
        records.pos_ned,
        records.euler,
        records.thrust_n,
        records.pos_ref_ned,
        vehicle.weight_n,
    ):
        job()
    series = run_series(
        records.pos_ned,
        records.pos_ref_ned,
        records.euler,
        records.euler_ref,
        records.thrust_n,
        records.surfaces,
        records.forces_cmd,
    )
    log_scalars(rec, records.t_s, series)
