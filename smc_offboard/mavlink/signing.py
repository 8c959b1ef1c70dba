"""MAVLink 2 message signing (the MAVLink "Message signing" spec): the key, signing what we send,
and checking what we receive.

The key is 32 bytes, from a file (32 raw bytes, or 64 hex digits) or from the environment
variable SMC_OFFBOARD_SIGNING_KEY (64 hex digits) — never from a configuration file that might be
committed. A signature is SHA-256(key ‖ frame up to the timestamp)[:6]; the 48-bit timestamp
counts 10 µs since 2015-01-01 00:00 UTC.

Incoming frames are checked here rather than by pymavlink, which records a stream's timestamp
before it verifies the signature (so one forged frame would lock a real stream out). Per the
spec: a bad signature is rejected; so is a timestamp not newer than the last one accepted from
the same (link id, system, component) stream (a replay), and a new stream's timestamp more than
a minute behind ours (an old recording). Unsigned frames are rejected when signing is required.
"""

from __future__ import annotations

import hashlib
import os
import stat
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from pymavlink.dialects.v20 import ardupilotmega as mavlink

KEY_ENV = "SMC_OFFBOARD_SIGNING_KEY"
KEY_BYTES = 32
EPOCH_2015 = 1_420_070_400
TICKS_PER_S = 100_000
NEW_STREAM_WINDOW = 60 * TICKS_PER_S
SIGNED = 0x01  # incompat flag: a signature block follows the checksum
SIGNATURE_LEN = 13  # link id, 6-byte timestamp, 6-byte signature


class SigningError(ValueError):
    """A key that cannot be used."""


def timestamp_now(clock: Callable[[], float] = time.time) -> int:
    """The signing timestamp of now: 10 µs units since 2015-01-01 UTC."""
    return int((clock() - EPOCH_2015) * TICKS_PER_S)


def parse_key(data: bytes, where: str) -> bytes:
    """32 raw bytes, or 64 hex digits (surrounding whitespace ignored)."""
    if len(data) == KEY_BYTES:
        return bytes(data)
    text = data.strip()
    try:
        key = bytes.fromhex(text.decode("ascii"))
    except (UnicodeDecodeError, ValueError):
        key = b""
    if len(key) != KEY_BYTES:
        raise SigningError(
            f"{where}: a signing key is 32 bytes: 32 raw bytes or 64 hex digits "
            f"(got {len(data)} bytes)"
        )
    return key


def load_key(
    path: str | os.PathLike[str] | None,
    environ: dict[str, str] | os._Environ[str] = os.environ,
    warn: Callable[[str], None] = lambda text: print(text, file=sys.stderr),
) -> bytes | None:
    """The key from `path` if given, else from $SMC_OFFBOARD_SIGNING_KEY, else None. A key file
    that others can read is used, with a warning."""
    if path is not None:
        path = Path(path)
        try:
            mode = path.stat().st_mode
            data = path.read_bytes()
        except OSError as exc:
            raise SigningError(f"{path}: cannot read the signing key: {exc.strerror}") from None
        if mode & (stat.S_IRWXG | stat.S_IRWXO):
            warn(
                f"warning: signing key file {path} is accessible by others "
                f"(mode {stat.S_IMODE(mode):04o}); chmod 600 it"
            )
        return parse_key(data, str(path))
    text = environ.get(KEY_ENV)
    if text:
        return parse_key(text.encode(), f"${KEY_ENV}")
    return None


ACCEPTED = frozenset({"signature_ok", "unsigned_accepted"})


@dataclass
class Signing:
    """Our key and policy on one link, with the streams seen on it."""

    key: bytes
    require_signed: bool = True
    link_id: int = 0
    clock: Callable[[], float] = time.time
    _streams: dict[tuple[int, int, int], int] = field(default_factory=dict)
    _latest: int = 0

    def __post_init__(self) -> None:
        if len(self.key) != KEY_BYTES:
            raise SigningError("a signing key is 32 bytes")

    def setup(self, encoder: mavlink.MAVLink) -> None:
        """Make `encoder` sign everything it packs."""
        encoder.signing.secret_key = self.key
        encoder.signing.link_id = self.link_id
        encoder.signing.sign_outgoing = True
        encoder.signing.timestamp = max(timestamp_now(self.clock), self._latest)

    def before_send(self, encoder: mavlink.MAVLink) -> None:
        """Keep the outgoing timestamp at least at the wall clock (it also counts up by one per
        frame, so it never repeats)."""
        now = timestamp_now(self.clock)
        if encoder.signing.timestamp < now:
            encoder.signing.timestamp = now

    def check(self, msg: mavlink.MAVLink_message) -> str:
        """The verdict on a decoded message, as a counter name; accepted if in ACCEPTED."""
        frame = msg.get_msgbuf()
        if not (frame[0] == 0xFD and frame[2] & SIGNED and len(frame) > SIGNATURE_LEN):
            return "unsigned_rejected" if self.require_signed else "unsigned_accepted"
        digest = hashlib.sha256(self.key + bytes(frame[:-6])).digest()[:6]
        if digest != frame[-6:]:
            return "bad_signature"
        stamp = int.from_bytes(frame[-12:-6], "little")
        stream = (frame[-SIGNATURE_LEN], msg.get_srcSystem(), msg.get_srcComponent())
        last = self._streams.get(stream)
        if last is not None:
            if stamp <= last:
                return "replayed"
        elif stamp + NEW_STREAM_WINDOW < max(timestamp_now(self.clock), self._latest):
            return "stale_timestamp"
        self._streams[stream] = stamp
        self._latest = max(self._latest, stamp)
        return "signature_ok"
