"""The PX4-style PID baseline: zero case, signs, saturations, anti-windup, closed loop."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smc_offboard.control import AttitudeReference, VehicleState, hover_reference
from smc_offboard.control.pid_attitude import PidAttitudeController, PidAttitudeGains
from smc_offboard.control.pid_position import PidPositionController, PidPositionGains
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, simulate
from smc_offboard.vehicle import VehicleParams

VEHICLE = VehicleParams()
ZERO = (0.0, 0.0, 0.0)
HOME = (0.0, 0.0, -2.0)


def state(pos=HOME, vel=ZERO, euler=ZERO, rates=ZERO) -> VehicleState:
    return VehicleState(tuple(pos), tuple(vel), tuple(euler), tuple(rates))


def outer() -> PidPositionController:
    return PidPositionController(PidPositionGains(), VEHICLE)


def test_all_zero_case_gives_hover_and_no_torque() -> None:
    law = outer()
    assert law.update(state(), hover_reference(HOME), 0.01)
    assert law.thrust_n == pytest.approx(-VEHICLE.weight_n, abs=1e-9)
    assert law.setpoint.euler == pytest.approx(ZERO, abs=1e-12)
    inner = PidAttitudeController(PidAttitudeGains(), VEHICLE)
    assert inner.update(ZERO, ZERO, AttitudeReference(ZERO), -VEHICLE.weight_n, 0.004)
    assert inner.forces == pytest.approx((VEHICLE.weight_n / 4,) * 4)


@pytest.mark.parametrize("offset,axis,sign", [((1, 0, 0), 1, -1), ((0, 1, 0), 0, 1)])
def test_signs_target_north_nose_down_target_east_roll_right(offset, axis, sign) -> None:
    law = outer()
    target = tuple(h + o for h, o in zip(HOME, offset))
    assert law.update(state(), hover_reference(target), 0.01)
    assert sign * law.setpoint.euler[axis] > 0.0


def test_target_above_gives_more_thrust() -> None:
    law = outer()
    assert law.update(state(), hover_reference((0.0, 0.0, -3.0)), 0.01)
    assert law.thrust_n < -VEHICLE.weight_n


def test_attitude_error_gives_restoring_torque() -> None:
    inner = PidAttitudeController(PidAttitudeGains(), VEHICLE)
    assert inner.update((0.2, 0.0, 0.0), ZERO, AttitudeReference(ZERO), -VEHICLE.weight_n, 0.004)
    wrench = inner.mixer.wrench(inner.forces)
    assert wrench[1] < 0.0  # rolled right → roll-left torque


def test_tilt_and_thrust_are_saturated() -> None:
    law = outer()
    assert law.update(state(), hover_reference((100.0, 0.0, -2.0)), 0.01)
    roll, pitch, _ = law.setpoint.euler
    tilt = math.acos(math.cos(roll) * math.cos(pitch))
    assert tilt == pytest.approx(PidPositionGains().tilt_max_rad, abs=1e-9)
    assert law.saturated
    climb = outer()
    assert climb.update(state(), hover_reference((0.0, 0.0, -500.0)), 0.01)
    assert -climb.thrust_n <= VEHICLE.thrust_max_n + 1e-9
    assert -climb.thrust_n >= PidPositionGains().thrust_min * VEHICLE.thrust_max_n - 1e-9


def test_anti_windup_stops_integrating_while_saturated() -> None:
    law = outer()
    far = hover_reference((100.0, 0.0, -2.0))
    for _ in range(500):
        assert law.update(state(), far, 0.01)
    assert law.saturated
    assert law.integral == [0.0, 0.0, 0.0]
    # Unsaturated, the integrator grows toward a steady error, and stays within its limit.
    near = hover_reference((0.2, 0.0, -2.0))
    for _ in range(2000):
        law.update(state(), near, 0.01)
    assert 0.0 < law.integral[0] <= PidPositionGains().integral_limit


def test_non_finite_state_is_refused() -> None:
    law = outer()
    assert not law.update(state(pos=(math.nan, 0.0, -2.0)), hover_reference(HOME), 0.01)
    inner = PidAttitudeController(PidAttitudeGains(), VEHICLE)
    assert not inner.update((math.nan, 0, 0), ZERO, AttitudeReference(ZERO), -40.0, 0.004)


def test_reset_is_bumpless() -> None:
    law = outer()
    for _ in range(100):
        law.update(state(), hover_reference((0.5, 0.5, -2.5)), 0.01)
    tilted = state(euler=(0.05, -0.03, 0.2))
    law.reset(tilted)
    assert law.integral == [0.0, 0.0, 0.0]
    assert law.setpoint.euler == (0.05, -0.03, 0.2)
    assert law.thrust_n == pytest.approx(-VEHICLE.weight_n / (math.cos(0.05) * math.cos(0.03)))


def test_pid_closed_loop_completes_the_paper_scenario(paper_scenario: Scenario) -> None:
    result = simulate(dataclasses.replace(paper_scenario, controller_type="pid"))
    assert result.exit_status is ExitStatus.COMPLETED, result.reason
    assert result.metrics.mean_position_error_m < 0.2


def test_px4_options_off_fly_the_baseline_bit_for_bit() -> None:
    """Yaw weight 1, no filters, no fade and the half-f_max mix: the campaigns' cascade."""
    vehicle = VehicleParams()
    spelled = dataclasses.replace(
        PidAttitudeGains(),
        yaw_weight=1.0,
        gyro_cutoff_hz=0.0,
        dgyro_cutoff_hz=0.0,
        integral_fade_radps=0.0,
        mix_per_rotor=(0.5, 0.5, 0.5),
    )
    a, b = (
        PidAttitudeController(PidAttitudeGains(), vehicle),
        PidAttitudeController(spelled, vehicle),
    )
    sp = AttitudeReference((0.1, -0.05, 0.4))
    for k in range(20):
        rates = (0.01 * k, -0.02 * k, 0.005 * k)
        a.update((0.0, 0.01, 0.0), rates, sp, -vehicle.weight_n, 0.004)
        b.update((0.0, 0.01, 0.0), rates, sp, -vehicle.weight_n, 0.004)
        assert a.forces == b.forces


