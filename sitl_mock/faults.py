"""Faults the mock can inject: timed faults on the flight clock (from the first lockstep frame, or
from boot) and per-direction link impairments. All seeded: the same flight meets the same faults.

Timed faults (`KIND[:START[:DURATION[:VALUES]]]` on the command line):
- `position_blackout`: no LOCAL_POSITION_NED (a stalled estimator).
- `nan_position`: LOCAL_POSITION_NED carries NaN (a broken estimator).
- `frozen_position`: LOCAL_POSITION_NED repeats its last values (a stuck estimator).
- `spike_position`: LOCAL_POSITION_NED jumps VALUE m north (default 10; a glitching estimator).
  A window one telemetry period long that starts between frame times is a single spike.
- `link_blackout`, `uplink_blackout`, `downlink_blackout`: nothing through, both ways or one.
- `refuse_offboard`: requests for the offboard/guided mode are DENIED.
- `refuse_arm`: arming is refused as a stack whose preflight checks have not passed yet
  refuses it (PX4 TEMPORARILY_REJECTED, ArduCopter FAILED with a PreArm text).
- `gust`: an external force of VALUES = fN,fE,fD newtons in NED (default 5,0,0).
- `rotor_loss`: rotor VALUES[0] (1..4) gives only 1 − VALUES[1] of its thrust (default 1,0.3).

Link impairments (per direction; uplink is client → vehicle, downlink vehicle → client): loss,
latency with jitter (order kept, as on a radio link), duplication, and reordering (a packet held
back behind later ones).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from smc_offboard.params import check_ranges, param

KINDS = (
    "position_blackout",
    "nan_position",
    "frozen_position",
    "spike_position",
    "link_blackout",
    "uplink_blackout",
    "downlink_blackout",
    "refuse_offboard",
    "refuse_arm",
    "gust",
    "rotor_loss",
)
DEFAULT_VALUES: dict[str, tuple[float, ...]] = {
    "spike_position": (10.0,),
    "gust": (5.0, 0.0, 0.0),
    "rotor_loss": (1.0, 0.3),
}


@dataclass(frozen=True)
class Fault:
    """One fault, active from `start_s` for `duration_s` of flight-clock time."""

    kind: str = param("", "", "what goes wrong", choices=KINDS)
    start_s: float = param(0.0, "s", "flight-clock time it starts", lo=0.0)
    duration_s: float = param(math.inf, "s", "how long it lasts (default: to the end)", lo=0.0)
    value: tuple[float, ...] = param((), "", "the kind's numbers (see the module doc)")

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown fault {self.kind!r}; known: {', '.join(KINDS)}")
        if not (self.start_s >= 0.0 and self.duration_s > 0.0):
            raise ValueError(f"fault {self.kind}: start must be ≥ 0 and duration > 0")
        default = DEFAULT_VALUES.get(self.kind, ())
        if not self.value:
            object.__setattr__(self, "value", default)
        elif len(self.value) != len(default):
            raise ValueError(
                f"fault {self.kind}: expected {len(default)} values, got {len(self.value)}"
            )
        if not all(math.isfinite(v) for v in self.value):
            raise ValueError(f"fault {self.kind}: values must be finite")
        if self.kind == "rotor_loss":
            rotor, fraction = self.value
            if rotor not in (1.0, 2.0, 3.0, 4.0) or not 0.0 <= fraction <= 1.0:
                raise ValueError("fault rotor_loss: expected ROTOR (1..4),FRACTION (0..1)")

    def active(self, t_s: float) -> bool:
        """Whether the fault is on at flight time `t_s`."""
        return self.start_s <= t_s < self.start_s + self.duration_s


def parse_fault(text: str) -> Fault:
    """`KIND[:START[:DURATION[:V1,V2,...]]]` (seconds), as on the command line."""
    kind, *fields = text.split(":")
    try:
        times = [float(v) for v in fields[:2]]
        value = tuple(float(v) for v in fields[2].split(",")) if len(fields) > 2 else ()
    except ValueError:
        raise ValueError(
            f"fault {text!r}: expected numbers (KIND[:START[:DURATION[:V1,V2,...]]])"
        ) from None
    if len(fields) > 3:
        raise ValueError(f"fault {text!r}: too many fields (KIND[:START[:DURATION[:VALUES]]])")
    return Fault(kind, *times, value=value)


@dataclass(frozen=True)
class LinkImpairment:
    """What one direction of the link does to packets."""

    loss: float = param(0.0, "", "probability that a packet is dropped", lo=0.0, hi=0.99)
    latency_ms: float = param(0.0, "ms", "mean one-way delay", lo=0.0, hi=10_000.0)
    jitter_ms: float = param(
        0.0, "ms", "delay varies uniformly by ± this (order kept)", lo=0.0, hi=10_000.0
    )
    duplicate: float = param(0.0, "", "probability that a packet arrives twice", lo=0.0, hi=1.0)
    reorder: float = param(
        0.0, "", "probability that a packet is held back behind later ones", lo=0.0, hi=1.0
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.jitter_ms > self.latency_ms:
            raise ValueError("jitter_ms must not exceed latency_ms (delays are never negative)")

    @property
    def active(self) -> bool:
        """True if this direction changes anything."""
        return any((self.loss, self.latency_ms, self.duplicate, self.reorder))


LINK_KEYS = ("loss", "latency_ms", "jitter_ms", "duplicate", "reorder")


def parse_impairment(text: str) -> LinkImpairment:
    """`loss=P,latency_ms=MS,jitter_ms=MS,duplicate=P,reorder=P` (any subset)."""
    values: dict[str, float] = {}
    for item in filter(None, text.split(",")):
        key, sep, number = item.partition("=")
        if not sep or key not in LINK_KEYS:
            raise ValueError(
                f"{item!r}: expected KEY=NUMBER with KEY one of {', '.join(LINK_KEYS)}"
            )
        try:
            values[key] = float(number)
        except ValueError:
            raise ValueError(f"{item!r}: {number!r} is not a number") from None
    return LinkImpairment(**values)


@dataclass(frozen=True)
class FaultPlan:
    """A fault mix as YAML (`sitl-mock --faults FILE`): link impairments each way, timed faults
    and the seed of every random draw."""

    seed: int = param(0, "", "seed of loss, delay, duplication and reordering draws")
    uplink: LinkImpairment = param(LinkImpairment(), "", "client → vehicle")
    downlink: LinkImpairment = param(LinkImpairment(), "", "vehicle → client")
    faults: tuple[Fault, ...] = param((), "", "timed faults")
    repeat_s: float = param(
        0.0, "s", "the timed faults come round again with this period (0: once)", lo=0.0
    )
