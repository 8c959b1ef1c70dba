"""The command protocol: COMMAND_LONG and COMMAND_INT in, one COMMAND_ACK out (then whatever
the command sends), the flavour's checks of the params before any handler runs.

The handlers live with the microservice they act on (`modes`, `streams`); each takes the seven
params and returns the MAV_RESULT and the messages to send after the ack.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.stack import Stack

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
TEMPORARILY_REJECTED = M.MAV_RESULT_TEMPORARILY_REJECTED
DENIED = M.MAV_RESULT_DENIED
UNSUPPORTED = M.MAV_RESULT_UNSUPPORTED
FAILED = M.MAV_RESULT_FAILED

CommandResult = tuple[int, list]
CommandHandler = Callable[[list[float]], CommandResult]


class FloatingPointTrap(Exception):  # noqa: N818 - named for what SITL reports
    """A NaN reached a conversion or comparison that a SITL build traps: ArduPilot SITL prints
    "ERROR: Floating point exception - aborting" and the process dies."""


def whole(value: float) -> int:
    """A command parameter as an integer; NaN (unused, as clients send it) and ±inf are −1."""
    return round(value) if math.isfinite(value) else -1


class CommandServer:
    """Answers COMMAND_LONG and COMMAND_INT with the handler of their command id."""

    def __init__(
        self, stack: Stack, fpe_trap: bool, handlers: Mapping[int, CommandHandler]
    ) -> None:
        self.stack = stack
        self.fpe_trap = fpe_trap
        self.commands = dict(handlers)
        self.handlers = {"COMMAND_LONG": self.on_command, "COMMAND_INT": self.on_command}

    def on_command(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """One command addressed to us: its COMMAND_ACK, then what the handler sends."""
        stack = self.stack
        if not stack.for_me(msg) or msg.target_system == 0:
            return []
        params = [msg.param1, msg.param2, msg.param3, msg.param4]
        if msg.get_type() == "COMMAND_INT":
            params += [msg.x, msg.y, msg.z]
        else:
            params += [msg.param5, msg.param6, msg.param7]
        stack.counters["commands"] += 1
        refusal = self.check_params(msg.command, params)
        if refusal is None:
            result, extra = self._dispatch(msg.command, params)
        else:
            result, extra = refusal, []
        ack = M.MAVLink_command_ack_message(
            msg.command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
        )
        return [ack, *extra]

    def check_params(self, command: int, p: list[float]) -> int | None:
        """The flavour's refusal of the params (`CommandRule`), or None; a NaN where a SITL
        build traps raises `FloatingPointTrap`."""
        stack = self.stack
        rule = stack.flavour.command_rules.get(command)
        if rule is None:
            return None
        if self.fpe_trap:
            for i in rule.reads:
                if math.isnan(p[i - 1]):
                    stack.counters["fpe_traps"] += 1
                    raise FloatingPointTrap(
                        f"Floating point exception: NaN in param{i} of command {command}"
                    )
        for i in rule.reserved:
            value = p[i - 1]
            if value != 0.0 and not (rule.nan_is_unset and math.isnan(value)):
                stack.counters["reserved_params_refused"] += 1
                return rule.refusal
        return None

    def _dispatch(self, command: int, p: list[float]) -> CommandResult:
        handler = self.commands.get(command)
        if handler is None:
            self.stack.counters["unsupported_commands"] += 1
            return UNSUPPORTED, []
        return handler(p)
