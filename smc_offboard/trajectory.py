"""Reference trajectories: rest-to-rest quintic segments in position and yaw (SPEC §7).

A trajectory is a list of segments laid end to end. Each moves the position from the previous
segment's end to its own in `duration_s`, and turns yaw to its own heading over the first
`yaw_duration_s` of it; both follow s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, which starts and ends at rest.
Yaw references are continuous (not wrapped): the laws wrap the error. After the last segment the
end point is held. Pure numpy, vectorized over time. `TrajectoryParams` is a trajectory as
configured (a fly configuration's `mission`, a scenario's `trajectory`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from smc_offboard.control.state import PositionReference
from smc_offboard.frames import Vec3
from smc_offboard.params import param


@dataclass(frozen=True)
class Segment:
    """Move to `end_ned` in `duration_s`, turning to `yaw` over the first `yaw_duration_s`."""

    end_ned: Vec3
    duration_s: float
    yaw: float
    yaw_duration_s: float = 0.0


@dataclass(frozen=True)
class ReferenceSamples:
    """A trajectory sampled at times `t_s` (shape (n,)); vectors have shape (n, 3)."""

    t_s: np.ndarray
    pos_ned: np.ndarray
    vel_ned: np.ndarray
    acc_ned: np.ndarray
    yaw: np.ndarray
    yaw_rate: np.ndarray
    yaw_acc: np.ndarray


def _quintic(tau: np.ndarray, duration: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s, ṡ, s̈ of the rest-to-rest quintic at normalized time τ ∈ [0, 1]."""
    tau2 = tau * tau
    s = tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2)
    ds = 30.0 * tau2 * (1.0 - 2.0 * tau + tau2) / duration
    dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * tau2) / (duration * duration)
    return s, ds, dds


