"""The mock over real UDP on 127.0.0.1: pymavlink's mavutil as the client, bad input, CLI."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mavlink_helpers import NAN, M

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil

from sitl_mock.server import MockOptions, start_in_thread

TIMEOUT_S = 20.0


@pytest.fixture
def link():
    """A pymavlink client listening on a free port; the mock under test sends there."""
    conn = mavutil.mavlink_connection(
        "udpin:127.0.0.1:0", source_system=255, source_component=190, dialect="ardupilotmega"
    )
    try:
        yield conn
    finally:
        conn.close()


@pytest.fixture
def mock_factory(link):
    started = []

    def start(**kw):
        port = link.port.getsockname()[1]
        kw.setdefault("speed", 20.0)
        kw.setdefault("estimator_ready_s", 0.5)
        server, thread = start_in_thread(MockOptions(out=f"udpout:127.0.0.1:{port}", **kw))
        started.append((server, thread))
        hb = link.wait_heartbeat(timeout=TIMEOUT_S)
        assert hb is not None, "no heartbeat from the mock"
        link.target_system, link.target_component = 1, 1
        return server

    yield start
    for server, thread in started:
        server.stop()
        thread.join(TIMEOUT_S)
        assert not thread.is_alive()


def wait_for(link, predicate, what: str, timeout: float = TIMEOUT_S, types=None):
    """Read messages until `predicate(msg)` holds; fail with `what` after `timeout` seconds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        msg = link.recv_match(type=types, blocking=True, timeout=0.5)
        if msg is not None and predicate(msg):
            return msg
    pytest.fail(f"timed out waiting for {what}")


def command_ack(link, command: int, *params: float):
    full = [*params, *([0.0] * (7 - len(params)))]
    link.mav.command_long_send(1, 1, command, 0, *full)
    return wait_for(link, lambda m: m.command == command, f"ACK of {command}", types="COMMAND_ACK")


def wait_mode(link, name: str):
    return wait_for(
        link, lambda m: mavutil.mode_string_v10(m) == name, f"mode {name}", types="HEARTBEAT"
    )


def wait_healthy(link):
    wait_for(
        link, lambda m: m.onboard_control_sensors_health & (1 << 28), "health", types="SYS_STATUS"
    )


