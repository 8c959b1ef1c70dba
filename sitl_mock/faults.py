"""Faults the mock can inject, on the flight clock (from the first lockstep frame, or from boot).

- `position_blackout`: no LOCAL_POSITION_NED (a stalled estimator).
- `nan_position`: LOCAL_POSITION_NED carries NaN (a broken estimator).
- `frozen_position`: LOCAL_POSITION_NED repeats its last values (a stuck estimator).
- `link_blackout`: nothing in or out on any link.
- `refuse_offboard`: requests for the offboard/guided mode are DENIED.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

KINDS = ("position_blackout", "nan_position", "frozen_position", "link_blackout", "refuse_offboard")


@dataclass(frozen=True)
class Fault:
    """One fault, active from `start_s` for `duration_s` of flight-clock time."""

    kind: str
    start_s: float = 0.0
    duration_s: float = math.inf

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown fault {self.kind!r}; known: {', '.join(KINDS)}")
        if not (self.start_s >= 0.0 and self.duration_s > 0.0):
            raise ValueError(f"fault {self.kind}: start must be ≥ 0 and duration > 0")

    def active(self, t_s: float) -> bool:
        """Whether the fault is on at flight time `t_s`."""
        return self.start_s <= t_s < self.start_s + self.duration_s


def parse_fault(text: str) -> Fault:
    """`KIND[:START[:DURATION]]` (seconds), as on the command line."""
    kind, *times = text.split(":")
    try:
        values = [float(v) for v in times]
    except ValueError:
        raise ValueError(
            f"fault {text!r}: times must be numbers (KIND[:START[:DURATION]])"
        ) from None
    return Fault(kind, *values)


def active_kinds(faults: tuple[Fault, ...], t_s: float) -> frozenset[str]:
    """The kinds of fault on at `t_s`."""
    return frozenset(f.kind for f in faults if f.active(t_s))
