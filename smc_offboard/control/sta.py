"""Modified super-twisting reaching term of the inner channels (paper eq. 14–15, SPEC §5)."""

from __future__ import annotations

from smc_offboard.control.gains import MORENO_OSORIO, StaGains
from smc_offboard.xmath import Num, clip, sign, sqrt


class SuperTwisting:
    """v = −K1 |S|^½ sign(S) − K2 S + ϖ,  ϖ̇ = −K3 sign(S) − K4 ϖ (or − K4 S).

    The paper writes +ϖ̇ in eq. 14; the integral state ϖ is meant (SPEC §5). ϖ advances by forward
    Euler at the loop's own rate and is clipped to ±integral_limit. ϖ is a float, or an array
    over a batch when S is.
    """

    __slots__ = ("_k1", "_k2", "_k3", "_k4", "_limit", "_moreno", "gains", "integral")

    def __init__(self, gains: StaGains) -> None:
        self.gains = gains
        self._k1, self._k2, self._k3, self._k4 = gains.k1, gains.k2, gains.k3, gains.k4
        self._limit = gains.integral_limit
        self._moreno = gains.integral_form == MORENO_OSORIO
        self.integral: Num = 0.0

    def update(self, surface: Num, dt: float) -> Num:
        """The reaching term v for this step; then ϖ advances by dt."""
        sgn = sign(surface)
        integral = self.integral
        v = -self._k1 * sqrt(abs(surface)) * sgn - self._k2 * surface + integral
        leak = self._k4 * (surface if self._moreno else integral)
        self.integral = clip(integral - dt * (self._k3 * sgn + leak), -self._limit, self._limit)
        return v

    def reset(self, integral: float = 0.0) -> None:
        """Set ϖ (cleared by default), within its limit."""
        self.integral = clip(integral, -self._limit, self._limit)
