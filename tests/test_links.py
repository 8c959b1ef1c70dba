"""Every link kind end to end: URL forms; TCP (the mock listens as ArduPilot SITL's 5760, one
client at a time; our client reconnects) and serial (a pty pair) carrying frames split anywhere;
our signing checks on both (a forged frame does not lock out the real sender, `--require-signed`
drops unsigned frames); `fly --connect tcp:…` flying a lockstep hover as a user runs it; the
mock's command line serving a pty (at a stable path) and TCP, signed."""

from __future__ import annotations

import json
import os
import select
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mavlink_helpers import M

from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.mavlink.links import LINK_CLASSES, open_link
from smc_offboard.mavlink.session import Session
from smc_offboard.mavlink.signing import TICKS_PER_S, Signing, timestamp_now
from smc_offboard.mavlink.tcp import TcpLink
from smc_offboard.mavlink.transport import LinkError, parse_url

KEY = bytes(range(32))
OTHER = bytes(range(1, 33))
FLY_TIMEOUT_S = 120.0
# A short hover from the ground: a 2 s climb, 2 s at 2 m, a 1.5 s descent, LAND.
SHORT = "takeoff_s: 2.0\ndescend_s: 1.5\nmission: {kind: hover, hover_s: 2.0}\n"


def test_url_forms() -> None:
    assert parse_url("tcp:127.0.0.1:5760") == ("tcp", "127.0.0.1", 5760)
    assert parse_url("tcpout://10.0.0.2:5760") == ("tcp", "10.0.0.2", 5760)
    assert parse_url("tcpin:0.0.0.0:5760") == ("tcpin", "0.0.0.0", 5760)
    assert parse_url("tcpin://:0") == ("tcpin", "127.0.0.1", 0)
    assert parse_url("udpout://127.0.0.1:14550") == ("udpout", "127.0.0.1", 14550)
    assert parse_url("/dev/ttyACM0,921600") == ("serial", "/dev/ttyACM0", 921600)
    assert parse_url("/dev/ttyUSB0") == ("serial", "/dev/ttyUSB0", 115200)
    assert parse_url("serial:///dev/ttyUSB0:57600") == ("serial", "/dev/ttyUSB0", 57600)
    assert parse_url("pty") == ("pty", "", 0)
    assert parse_url("pty:/tmp/ttyMOCK") == ("pty", "/tmp/ttyMOCK", 0)
    for bad, words in (
        ("tcp:127.0.0.1:0", "needs the peer's port"),
        ("/dev/ttyUSB0,fast", "baud rate 'fast'"),
        ("/dev/ttyUSB0,0", "must be positive"),
        ("carrier:pigeon", "expected udpin:HOST:PORT"),
    ):
        with pytest.raises(LinkError, match=words):
            parse_url(bad)


def test_every_url_kind_opens_through_one_table() -> None:
    urls = ("udpin:127.0.0.1:0", "udp://:0", "udpout:127.0.0.1:1", "tcp:127.0.0.1:1")
    urls += ("tcpin:127.0.0.1:0", "/dev/ttyACM0", "serial:///dev/ttyACM0:57600", "pty")
    assert {parse_url(url)[0] for url in urls} == set(LINK_CLASSES)


