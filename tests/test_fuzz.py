"""Seeded fuzzing of MAVLink input: garbage, truncated and mutated frames into the mock's flight
stack and the client's session, in-process and over UDP. No exception escapes, nothing stalls;
counters say what was dropped."""

from __future__ import annotations

import math
import socket
import time

from mavlink_helpers import M

from sitl_mock.autopilot import Autopilot
from sitl_mock.flavours import ARDUPILOT, PX4
from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.fuzz import fuzz, mutants
from smc_offboard.mavlink.session import Session
from smc_offboard.sim.scenario import Scenario

FRAMES = 20_000


def _autopilot_tick(ap: Autopilot):
    def tick() -> None:
        ap.step()
        ap.due()

    return tick


def test_mock_flight_stack_survives_mutated_frames() -> None:
    for flavour in (PX4, ARDUPILOT):
        # (A flight-controller build: SITL would die of the first NaN command, as it should.)
        ap = Autopilot(flavour, Scenario(), estimator_ready_s=0.0, fpe_trap=False)
        result = fuzz("mock", ap.handle, 7, FRAMES // 2, _autopilot_tick(ap))
        assert result.counters["datagrams"] == FRAMES // 2
        assert result.counters["bad_frames"] > FRAMES // 10
        assert result.messages > FRAMES // 10
        # Whatever got through, the vehicle state is still finite.
        state = ap.vehicle.state
        assert all(math.isfinite(v) for v in (*state.pos_ned, *state.vel_ned, *state.q_wxyz))


def test_client_session_survives_mutated_frames() -> None:
    session = Session("udpin:127.0.0.1:0")
    try:
        result = fuzz("client", session.dispatch, 11, FRAMES // 2)
        assert result.counters["bad_frames"] > FRAMES // 10
        assert session.target_system == 1  # the valid vehicle heartbeats got through
    finally:
        session.close()


def _blast(sock: socket.socket, address, seed: int, count: int) -> None:
    for datagram in mutants(seed, count):
        try:
            sock.sendto(datagram, address)
        except BlockingIOError:  # the receiver's buffer is full: it drops, as UDP does
            time.sleep(0.001)


def test_mock_over_udp_survives_garbage_and_still_answers() -> None:
    server, thread = start_in_thread(MockOptions(out="udpin:127.0.0.1:0", estimator_ready_s=0.0))
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        sock.bind(("127.0.0.1", 0))
        address = server.links[0].local_address
        _blast(sock, address, 3, FRAMES // 4)
        # Still alive and answering: a command gets its ACK.
        gcs = M.MAVLink(None, srcSystem=255, srcComponent=190)
        request = M.MAVLink_command_long_message(
            1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0
        )
        decoder = DatagramDecoder()
        sock.settimeout(0.05)
        acked = False
        deadline = time.monotonic() + 5.0
        next_try = 0.0
        while not acked and time.monotonic() < deadline:
            if time.monotonic() >= next_try:
                sock.sendto(request.pack(gcs), address)
                next_try = time.monotonic() + 0.2
            try:
                data, _ = sock.recvfrom(65535)
            except TimeoutError:
                continue
            for msg in decoder.decode(data):
                acked |= msg.get_type() == "COMMAND_ACK" and msg.command == request.command
        assert acked, dict(server.autopilot.counters)
        assert thread.is_alive()
        counters = server.link_counters()
        assert counters["bad_frames"] > FRAMES // 40
        assert server.counters["handler_errors"] == 0
    finally:
        sock.close()
        server.stop()
        thread.join(10)
    assert not thread.is_alive()


def test_client_over_udp_survives_garbage() -> None:
    session = Session("udpin:127.0.0.1:0")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setblocking(False)
    try:
        address = session.link.local_address
        sent = 0
        for start in range(0, FRAMES // 4, 500):
            _blast(sock, address, 5 + start, 500)
            sent += 500
            session.pump(0.0)
        deadline = time.monotonic() + 2.0
        counters = session.link.decoder.counters
        while (
            time.monotonic() < deadline
            and counters["datagrams"] + counters["skipped_unwanted"] < sent
        ):
            session.pump(0.01)
        assert counters["bad_frames"] > FRAMES // 40
        assert session.target_system == 1
    finally:
        sock.close()
        session.close()
