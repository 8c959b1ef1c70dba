"""UDP links: `udpout:HOST:PORT` sends there and answers whoever talks back; `udpin:HOST:PORT`
(MAVSDK's `udp://`) listens and answers the last sender."""

from __future__ import annotations

import socket

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.transport import Endpoint, LinkError, LinkSetup, is_loopback

MAX_DATAGRAM = 65535


class UdpLink(Endpoint):
    """One UDP endpoint. udpout sends to HOST:PORT from 127.0.0.1 and answers whoever talks to
    it; udpin listens on HOST:PORT and answers the last sender."""

    def __init__(self, url: str, kind: str, host: str, port: int, setup: LinkSetup) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        try:
            if kind == "udpout":
                # An ephemeral source port; on loopback only, unless the peer is elsewhere.
                self.sock.bind(("127.0.0.1" if is_loopback(host) else "0.0.0.0", 0))
                self.peer: tuple[str, int] | None = (host, port)
            else:
                self.sock.bind((host, port))
                self.peer = None
        except OSError as exc:
            self.sock.close()
            raise LinkError(f"{url!r}: cannot bind: {exc.strerror}") from None
        super().__init__(url, setup)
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

    def send_burst(self, msgs: list[mavlink.MAVLink_message]) -> None:
        """One datagram per message, as PX4 and ArduPilot send them, but all packed before the
        first goes out: the datagrams leave back to back, so a receiver asleep in select()
        wakes once for the burst rather than once per message as it would with an encode
        between sends."""
        if self.peer is None or not msgs:
            return
        sendto, peer, counters = self.sock.sendto, self.peer, self.counters
        for data in [self._pack(msg) for msg in msgs]:
            try:
                sendto(data, peer)
                counters["sent"] += 1
            except OSError:
                counters["send_errors"] += 1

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