class Trajectory:
    """Segments starting at `start_ned` with heading `start_yaw`."""

    def __init__(self, start_ned: Vec3, start_yaw: float, segments: Sequence[Segment]) -> None:
        for i, seg in enumerate(segments):
            if not seg.duration_s > 0.0:
                raise ValueError(f"segment {i}: duration_s must be > 0, got {seg.duration_s}")
            if not 0.0 <= seg.yaw_duration_s <= seg.duration_s:
                raise ValueError(
                    f"segment {i}: yaw_duration_s must be in [0, duration_s], "
                    f"got {seg.yaw_duration_s}"
                )
        self.start_ned = tuple(float(v) for v in start_ned)
        self.start_yaw = float(start_yaw)
        self.segments = tuple(segments)
        ends = np.array([self.start_ned] + [s.end_ned for s in segments], dtype=float)
        yaws = np.array([self.start_yaw] + [s.yaw for s in segments], dtype=float)
        durations = np.array([s.duration_s for s in segments], dtype=float)
        self._t_start = np.concatenate(([0.0], np.cumsum(durations)))
        self._p0, self._p1 = ends[:-1], ends[1:]
        self._y0, self._y1 = yaws[:-1], yaws[1:]
        self._dur = durations
        self._yaw_dur = np.array([s.yaw_duration_s for s in segments], dtype=float)

    @property
    def duration_s(self) -> float:
        """Total time of all segments."""
        return float(self._t_start[-1])

    def sample(self, t_s: np.ndarray | Sequence[float]) -> ReferenceSamples:
        """Position, velocity, acceleration, yaw and its derivatives at each time."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        n_seg = len(self._dur)
        if n_seg == 0:
            n = len(t)
            zeros3 = np.zeros((n, 3))
            return ReferenceSamples(
                t,
                np.tile(self.start_ned, (n, 1)),
                zeros3,
                zeros3.copy(),
                np.full(n, self.start_yaw),
                np.zeros(n),
                np.zeros(n),
            )
        idx = np.clip(np.searchsorted(self._t_start, t, side="right") - 1, 0, n_seg - 1)
        local = np.clip(t - self._t_start[idx], 0.0, None)
        dur = self._dur[idx]
        s, ds, dds = _quintic(np.clip(local / dur, 0.0, 1.0), dur)
        after = local >= dur
        ds, dds = np.where(after, 0.0, ds), np.where(after, 0.0, dds)
        delta = self._p1[idx] - self._p0[idx]
        pos = self._p0[idx] + s[:, None] * delta
        vel = ds[:, None] * delta
        acc = dds[:, None] * delta

        yaw_dur = self._yaw_dur[idx]
        turning = yaw_dur > 0.0
        safe_dur = np.where(turning, yaw_dur, 1.0)
        ys, yds, ydds = _quintic(np.clip(local / safe_dur, 0.0, 1.0), safe_dur)
        done = (local >= yaw_dur) | ~turning
        ys = np.where(done, 1.0, ys)
        yds, ydds = np.where(done, 0.0, yds), np.where(done, 0.0, ydds)
        dyaw = self._y1[idx] - self._y0[idx]
        return ReferenceSamples(
            t, pos, vel, acc, self._y0[idx] + ys * dyaw, yds * dyaw, ydds * dyaw
        )

    def at(self, t_s: float) -> PositionReference:
        """The reference at one time."""
        return references(self.sample([t_s]))[0]


class Curve:
    """A closed planar curve flown `laps` times at the start altitude, yaw held (campaigns'
    held-out shapes): `circle` (radius R, through the start point) or `figure_eight` (half-width
    R, R/2 lobes). The phase θ(t) is 0 through `hover_s`, speeds up to 2π / `period_s` over
    `ramp_s` with the quintic's smooth acceleration, holds, slows down the same way to end at
    θ = 2π · laps, then the start point is held for `final_hover_s`."""

    KINDS = ("circle", "figure_eight")

    def __init__(
        self,
        kind: str,
        start_ned: Vec3,
        radius_m: float,
        period_s: float,
        laps: int = 1,
        ramp_s: float = 5.0,
        hover_s: float = 5.0,
        final_hover_s: float = 5.0,
        start_yaw: float = 0.0,
    ) -> None:
        if kind not in self.KINDS:
            raise ValueError(f"curve kind must be one of {self.KINDS}, got {kind!r}")
        if not (period_s > 0.0 and ramp_s >= 0.0 and laps >= 1):
            raise ValueError("a curve needs period_s > 0, ramp_s ≥ 0 and laps ≥ 1")
        if ramp_s > laps * period_s:
            raise ValueError(f"ramp_s {ramp_s} s is longer than the {laps * period_s} s of laps")
        self.kind = kind
        self.start_ned = tuple(float(v) for v in start_ned)
        self.start_yaw = float(start_yaw)
        self.radius_m = radius_m
        self._omega = 2.0 * math.pi / period_s
        self._ramp = ramp_s
        self._hover = hover_s
        # Time at full speed: the two ramps together cover ω ramp_s of phase.
        self._cruise = laps * period_s - ramp_s
        self._laps = laps
        self._end = hover_s + 2.0 * ramp_s + self._cruise
        self.duration_s = self._end + final_hover_s

    def _phase(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """θ, θ̇, θ̈ at times t."""
        w, ramp = self._omega, self._ramp
        local = np.clip(t - self._hover, 0.0, self._end - self._hover)
        up = np.clip(local, 0.0, ramp)
        down = np.clip(local - ramp - self._cruise, 0.0, ramp)
        theta = w * (_ramp_integral(up, ramp) + np.clip(local - ramp, 0.0, self._cruise))
        theta = theta + w * (down - _ramp_integral(down, ramp))
        speed_up, acc_up = _ramp_profile(up, ramp)
        speed_down, acc_down = _ramp_profile(down, ramp)
        rate = w * (speed_up - speed_down)
        acc = w * (acc_up - acc_down)
        moving = (t > self._hover) & (t < self._end)
        theta = np.where(t >= self._end, 2.0 * math.pi * self._laps, theta)
        return theta, np.where(moving, rate, 0.0), np.where(moving, acc, 0.0)

    def sample(self, t_s: np.ndarray | Sequence[float]) -> ReferenceSamples:
        """Position, velocity, acceleration and (constant) yaw at each time."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        theta, rate, acc = self._phase(t)
        r = self.radius_m
        s, c = np.sin(theta), np.cos(theta)
        if self.kind == "circle":
            x, y = r * s, r * (1.0 - c)
            dx_dtheta, dy_dtheta = r * c, r * s
            ddx, ddy = -r * s, r * c
        else:
            s2, c2 = np.sin(2.0 * theta), np.cos(2.0 * theta)
            x, y = r * s, 0.5 * r * s2
            dx_dtheta, dy_dtheta = r * c, r * c2
            ddx, ddy = -r * s, -2.0 * r * s2
        n = len(t)
        start = np.asarray(self.start_ned)
        pos = np.tile(start, (n, 1))
        pos[:, 0] += x
        pos[:, 1] += y
        vel = np.zeros((n, 3))
        vel[:, 0], vel[:, 1] = dx_dtheta * rate, dy_dtheta * rate
        accel = np.zeros((n, 3))
        accel[:, 0] = ddx * rate * rate + dx_dtheta * acc
        accel[:, 1] = ddy * rate * rate + dy_dtheta * acc
        zeros = np.zeros(n)
        return ReferenceSamples(t, pos, vel, accel, np.full(n, self.start_yaw), zeros, zeros)

    def at(self, t_s: float) -> PositionReference:
        """The reference at one time."""
        return references(self.sample([t_s]))[0]


