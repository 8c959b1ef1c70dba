"""MAVLink 2 signing: keys, the checks (bad signature, unsigned, replay, stale timestamp), the mock
and the client obeying only signed traffic, and a signed flight end to end."""

from __future__ import annotations

import dataclasses
import os
import socket
import time
from pathlib import Path

import pytest
from flight_helpers import HOVER, SHORT
from mavlink_helpers import NAN, M

from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.cli import main as cli_main
from smc_offboard.config import ConfigError
from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.session import Session
from smc_offboard.mavlink.signing import (
    KEY_ENV,
    TICKS_PER_S,
    Signing,
    SigningError,
    load_key,
    timestamp_now,
)
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.offboard.flight import Flight, open_session
from smc_offboard.offboard.report import ExitCode

KEY = bytes(range(32))
OTHER = bytes(range(1, 33))


def _encoder(key: bytes | None, sysid: int = 255, compid: int = 190, timestamp: int | None = None):
    mav = M.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    if key is not None:
        Signing(key).setup(mav)
        if timestamp is not None:
            mav.signing.timestamp = timestamp
    return mav


def _request(target: int = 1) -> M.MAVLink_message:
    return M.MAVLink_command_long_message(
        target, 1, M.MAV_CMD_REQUEST_MESSAGE, 0, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION, *[NAN] * 6
    )


# --- keys -----------------------------------------------------------------------------------------


def test_keys_from_files_and_the_environment(tmp_path: Path) -> None:
    raw = tmp_path / "raw.key"
    raw.write_bytes(KEY)
    raw.chmod(0o600)
    text = tmp_path / "hex.key"
    text.write_text(KEY.hex() + "\n")
    text.chmod(0o600)
    warnings: list[str] = []
    assert load_key(raw, {}, warnings.append) == KEY
    assert load_key(text, {KEY_ENV: OTHER.hex()}, warnings.append) == KEY  # the file wins
    assert load_key(None, {KEY_ENV: OTHER.hex()}, warnings.append) == OTHER
    assert load_key(None, {}, warnings.append) is None
    assert warnings == []


def test_bad_keys_and_loose_permissions(tmp_path: Path) -> None:
    short = tmp_path / "short.key"
    short.write_text("abcd\n")
    with pytest.raises(SigningError, match=r"short.key: a signing key is 32 bytes"):
        load_key(short, {})
    with pytest.raises(SigningError, match=KEY_ENV):
        load_key(None, {KEY_ENV: "not hex"})
    with pytest.raises(SigningError, match="cannot read"):
        load_key(tmp_path / "missing.key", {})
    loose = tmp_path / "loose.key"
    loose.write_bytes(KEY)
    loose.chmod(0o644)
    warnings: list[str] = []
    assert load_key(loose, {}, warnings.append) == KEY
    assert len(warnings) == 1 and "0644" in warnings[0] and "chmod 600" in warnings[0]


def test_a_signing_key_in_yaml_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "fly.yaml"
    path.write_text(f"link: {{signing_key: {KEY.hex()}}}\n")
    with pytest.raises(ConfigError, match="--signing-key-file") as err:
        load_fly_config(path, None)
    assert "link.signing_key" in str(err.value)


def test_require_signed_without_a_key_is_a_usage_error(monkeypatch, capsys) -> None:
    monkeypatch.delenv(KEY_ENV, raising=False)
    code = cli_main(["fly", "--connect", "udpin:127.0.0.1:0", "--require-signed"])
    assert code == 2 and "--require-signed needs a key" in capsys.readouterr().err


# --- the checks -----------------------------------------------------------------------------------


def _verdicts(signing: Signing, frames: list[bytes]) -> list[str]:
    decoder = DatagramDecoder(signing=signing)
    out = []
    for frame in frames:
        before = dict(decoder.counters)
        decoder.decode(frame)
        out += [
            k for k, v in decoder.counters.items() if v != before.get(k, 0) and k != "datagrams"
        ]
    return out


def test_signature_checks() -> None:
    good, other, plain = _encoder(KEY), _encoder(OTHER), _encoder(None)
    first = _request().pack(good)
    frames = [
        first,
        _request().pack(good),
        _request().pack(other),
        _request().pack(plain),
        first,  # a replay
        # A new stream (another component) whose first frame is two minutes old: a recording.
        _request().pack(_encoder(KEY, compid=191, timestamp=timestamp_now() - 120 * TICKS_PER_S)),
    ]
    assert _verdicts(Signing(KEY), frames) == [
        "signature_ok",
        "signature_ok",
        "bad_signature",
        "unsigned_rejected",
        "replayed",
        "stale_timestamp",
    ]
    lenient = Signing(KEY, require_signed=False)
    assert _verdicts(lenient, [_request().pack(plain), _request().pack(other)]) == [
        "unsigned_accepted",
        "bad_signature",
    ]


def test_a_forged_frame_does_not_lock_out_the_real_stream() -> None:
    # A frame with a far-future timestamp and a wrong signature, from the real stream's ids.
    forger = _encoder(OTHER, timestamp=timestamp_now() + 3600 * TICKS_PER_S)
    forger.signing.link_id = 0
    real = _encoder(KEY)
    verdicts = _verdicts(Signing(KEY), [_request().pack(forger), _request().pack(real)])
    assert verdicts == ["bad_signature", "signature_ok"]


# --- the mock and the client obey only signed traffic ------------------------------------------


