"""Driving the mock's flight stack directly (no sockets, simulated clock): a client's
messages in, the stack stepped, its replies and streams out."""

from __future__ import annotations

from mavlink_helpers import Client, M
from pymavlink import mavutil

from sitl_mock.autopilot import Autopilot
from sitl_mock.flavours import PX4
from sitl_mock.telemetry import heartbeat as build_heartbeat
from smc_offboard.sim.scenario import Scenario

CLIENT = Client()


def make(flavour=PX4, ready_s: float = 0.2, scenario: Scenario | None = None) -> Autopilot:
    return Autopilot(flavour, scenario or Scenario(), estimator_ready_s=ready_s)


def run(ap: Autopilot, seconds: float, setpoint=None, rate_hz: float = 50.0) -> list:
    """Step `seconds` of simulated time; with `setpoint` (a message factory), stream it."""
    out = []
    steps = round(seconds / ap.vehicle.plant.dt_s)
    every = max(round(1.0 / (rate_hz * ap.vehicle.plant.dt_s)), 1)
    for k in range(steps):
        if setpoint is not None and k % every == 0:
            ap.handle(setpoint())
        ap.step()
        out.extend(ap.due())
    return out


def ack(ap: Autopilot, msg) -> int:
    replies = ap.handle(msg)
    acks = [r for r in replies if r.get_type() == "COMMAND_ACK"]
    assert len(acks) == 1, replies
    assert acks[0].command == msg.command
    return acks[0].result


def arm(ap: Autopilot) -> int:
    return ack(ap, CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1))


def heartbeat(ap: Autopilot):
    return build_heartbeat(ap)


def mode_name(ap: Autopilot) -> str:
    return mavutil.mode_string_v10(heartbeat(ap))


def set_mode_px4(ap: Autopilot, main: int, sub: int = 0) -> int:
    return ack(ap, CLIENT.command(M.MAV_CMD_DO_SET_MODE, 1, main, sub))


def set_mode_ap(ap: Autopilot, number: int) -> int:
    return ack(ap, CLIENT.command(M.MAV_CMD_DO_SET_MODE, 1, number))


HOVER_SETPOINT = lambda: CLIENT.attitude_target(thrust=0.5)  # noqa: E731
