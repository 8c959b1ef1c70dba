"""A MAVSDK-Python mission against the bundled mock: connect over TCP, wait for the estimator,
arm, take off in offboard position control, fly a 1.5 m square, hold, land, wait for the disarm.

    python examples/mavsdk_mission.py                      # starts a PX4-flavoured mock itself
    python examples/mavsdk_mission.py --connect udpin://0.0.0.0:14540   # a real PX4 SITL

MAVSDK flies PX4's offboard protocol (setpoints before OFFBOARD, SPEC §8); the mock's PX4
flavour answers as PX4 does and flies SET_POSITION_TARGET_LOCAL_NED with its own position
controller. (The mock has no MAVLink mission protocol, so the "mission" is flown as offboard
waypoints rather than uploaded with MAVSDK's Mission plugin.) Exit 0 when every step happened.
"""

from __future__ import annotations

import argparse
import asyncio
import socket
import sys
import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore", FutureWarning)  # mavsdk 3.x announces its rename
    from mavsdk import System
    from mavsdk.offboard import PositionNedYaw
    from mavsdk.telemetry import FlightMode

# Waypoints (north, east, down) m: the start 2 m up, then a 1.5 m square back to it.
SQUARE_NED = [(0.0, 0.0, -2.0), (1.5, 0.0, -2.0), (1.5, 1.5, -2.0), (0.0, 1.5, -2.0)]
SQUARE_NED.append(SQUARE_NED[0])
REACHED_M = 0.3
TIMEOUT_S = 120.0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


async def _first(stream, predicate):
    async for item in stream:
        if predicate(item):
            return item
    raise RuntimeError("stream ended")


async def fly(connect: str) -> list[str]:
    # mavsdk_server listens for its gRPC client on a port of its own: a free one, on loopback.
    drone = System(port=_free_port())
    log: list[str] = []
    try:
        await drone.connect(system_address=connect)
        await _first(drone.core.connection_state(), lambda s: s.is_connected)
        log.append("connected")
        await _first(
            drone.telemetry.health(),
            lambda h: h.is_local_position_ok and h.is_home_position_ok and h.is_armable,
        )
        log.append("healthy")
        await drone.action.arm()
        await _first(drone.telemetry.armed(), bool)
        log.append("armed")
        # PX4 needs setpoints streaming before it accepts OFFBOARD: MAVSDK sends this one on.
        await drone.offboard.set_position_ned(PositionNedYaw(0.0, 0.0, 0.0, 0.0))
        await drone.offboard.start()
        await _first(drone.telemetry.flight_mode(), lambda m: m == FlightMode.OFFBOARD)
        log.append("offboard")
        for north, east, down in SQUARE_NED:
            await drone.offboard.set_position_ned(PositionNedYaw(north, east, down, 0.0))

            def near(pv, target=(north, east, down)) -> bool:
                p = pv.position
                error = (p.north_m - target[0], p.east_m - target[1], p.down_m - target[2])
                return sum(e * e for e in error) ** 0.5 < REACHED_M

            await _first(drone.telemetry.position_velocity_ned(), near)
            log.append(f"reached {north:g},{east:g},{down:g}")
        await drone.offboard.stop()
        await _first(drone.telemetry.flight_mode(), lambda m: m == FlightMode.HOLD)
        log.append("hold")
        await drone.action.land()
        await _first(drone.telemetry.armed(), lambda armed: not armed)
        log.append("landed and disarmed")
    finally:
        drone._stop_mavsdk_server()
    return log


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", help="a MAVSDK connection URL (default: start the mock)")
    args = parser.parse_args()
    mock = None
    if args.connect is None:
        from sitl_mock.api import start_mock

        # Four times real time: the flight's timers run on the mock's clock; MAVSDK's run on
        # the wall's and are loose enough (it resends setpoints at 20 Hz, PX4 wants > 2 Hz).
        mock = start_mock("px4", links=("tcp",), speed=4.0, estimator_ready_s=1.0)
        args.connect = mock.mavsdk  # tcpout://127.0.0.1:PORT
    try:
        for step in asyncio.run(asyncio.wait_for(fly(args.connect), TIMEOUT_S)):
            print(f"mavsdk: {step}")
        if mock is not None:
            events = [e for _, e in mock.autopilot.events if e.startswith("mode ")]
            print(f"mock: {', '.join(events)}; armed {mock.autopilot.armed}")
    finally:
        if mock is not None:
            mock.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
