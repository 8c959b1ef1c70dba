"""What every microservice of the mock's flight stack shares: identity, the simulated clock,
mode and arming state, the parameter table, counters and events, and the injected faults.

`Autopilot` (`sitl_mock.autopilot`) is this state plus the microservices that act on it; each
of them (`modes`, `commands`, `parameters`, `setpoints`, `streams`, `position_hold`) takes the
`Stack` it serves.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.faults import Fault
from sitl_mock.flavours import Flavour, Mode, Param
from sitl_mock.vehicle import SimVehicle
from smc_offboard.sim.scenario import Scenario

M = mavlink


@dataclass(frozen=True)
class Home:
    """Where the vehicle boots: the NED origin, on the ground."""

    lat_deg: float = 47.397742
    lon_deg: float = 8.545594
    alt_m: float = 488.0


class Stack:
    """The flight stack's shared state around a `SimVehicle`."""

    def __init__(
        self,
        flavour: Flavour,
        scenario: Scenario,
        onboard: str,
        sysid: int,
        compid: int,
        home: Home,
        estimator_ready_s: float,
        faults: tuple[Fault, ...],
        fault_repeat_s: float,
    ) -> None:
        self.flavour = flavour
        self.vehicle = SimVehicle(scenario, onboard)
        self.faults = faults
        self.fault_repeat_s = fault_repeat_s
        self._clock_origin_s = 0.0
        self.sysid, self.compid = sysid, compid
        self.home = home
        self.estimator_ready_s = estimator_ready_s
        self.params: dict[str, Param] = {p.name: p for p in flavour.params}
        self.mode: Mode = flavour.mode(flavour.initial_mode)
        self.armed = False
        self.in_failsafe = False
        # A setpoint has ever arrived: PX4's offboard_control_mode exists, so OFFBOARD's
        # control flags (STABILIZE in the heartbeat) are known.
        self.offboard_seen = False
        self.counters: Counter[str] = Counter()
        self.events: list[tuple[float, str]] = []
        # STATUSTEXTs not sent yet (the streams send them with the next `due()`)
        self.statustext: list[tuple[int, str]] = []

    @property
    def t_s(self) -> float:
        """The simulated clock."""
        return self.vehicle.t_s

    @property
    def time_boot_ms(self) -> int:
        """The simulated clock in ms, as every message carries it."""
        return int(self.vehicle.step_index * self.vehicle.plant.dt_s * 1000.0 + 1e-6)

    @property
    def flight_t_s(self) -> float:
        """Time on the flight clock (from the last clock restart), where faults are timed."""
        return self.t_s - self._clock_origin_s

    def restart_flight_clock(self) -> None:
        """Start the flight clock (where faults are timed) from now."""
        self._clock_origin_s = self.t_s

    def fault(self, kind: str) -> bool:
        """Whether a fault of `kind` is active now."""
        return self.active_fault(kind) is not None

    def active_fault(self, kind: str) -> Fault | None:
        """The first fault of `kind` active now, if any."""
        t = self.flight_t_s
        if self.fault_repeat_s:
            t %= self.fault_repeat_s
        for f in self.faults:
            if f.kind == kind and f.active(t):
                return f
        return None

    @property
    def healthy(self) -> bool:
        """Estimator converged: position valid and pre-arm checks pass."""
        return self.t_s >= self.estimator_ready_s

    def param(self, name: str) -> float:
        """A parameter's current value."""
        return self.params[name].value

    def event(self, text: str, severity: int = M.MAV_SEVERITY_INFO) -> None:
        """Record an event and queue it as a STATUSTEXT."""
        self.events.append((self.t_s, text))
        self.statustext.append((severity, text))

    def for_me(self, msg: mavlink.MAVLink_message) -> bool:
        """Addressed to this system (component 0 or ours); others are counted and ignored."""
        target_system = getattr(msg, "target_system", self.sysid)
        target_component = getattr(msg, "target_component", 0)
        if target_system not in (self.sysid, 0) or target_component not in (0, self.compid):
            self.counters["not_for_me"] += 1
            return False
        return True