def test_bad_endpoints_are_clear_errors(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setattr(TcpLink, "connect_timeout_s", 0.3)
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # bound, not listening: connections are refused
        with pytest.raises(LinkError, match=r"cannot connect to 127\.0\.0\.1:\d+: .*tried for"):
            open_link(f"tcp:127.0.0.1:{port}", 245, 191)
    with pytest.raises(LinkError, match="cannot open"):
        open_link(f"{tmp_path}/nothing,57600", 245, 191)
    plain = tmp_path / "plain"
    plain.write_text("")
    with pytest.raises(LinkError, match="not a terminal"):
        open_link(str(plain), 245, 191)
    pty = open_link("pty", 1, 1)
    try:
        with pytest.raises(LinkError, match="baud rate 12345"):
            open_link(f"{pty.device},12345", 245, 191)
    finally:
        pty.close()


def _receive(link, predicate, timeout_s: float = 5.0) -> list:
    """Messages from `link` until `predicate(all so far)` holds."""
    got: list = []
    deadline = time.monotonic() + timeout_s
    while not predicate(got) and time.monotonic() < deadline:
        select.select([link.fileno()], [], [], 0.05)
        got += link.receive()
    return got


def _stream_pair(kind: str, signing: Signing):
    """(the raw writing end, a client link with `signing`, a cleanup) for tcp or serial."""
    if kind == "tcp":
        server = open_link("tcpin:127.0.0.1:0", 1, 1)
        client = open_link(server.client_url, 245, 191, signing=signing)
        _receive(server, lambda _: server.connected)
        raw = server.sock
        return (lambda data: raw.sendall(data)), client, lambda: (client.close(), server.close())
    pty = open_link("pty", 1, 1)
    client = open_link(f"{pty.device},921600", 245, 191, signing=signing)
    return (lambda data: os.write(pty.master, data)), client, lambda: (client.close(), pty.close())


def _heartbeat(mav) -> bytes:
    return M.MAVLink_heartbeat_message(2, 12, 29, 6 << 16, 4, 3).pack(mav)


def _vehicle(key: bytes | None, timestamp: int | None = None):
    mav = M.MAVLink(None, srcSystem=1, srcComponent=1)
    if key is not None:
        Signing(key).setup(mav)
        if timestamp is not None:
            mav.signing.timestamp = timestamp
    return mav


@pytest.mark.parametrize("kind", ["tcp", "serial"])
def test_stream_links_use_our_signing_checks(kind: str) -> None:
    write, client, cleanup = _stream_pair(kind, Signing(KEY, require_signed=True))
    try:
        # A forged frame from the vehicle's ids with a timestamp an hour ahead (pymavlink would
        # record that timestamp before checking the signature and lock the real sender out),
        # an unsigned one, then the real, signed stream — sent a byte at a time, as a slow
        # UART delivers it, and then in one burst.
        forger = _vehicle(OTHER, timestamp=timestamp_now() + 3600 * TICKS_PER_S)
        stream = _heartbeat(forger) + _heartbeat(_vehicle(None))
        real = _vehicle(KEY)
        stream += b"".join(_heartbeat(real) for _ in range(3))
        for i in range(len(stream)):
            write(stream[i : i + 1])
        write(b"".join(_heartbeat(real) for _ in range(5)))
        got = _receive(client, lambda got: len(got) >= 8)
        assert len(got) == 8 and {m.get_type() for m in got} == {"HEARTBEAT"}
        counters = client.decoder.counters
        assert counters["bad_signature"] == 1 and counters["unsigned_rejected"] == 1
        assert counters["signature_ok"] == 8 and not counters["replayed"]
    finally:
        cleanup()


def test_tcp_serves_one_client_at_a_time_and_our_client_reconnects() -> None:
    server, thread = start_in_thread(MockOptions(out="tcpin:127.0.0.1:0", estimator_ready_s=0))
    try:
        url = server.links[0].client_url
        for _ in range(2):  # a client, then the next one after it left
            session = Session(url)
            try:
                assert session.pump_until(lambda s=session: s.heartbeat is not None, 5.0)
            finally:
                session.close()
    finally:
        server.stop()
        thread.join(10)
    assert not thread.is_alive()
    assert server.link_counters()["connections"] == 2

    # The mock restarted on the same port: our client's link comes back by itself.
    listener = open_link("tcpin:127.0.0.1:0", 1, 1)
    client = open_link(listener.client_url, 245, 191)
    try:
        _receive(listener, lambda _: listener.connected)
        listener.sock.shutdown(socket.SHUT_RDWR)  # the peer goes away
        _receive(client, lambda _: not client.connected, 2.0)
        assert client.counters["disconnects"] == 1

        def back(_) -> bool:
            listener.receive()  # (accepts the client's next attempt, made once a second)
            return client.connected and listener.generation == 2

        _receive(client, back, 5.0)
        listener.send(M.MAVLink_heartbeat_message(2, 12, 29, 0, 4, 3))
        assert len(_receive(client, lambda got: got, 2.0)) == 1
        assert client.counters["connections"] == 2
    finally:
        client.close()
        listener.close()


def _fly(url: str, tmp_path: Path, *args: str) -> tuple[int, dict, str]:
    """`smc-offboard fly` as a user runs it, on a short hover; (exit code, report, stderr)."""
    config = tmp_path / "short.yaml"
    config.write_text(SHORT)
    report = tmp_path / "report.json"
    run = subprocess.run(
        [
            *(sys.executable, "-m", "smc_offboard.cli", "fly", "--connect", url),
            *("--config", str(config), "--json", str(report), *args),
        ],
        capture_output=True,
        text=True,
        timeout=FLY_TIMEOUT_S,
        stdin=subprocess.DEVNULL,
    )
    return run.returncode, json.loads(report.read_text()) if report.exists() else {}, run.stderr


def test_fly_over_tcp_end_to_end(tmp_path: Path) -> None:
    # The mock listens as ArduPilot SITL's 5760 does; fly connects to it.
    server, thread = start_in_thread(
        MockOptions(autopilot="px4", out="tcpin:127.0.0.1:0", lockstep=True, estimator_ready_s=0.5)
    )
    try:
        code, report, err = _fly(server.links[0].client_url, tmp_path)
    finally:
        server.stop()
        thread.join(10)
    assert not thread.is_alive()
    assert code == 0, err[-2000:]
    assert report["status"] == "completed" and report["url"].startswith("tcp:127.0.0.1:")
    assert report["mission_frames"] > 400  # (5.5 s of mission at 100 Hz)
    assert server.frames >= report["mission_frames"]  # every one a lockstep frame
    assert not server.autopilot.armed and report["final_state"] == "landed, disarmed"


def test_the_mock_serves_a_serial_device_and_tcp_from_its_command_line(tmp_path: Path) -> None:
    # (`fly` on a serial device flies in test_watch.py, and signed in examples/fly_library.py.)
    key = tmp_path / "signing.key"
    key.write_bytes(KEY)
    key.chmod(0o600)
    device, stats = tmp_path / "ttyMOCK", tmp_path / "stats.json"
    mock = subprocess.Popen(
        [
            *(sys.executable, "-m", "sitl_mock", "--out", f"pty:{device}"),
            *("--serve", "tcpin:127.0.0.1:0", "--estimator-ready", "0"),
            *("--signing-key-file", str(key), "--stats", str(stats)),
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = mock.stderr.readline()  # the mock says where it is once its links are up
        assert f"pty:{device} (connect: {device})" in line, line
        tcp_url = line.split("tcpin:127.0.0.1:0 (connect: ")[1].split(")")[0]
        assert device.is_symlink() and os.path.realpath(device).startswith("/dev/pts/")
        for url in (f"{device},921600", tcp_url):
            session = Session(url, signing=Signing(KEY, require_signed=True))
            try:
                assert session.pump_until(lambda s=session: s.heartbeat is not None, 5.0), url
                assert session.link.decoder.counters["signature_ok"] >= 1
                assert not session.link.decoder.counters["unsigned_rejected"]
                # An answered command: the mock read our signed frames before the link closes.
                interval = (M.MAVLINK_MSG_ID_HEARTBEAT, 1e6)
                assert session.command_wait(M.MAV_CMD_SET_MESSAGE_INTERVAL, *interval) == 0
            finally:
                session.close()
    finally:
        mock.send_signal(signal.SIGTERM)
        try:
            mock.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            mock.kill()
            mock.communicate()
    assert mock.returncode == 0
    counters = json.loads(stats.read_text())
    assert counters["signature_ok"] >= 2  # our heartbeats, on each link
    assert not counters.get("unsigned_rejected") and not counters.get("bad_signature")
    assert not device.exists()  # the symlink goes with the mock
