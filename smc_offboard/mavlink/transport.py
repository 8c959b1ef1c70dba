"""MAVLink links of every kind PX4 and ArduPilot tools use, all on one interface (`fileno`,
`send`, `receive`, `close`, `counters`, `decoder`), MAVLink 2, one encoder (sequence numbers,
source ids) and one decoder per link, and our own signing checks (`signing.Signing`) on every
kind:

- UDP (`Link`): `udpout:HOST:PORT` sends there and answers whoever talks back;
  `udpin:HOST:PORT` listens and answers the last sender.
- TCP (`TcpLink`, `TcpServerLink`): `tcp:HOST:PORT` connects, as a ground station connects to
  ArduPilot SITL's 5760, and reconnects when the peer goes away; `tcpin:HOST:PORT` listens and
  serves one client at a time, as SITL does.
- Serial (`SerialLink`, `PtyLink`): `DEVICE[,BAUD]` (`/dev/ttyACM0,921600`) opens a tty raw at
  that baud rate and reopens it when it goes away (a USB adapter replugged); `pty[:PATH]` makes
  a pseudo-terminal pair and serves its master end, the slave end being the device a client
  opens (PATH, if given, is a symlink to it).

A byte stream carries frames split anywhere, so stream links decode with `DatagramDecoder.feed`,
which keeps a partial frame for the next read; what they cannot write at once waits in a bounded
buffer, and whole frames are dropped (counted) when it is full, never parts of frames.
"""

from __future__ import annotations

import contextlib
import errno
import os
import socket
import sys
import time
from collections import Counter
from pathlib import Path

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.signing import Signing

MAX_DATAGRAM = 65535
READ_CHUNK = 65536
# Bytes a stream link holds for a peer that reads slower than we write: about a second of
# 100 Hz telemetry at 921600 baud. Beyond it, whole frames are dropped, as a radio would.
MAX_PENDING = 128 * 1024
RECONNECT_S = 1.0  # between attempts to reopen a lost TCP connection or serial device
CONNECT_TIMEOUT_S = 5.0  # the first connection of a tcp: link (SITL may still be starting)
DEFAULT_BAUD = 115200


class LinkError(ValueError):
    """A link URL that cannot be used."""


def _is_loopback(host: str) -> bool:
    return host == "localhost" or host.startswith("127.")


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


class _Endpoint:
    """What every link has: the encoder (our ids, sequence numbers, signing), the decoder (with
    the signing checks) and the counters."""

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None,
        signing: Signing | None,
    ) -> None:
        self.url = url
        self.encoder = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self.decoder = DatagramDecoder(wanted, signing)
        self.signing = signing
        if signing is not None:
            signing.setup(self.encoder)
        self.counters: Counter[str] = Counter()

    def _pack(self, msg: mavlink.MAVLink_message) -> bytes:
        encoder = self.encoder
        if self.signing is not None:
            self.signing.before_send(encoder)
        data = msg.pack(encoder)
        # pack() stamps the sequence number and leaves counting it to send(), which we do not
        # use: count here, so a receiver can tell lost frames from the gaps (MAVLink's seq).
        encoder.seq = (encoder.seq + 1) % 256
        return data


