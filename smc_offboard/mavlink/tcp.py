"""TCP links: `tcp:HOST:PORT` connects, as a ground station connects to ArduPilot SITL's 5760,
and reconnects when the peer goes away; `tcpin:HOST:PORT` listens and serves one client at a
time, as SITL does."""

from __future__ import annotations

import socket
import time

from smc_offboard.mavlink.stream import SocketStream
from smc_offboard.mavlink.transport import LinkError, LinkSetup

CONNECT_TIMEOUT_S = 5.0  # the first connection of a tcp: link (SITL may still be starting)


class TcpLink(SocketStream):
    """`tcp:HOST:PORT`: a TCP client, as a ground station connects to SITL's 5760. The first
    connection is tried for up to `connect_timeout_s` (the peer may still be starting); a lost
    one is retried in the background."""

    # How long the first connection is tried for (s).
    connect_timeout_s = CONNECT_TIMEOUT_S

    def __init__(self, url: str, kind: str, host: str, port: int, setup: LinkSetup) -> None:
        super().__init__(url, setup)
        self.address = (host, port)
        self.sock: socket.socket | None = None
        deadline = time.monotonic() + self.connect_timeout_s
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
                        f"{exc.strerror or exc} (tried for {self.connect_timeout_s:g} s)"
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


class TcpServerLink(SocketStream):
    """`tcpin:HOST:PORT`: listens (127.0.0.1 unless HOST says otherwise) and serves one client
    at a time, as ArduPilot SITL's TCP ports do; the next client is accepted when it leaves."""

    def __init__(self, url: str, kind: str, host: str, port: int, setup: LinkSetup) -> None:
        listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            listener.bind((host, port))
            listener.listen(1)
        except OSError as exc:
            listener.close()
            raise LinkError(f"{url!r}: cannot listen: {exc.strerror}") from None
        listener.setblocking(False)
        super().__init__(url, setup)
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