def _ramp_profile(local: np.ndarray, ramp: float) -> tuple[np.ndarray, np.ndarray]:
    """Speed fraction s(τ) and its time derivative over a ramp of `ramp` seconds."""
    if ramp <= 0.0:
        return np.ones_like(local), np.zeros_like(local)
    s, ds, _ = _quintic(np.clip(local / ramp, 0.0, 1.0), ramp)
    return s, np.where(local >= ramp, 0.0, ds)


def _ramp_integral(local: np.ndarray, ramp: float) -> np.ndarray:
    """∫₀ᵗ s(τ) dt over a ramp: ramp (2.5 τ⁴ − 3 τ⁵ + τ⁶), then growing by one per second."""
    if ramp <= 0.0:
        return local
    tau = np.clip(local / ramp, 0.0, 1.0)
    tau4 = tau**4
    return ramp * tau4 * (2.5 - 3.0 * tau + tau * tau) + np.clip(local - ramp, 0.0, None)


class ReferenceTable:
    """A trajectory tabulated at whole milliseconds (the autopilot's time_boot_ms resolution),
    filled a second at a time as it is asked for, so a telemetry-paced loop looks references
    up instead of evaluating polynomials each frame."""

    def __init__(self, trajectory: Trajectory, chunk_ms: int = 1000) -> None:
        self.trajectory = trajectory
        self._chunk = chunk_ms
        self._chunks: dict[int, list[PositionReference]] = {}

    def at_ms(self, t_ms: int) -> PositionReference:
        """The reference at t_ms milliseconds (t_ms ≥ 0)."""
        index, offset = divmod(t_ms, self._chunk)
        chunk = self._chunks.get(index)
        if chunk is None:
            start = index * self._chunk
            times = np.arange(start, start + self._chunk) / 1000.0
            chunk = self._chunks[index] = references(self.trajectory.sample(times))
            self._chunks.pop(index - 2, None)
        return chunk[offset]


def references(samples: ReferenceSamples) -> list[PositionReference]:
    """The samples as a list of `PositionReference` of plain floats (for the scalar laws)."""
    pos, vel, acc = samples.pos_ned.tolist(), samples.vel_ned.tolist(), samples.acc_ned.tolist()
    yaw, rate, yacc = samples.yaw.tolist(), samples.yaw_rate.tolist(), samples.yaw_acc.tolist()
    return [
        PositionReference(tuple(p), tuple(v), tuple(a), y, r, ya)
        for p, v, a, y, r, ya in zip(pos, vel, acc, yaw, rate, yacc)
    ]


def hover(pos_ned: Vec3, duration_s: float, yaw: float = 0.0) -> Trajectory:
    """Hold `pos_ned` and `yaw` for `duration_s`."""
    return Trajectory(pos_ned, yaw, [Segment(tuple(pos_ned), duration_s, yaw)])