class Link(_Endpoint):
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
        kind, host, port = parse_url(url)
        if kind not in ("udpin", "udpout"):
            raise LinkError(f"{url!r}: a UDP link needs udpin:, udpout: or udp://")
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        try:
            if kind == "udpout":
                # An ephemeral source port; on loopback only, unless the peer is elsewhere.
                self.sock.bind(("127.0.0.1" if _is_loopback(host) else "0.0.0.0", 0))
                self.peer: tuple[str, int] | None = (host, port)
            else:
                self.sock.bind((host, port))
                self.peer = None
        except OSError as exc:
            self.sock.close()
            raise LinkError(f"{url!r}: cannot bind: {exc.strerror}") from None
        super().__init__(url, sysid, compid, wanted, signing)
        self.generation = 0

    def fileno(self) -> int:
        """For select()."""
        return self.sock.fileno()

    @property
    def local_address(self) -> tuple[str, int]:
        """The bound address (useful with port 0)."""
        return self.sock.getsockname()

    @property
    def client_url(self) -> str:
        """Where a client reaches this link: udpout to a udpin link's address; a udpout link is
        reached by listening where it sends."""
        if self.url.startswith(("udpout", "udpout://")) and self.peer is not None:
            return f"udpin:{self.peer[0]}:{self.peer[1]}"
        host, port = self.local_address
        return f"udpout:{'127.0.0.1' if host == '0.0.0.0' else host}:{port}"

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Encode and send one message to the peer (dropped while there is none)."""
        if self.peer is None:
            return
        try:
            self.sock.sendto(self._pack(msg), self.peer)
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


class StreamLink(_Endpoint):
    """MAVLink over a byte stream that may go away and come back (a TCP connection, a serial
    device). Subclasses open the stream (`_open`), read and write it; while it is down,
    `fileno()` is a descriptor that never becomes readable (or a listening socket), sends are
    dropped and counted, and reopening is tried at most once a RECONNECT_S."""

    max_pending = MAX_PENDING

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None,
        signing: Signing | None,
    ) -> None:
        super().__init__(url, sysid, compid, wanted, signing)
        self._pending = bytearray()
        self._next_attempt = 0.0
        self._connected = False
        self._closed = False
        # A socket pair nobody writes to: select() on it sleeps while the stream is down.
        self._idle_r, self._idle_w = socket.socketpair()
        # Bumped at each (re)connection, so a selector can tell a new descriptor from an old
        # one that happens to get the same number.
        self.generation = 0

    # --- what subclasses provide -----------------------------------------------------------

    def _open(self) -> None:
        """Open the stream (raise OSError when it cannot be opened now)."""
        raise NotImplementedError

    def _stream_fd(self) -> int:
        raise NotImplementedError

    def _read(self) -> bytes:
        raise NotImplementedError

    def _write(self, data: memoryview) -> int:
        raise NotImplementedError

    def _shut(self) -> None:
        """Close the stream (not the link)."""
        raise NotImplementedError

    def _waiting_fd(self) -> int:
        """What select() watches while the stream is down."""
        return self._idle_r.fileno()

    # --- the link ------------------------------------------------------------------------------

    @property
    def connected(self) -> bool:
        """The stream is up."""
        return self._connected

    @property
    def client_url(self) -> str:
        """How the far end is reached (this link's own URL, unless a subclass knows better)."""
        return self.url

    def fileno(self) -> int:
        """For select(): the stream while it is up."""
        return self._stream_fd() if self._connected else self._waiting_fd()

    def _up(self) -> None:
        self._connected = True
        self.counters["connections"] += 1
        self.generation += 1
        self._pending.clear()
        if self.generation > 1:
            # Parsing starts afresh: a frame cut off with the old stream is not spliced to the
            # new one. (Counters and signing streams carry over.)
            old = self.decoder
            self.decoder = DatagramDecoder(old.wanted, old.signing)
            self.decoder.counters = old.counters

    def _down(self, why: str) -> None:
        if self._connected:
            self.counters[why] += 1
            self._shut()
        self._connected = False
        self._pending.clear()
        self._next_attempt = time.monotonic() + RECONNECT_S

    def _reopen(self) -> bool:
        """Try to bring the stream back, at most once a RECONNECT_S; True if it is up."""
        if self._connected:
            return True
        if self._closed or time.monotonic() < self._next_attempt:
            return False
        try:
            self._open()
        except (OSError, ValueError):  # (ValueError: a LinkError, the device is another now)
            self._next_attempt = time.monotonic() + RECONNECT_S
            return False
        self._up()
        return True

    def send(self, msg: mavlink.MAVLink_message) -> None:
        """Encode and send one message; dropped (counted) while the stream is down or its
        buffer is full."""
        data = self._pack(msg)
        if not self._reopen():
            self.counters["send_dropped"] += 1
            return
        if len(self._pending) + len(data) > self.max_pending:
            self.counters["send_overflow"] += 1
            return
        self._pending += data
        self.counters["sent"] += 1
        self._flush()

    def _flush(self) -> None:
        pending = self._pending
        while pending:
            # (The view is released before the buffer is resized, whatever happens.)
            with memoryview(pending) as view:
                try:
                    written = self._write(view)
                except (BlockingIOError, InterruptedError):
                    return
                except OSError:
                    written = -1
            if written < 0:
                self._down("write_errors")
                return
            del pending[:written]

    def receive(self) -> list[mavlink.MAVLink_message]:
        """The messages completed by what has arrived; bad bytes are counted, dropped."""
        if not self._reopen():
            return []
        out: list[mavlink.MAVLink_message] = []
        while True:
            try:
                data = self._read()
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self._down("read_errors")
                break
            if not data:
                self._down("disconnects")
                break
            self.counters["bytes_received"] += len(data)
            out.extend(self.decoder.feed(data))
        if self._pending and self._connected:
            self._flush()
        return out

    def close(self) -> None:
        """Close the stream and the link for good."""
        self._closed = True
        if self._connected:
            self._shut()
        self._connected = False
        self._idle_r.close()
        self._idle_w.close()


class _SocketStream(StreamLink):
    """A stream link over a connected socket (`sock`, None while down)."""

    def _stream_fd(self) -> int:
        return self.sock.fileno()

    def _read(self) -> bytes:
        return self.sock.recv(READ_CHUNK)

    def _write(self, data: memoryview) -> int:
        return self.sock.send(data)

    def _shut(self) -> None:
        if self.sock is not None:
            self.sock.close()
            self.sock = None


class TcpLink(_SocketStream):
    """`tcp:HOST:PORT`: a TCP client, as a ground station connects to SITL's 5760. The first
    connection is tried for up to `connect_timeout_s` (the peer may still be starting); a lost
    one is retried in the background."""

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None = None,
        signing: Signing | None = None,
        connect_timeout_s: float = CONNECT_TIMEOUT_S,
    ) -> None:
        kind, host, port = parse_url(url)
        if kind != "tcp":
            raise LinkError(f"{url!r}: a TCP client link needs tcp:HOST:PORT")
        super().__init__(url, sysid, compid, wanted, signing)
        self.address = (host, port)
        self.sock: socket.socket | None = None
        deadline = time.monotonic() + connect_timeout_s
        while True:
            try:
                self._open(timeout_s=0.5)
                break
            except socket.gaierror as exc:
                self.close()
                raise LinkError(f"{url!r}: unknown host {host!r}: {exc.strerror}") from None
            except OSError as exc:
                if time.monotonic() >= deadline:
                    self.close()
                    raise LinkError(
                        f"{url!r}: cannot connect to {host}:{port}: "
                        f"{exc.strerror or exc} (tried for {connect_timeout_s:g} s)"
                    ) from None
                time.sleep(0.2)
        self._up()

    def _open(self, timeout_s: float = 0.2) -> None:
        # (Reconnecting: a short timeout, as the caller's loop waits meanwhile.)
        sock = socket.create_connection(self.address, timeout=timeout_s)
        sock.setblocking(False)
        # Frames go out as they are written: Nagle's delay would hold a setpoint for the
        # peer's delayed ACK (tens of ms), and a lockstepped frame for as long.
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock = sock


