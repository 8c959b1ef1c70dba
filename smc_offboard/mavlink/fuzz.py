"""Seeded MAVLink fuzzing: valid frames of what either side reads, mutated, truncated, spliced
and replaced by junk; and the client's session fed with them. No exception may escape; the
decoder's counters say what was dropped."""

from __future__ import annotations

import math
import random
import time
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.codec import DatagramDecoder

M = mavlink
NAN = math.nan
# Payload bit patterns of NaN, +inf and the largest float32.
BAD_FLOATS = (b"\x00\x00\xc0\x7f", b"\x00\x00\x80\x7f", b"\xff\xff\x7f\x7f")


def seed_frames() -> list[bytes]:
    """Valid frames of the messages either side reads, from a client and from an autopilot."""
    client = M.MAVLink(None, srcSystem=255, srcComponent=190)
    vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
    cmd = M.MAVLink_command_long_message
    msgs = [
        (client, cmd(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, *[NAN] * 6)),
        (client, cmd(1, 1, M.MAV_CMD_DO_SET_MODE, 0, 1, 6, 0, *[NAN] * 4)),
        (client, cmd(1, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 32, 1e4, *[NAN] * 5)),
        (
            client,
            M.MAVLink_command_int_message(
                1, 1, 6, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 0, 0, 3.0
            ),
        ),
        (client, M.MAVLink_set_attitude_target_message(0, 1, 1, 7, [1, 0, 0, 0], 0, 0, 0, 0.5)),
        (client, M.MAVLink_set_mode_message(1, 1, 20)),
        (client, M.MAVLink_param_request_read_message(1, 1, b"COM_OF_LOSS_T", -1)),
        (client, M.MAVLink_param_set_message(1, 1, b"GUID_OPTIONS", 8.0, 6)),
        (client, M.MAVLink_param_request_list_message(1, 1)),
        (client, M.MAVLink_request_data_stream_message(1, 1, 0, 10, 1)),
        (client, M.MAVLink_timesync_message(0, 12345)),
        (client, M.MAVLink_heartbeat_message(18, 8, 0, 0, 4, 3)),
        (vehicle, M.MAVLink_heartbeat_message(2, 12, 29, 6 << 16, 4, 3)),
        (vehicle, M.MAVLink_local_position_ned_message(1000, 1.0, 2.0, -3.0, 0.1, 0.2, 0.3)),
        (vehicle, M.MAVLink_attitude_message(1000, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0)),
        (vehicle, M.MAVLink_attitude_quaternion_message(1000, 1, 0, 0, 0, 0, 0, 0, [0] * 4)),
        (vehicle, M.MAVLink_command_ack_message(176, 0, 0, 0, 245, 191)),
        (vehicle, M.MAVLink_param_value_message(b"GUID_OPTIONS", 8.0, 6, 9, 0)),
        (vehicle, M.MAVLink_sys_status_message(*[0] * 13)),
        (vehicle, M.MAVLink_statustext_message(6, b"hello")),
    ]
    return [bytes(msg.pack(mav)) for mav, msg in msgs]


def mutants(seed: int, count: int, frames: list[bytes] | None = None) -> Iterator[bytes]:
    """`count` datagrams, reproducibly: bytes flipped (header, payload or checksum), frames
    truncated, spliced with others or with junk, junk after a valid magic, floats made NaN/inf
    — and one in six left valid."""
    rng = random.Random(seed)
    frames = frames or seed_frames()
    for _ in range(count):
        frame = bytearray(rng.choice(frames))
        kind = rng.randrange(6)
        if kind == 0:
            for _ in range(rng.randint(1, 4)):
                frame[rng.randrange(len(frame))] = rng.randrange(256)
        elif kind == 1:
            frame = frame[: rng.randrange(1, len(frame))]
        elif kind == 2:
            frame += rng.choice(frames)[rng.randrange(4) :]
        elif kind == 3:
            frame = bytearray([0xFD]) + bytearray(rng.randbytes(rng.randint(0, 300)))
        elif kind == 4:
            for i in range(10, len(frame) - 2, 4):
                if rng.random() < 0.3:
                    frame[i : i + 4] = rng.choice(BAD_FLOATS)
        yield bytes(frame)


class FuzzError(RuntimeError):
    """An exception escaped: which datagram of which run, to replay it."""

    def __init__(self, target: str, seed: int, index: int, datagram: bytes) -> None:
        super().__init__(
            f"{target}: datagram {index} of seed {seed} raised (bytes {datagram.hex()})"
        )
        self.target, self.seed, self.index, self.datagram = target, seed, index, datagram


@dataclass
class FuzzResult:
    """What a fuzz run fed in and what came of it."""

    target: str
    datagrams: int = 0
    messages: int = 0
    seconds: float = 0.0
    counters: Counter[str] = field(default_factory=Counter)

    @property
    def rate(self) -> float:
        """Datagrams per second."""
        return self.datagrams / self.seconds if self.seconds else math.inf


def fuzz(
    target: str,
    handle: Callable[[mavlink.MAVLink_message], object],
    seed: int,
    count: int,
    tick: Callable[[], object] = lambda: None,
) -> FuzzResult:
    """Decode `count` mutants and hand every message that survives to `handle`; `tick` runs every
    50 datagrams (a flight stack's step). An exception that escapes is a FuzzError."""
    decoder = DatagramDecoder()
    result = FuzzResult(target)
    start = time.perf_counter()
    for k, datagram in enumerate(mutants(seed, count)):
        try:
            for msg in decoder.decode(datagram):
                handle(msg)
                result.messages += 1
            if k % 50 == 0:
                tick()
        except Exception as exc:
            raise FuzzError(target, seed, k, datagram) from exc
    result.seconds = time.perf_counter() - start
    result.datagrams = count
    result.counters.update(decoder.counters)
    return result
