"""A mission from the ground: climb to the trajectory's start, the trajectory, descend."""

from __future__ import annotations

from dataclasses import dataclass

from smc_offboard.frames import Vec3, wrap_pi
from smc_offboard.trajectory import Segment, Trajectory


@dataclass(frozen=True)
class Mission:
    """The full reference and where its parts begin and end (mission time, s)."""

    reference: Trajectory
    trajectory_start_s: float
    trajectory_end_s: float

    @property
    def duration_s(self) -> float:
        """Until the end of the descent."""
        return self.reference.duration_s


def build_mission(
    trajectory: Trajectory,
    start_ned: Vec3,
    start_yaw: float,
    takeoff_s: float,
    descend_s: float,
    land_height_m: float,
) -> Mission:
    """Quintic climb from `start_ned` to the trajectory's start (turning to its heading), the
    trajectory, then a quintic descent to `land_height_m` above the start's ground level."""
    end = trajectory.sample([trajectory.duration_s])
    end_pos = tuple(float(v) for v in end.pos_ned[0])
    end_yaw = float(end.yaw[0])
    ground_z = start_ned[2]
    # Turn the short way round to the trajectory's heading.
    start_yaw = trajectory.start_yaw + wrap_pi(start_yaw - trajectory.start_yaw)
    segments = [Segment(trajectory.start_ned, takeoff_s, trajectory.start_yaw, takeoff_s)]
    segments += list(trajectory.segments)
    segments.append(Segment((end_pos[0], end_pos[1], ground_z - land_height_m), descend_s, end_yaw))
    reference = Trajectory(start_ned, start_yaw, segments)
    return Mission(reference, takeoff_s, takeoff_s + trajectory.duration_s)
