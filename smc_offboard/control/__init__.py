"""The control laws of SPEC §4–5: pure math (numpy at most), no I/O, no clocks.

Each law steps one vehicle (floats) or a batch (arrays over the batch axis) through `xmath`.
"""

from smc_offboard.control.altitude import AltitudeLaw
from smc_offboard.control.attitude import AttitudeLaw
from smc_offboard.control.cascade import (
    OffboardCascade,
    OffboardController,
    OnboardController,
    PaperCascade,
)
from smc_offboard.control.gains import (
    CascadeGains,
    ControllerParams,
    ErlGains,
    Limits,
    StaGains,
)
from smc_offboard.control.mixer import Mixer
from smc_offboard.control.position import PositionLaw
from smc_offboard.control.reaching import reaching_gain, reaching_law, switching
from smc_offboard.control.sta import SuperTwisting
from smc_offboard.control.state import (
    AttitudeReference,
    PositionReference,
    VehicleState,
    hover_reference,
)
from smc_offboard.control.surface import ErrorIntegral, surface, yaw_error
from smc_offboard.control.thrust_delay import ThrustDelay
from smc_offboard.xmath import sign

__all__ = [
    "AltitudeLaw",
    "AttitudeLaw",
    "AttitudeReference",
    "CascadeGains",
    "ControllerParams",
    "ErlGains",
    "ErrorIntegral",
    "Limits",
    "Mixer",
    "OffboardCascade",
    "OffboardController",
    "OnboardController",
    "PaperCascade",
    "PositionLaw",
    "PositionReference",
    "StaGains",
    "SuperTwisting",
    "ThrustDelay",
    "VehicleState",
    "hover_reference",
    "reaching_gain",
    "reaching_law",
    "sign",
    "surface",
    "switching",
    "yaw_error",
]
