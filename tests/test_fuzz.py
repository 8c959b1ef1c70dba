"""Seeded fuzzing of MAVLink input: garbage, truncated and mutated frames into the mock's flight
stack and the client's session. No exception escapes; counters say what was dropped."""

from __future__ import annotations

import math
import random

from mavlink_helpers import NAN, M

from sitl_mock.autopilot import Autopilot
from sitl_mock.flavours import ARDUPILOT, PX4
from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.session import Session
from smc_offboard.sim.scenario import Scenario

FRAMES = 20_000


def _seed_frames() -> list[bytes]:
    """Valid frames of the messages either side reads, from a client and from an autopilot."""
    client = M.MAVLink(None, srcSystem=255, srcComponent=190)
    vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
    msgs = [
        (
            client,
            M.MAVLink_command_long_message(1, 1, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, *[NAN] * 6),
        ),
        (
            client,
            M.MAVLink_command_long_message(1, 1, M.MAV_CMD_DO_SET_MODE, 0, 1, 6, 0, *[NAN] * 4),
        ),
        (
            client,
            M.MAVLink_command_long_message(
                1, 1, M.MAV_CMD_SET_MESSAGE_INTERVAL, 0, 32, 1e4, *[NAN] * 5
            ),
        ),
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


def _mutants(seed: int, count: int):
    """Mutated, truncated, spliced and random datagrams, reproducibly."""
    rng = random.Random(seed)
    frames = _seed_frames()
    for _ in range(count):
        frame = bytearray(rng.choice(frames))
        kind = rng.randrange(6)
        if kind == 0:  # flip bytes (the payload, the header, the checksum)
            for _ in range(rng.randint(1, 4)):
                frame[rng.randrange(len(frame))] = rng.randrange(256)
        elif kind == 1:  # truncate
            frame = frame[: rng.randrange(1, len(frame))]
        elif kind == 2:  # splice two frames, or a frame and junk
            frame += rng.choice(frames)[rng.randrange(4) :]
        elif kind == 3:  # random bytes after a valid magic
            frame = bytearray([0xFD]) + bytearray(rng.randbytes(rng.randint(0, 300)))
        elif kind == 4:  # a valid frame whose floats are NaN/inf/huge (payload bit patterns)
            for i in range(10, len(frame) - 2, 4):
                if rng.random() < 0.3:
                    frame[i : i + 4] = rng.choice(
                        [b"\x00\x00\xc0\x7f", b"\x00\x00\x80\x7f", b"\xff\xff\x7f\x7f"]
                    )
        # kind 5: the frame as it is
        yield bytes(frame)


def test_mock_flight_stack_survives_mutated_frames() -> None:
    for flavour in (PX4, ARDUPILOT):
        ap = Autopilot(flavour, Scenario(), estimator_ready_s=0.0)
        decoder = DatagramDecoder()
        handled = 0
        for k, datagram in enumerate(_mutants(7, FRAMES // 2)):
            for msg in decoder.decode(datagram):
                ap.handle(msg)
                handled += 1
            if k % 50 == 0:
                ap.step()
                ap.due()
        counters = decoder.counters
        assert counters["datagrams"] == FRAMES // 2
        assert counters["bad_frames"] > FRAMES // 10
        assert handled > FRAMES // 10
        # Whatever got through, the vehicle state is still finite.
        state = ap.vehicle.state
        assert all(math.isfinite(v) for v in (*state.pos_ned, *state.vel_ned, *state.q_wxyz))


def test_client_session_survives_mutated_frames() -> None:
    session = Session("udpin:127.0.0.1:0")
    try:
        decoder = DatagramDecoder()
        for datagram in _mutants(11, FRAMES // 2):
            for msg in decoder.decode(datagram):
                session._dispatch(msg)
        assert decoder.counters["bad_frames"] > FRAMES // 10
        assert session.target_system == 1  # the valid vehicle heartbeats got through
    finally:
        session.close()
