"""The ArduCopter-style attitude loop (AC_AttitudeControl): the square-root controller, input
shaping's acceleration limit, the angle boost, refusals, and a step on the SITL airframe."""

from __future__ import annotations

import dataclasses
import itertools
import math

import pytest

from smc_offboard.config import bundled_configs_dir, load
from smc_offboard.control.atc_attitude import (
    AtcAttitudeController,
    AtcAttitudeGains,
    sqrt_controller,
)
from smc_offboard.control.state import AttitudeReference
from smc_offboard.frames import quat_to_euler
from smc_offboard.sim.plant import Plant, hover_state
from smc_offboard.vehicle import VehicleParams

AIRFRAME = load(VehicleParams, bundled_configs_dir() / "vehicle" / "arducopter_sitl.yaml")
DT = 0.004


def test_sqrt_controller_is_linear_near_zero_and_a_square_root_far_out() -> None:
    p, accel = 4.5, 9.6
    linear = accel / p**2
    assert sqrt_controller(0.5 * linear, p, accel, 0.0) == pytest.approx(0.5 * linear * p)
    far = 3.0 * linear
    assert sqrt_controller(-far, p, accel, 0.0) == pytest.approx(
        -math.sqrt(2.0 * accel * (far - 0.5 * linear))
    )
    assert sqrt_controller(0.01, p, 0.0, 0.0) == pytest.approx(0.045)
    # Never more than the whole error in one step.
    assert sqrt_controller(1e-4, 1e3, 0.0, DT) == pytest.approx(1e-4 / DT)


def _fly_step(gains: AtcAttitudeGains, roll_sp: float, seconds: float) -> list[tuple]:
    """The loop on the airframe (its plant, no lag), from hover, toward a roll setpoint."""
    plant = Plant(AIRFRAME, 0.002)
    law = AtcAttitudeController(gains, AIRFRAME)
    state = hover_state(AIRFRAME)
    trace = []
    for _ in range(round(seconds / DT)):
        euler = quat_to_euler(state.q_wxyz)
        assert law.update(
            euler, state.rates_frd, AttitudeReference((roll_sp, 0.0, 0.0)), -AIRFRAME.weight_n, DT
        )
        state = plant.step(plant.step(state, law.forces), law.forces)
        trace.append((euler, law._target_rates[0]))
    return trace


def test_a_roll_step_is_shaped_and_reached() -> None:
    gains = AtcAttitudeGains()
    trace = _fly_step(gains, 0.3, 1.5)
    shaped = [rate for _, rate in trace]
    steps = [abs(b - a) for a, b in itertools.pairwise(shaped)]
    # Input shaping: the target's rate changes by at most ATC_ACCEL_R_MAX dt a step.
    assert max(steps) <= gains.accel_max_radps2[0] * DT * (1 + 1e-9)
    rolls = [euler[0] for euler, _ in trace]
    assert rolls[-1] == pytest.approx(0.3, abs=0.01)
    assert max(rolls) < 0.3 * 1.1
    # The 0.15 s input time constant: past 63 % by about 0.15 s plus the loop's lag.
    assert rolls[round(0.1 / DT)] < 0.63 * 0.3 < rolls[round(0.35 / DT)]


def test_angle_boost_divides_the_thrust_by_the_tilt() -> None:
    tilt = 0.2
    sp = AttitudeReference((tilt, 0.0, 0.0))
    boosted = AtcAttitudeController(AtcAttitudeGains(), AIRFRAME)
    plain = AtcAttitudeController(
        dataclasses.replace(AtcAttitudeGains(), angle_boost=False), AIRFRAME
    )
    for law in (boosted, plain):
        assert law.update((tilt, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, DT)
    assert sum(boosted.forces) == pytest.approx(20.0 / math.cos(tilt), rel=1e-12)
    assert sum(plain.forces) == pytest.approx(20.0, rel=1e-12)


def test_non_finite_input_leaves_the_forces_alone() -> None:
    law = AtcAttitudeController(AtcAttitudeGains(), AIRFRAME)
    before = law.forces
    sp = AttitudeReference((0.0, 0.0, 0.0))
    assert not law.update((math.nan, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, DT)
    assert not law.update((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, 0.0)
    assert law.forces == before


def test_new_gains_keep_the_target_and_a_zero_accel_limit_is_no_limit() -> None:
    sp = AttitudeReference((0.2, 0.0, 0.0))
    a = AtcAttitudeController(AtcAttitudeGains(), AIRFRAME)
    b = AtcAttitudeController(AtcAttitudeGains(), AIRFRAME)
    for law in (a, b):
        for _ in range(5):
            law.update((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, DT)
    b.set_gains(dataclasses.replace(AtcAttitudeGains(), rate_imax=(0.4, 0.4, 0.4)))
    for law in (a, b):
        law.update((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, DT)
    assert a.forces == b.forces
    unlimited = dataclasses.replace(AtcAttitudeGains(), accel_max_radps2=(0.0, 0.0, 0.0))
    law = AtcAttitudeController(unlimited, AIRFRAME)
    law.update((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, DT)
    law.update((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sp, -20.0, DT)
    # ArduPilot: no limit, a linear input shaping of gain 1 / ATC_INPUT_TC.
    assert law._target_rates[0] > 0.0
