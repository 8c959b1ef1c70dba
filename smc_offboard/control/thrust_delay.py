"""The delayed thrust τ̂1(t) = τ1(t − L) that the position law assumes (paper eq. 11, SPEC §4)."""

from __future__ import annotations

from collections import deque


class ThrustDelay:
    """Holds recent τ1 commands; `thrust_hat(t)` is the newest one commanded at or before t − L.

    Queried before the current command is pushed, L = 0 gives the previous command (offboard).
    """

    __slots__ = ("_history", "delay_s")

    _EPS = 1e-9

    def __init__(self, delay_s: float, thrust_n: float) -> None:
        self.delay_s = delay_s
        self._history: deque[tuple[float, float]] = deque([(float("-inf"), thrust_n)])

    def push(self, t: float, thrust_n: float) -> None:
        """Record τ1 commanded at time t (times must not decrease)."""
        self._history.append((t, thrust_n))

    def thrust_hat(self, t: float) -> float:
        """τ1(t − L); older samples that can no longer be asked for are dropped."""
        history = self._history
        cutoff = t - self.delay_s + self._EPS
        while len(history) > 1 and history[1][0] <= cutoff:
            history.popleft()
        return history[0][1]

    def reset(self, thrust_n: float) -> None:
        """Forget the history; τ̂1 is `thrust_n` until newer commands age past L."""
        self._history.clear()
        self._history.append((float("-inf"), thrust_n))