class _Gcs:
    """A socket talking to a mock on 127.0.0.1, collecting COMMAND_ACKs."""

    def __init__(self, address) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.address = address
        self.decoder = DatagramDecoder()
        self.replies: list[M.MAVLink_message] = []

    def send(self, data: bytes, wait_s: float = 0.5) -> list[M.MAVLink_message]:
        """Send one datagram; the ACKs that come back within `wait_s`."""
        self.sock.sendto(data, self.address)
        acks = []
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            try:
                datagram, _ = self.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for msg in self.decoder.decode(datagram):
                self.replies.append(msg)
                if msg.get_type() == "COMMAND_ACK":
                    acks.append(msg)
        return acks


@pytest.fixture
def signed_mock():
    server, thread = start_in_thread(
        MockOptions(out="udpin:127.0.0.1:0", estimator_ready_s=0.0, signing_key=KEY)
    )
    gcs = _Gcs(server.links[0].local_address)
    try:
        yield server, gcs
    finally:
        gcs.sock.close()
        server.stop()
        thread.join(10)
    assert not thread.is_alive()


def test_mock_obeys_only_correctly_signed_fresh_commands(signed_mock) -> None:
    server, gcs = signed_mock
    good = _encoder(KEY)
    assert gcs.send(_request().pack(_encoder(None))) == []
    assert gcs.send(_request().pack(_encoder(OTHER))) == []
    signed = _request().pack(good)
    (ack,) = gcs.send(signed)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    assert gcs.send(signed) == []  # the same frame again: a replay
    old = _encoder(KEY, compid=42, timestamp=timestamp_now() - 120 * TICKS_PER_S)
    assert gcs.send(_request().pack(old)) == []
    counters = server.link_counters()
    assert counters["unsigned_rejected"] >= 1  # (a heartbeat may have come too)
    assert counters["bad_signature"] == 1
    assert counters["replayed"] == 1 and counters["stale_timestamp"] == 1
    assert counters["signature_ok"] == 1
    # What the mock sends is signed with the key: it verifies on our side.
    assert gcs.replies and Signing(KEY).check(gcs.replies[0]) == "signature_ok"
    assert all(m.get_msgbuf()[2] & 0x01 for m in gcs.replies)


def test_client_drops_unsigned_and_forged_telemetry() -> None:
    def heartbeats(session: Session, mav) -> None:
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            msg = M.MAVLink_heartbeat_message(2, 12, 29, 6 << 16, 4, 3)
            sock.sendto(msg.pack(mav), session.link.local_address)
        finally:
            sock.close()
        session.pump(0.5)

    for require, accepted_plain in ((True, False), (False, True)):
        session = Session("udpin:127.0.0.1:0", signing=Signing(KEY, require_signed=require))
        try:
            heartbeats(session, _encoder(OTHER, sysid=1, compid=1))
            assert session.target_system == 0
            heartbeats(session, _encoder(None, sysid=1, compid=1))
            assert (session.target_system == 1) is accepted_plain
            heartbeats(session, _encoder(KEY, sysid=1, compid=1))
            assert session.target_system == 1
            counters = session.link.decoder.counters
            assert counters["bad_signature"] == 1 and counters["signature_ok"] == 1
        finally:
            session.close()


# --- flights ------------------------------------------------------------------------------------


def _flight(client_key: bytes | None, require: bool = True):
    session = open_session(
        "udpin:127.0.0.1:0",
        SHORT,
        Signing(client_key, require_signed=require) if client_key else None,
    )
    server, thread = start_in_thread(
        MockOptions(
            out=f"udpout:127.0.0.1:{session.link.local_address[1]}",
            lockstep=True,
            estimator_ready_s=0.5,
            signing_key=KEY,
        )
    )
    try:
        fast = dataclasses.replace(
            SHORT,
            link=dataclasses.replace(SHORT.link, heartbeat_timeout_s=3.0, command_retries=1),
        )
        report = Flight(session, fast, HOVER, autopilot="px4").run()
        return report, server
    finally:
        server.stop()
        thread.join(10)
        session.close()


def test_a_signed_flight_completes() -> None:
    report, server = _flight(KEY)
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert report.counters["signature_ok"] > 500
    assert not report.counters.get("bad_signature") and not report.counters.get("unsigned_rejected")
    counters = server.link_counters()
    assert counters["signature_ok"] > 500
    assert not any(counters.get(k) for k in ("bad_signature", "unsigned_rejected", "replayed"))


def test_an_unsigned_client_cannot_command_a_signing_vehicle() -> None:
    report, server = _flight(None)
    assert report.exit_code == ExitCode.LINK_OR_PREFLIGHT, report.reason
    assert not server.autopilot.armed
    assert not any(e == "armed" for _, e in server.autopilot.events)
    counters = server.link_counters()
    assert counters["unsigned_rejected"] > 0 and counters["signature_ok"] == 0


def test_a_client_with_another_key_trusts_nothing_and_commands_nothing() -> None:
    report, server = _flight(OTHER, require=False)
    assert report.exit_code == ExitCode.LINK_OR_PREFLIGHT and "heartbeat" in report.reason
    assert report.counters["bad_signature"] > 0 and not report.counters.get("signature_ok")
    assert not server.autopilot.armed
    assert server.link_counters()["signature_ok"] == 0


def test_env_var_key_reaches_both_sides_of_the_demo(monkeypatch) -> None:
    monkeypatch.setenv(KEY_ENV, KEY.hex())
    assert os.environ[KEY_ENV] == KEY.hex()
    code = cli_main(["demo", "--mission", "hover", "--require-signed", "--json", os.devnull])
    assert code == 0
