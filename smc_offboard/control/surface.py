"""The sliding surface S = ė + Kp e (paper eq. 12), optionally with an integral term; eq. 16's
sign is `xmath.sign`."""

from __future__ import annotations

from smc_offboard.frames import wrap_pi
from smc_offboard.xmath import Mask, Num, clip, where


def surface(error: Num, error_rate: Num, kp: Num, integral: Num = 0.0) -> Num:
    """S = ė + Kp e (eq. 12), plus `integral` = Ki ∫e for the integral surface."""
    return error_rate + kp * error + integral


def yaw_error(yaw: Num, yaw_ref: Num) -> Num:
    """e_ψ = ψ − ψ*, wrapped to (−π, π] (SPEC §1, §5)."""
    return wrap_pi(yaw - yaw_ref)


class ErrorIntegral:
    """The integral term I = Ki ∫e of the integral surface S = ė + Kp e + Ki ∫e.

    With it the law's equivalent control gains −Ki e (Ṡ = ë + Kp ė + Ki e), so a constant
    disturbance is held by a constant S ≠ 0 with e → 0, where eq. 12's surface leaves
    e = S / Kp. Anti-windup: |I| ≤ limit, and I is frozen while the law's output saturates and
    integrating would grow |S| (conditional integration). Bumpless reset: the first update after
    `reset()` starts I at −(ė + Kp e), so S starts at zero and the switching term does not step
    (integral sliding mode: no reaching phase). Ki = 0 leaves I at zero. A float, or an array
    over a batch.
    """

    __slots__ = ("_limit", "_seed", "ki", "value")

    def __init__(self, ki: Num, limit: Num) -> None:
        self.ki = ki
        self._limit = limit
        self._seed = True
        self.value: Num = 0.0

    def start(self, error: Num, error_rate: Num, kp: Num) -> Num:
        """I for this step: after a reset, the value that makes S zero (within the limit)."""
        if self._seed:
            self._seed = False
            on = self.ki > 0.0
            self.value = where(on, clip(-(error_rate + kp * error), -self._limit, self._limit), 0.0)
        return self.value

    def advance(self, error: Num, s: Num, saturated: Mask, dt: float) -> None:
        """I += Ki e dt, unless the output saturates and that would grow |S|; then clip."""
        step = self.ki * error * dt
        frozen = saturated & (step * s > 0.0)
        self.value = clip(self.value + where(frozen, 0.0, step), -self._limit, self._limit)

    def reset(self) -> None:
        """Bumpless handover: I is set at the next update so that S starts at zero."""
        self._seed = True
        self.value = 0.0