def test_pymavlink_flies_px4_flavour(link, mock_factory) -> None:
    mock_factory(autopilot="px4")
    assert link.flightmode == "LOITER"
    wait_healthy(link)
    assert command_ack(link, M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    wait_for(link, lambda m: m.base_mode & 128, "armed heartbeat", types="HEARTBEAT")
    assert link.motors_armed()
    assert command_ack(link, M.MAV_CMD_NAV_TAKEOFF).result == 0
    wait_mode(link, "TAKEOFF")
    wait_mode(link, "LOITER")
    wait_for(link, lambda m: m.relative_alt > 2300, "takeoff altitude", types="GLOBAL_POSITION_INT")
    link.set_mode("POSCTL")
    wait_mode(link, "POSCTL")
    link.set_mode("LAND")
    wait_mode(link, "LAND")
    wait_for(link, lambda m: not m.base_mode & 128, "disarm after landing", types="HEARTBEAT")


def test_pymavlink_flies_ardupilot_flavour(link, mock_factory) -> None:
    mock_factory(autopilot="ardupilot")
    assert link.flightmode == "STABILIZE"
    # ArduPilot streams nothing until asked.
    link.mav.request_data_stream_send(1, 1, M.MAV_DATA_STREAM_ALL, 10, 1)
    wait_healthy(link)
    link.set_mode("GUIDED")
    wait_mode(link, "GUIDED")
    link.arducopter_arm()
    link.motors_armed_wait()
    assert command_ack(link, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 3.0).result == 0
    wait_for(link, lambda m: m.relative_alt > 2800, "takeoff altitude", types="GLOBAL_POSITION_INT")
    link.set_mode("LAND")
    wait_mode(link, "LAND")
    link.motors_disarmed_wait()


def test_garbage_is_counted_and_the_mock_keeps_answering(link, mock_factory) -> None:
    server = mock_factory(autopilot="px4")
    mock_addr = server.links[0].local_address
    good = M.MAVLink_command_long_message(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, 148, *[NAN] * 6)
    frame = good.pack(M.MAVLink(None, srcSystem=255, srcComponent=190))
    bad_crc = frame[:-3] + bytes([frame[-3] ^ 0xFF]) + frame[-2:]
    unknown = bytearray(
        M.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3).pack(
            M.MAVLink(None, srcSystem=255, srcComponent=190)
        )
    )
    unknown[7:10] = (60000).to_bytes(3, "little")  # a message id no dialect defines
    nan_setpoint = M.MAVLink_set_attitude_target_message(
        0, 1, 1, 7, [NAN, 0, 0, 0], 0, 0, 0, NAN
    ).pack(M.MAVLink(None, srcSystem=255, srcComponent=190))
    junk = [os.urandom(n) for n in (1, 7, 64, 279, 1000)] + [
        bad_crc,
        frame[: len(frame) // 2],
        bytes(unknown),
        nan_setpoint,
        b"\xfd" * 300,
    ]
    # From the client's own socket: a valid frame from elsewhere would (rightly) move the reply
    # address, as PX4's "answer whoever talks" links do.
    # Round by round, so the mock's socket buffer never overflows and every datagram counts.
    for round_ in range(1, 41):
        for datagram in junk:
            link.port.sendto(datagram, mock_addr)
        deadline = time.monotonic() + TIMEOUT_S
        while server.link_counters()["datagrams"] < round_ * len(junk):
            assert time.monotonic() < deadline, "the mock stopped reading"
            link.recv_match(blocking=True, timeout=0.01)
    # Still alive and answering the client: a command gets its ACK.
    assert command_ack(link, M.MAV_CMD_REQUEST_MESSAGE, 148).result == 0
    counters = server.link_counters()
    assert counters["bad_frames"] >= 40 * 4
    assert server.autopilot.counters["setpoint_non_finite"] == 40
    assert server.counters["handler_errors"] == 0


def _start_cli(tmp_path: Path, port: int, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sitl_mock",
            "--out",
            f"udpout:127.0.0.1:{port}",
            "--truth-log",
            str(tmp_path / "truth.csv"),
            "--speed",
            "5",
            *extra,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_cli_stops_cleanly_on_signals_and_flushes_the_truth_log(link, tmp_path, sig) -> None:
    port = link.port.getsockname()[1]
    proc = _start_cli(tmp_path, port)
    try:
        assert link.wait_heartbeat(timeout=TIMEOUT_S) is not None
        wait_for(link, lambda m: m.time_boot_ms > 2000, "2 s of simulated time", types="ATTITUDE")
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=TIMEOUT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert "stopped at t=" in err
    rows = (tmp_path / "truth.csv").read_text().splitlines()
    assert rows[0].startswith("t_s,time_boot_ms,x_m")
    assert len(rows) > 2 * 250  # ≥ 2 s at the onboard rate


def test_cli_rejects_bad_arguments(tmp_path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("plant: {mass_scale: -3}\n")
    for args, fragment in [
        (["--config", str(bad)], "plant.mass_scale"),
        (["--out", "tcp:127.0.0.1:5760"], "udpout:"),
        (["--speed", "0"], "speed"),
    ]:
        result = subprocess.run(
            [sys.executable, "-m", "sitl_mock", *args],
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
            check=False,
        )
        assert result.returncode == 2, result.stderr
        assert fragment in result.stderr


def test_cli_help_explains() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "sitl_mock", "--help"],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=True,
    )
    for flag in ("--autopilot", "--lockstep", "--speed", "--truth-log", "--gcs", "--sysid"):
        assert flag in result.stdout


def test_lockstep_waits_for_setpoints_then_counts_misses_and_releases(link, mock_factory) -> None:
    server = mock_factory(autopilot="px4", lockstep=True, speed=1.0, lockstep_wait_s=0.05)
    wait_healthy(link)
    link.mav.command_long_send(
        1,
        1,
        M.MAV_CMD_SET_MESSAGE_INTERVAL,
        0,
        M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
        10_000,
        NAN,
        NAN,
        NAN,
        NAN,
        NAN,
    )

    def setpoint() -> None:
        link.mav.set_attitude_target_send(0, 1, 1, 7, [1, 0, 0, 0], 0, 0, 0, 0.0)

    # Answer 200 frames: the simulated clock advances exactly one frame per answer.
    setpoint()
    first = wait_for(link, lambda m: True, "a frame", types="LOCAL_POSITION_NED").time_boot_ms
    for _ in range(200):
        setpoint()
        last = wait_for(link, lambda m: True, "a frame", types="LOCAL_POSITION_NED")
    assert server.counters["lockstep_engaged"] == 1
    assert last.time_boot_ms - first == pytest.approx(2000, abs=20)
    assert server.counters["lockstep_misses"] == 0
    # Stop answering: after the bounded waits it counts misses and runs on by itself.
    wait_for(
        link,
        lambda m: m.time_boot_ms > last.time_boot_ms + 1000,
        "free running",
        types="LOCAL_POSITION_NED",
    )
    assert server.counters["lockstep_misses"] == server.options.lockstep_max_misses
    assert server.counters["lockstep_released"] == 1