def paper_square(
    side_m: float = 4.0,
    altitude_m: float = 2.0,
    hover_s: float = 5.0,
    side_s: float = 10.0,
    yaw_turn_s: float = 2.0,
    final_hover_s: float = 5.0,
    laps: int = 1,
) -> Trajectory:
    """SPEC §7: hover at (0, 0, −h), the square (0,0)→(L,0)→(L,L)→(0,L)→(0,0), hover.

    Yaw ψ* = 0°, 90°, 180°, 270° on sides 1–4, each change a quintic at the side's start. With
    `laps` > 1 the square is flown again, yaw going on turning +90° per side.
    """
    if laps < 1:
        raise ValueError(f"laps must be ≥ 1, got {laps}")
    z = -altitude_m
    corners = [(side_m, 0.0, z), (side_m, side_m, z), (0.0, side_m, z), (0.0, 0.0, z)] * laps
    segments = [Segment((0.0, 0.0, z), hover_s, 0.0)]
    for k, corner in enumerate(corners):
        segments.append(Segment(corner, side_s, k * math.pi / 2.0, yaw_turn_s if k else 0.0))
    segments.append(Segment((0.0, 0.0, z), final_hover_s, (len(corners) - 1) * math.pi / 2.0))
    return Trajectory((0.0, 0.0, z), 0.0, segments)


@dataclass(frozen=True)
class WaypointParams:
    """A waypoint of a `waypoints` trajectory: reached at rest after `duration_s`."""

    pos_ned: tuple[float, float, float] = param((0.0, 0.0, -2.0), "m", "waypoint, NED")
    duration_s: float = param(5.0, "s", "time of the segment ending here", lo=1e-3)
    yaw_deg: float = param(0.0, "deg", "heading held from this segment on")
    yaw_duration_s: float = param(0.0, "s", "time of the turn, at the segment's start", lo=0.0)


@dataclass(frozen=True)
class TrajectoryParams:
    """The reference: the paper square (SPEC §7), a hover, a list of waypoints, or a closed
    curve (circle, figure-eight)."""

    kind: str = param(
        "paper_square",
        "",
        "trajectory kind",
        choices=("paper_square", "hover", "waypoints", "circle", "figure_eight"),
    )
    start_ned: tuple[float, float, float] = param(
        (0.0, 0.0, -2.0), "m", "start and hover point, NED"
    )
    side_m: float = param(4.0, "m", "paper_square: side length", lo=0.0)
    hover_s: float = param(5.0, "s", "initial (and hover kind's) hover time", lo=0.0)
    side_s: float = param(10.0, "s", "paper_square: time per side", lo=1e-3)
    yaw_turn_s: float = param(2.0, "s", "paper_square: yaw change time", lo=0.0)
    final_hover_s: float = param(5.0, "s", "paper_square: final hover time", lo=0.0)
    laps: int = param(1, "", "paper_square, circle, figure_eight: times round", lo=1, hi=10_000)
    radius_m: float = param(2.0, "m", "circle: radius; figure_eight: half-width", lo=0.0)
    period_s: float = param(20.0, "s", "circle, figure_eight: time per lap at speed", lo=1e-3)
    ramp_s: float = param(5.0, "s", "circle, figure_eight: speed-up and slow-down time", lo=0.0)
    waypoints: tuple[WaypointParams, ...] = param((), "", "waypoints kind: the list")

    def build(self) -> Trajectory | Curve:
        """The trajectory these parameters describe."""
        if self.kind == "paper_square":
            return paper_square(
                self.side_m,
                -self.start_ned[2],
                self.hover_s,
                self.side_s,
                self.yaw_turn_s,
                self.final_hover_s,
                self.laps,
            )
        if self.kind == "hover":
            return hover(self.start_ned, self.hover_s)
        if self.kind in Curve.KINDS:
            return Curve(
                self.kind,
                self.start_ned,
                self.radius_m,
                self.period_s,
                self.laps,
                self.ramp_s,
                self.hover_s,
                self.final_hover_s,
            )
        segments = [
            Segment(w.pos_ned, w.duration_s, math.radians(w.yaw_deg), w.yaw_duration_s)
            for w in self.waypoints
        ]
        return Trajectory(self.start_ned, 0.0, segments)