class TcpServerLink(_SocketStream):
    """`tcpin:HOST:PORT`: listens (127.0.0.1 unless HOST says otherwise) and serves one client
    at a time, as ArduPilot SITL's TCP ports do; the next client is accepted when it leaves."""

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None = None,
        signing: Signing | None = None,
    ) -> None:
        kind, host, port = parse_url(url)
        if kind != "tcpin":
            raise LinkError(f"{url!r}: a TCP server link needs tcpin:HOST:PORT")
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            listener.bind((host, port))
            listener.listen(1)
        except OSError as exc:
            listener.close()
            raise LinkError(f"{url!r}: cannot listen: {exc.strerror}") from None
        listener.setblocking(False)
        super().__init__(url, sysid, compid, wanted, signing)
        self.listener = listener
        self.sock: socket.socket | None = None
        self.peer: tuple[str, int] | None = None

    @property
    def local_address(self) -> tuple[str, int]:
        """The listening address (useful with port 0)."""
        return self.listener.getsockname()

    @property
    def client_url(self) -> str:
        """Where a client connects."""
        host, port = self.local_address
        return f"tcp:{host}:{port}"

    def _waiting_fd(self) -> int:
        return self.listener.fileno()

    def _reopen(self) -> bool:
        # A waiting client is accepted as soon as it is there (no RECONNECT_S pause).
        if not self._connected and not self._closed:
            self._next_attempt = 0.0
        return super()._reopen()

    def _open(self) -> None:
        sock, self.peer = self.listener.accept()
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.sock = sock

    def _shut(self) -> None:
        super()._shut()
        self.peer = None

    def close(self) -> None:
        """Close the connection and stop listening."""
        super().close()
        self.listener.close()


def _termios():
    if sys.platform == "win32":
        raise LinkError("serial links need a POSIX system (termios)")
    import termios
    import tty

    return termios, tty


def _make_raw(fd: int, baud: int | None, url: str) -> None:
    """8N1, raw (no echo, no line editing, no CR/LF translation, no XON/XOFF or RTS/CTS flow
    control), at `baud` if given: what a MAVLink serial link needs."""
    termios, tty = _termios()
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    attrs[2] |= termios.CLOCAL | termios.CREAD
    attrs[2] &= ~getattr(termios, "CRTSCTS", 0)
    if baud is not None:
        speed = getattr(termios, f"B{baud}", None)
        if speed is None:
            raise LinkError(f"{url!r}: baud rate {baud} is not one this system's termios knows")
        attrs[4] = attrs[5] = speed
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


