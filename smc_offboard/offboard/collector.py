"""Garbage collection kept out of the telemetry → setpoint path of the mission loop."""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator

# The mission loop collects the young generations every this many answered frames.
GC_EVERY_FRAMES = 50


@contextlib.contextmanager
def collector_between_setpoints() -> Iterator[None]:
    """Arming to the mission's end without automatic garbage collection: profiled in the
    100 Hz loop, a generation-1 pass took 1–1.5 ms and a full one 4–120 ms, inside the
    telemetry → setpoint path. What exists before is frozen out of every pass; the mission
    loop collects the young generations itself, after a setpoint (`YoungCollector`)."""
    gc.collect()
    gc.freeze()
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()


class YoungCollector:
    """Every `GC_EVERY_FRAMES` answered frames, right after the setpoint went out (and a
    period before the next frame), collect the young generations."""

    def __init__(self) -> None:
        self.frames_answered = 0

    def after_setpoint(self) -> None:
        """One frame answered."""
        self.frames_answered += 1
        if self.frames_answered % GC_EVERY_FRAMES == 0:
            gc.collect(1)
