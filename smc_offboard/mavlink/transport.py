"""UDP links as PX4 and ArduPilot tools use them: `udpout:HOST:PORT` sends there and answers
whoever talks back; `udpin:HOST:PORT` listens and answers the last sender. MAVLink 2, one
encoder (sequence numbers, source ids) and one datagram decoder per link."""

from __future__ import annotations

import socket
from collections import Counter

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.signing import Signing

MAX_DATAGRAM = 65535


class LinkError(ValueError):
    """A link URL that cannot be used."""


def _is_loopback(host: str) -> bool:
    return host == "localhost" or host.startswith("127.")


def parse_url(url: str) -> tuple[str, str, int]:
    """A link URL → (kind, host or device, port or baud).

    pymavlink forms: `udpin:HOST:PORT`, `udpout:HOST:PORT`, `tcp:HOST:PORT`, `DEVICE[,BAUD]`
    (a path such as /dev/ttyACM0); MAVSDK's `udp://HOST:PORT` (and `udpin://`) listens like
    udpin. An empty host is 127.0.0.1.
    """
    if url.startswith("/") or url.upper().startswith("COM"):
        device, _, baud_text = url.partition(",")
        baud = _number(url, baud_text or "115200", "baud rate")
        return "serial", device, baud
    kind, rest = "", url
    for prefix, name in (("udp://", "udpin"), ("udpin://", "udpin"), ("tcp://", "tcp")):
        if url.startswith(prefix):
            kind, rest = name, url[len(prefix) :]
            break
    else:
        kind, sep, rest = url.partition(":")
        if not sep or kind not in ("udpout", "udpin", "tcp"):
            raise LinkError(
                f"{url!r}: expected udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, "
                "udp://HOST:PORT or a serial device such as /dev/ttyACM0,921600"
            )
    host, sep, port_text = rest.rpartition(":")
    if not sep:
        raise LinkError(f"{url!r}: expected HOST:PORT")
    port = _number(url, port_text, "port")
    if not 0 <= port <= 65535:
        raise LinkError(f"{url!r}: port {port} is outside 0..65535")
    return kind, host or "127.0.0.1", port


def _number(url: str, text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise LinkError(f"{url!r}: {what} {text!r} is not a number") from None


class Link:
    """One UDP endpoint. udpout sends to HOST:PORT from 127.0.0.1 and answers whoever talks to
    it; udpin listens on HOST:PORT and answers the last sender."""

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None = None,
        signing: Signing | None = None,
    ) -> None:
        self.url = url
        kind, host, port = parse_url(url)
        if kind not in ("udpin", "udpout"):
            raise LinkError(f"{url!r}: a UDP link needs udpin:, udpout: or udp://")
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        if kind == "udpout":
            # An ephemeral source port; on loopback only, unless the peer is elsewhere.
            self.sock.bind(("127.0.0.1" if _is_loopback(host) else "0.0.0.0", 0))
            self.peer: tuple[str, int] | None = (host, port)
        else:
            self.sock.bind((host, port))
            self.peer = None
        self.encoder = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.decoder = DatagramDecoder(wanted, signing)
        self.signing = signing
        if signing is not None:
            signing.setup(self.encoder)
        self.counters: Counter[str] = Counter()

    def fileno(self) -> int:
        """For select()."""
        return self.sock.fileno()

    @property
    def local_address(self) -> tuple[str, int]:
        """The bound address (useful with port 0)."""
        return self.sock.getsockname()

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Encode and send one message to the peer (dropped while there is none)."""
        if self.peer is None:
            return
        if self.signing is not None:
            self.signing.before_send(self.encoder)
        try:
            self.sock.sendto(msg.pack(self.encoder), self.peer)
            self.counters["sent"] += 1
        except OSError:
            # Nobody listening yet (ICMP port unreachable) or buffer full: datagrams may drop.
            self.counters["send_errors"] += 1

    def receive(self) -> list[mavlink.MAVLink_message]:
        """All complete, valid messages waiting on the socket; bad bytes are counted, dropped."""
        out: list[mavlink.MAVLink_message] = []
        while True:
            try:
                data, addr = self.sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                return out
            except OSError:
                self.counters["receive_errors"] += 1
                return out
            msgs = self.decoder.decode(data)
            if msgs:
                self.peer = addr
                out.extend(msgs)

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()


class MavutilLink:
    """TCP and serial links through pymavlink's mavutil, on `Link`'s interface."""

    def __init__(self, url: str, sysid: int, compid: int, signing: Signing | None = None) -> None:
        from pymavlink import mavutil

        kind, host, port = parse_url(url)
        self.url = url
        target = f"tcp:{host}:{port}" if kind == "tcp" else host
        try:
            self.conn = mavutil.mavlink_connection(
                target,
                baud=port if kind == "serial" else 115200,
                source_system=sysid,
                source_component=compid,
                dialect="ardupilotmega",
                autoreconnect=kind == "tcp",
            )
        except Exception as exc:  # mavutil raises bare exceptions for unreachable endpoints
            raise LinkError(f"{url!r}: cannot open: {exc}") from None
        self.conn.mav.robust_parsing = True
        self.counters: Counter[str] = Counter()
        self.decoder = DatagramDecoder(signing=signing)
        self.signing = signing
        if signing is not None:
            signing.setup(self.conn.mav)

    def fileno(self) -> int:
        """For select()."""
        return self.conn.fd

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Encode and send one message."""
        if self.signing is not None:
            self.signing.before_send(self.conn.mav)
        try:
            self.conn.mav.send(msg)
            self.counters["sent"] += 1
        except OSError:
            self.counters["send_errors"] += 1

    def receive(self) -> list[mavlink.MAVLink_message]:
        """The messages available now; bad bytes are counted, dropped."""
        out = []
        while True:
            msg = self.conn.recv_msg()
            if msg is None:
                return out
            if msg.get_type() == "BAD_DATA":
                self.decoder.counters["bad_frames"] += 1
            elif self.signing is None or self.decoder.verified(msg):
                out.append(msg)

    def close(self) -> None:
        """Close the connection."""
        self.conn.close()