class SerialLink(StreamLink):
    """`DEVICE[,BAUD]`: a serial device (a flight controller's USB or UART port, or the slave
    end of a pseudo-terminal), raw at BAUD (default 115200; a pty ignores it). Reopened when it
    goes away."""

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None = None,
        signing: Signing | None = None,
    ) -> None:
        kind, device, baud = parse_url(url)
        if kind != "serial":
            raise LinkError(f"{url!r}: a serial link needs a device such as /dev/ttyACM0,921600")
        _termios()
        super().__init__(url, sysid, compid, wanted, signing)
        self.device, self.baud = device, baud
        self.fd: int | None = None
        try:
            self._open()
        except OSError as exc:
            self.close()
            raise LinkError(f"{url!r}: cannot open {device}: {exc.strerror}") from None
        except LinkError:
            self.close()
            raise
        self._up()

    def _open(self) -> None:
        termios, _ = _termios()
        fd = os.open(self.device, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        try:
            if not os.isatty(fd):
                raise LinkError(f"{self.url!r}: {self.device} is not a terminal device")
            _make_raw(fd, self.baud, self.url)
            # Whatever waited in the input queue is from before us: a stale burst.
            termios.tcflush(fd, termios.TCIFLUSH)
        except BaseException:
            os.close(fd)
            raise
        self.fd = fd

    def _stream_fd(self) -> int:
        return self.fd

    def _read(self) -> bytes:
        return os.read(self.fd, READ_CHUNK)

    def _write(self, data: memoryview) -> int:
        return os.write(self.fd, data)

    def _shut(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


class PtyLink(StreamLink):
    """`pty[:PATH]`: a pseudo-terminal pair whose master end this link serves; a client opens
    the slave end (`device`, or the symlink PATH) as it would a flight controller's serial
    port. The slave end is held open here too, so the link lives on while clients come and
    go."""

    # Nobody may be reading the slave end: a UART with no listener loses what it sends, and
    # a client that opens the device later must not get seconds of stale frames.
    max_pending = 4096

    def __init__(
        self,
        url: str,
        sysid: int,
        compid: int,
        wanted: frozenset[int] | None = None,
        signing: Signing | None = None,
    ) -> None:
        kind, path, _ = parse_url(url)
        if kind != "pty":
            raise LinkError(f"{url!r}: a pseudo-terminal link is pty or pty:PATH")
        _termios()
        self.master, self._slave = os.openpty()
        try:
            # Raw on the slave side: no echo of what we write back to us, no line discipline.
            _make_raw(self._slave, None, url)
            os.set_blocking(self.master, False)
            self.device = os.ttyname(self._slave)
            self.link_path: Path | None = None
            if path:
                self.link_path = Path(path)
                if self.link_path.is_symlink():
                    self.link_path.unlink()
                self.link_path.symlink_to(self.device)
        except OSError as exc:
            os.close(self.master)
            os.close(self._slave)
            raise LinkError(f"{url!r}: cannot make the pseudo-terminal: {exc.strerror}") from None
        super().__init__(url, sysid, compid, wanted, signing)
        self._up()

    @property
    def client_url(self) -> str:
        """The device a client opens (PATH when given)."""
        return str(self.link_path or self.device)

    def _open(self) -> None:
        raise OSError(errno.EIO, "the pseudo-terminal is gone")

    def _stream_fd(self) -> int:
        return self.master

    def _read(self) -> bytes:
        try:
            return os.read(self.master, READ_CHUNK)
        except OSError as exc:
            if exc.errno == errno.EIO:
                # (No slave open: with ours held, not expected; nothing to read.)
                raise BlockingIOError from None
            raise

    def _write(self, data: memoryview) -> int:
        return os.write(self.master, data)

    def _shut(self) -> None:
        pass

    def close(self) -> None:
        """Close both ends and remove the symlink."""
        super().close()
        for fd in (self.master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        if self.link_path is not None:
            with contextlib.suppress(OSError):
                if self.link_path.is_symlink():
                    self.link_path.unlink()


AnyLink = Link | TcpLink | TcpServerLink | SerialLink | PtyLink
_KINDS = {
    "udpin": Link,
    "udpout": Link,
    "tcp": TcpLink,
    "tcpin": TcpServerLink,
    "serial": SerialLink,
    "pty": PtyLink,
}


def open_link(
    url: str,
    sysid: int,
    compid: int,
    wanted: frozenset[int] | None = None,
    signing: Signing | None = None,
) -> AnyLink:
    """The link a URL names (`parse_url`), with our ids and, if given, signing. `wanted` lets a
    UDP link skip other messages from their header alone."""
    kind, _, _ = parse_url(url)
    return _KINDS[kind](url, sysid, compid, wanted, signing)
