"""Property tests: any finite state inside the envelope gives finite, bounded commands."""

from __future__ import annotations

import math

from hypothesis import assume, given, settings
from hypothesis import strategies as st

from smc_offboard.control import (
    ControllerParams,
    OffboardController,
    OnboardController,
    PaperCascade,
    PositionReference,
    VehicleState,
)
from smc_offboard.vehicle import VehicleParams

VEHICLE = VehicleParams()
PARAMS = ControllerParams()
ENVELOPE = PARAMS.limits.envelope_tilt_rad

coord = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
speed = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False)
rate = st.floats(-20.0, 20.0, allow_nan=False, allow_infinity=False)
tilt = st.floats(-ENVELOPE, ENVELOPE, allow_nan=False, allow_infinity=False)
heading = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vec = st.tuples(coord, coord, coord)

states = st.builds(
    VehicleState,
    vec,
    st.tuples(speed, speed, speed),
    st.tuples(tilt, tilt, heading),
    st.tuples(rate, rate, rate),
)
references = st.builds(
    PositionReference,
    vec,
    st.tuples(speed, speed, speed),
    st.tuples(speed, speed, speed),
    heading,
    rate,
    rate,
)


def _inside_envelope(state: VehicleState) -> bool:
    """Tilt of the body z axis from vertical within the envelope."""
    return math.cos(state.euler[0]) * math.cos(state.euler[1]) >= math.cos(ENVELOPE)


def _bounded_forces(forces) -> bool:
    return all(math.isfinite(f) and 0.0 <= f <= VEHICLE.rotor_force_max_n for f in forces)


@settings(max_examples=300, deadline=None)
@given(states, references, st.floats(-200.0, 10.0, allow_nan=False))
def test_paper_cascade_commands_are_finite_and_bounded(state, ref, thrust_hat) -> None:
    assume(_inside_envelope(state))
    cascade = PaperCascade(PARAMS, VEHICLE)
    cascade.thrust_delay.reset(thrust_hat)
    assert cascade.update_outer(0.0, state, ref)
    roll_sp, pitch_sp = cascade.tilt_setpoint
    assert abs(roll_sp) <= PARAMS.limits.tilt_max_rad + 1e-12
    assert abs(pitch_sp) <= PARAMS.limits.tilt_max_rad + 1e-12
    assert cascade.update_inner(0.0, state, ref, 0.004)
    assert -VEHICLE.thrust_max_n <= cascade.thrust_n <= -PARAMS.limits.thrust_min_n
    assert _bounded_forces(cascade.forces)
    assert all(math.isfinite(s) for s in cascade.surfaces)


@settings(max_examples=300, deadline=None)
@given(states, references)
def test_offboard_split_commands_are_finite_and_bounded(state, ref) -> None:
    assume(_inside_envelope(state))
    outer, inner = OffboardController(PARAMS, VEHICLE), OnboardController(PARAMS, VEHICLE)
    assert outer.update(state, ref, 0.01)
    assert 0.0 <= outer.thrust_norm() <= 1.0
    assert all(math.isfinite(a) for a in outer.setpoint.euler)
    assert inner.update(state.euler, state.rates_frd, outer.setpoint, outer.thrust_n, 0.004)
    assert _bounded_forces(inner.forces)
