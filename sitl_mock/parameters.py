"""The parameter protocol: PARAM_REQUEST_LIST, PARAM_REQUEST_READ and PARAM_SET, answered with
PARAM_VALUE in each stack's encoding (PX4 sends integers bytewise, ArduPilot casts them).

The table is the flavour's parameters, the hover thrust of the airframe flown, and, when the
onboard loop is the stack's own, its gains by the stack's names (`sitl_mock.onboard_params`),
which a PARAM_SET retunes.
"""

from __future__ import annotations

import math
import struct

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock import onboard_params
from sitl_mock.flavours import Param
from sitl_mock.stack import Stack

M = mavlink
HOVER_THRUST_PARAMS = ("MPC_THR_HOVER", "MOT_THST_HOVER")
# The system id: PX4's, ArduPilot's (4.7 on)
SYSID_PARAMS = ("MAV_SYS_ID", "MAV_SYSID")


class ParameterServer:
    """The stack's parameter table (in `stack.params`) as a client reads and sets it."""

    def __init__(self, stack: Stack, onboard: str) -> None:
        self.stack = stack
        flavour = stack.flavour
        vehicle = stack.vehicle
        params = stack.params
        # The hover thrust the stack publishes is its airframe's (as a tuned or learned
        # MPC_THR_HOVER / MOT_THST_HOVER is).
        hover = vehicle.model.weight_n / vehicle.thrust_max_n
        for name in HOVER_THRUST_PARAMS:
            if name in params:
                params[name] = Param(name, hover, params[name].param_type)
        # The system id the stack publishes is the one it speaks as.
        for name in SYSID_PARAMS:
            if name in params:
                params[name] = Param(name, stack.sysid, params[name].param_type)
        # The onboard loop's gains, by the stack's names, when it is that stack's loop.
        self._onboard_params = (
            onboard_params.TABLES[onboard]
            if (flavour.name, onboard) in (("px4", "pid"), ("ardupilot", "atc"))
            else {}
        )
        if self._onboard_params:
            for p in onboard_params.params_of(onboard, vehicle.onboard.gains):
                params[p.name] = p
        self._order = [p.name for p in flavour.params] + list(self._onboard_params)
        self.handlers = {
            "PARAM_REQUEST_LIST": self.on_request_list,
            "PARAM_REQUEST_READ": self.on_request_read,
            "PARAM_SET": self.on_set,
        }

    def on_request_list(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """Every parameter, in table order."""
        if not self.stack.for_me(msg):
            return []
        return [self._value(name) for name in self._order]

    def on_request_read(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """One parameter, by index (≥ 0) or by name; nothing for an unknown one."""
        if not self.stack.for_me(msg):
            return []
        if msg.param_index >= 0:
            if msg.param_index >= len(self._order):
                return []
            return [self._value(self._order[msg.param_index])]
        name = _param_name(msg.param_id)
        if name not in self.stack.params:
            self.stack.counters["unknown_params"] += 1
            return []
        return [self._value(name)]

    def on_set(self, msg: mavlink.MAVLink_message) -> list[mavlink.MAVLink_message]:
        """Set a known parameter and echo its value (the old one when the value is refused)."""
        stack = self.stack
        if not stack.for_me(msg):
            return []
        name = _param_name(msg.param_id)
        current = stack.params.get(name)
        if current is None:
            stack.counters["unknown_params"] += 1
            return []
        value = self._decode(current.param_type, msg.param_value)
        if not math.isfinite(value):
            stack.counters["bad_param_values"] += 1
            return [self._value(name)]
        if current.param_type != M.MAV_PARAM_TYPE_REAL32:
            value = round(value)
        if name in self._onboard_params:
            vehicle = stack.vehicle
            kind = vehicle.onboard_kind
            try:
                gains = onboard_params.with_param(kind, vehicle.onboard.gains, name, value)
            except ValueError:
                stack.counters["bad_param_values"] += 1
                return [self._value(name)]
            vehicle.retune(gains)
        stack.params[name] = Param(name, value, current.param_type)
        return [self._value(name)]

    def _value(self, name: str) -> mavlink.MAVLink_message:
        param = self.stack.params[name]
        return M.MAVLink_param_value_message(
            name.encode(),
            self._encode(param),
            param.param_type,
            len(self._order),
            self._order.index(name),
        )

    def _encode(self, param: Param) -> float:
        if param.param_type == M.MAV_PARAM_TYPE_REAL32 or self.stack.flavour.name != "px4":
            return float(param.value)
        # PX4 sends integers bytewise: the int32's bytes in the float field.
        return struct.unpack("<f", struct.pack("<i", int(param.value)))[0]

    def _decode(self, param_type: int, value: float) -> float:
        if param_type == M.MAV_PARAM_TYPE_REAL32 or self.stack.flavour.name != "px4":
            return value
        return float(struct.unpack("<i", struct.pack("<f", value))[0])


def _param_name(param_id: str | bytes) -> str:
    if isinstance(param_id, bytes):
        param_id = param_id.decode("ascii", "replace")
    return param_id.rstrip("\x00")
