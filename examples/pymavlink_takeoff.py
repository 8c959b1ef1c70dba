"""A pymavlink script against the bundled mock, ArduCopter-flavoured, over TCP as ArduPilot
SITL's port 5760 is used: ask for streams, GUIDED, arm, take off to 3 m, LAND, wait for the
disarm, printing the vehicle's STATUSTEXTs on the way.

    python examples/pymavlink_takeoff.py                           # starts the mock itself
    python examples/pymavlink_takeoff.py --connect tcp:127.0.0.1:5760   # a real ArduCopter SITL

Exit 0 when it landed and disarmed.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("MAVLINK20", "1")  # before pymavlink is imported: MAVLink 2 framing
from pymavlink import mavutil

TIMEOUT_S = 60.0
TAKEOFF_M = 3.0


def wait(conn, kind: str, predicate, what: str):
    """The first `kind` message for which `predicate` holds, printing STATUSTEXTs meanwhile."""
    deadline = time.monotonic() + TIMEOUT_S
    while time.monotonic() < deadline:
        msg = conn.recv_match(type=[kind, "STATUSTEXT"], blocking=True, timeout=0.5)
        if msg is None:
            continue
        if msg.get_type() == "STATUSTEXT":
            print(f"vehicle: {msg.text}")
        elif predicate(msg):
            return msg
    raise TimeoutError(f"no {what} within {TIMEOUT_S:g} s")


def command(conn, command_id: int, *params: float) -> None:
    """COMMAND_LONG with its unused params 0 (ArduPilot refuses a non-zero reserved param3 of
    SET_MESSAGE_INTERVAL, and its SITL dies of a NaN), and its ACK checked."""
    full = [*params, *[0.0] * (7 - len(params))]
    conn.mav.command_long_send(conn.target_system, conn.target_component, command_id, 0, *full)
    ack = wait(conn, "COMMAND_ACK", lambda m: m.command == command_id, f"ACK of {command_id}")
    if ack.result != mavutil.mavlink.MAV_RESULT_ACCEPTED:
        raise RuntimeError(f"command {command_id} refused with result {ack.result}")


def fly(url: str) -> None:
    conn = mavutil.mavlink_connection(url, source_system=255, source_component=190)
    try:
        heartbeat = conn.wait_heartbeat(timeout=TIMEOUT_S)
        if heartbeat is None:
            raise TimeoutError(f"no heartbeat on {url}")
        print(f"connected: system {conn.target_system}, mode {conn.flightmode}")
        # ArduPilot streams little until asked: position at 10 Hz, health at 2 Hz.
        m = mavutil.mavlink
        command(conn, m.MAV_CMD_SET_MESSAGE_INTERVAL, m.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 1e5)
        command(conn, m.MAV_CMD_SET_MESSAGE_INTERVAL, m.MAVLINK_MSG_ID_SYS_STATUS, 5e5)
        wait(
            conn,
            "SYS_STATUS",
            lambda s: s.onboard_control_sensors_health & m.MAV_SYS_STATUS_PREARM_CHECK,
            "pre-arm checks passing",
        )
        conn.set_mode("GUIDED")
        wait(conn, "HEARTBEAT", lambda h: mavutil.mode_string_v10(h) == "GUIDED", "GUIDED")
        command(conn, m.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        print("armed")
        command(conn, m.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, TAKEOFF_M)
        top = wait(
            conn,
            "GLOBAL_POSITION_INT",
            lambda p: p.relative_alt > (TAKEOFF_M - 0.2) * 1000,
            "the takeoff altitude",
        )
        print(f"at {top.relative_alt / 1000:.2f} m")
        conn.set_mode("LAND")
        wait(
            conn,
            "HEARTBEAT",
            lambda h: not h.base_mode & m.MAV_MODE_FLAG_SAFETY_ARMED,
            "the disarm after landing",
        )
        print("landed and disarmed")
    finally:
        conn.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", help="a pymavlink URL (default: start the mock)")
    args = parser.parse_args()
    mock = None
    if args.connect is None:
        from sitl_mock.api import start_mock

        mock = start_mock("ardupilot", links=("tcp",), speed=4.0, estimator_ready_s=1.0)
        args.connect = mock.tcp  # tcp:127.0.0.1:PORT
    try:
        fly(args.connect)
    finally:
        if mock is not None:
            mock.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