def test_yaw_weight_scales_the_yaw_share_of_the_setpoint() -> None:
    """PX4's blend: the tilt goes all the way, yaw by the weight (AttitudeControl.cpp)."""
    from smc_offboard.control.pid_attitude import _yaw_weighted
    from smc_offboard.frames import euler_to_quat, quat_to_euler

    q = euler_to_quat(0.0, 0.0, 0.0)
    for weight in (0.0, 0.4, 1.0):
        mixed = quat_to_euler(_yaw_weighted(q, euler_to_quat(0.0, 0.0, 1.0), weight))
        assert mixed == pytest.approx((0.0, 0.0, weight * 1.0), abs=1e-12)
    tilted = quat_to_euler(_yaw_weighted(q, euler_to_quat(0.2, 0.0, 0.0), 0.4))
    assert tilted == pytest.approx((0.2, 0.0, 0.0), abs=1e-12)


def test_gyro_low_pass_is_px4s_butterworth() -> None:
    """Unit DC gain and −3 dB at the cutoff (LowPassFilter2p, 250 Hz samples, 40 Hz)."""
    from smc_offboard.control.filters import LowPass2

    dt, fc = 0.004, 40.0
    step = LowPass2(fc)
    for _ in range(200):
        out = step.apply((1.0, 2.0, -1.0), dt)
    assert out == pytest.approx((1.0, 2.0, -1.0), rel=1e-9)
    sine = LowPass2(fc)
    n = np.arange(5000)
    x = np.sin(2 * math.pi * fc * n * dt)
    y = np.array([sine.apply((v, 0.0, 0.0), dt)[0] for v in x])
    assert y[2500:].std() / x[2500:].std() == pytest.approx(math.sqrt(0.5), rel=0.01)


def test_px4_mix_gives_a_unit_torque_its_normalized_allocation() -> None:
    """A saturated roll command moves each rotor by mix × f_max (PX4: 1/√2 for an X quad)."""
    vehicle = VehicleParams()
    gains = dataclasses.replace(PidAttitudeGains(), mix_per_rotor=(math.sqrt(0.5), 0.5, 1.0))
    law = PidAttitudeController(gains, vehicle)
    thrust = -20.0  # 5 N a rotor: room for the deflection below f_max
    law.update(
        (0.0, 0.0, 0.0), (-100.0, 0.0, 0.0), AttitudeReference((0.0, 0.0, 0.0)), thrust, 0.004
    )
    f1 = law.forces[0] - (-thrust / 4.0)
    assert f1 == pytest.approx(math.sqrt(0.5) * vehicle.rotor_force_max_n, rel=1e-12)


def test_new_gains_keep_the_loops_state() -> None:
    """A parameter set mid-flight (`set_gains`) changes the gains, not the integrals or the
    filters: the next output is the old loop's with the new gain."""
    vehicle = VehicleParams()
    gains = dataclasses.replace(PidAttitudeGains(), gyro_cutoff_hz=40.0, dgyro_cutoff_hz=30.0)
    a, b = PidAttitudeController(gains, vehicle), PidAttitudeController(gains, vehicle)
    sp = AttitudeReference((0.1, 0.0, 0.0))
    for k in range(10):
        for law in (a, b):
            law.update((0.0, 0.0, 0.0), (0.01 * k, 0.0, 0.0), sp, -vehicle.weight_n, 0.004)
    same = dataclasses.replace(gains, rate_max_radps=(4.0, 4.0, 3.0))
    b.set_gains(same)
    for law in (a, b):
        law.update((0.0, 0.0, 0.0), (0.1, 0.0, 0.0), sp, -vehicle.weight_n, 0.004)
    assert a.forces == b.forces and a.integral == b.integral


def test_gyro_low_pass_passes_through_at_nyquist_and_yaw_weight_survives_upside_down() -> None:
    from smc_offboard.control.filters import LowPass2
    from smc_offboard.control.pid_attitude import _yaw_weighted
    from smc_offboard.frames import euler_to_quat

    assert LowPass2(125.0).apply((1.0, -2.0, 3.0), 0.004) == (1.0, -2.0, 3.0)
    upright, flipped = euler_to_quat(0.0, 0.0, 0.0), euler_to_quat(math.pi, 0.0, 0.3)
    assert _yaw_weighted(upright, flipped, 0.4) == pytest.approx(flipped)
