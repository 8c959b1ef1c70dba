"""Helpers for tests that talk MAVLink to the mock: build messages as a client would send them."""

from __future__ import annotations

import math
import socket

from pymavlink.dialects.v20 import ardupilotmega as mavlink

NAN = math.nan
M = mavlink


class Client:
    """Encodes messages as a GCS (sysid 255) would and decodes them again, so they carry a
    header like messages off the wire."""

    def __init__(self, sysid: int = 255, compid: int = 190) -> None:
        self._enc = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self._dec = mavlink.MAVLink(None)

    def wire(self, msg: mavlink.MAVLink_message) -> mavlink.MAVLink_message:
        """`msg` as the autopilot receives it."""
        (decoded,) = self._dec.parse_buffer(msg.pack(self._enc))
        return decoded

    def command(self, command: int, *params: float, target=(1, 1)) -> mavlink.MAVLink_message:
        """COMMAND_LONG with up to seven params (the rest 0, MAVLink's reserved value)."""
        full = [*params, *([0.0] * (7 - len(params)))]
        return self.wire(M.MAVLink_command_long_message(*target, command, 0, *full))

    def attitude_target(
        self,
        q=(1.0, 0.0, 0.0, 0.0),
        thrust: float = 0.5,
        type_mask: int = 7,
        target=(1, 1),
        time_boot_ms: int = 0,
    ) -> mavlink.MAVLink_message:
        """SET_ATTITUDE_TARGET, body rates ignored by default."""
        return self.wire(
            M.MAVLink_set_attitude_target_message(
                time_boot_ms, *target, type_mask, list(q), 0.0, 0.0, 0.0, thrust
            )
        )


def free_udp_port() -> int:
    """A UDP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def free_tcp_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]
