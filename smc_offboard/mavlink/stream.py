"""Links over a byte stream that may go away and come back (a TCP connection, a serial device):
frames split anywhere are reassembled (`DatagramDecoder.feed`), what cannot be written at once
waits in a bounded buffer (whole frames dropped, counted, when it is full), and a lost stream is
reopened at most once a RECONNECT_S."""

from __future__ import annotations

import socket
import time

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.codec import DatagramDecoder
from smc_offboard.mavlink.transport import Endpoint, LinkSetup

READ_CHUNK = 65536
# Bytes a stream link holds for a peer that reads slower than we write: about a second of
# 100 Hz telemetry at 921600 baud. Beyond it, whole frames are dropped, as a radio would.
MAX_PENDING = 128 * 1024
RECONNECT_S = 1.0  # between attempts to reopen a lost TCP connection or serial device


class StreamLink(Endpoint):
    """MAVLink over a byte stream that may go away and come back (a TCP connection, a serial
    device). Subclasses open the stream (`_open`), read and write it; while it is down,
    `fileno()` is a descriptor that never becomes readable (or a listening socket), sends are
    dropped and counted, and reopening is tried at most once a RECONNECT_S."""

    max_pending = MAX_PENDING

    def __init__(self, url: str, setup: LinkSetup) -> None:
        super().__init__(url, setup)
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


class SocketStream(StreamLink):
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
