"""What the controller sees of the plant: its state as a `VehicleState`, plus noise."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from smc_offboard import xmath
from smc_offboard.control.state import VehicleState
from smc_offboard.frames import Vec3, quat_to_euler
from smc_offboard.sim.plant import PlantState
from smc_offboard.sim.scenario import NoiseParams


def measure(state: PlantState, n: Sequence[Any], euler: Vec3 | None = None) -> VehicleState:
    """What the controller sees: the true state plus measurement noise `n` (12 values).

    `euler` is `quat_to_euler(state.q_wxyz)` when the caller has it already."""
    pos, vel, rates = state.pos_ned, state.vel_ned, state.rates_frd
    roll, pitch, yaw = quat_to_euler(state.q_wxyz) if euler is None else euler
    return VehicleState(
        (pos[0] + n[0], pos[1] + n[1], pos[2] + n[2]),
        (vel[0] + n[3], vel[1] + n[4], vel[2] + n[5]),
        (roll + n[6], pitch + n[7], yaw + n[8]),
        (rates[0] + n[9], rates[1] + n[10], rates[2] + n[11]),
    )


class SettlingError:
    """The estimate's slow horizontal error that the vehicle's heading and motion drive
    (`NoiseParams.velocity_offset_frd_mps` and the keys after it; ArduCopter SITL's EKF3).

    Its velocity error e_v settles, with time constant τ (`offset_tau_s`), to the offset b
    (forward, right) turned to the true heading ψ, while the true horizontal acceleration a and
    velocity v push it: ė_v = (R(ψ) b − e_v)/τ + G a + H v, G and H each a part along the
    vector and a part 90° to its right. Its position error integrates e_v and leaks with
    `drift_tau_s`, as the drift's does, and trails the truth by `position_lag_s`: the reported
    position is p + e_p − ℓ v. It starts settled, at rest. Scalars, or arrays over a batch."""

    __slots__ = ("_b", "_ep", "_ev", "_g", "_h", "_lag", "_leak", "_t", "_tau", "_v_true")

    def __init__(self, noise: NoiseParams) -> None:
        self._b = noise.velocity_offset_frd_mps
        self._g = noise.offset_from_acceleration_s
        self._h = noise.offset_from_velocity_per_s
        self._tau, self._leak = noise.offset_tau_s, noise.drift_tau_s
        self._lag = noise.position_lag_s
        self._t: Any = None
        self._v_true: tuple[Any, Any] = (0.0, 0.0)
        self._ev: tuple[Any, Any] = (0.0, 0.0)
        self._ep: tuple[Any, Any] = (0.0, 0.0)

    def restart(self) -> None:
        """Settle afresh at the next `add` (the noise sources' restart)."""
        self._t = None

    def add(self, n: Sequence[Any], t_s: float, yaw: Any, vel_ned: Sequence[Any]) -> list[Any]:
        """The noise row `n` (12 values) plus the error at time `t_s` (seconds, never
        decreasing) for the true heading `yaw` and velocity `vel_ned`; `n` is left as it is."""
        c, s = xmath.cos(yaw), xmath.sin(yaw)
        forward, right = self._b
        bx, by = c * forward - s * right, s * forward + c * right
        vx, vy = vel_ned[0], vel_ned[1]
        if self._t is None:
            self._ev, self._ep = (bx, by), (bx * self._leak, by * self._leak)
        else:
            # Explicit Euler over the interval since the last call (ms against τ of seconds);
            # the acceleration enters as the velocity's change, so it is exact whatever the
            # interval.
            dt = t_s - self._t
            ax, ay = vx - self._v_true[0], vy - self._v_true[1]
            (g_along, g_right), (h_along, h_right) = self._g, self._h
            ex, ey = self._ev
            k = dt / self._tau
            # 90° to the right of (x, y), NED: (−y, x).
            ex += (bx - ex) * k + g_along * ax - g_right * ay + (h_along * vx - h_right * vy) * dt
            ey += (by - ey) * k + g_along * ay + g_right * ax + (h_along * vy + h_right * vx) * dt
            px, py = self._ep
            self._ev = (ex, ey)
            self._ep = (px + (ex - px / self._leak) * dt, py + (ey - py / self._leak) * dt)
        self._t = t_s
        self._v_true = (vx, vy)
        out = list(n)
        out[0] = out[0] + self._ep[0] - self._lag * vx
        out[1] = out[1] + self._ep[1] - self._lag * vy
        out[3] = out[3] + self._ev[0]
        out[4] = out[4] + self._ev[1]
        return out


def settling_error(noise: NoiseParams) -> SettlingError | None:
    """The noise's `SettlingError`, or None when it has none (nothing to step)."""
    values = (
        *noise.velocity_offset_frd_mps,
        *noise.offset_from_acceleration_s,
        *noise.offset_from_velocity_per_s,
        noise.position_lag_s,
    )
    if any(xmath.any_true(value != 0.0) for value in values):
        return SettlingError(noise)
    return None
