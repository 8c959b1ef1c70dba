"""The one way to open a link: its URL's kind (`transport.parse_url`) picks the link class, and
every class is constructed the same way (the URL, its parsed kind, host or device and port or
baud rate, and the `LinkSetup`)."""

from __future__ import annotations

from smc_offboard.mavlink.serial import PtyLink, SerialLink
from smc_offboard.mavlink.signing import Signing
from smc_offboard.mavlink.tcp import TcpLink, TcpServerLink
from smc_offboard.mavlink.transport import LinkSetup, parse_url
from smc_offboard.mavlink.udp import UdpLink

AnyLink = UdpLink | TcpLink | TcpServerLink | SerialLink | PtyLink
LINK_CLASSES: dict[str, type[AnyLink]] = {
    "udpin": UdpLink,
    "udpout": UdpLink,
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
    kind, where, number = parse_url(url)
    return LINK_CLASSES[kind](url, kind, where, number, LinkSetup(sysid, compid, wanted, signing))
