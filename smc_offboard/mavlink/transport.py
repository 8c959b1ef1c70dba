"""What every MAVLink link shares: the URL that names it (`parse_url`) and the endpoint it is
(`Endpoint`: MAVLink 2, one encoder (sequence numbers, source ids) and one decoder per link,
and our own signing checks, `signing.Signing`, on every kind). `links.open_link` opens the link
a URL names; every kind has one interface (`fileno`, `send`, `receive`, `close`, `counters`,
`decoder`):

- UDP (`udp.UdpLink`): `udpout:HOST:PORT` sends there and answers whoever talks back;
  `udpin:HOST:PORT` listens and answers the last sender.
- TCP (`tcp.TcpLink`, `tcp.TcpServerLink`): `tcp:HOST:PORT` connects, as a ground station
  connects to ArduPilot SITL's 5760, and reconnects when the peer goes away; `tcpin:HOST:PORT`
  listens and serves one client at a time, as SITL does.
- Serial (`serial.SerialLink`, `serial.PtyLink`): `DEVICE[,BAUD]` (`/dev/ttyACM0,921600`) opens
  a tty raw at that baud rate and reopens it when it goes away (a USB adapter replugged);
  `pty[:PATH]` makes a pseudo-terminal pair and serves its master end, the slave end being the
  device a client opens (PATH, if given, is a symlink to it).

A byte stream carries frames split anywhere, so stream links (`stream.StreamLink`) decode with
`DatagramDecoder.feed`, which keeps a partial frame for the next read; what they cannot write at
once waits in a bounded buffer, and whole frames are dropped (counted) when it is full, never
parts of frames.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.signing import Signing

DEFAULT_BAUD = 115200


class LinkError(ValueError):
    """A link URL that cannot be used."""


def parse_url(url: str) -> tuple[str, str, int]:
    """A link URL → (kind, host or device, port or baud); kind is udpin, udpout, tcp, tcpin,
    serial or pty.

    pymavlink forms: `udpin:HOST:PORT`, `udpout:HOST:PORT`, `tcp:HOST:PORT`, `tcpin:HOST:PORT`,
    `DEVICE[,BAUD]` (a path such as /dev/ttyACM0); MAVSDK's `udp://HOST:PORT` (and `udpin://`)
    listens like udpin, `udpout://`, `tcpout://` (`tcp://`), `tcpin://` and
    `serial://DEVICE[:BAUD]`; `pty` or `pty:PATH` (a pseudo-terminal, for the mock). An empty
    host is 127.0.0.1.
    """
    if url.startswith("/") or url.upper().startswith("COM"):
        device, _, baud_text = url.partition(",")
        return "serial", device, _baud(url, baud_text)
    if url.startswith("serial://"):
        device, sep, baud_text = url[len("serial://") :].rpartition(":")
        if not sep or not baud_text.isdigit():
            device, baud_text = url[len("serial://") :], ""
        return "serial", device, _baud(url, baud_text)
    if url == "pty" or url.startswith("pty:"):
        return "pty", url[len("pty:") :], 0
    kind, rest = "", url
    for prefix, name in (
        ("udp://", "udpin"),
        ("udpin://", "udpin"),
        ("udpout://", "udpout"),
        ("tcp://", "tcp"),
        ("tcpout://", "tcp"),
        ("tcpin://", "tcpin"),
    ):
        if url.startswith(prefix):
            kind, rest = name, url[len(prefix) :]
            break
    else:
        kind, sep, rest = url.partition(":")
        kind = "tcp" if kind == "tcpout" else kind
        if not sep or kind not in ("udpout", "udpin", "tcp", "tcpin"):
            raise LinkError(
                f"{url!r}: expected udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, "
                "tcpin:HOST:PORT, udp://HOST:PORT or a serial device such as "
                "/dev/ttyACM0,921600"
            )
    host, sep, port_text = rest.rpartition(":")
    if not sep:
        raise LinkError(f"{url!r}: expected HOST:PORT")
    port = _number(url, port_text, "port")
    if not 0 <= port <= 65535:
        raise LinkError(f"{url!r}: port {port} is outside 0..65535")
    if kind == "tcp" and port == 0:
        raise LinkError(f"{url!r}: a TCP connection needs the peer's port, not 0")
    return kind, host or "127.0.0.1", port


def _number(url: str, text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise LinkError(f"{url!r}: {what} {text!r} is not a number") from None


def _baud(url: str, text: str) -> int:
    baud = _number(url, text or str(DEFAULT_BAUD), "baud rate")
    if baud <= 0:
        raise LinkError(f"{url!r}: baud rate {baud} must be positive")
    return baud


def is_loopback(host: str) -> bool:
    """Whether `host` names this machine's loopback interface."""
    return host == "localhost" or host.startswith("127.")


@dataclass(frozen=True)
class LinkSetup:
    """What a link is opened with besides its URL: our ids (the encoder's source system and
    component), the messages the decoder keeps (`wanted`, None for all: a UDP link skips the
    others from their header alone) and the signing, if any."""

    sysid: int
    compid: int
    wanted: frozenset[int] | None = None
    signing: Signing | None = None


class Endpoint:
    """What every link has: the encoder (our ids, sequence numbers, signing), the decoder (with
    the signing checks) and the counters."""

    def __init__(self, url: str, setup: LinkSetup) -> None:
        self.url = url
        signing = setup.signing
        self.encoder = mavlink.MAVLink(None, srcSystem=setup.sysid, srcComponent=setup.compid)
        self.decoder = DatagramDecoder(setup.wanted, signing)
        self.signing = signing
        if signing is not None:
            signing.setup(self.encoder)
        self.counters: Counter[str] = Counter()

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Encode and send one message (each link kind's own)."""
        raise NotImplementedError

    def send_burst(self, msgs: list[mavlink.MAVLink_message]) -> None:
        """Send `msgs` in order, as close together as the link allows (one step's telemetry)."""
        for msg in msgs:
            self.send(msg)

    def _pack(self, msg: mavlink.MAVLink_message) -> bytes:
        encoder = self.encoder
        if self.signing is not None:
            self.signing.before_send(encoder)
        data = msg.pack(encoder)
        # pack() stamps the sequence number and leaves counting it to send(), which we do not
        # use: count here, so a receiver can tell lost frames from the gaps (MAVLink's seq).
        encoder.seq = (encoder.seq + 1) % 256
        return data
