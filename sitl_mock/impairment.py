"""One direction of an impaired link, on the simulated clock: packets go in with `submit`, come
out with `release` once their delay has passed. Seeded, so a lockstepped flight meets the same
losses and delays whatever the wall clock does."""

from __future__ import annotations

import heapq
import random
from collections import Counter
from collections.abc import Callable
from typing import Generic, TypeVar

from sitl_mock.faults import LinkImpairment

T = TypeVar("T")
# How long a reordered packet is held back: past the next few packets at telemetry rates.
REORDER_HOLD_S = 0.03


class Channel(Generic[T]):
    """Loss, delay with order-keeping jitter, duplication and reordering for one direction."""

    def __init__(self, impairment: LinkImpairment, seed: str, counters: Counter[str], name: str):
        self.impairment = impairment
        self._rng = random.Random(seed)
        self._counters = counters
        self._name = name
        self._queue: list[tuple[float, int, T]] = []
        self._order = 0
        self._last_due = -1.0
        self._delay_s = impairment.latency_ms / 1000.0
        self._jitter_s = impairment.jitter_ms / 1000.0

    def reseed(self, seed: str) -> None:
        """Start the draws afresh (the start of a lockstepped flight)."""
        self._rng = random.Random(seed)

    def clear(self) -> int:
        """Drop everything in flight; returns how many items that was."""
        dropped = len(self._queue)
        self._queue.clear()
        self._last_due = -1.0
        return dropped

    def submit(self, item: T, now_s: float) -> bool:
        """Queue `item`, sent at `now_s`; False if it was lost."""
        imp, rng = self.impairment, self._rng
        if imp.loss and rng.random() < imp.loss:
            self._counters[f"{self._name}_lost"] += 1
            return False
        copies = 2 if imp.duplicate and rng.random() < imp.duplicate else 1
        if copies == 2:
            self._counters[f"{self._name}_duplicated"] += 1
        for _ in range(copies):
            due = now_s + self._delay_s
            if self._jitter_s:
                due += rng.uniform(-self._jitter_s, self._jitter_s)
            # Jitter keeps the order (a radio link queues); reordering is its own draw.
            due = max(due, self._last_due)
            self._last_due = due
            if imp.reorder and rng.random() < imp.reorder:
                self._counters[f"{self._name}_reordered"] += 1
                due += REORDER_HOLD_S
            heapq.heappush(self._queue, (due, self._order, item))
            self._order += 1
        return True

    def release(self, now_s: float, last: Callable[[T], bool] | None = None) -> list[T]:
        """The items due by `now_s`, in arrival order; with `last`, none after the first item
        for which it holds (the rest wait for the next call)."""
        queue = self._queue
        out: list[T] = []
        while queue and queue[0][0] <= now_s:
            item = heapq.heappop(queue)[2]
            out.append(item)
            if last is not None and last(item):
                break
        return out
