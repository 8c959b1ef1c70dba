"""The integral sliding surface S = ė + Kp e + Ki ∫e: anti-windup, recovery, bumpless reset,
the ERL boundary layer, and a constant side force held to centimetres."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from smc_offboard.config import bundled_configs_dir, load
from smc_offboard.control import (
    AltitudeLaw,
    ControllerParams,
    ErrorIntegral,
    PositionLaw,
    VehicleState,
    hover_reference,
    surface,
    switching,
)
from smc_offboard.sim.scenario import DisturbanceParams, NoiseParams, Scenario, SineTerm
from smc_offboard.sim.simulator import ExitStatus, simulate, simulate_batch
from smc_offboard.vehicle import VehicleParams

CONFIGS = bundled_configs_dir()
VEHICLE = VehicleParams()
START = load(ControllerParams, CONFIGS / "gains" / "integral_start.yaml")


def test_the_integral_adds_to_eq_12s_surface() -> None:
    assert surface(0.2, -0.1, 2.0) == pytest.approx(0.3)
    assert surface(0.2, -0.1, 2.0, 0.5) == pytest.approx(0.8)


def test_reset_starts_the_surface_at_zero_within_the_limit() -> None:
    # GIVEN an error at handover WHEN the first update runs after reset THEN S = 0: no step in
    # the switching term (no reaching phase). A seed beyond the limit is clipped.
    integral = ErrorIntegral(0.5, 3.0)
    value = integral.start(0.4, 0.1, 2.0)
    assert surface(0.4, 0.1, 2.0, value) == pytest.approx(0.0)
    assert integral.start(1.0, 1.0, 2.0) == value  # seeded once per reset
    integral.reset()
    assert integral.value == 0.0
    assert integral.start(5.0, 0.0, 2.0) == -3.0


def test_zero_ki_keeps_eq_12() -> None:
    integral = ErrorIntegral(0.0, 3.0)
    assert integral.start(0.4, 0.1, 2.0) == 0.0
    integral.advance(0.4, 1.0, False, 0.01)
    assert integral.value == 0.0


def test_the_integral_saturates_at_its_limit() -> None:
    integral = ErrorIntegral(2.0, 0.5)
    integral.start(0.0, 0.0, 1.0)
    for _ in range(1000):
        integral.advance(1.0, 1.0, False, 0.01)
    assert integral.value == 0.5
    for _ in range(1000):
        integral.advance(-1.0, -1.0, False, 0.01)
    assert integral.value == -0.5


def test_saturated_output_freezes_winding_up_but_not_unwinding() -> None:
    integral = ErrorIntegral(1.0, 10.0)
    integral.start(0.0, 0.0, 1.0)
    integral.advance(1.0, 0.5, True, 0.1)  # would grow |S|: frozen
    assert integral.value == 0.0
    integral.advance(1.0, -0.5, True, 0.1)  # shrinks |S|: integrates
    assert integral.value == pytest.approx(0.1)
    integral.advance(1.0, 0.5, False, 0.1)  # not saturated: integrates
    assert integral.value == pytest.approx(0.2)


def test_a_batch_freezes_only_its_saturated_members() -> None:
    integral = ErrorIntegral(np.array([1.0, 1.0, 0.0]), 10.0)
    integral.start(np.zeros(3), np.zeros(3), 1.0)
    integral.advance(np.ones(3), np.ones(3), np.array([True, False, False]), 0.1)
    assert integral.value.tolist() == [0.0, pytest.approx(0.1), 0.0]


def _law(ki: float, limit: float = 3.0) -> PositionLaw:
    x = dataclasses.replace(START.gains.x, ki=ki, surface_integral_limit=limit)
    gains = dataclasses.replace(START.gains, x=x, y=x)
    return PositionLaw(gains, START.limits, VEHICLE)


def _level(pos: tuple[float, float, float]) -> VehicleState:
    return VehicleState(pos, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_the_position_integral_does_not_wind_up_while_the_tilt_clips_and_then_recovers() -> None:
    # GIVEN a 30 m error, the tilt clipped: the integral is seeded (clipped to its limit) and
    # then frozen, so it does not wind up while the vehicle cannot follow.
    law = _law(ki=0.5, limit=3.0)
    far, ref = _level((-30.0, 0.0, -2.0)), hover_reference((0.0, 0.0, -2.0))
    for _ in range(500):
        assert law.update(far, ref, -VEHICLE.weight_n, 0.01)
    assert abs(law.pitch_sp) == pytest.approx(START.limits.tilt_max_rad)
    assert law.integral_x.value == 3.0  # the seed −Kp e = 60 clipped, and held
    assert law.integral_y.value == 0.0
    # WHEN the vehicle arrives THEN the integral unwinds at once.
    near = _level((-0.1, 0.0, -2.0))
    assert law.update(near, ref, -VEHICLE.weight_n, 0.01)
    assert law.integral_x.value == pytest.approx(3.0 + 0.5 * -0.1 * 0.01)


def test_position_reset_is_bumpless() -> None:
    # After reset the first command from an offset state has S = 0: only the equivalent
    # control −Kp ė − Ki e acts, the same with or without a history before the reset.
    law, fresh = _law(ki=0.5), _law(ki=0.5)
    ref = hover_reference((0.0, 0.0, -2.0))
    for _ in range(300):
        law.update(_level((1.0, -1.0, -2.0)), ref, -VEHICLE.weight_n, 0.01)
    offset = _level((0.2, 0.1, -2.0))
    law.reset(offset)
    assert law.update(offset, ref, -VEHICLE.weight_n, 0.01)
    assert fresh.update(offset, ref, -VEHICLE.weight_n, 0.01)
    assert law.surface_x == pytest.approx(0.0, abs=1e-12) and law.surface_y == pytest.approx(
        0.0, abs=1e-12
    )
    assert (law.roll_sp, law.pitch_sp) == (fresh.roll_sp, fresh.pitch_sp)


def test_the_altitude_integral_is_frozen_while_thrust_clips() -> None:
    z = dataclasses.replace(START.gains.z, ki=1.0, surface_integral_limit=100.0)
    law = AltitudeLaw(z, START.limits, VEHICLE)
    below, ref = _level((0.0, 0.0, 40.0)), hover_reference((0.0, 0.0, -2.0))
    law.update(below, ref, 0.004)
    seeded = law.integral.value
    for _ in range(200):
        law.update(below, ref, 0.004)
    assert law.saturated
    assert law.integral.value == seeded


def test_the_boundary_layer_is_linear_inside_and_sign_outside() -> None:
    assert switching(0.05, 0.0) == 1.0 and switching(0.0, 0.0) == 0.0
    assert switching(0.05, 0.1) == pytest.approx(0.5)
    assert switching(-0.3, 0.1) == -1.0
    batch = switching(np.array([0.05, 0.05]), np.array([0.0, 0.1]))
    assert batch.tolist() == [1.0, pytest.approx(0.5)]


def _side_force_hover(controller: ControllerParams) -> Scenario:
    # Hover at (0, 0, −2) for 30 s against a constant 4 N north, no noise.
    base = load(Scenario, CONFIGS / "scenarios" / "hover.yaml")
    push = DisturbanceParams(
        noise=NoiseParams(0.0, 0.0, 0.0, 0.0), force_n=(SineTerm(axis="x", offset=4.0),)
    )
    trajectory = dataclasses.replace(base.trajectory, kind="hover", hover_s=30.0)
    return dataclasses.replace(
        base, controller=controller, disturbances=push, trajectory=trajectory, controller_type="smc"
    )


def test_a_constant_4_n_side_force_settles_to_0_2_mm_with_the_integral_surface() -> None:
    with_integral = _side_force_hover(START)
    x0 = dataclasses.replace(START.gains.x, ki=0.0)
    without = _side_force_hover(
        dataclasses.replace(START, gains=dataclasses.replace(START.gains, x=x0, y=x0))
    )
    results = {}
    for name, scenario in (("integral", with_integral), ("eq12", without)):
        result = simulate(scenario)
        assert result.exit_status is ExitStatus.COMPLETED
        rec = result.records
        last = rec.t_s >= rec.t_s[-1] - 5.0  # steady state: the last 5 s
        error = np.linalg.norm(rec.pos_ned[last] - rec.pos_ref_ned[last], axis=1)
        results[name] = float(error.max())
    # docs/results/tuning.md's figures to their printed digits: 0.2 mm with the integral
    # surface, 221 mm without (eq. 12's surface holds the force with an offset).
    assert results["integral"] == pytest.approx(0.2e-3, abs=0.05e-3)
    assert results["eq12"] == pytest.approx(0.221, abs=0.5e-3)


def test_a_batch_with_integral_gains_equals_its_single_runs() -> None:
    base = dataclasses.replace(
        load(Scenario, CONFIGS / "scenarios" / "paper_integral.yaml"), controller_type="smc"
    )
    scenarios = []
    for i, (ki, layer) in enumerate(((0.0, 0.0), (0.5, 0.0), (1.5, 0.05))):
        x = dataclasses.replace(base.controller.gains.x, ki=ki, boundary_layer=layer)
        z = dataclasses.replace(base.controller.gains.z, ki=0.3 * i)
        roll = dataclasses.replace(base.controller.gains.roll, ki=0.2 * i)
        gains = dataclasses.replace(base.controller.gains, x=x, y=x, z=z, roll=roll)
        controller = dataclasses.replace(base.controller, gains=gains)
        scenarios.append(dataclasses.replace(base, controller=controller, seed=3 + i))
    members = simulate_batch(scenarios, duration_s=8.0)
    means = set()
    for scenario, member in zip(scenarios, members):
        single = simulate(scenario, duration_s=8.0)
        assert member.exit_status is single.exit_status is ExitStatus.COMPLETED
        assert dataclasses.astuple(member.metrics) == dataclasses.astuple(single.metrics)
        means.add(member.metrics.mean_position_error_m)
    assert len(means) == 3


def _torque_hover(form: str) -> Scenario:
    # Hover with a constant 0.2 N m roll torque (a weak rotor), no noise.
    channels = {
        name: dataclasses.replace(getattr(START.gains, name), integral_form=form)
        for name in ("roll", "pitch", "yaw")
    }
    controller = dataclasses.replace(START, gains=dataclasses.replace(START.gains, **channels))
    scenario = _side_force_hover(controller)
    disturbances = dataclasses.replace(
        scenario.disturbances, force_n=(), torque_nm=(SineTerm(axis="x", offset=0.2),)
    )
    return dataclasses.replace(scenario, disturbances=disturbances)


def test_the_moreno_osorio_integral_holds_a_constant_torque_where_the_leak_cannot() -> None:
    offsets = {}
    for form in ("leak", "moreno_osorio"):
        result = simulate(_torque_hover(form))
        assert result.exit_status is ExitStatus.COMPLETED
        rec = result.records
        last = rec.t_s >= rec.t_s[-1] - 5.0
        offsets[form] = abs(float(np.mean(rec.euler[last, 0] - rec.euler_ref[last, 0])))
    # The leak's ϖ settles where −K3 sign(S) − K4 ϖ balance, short of the torque, leaving a
    # standing roll error; ϖ̇ = −K3 sign(S) − K4 S stops only when S averages zero.
    # docs/results/tuning.md's 0.0003 rad and 0.012 rad, to their printed digits.
    assert offsets["moreno_osorio"] == pytest.approx(0.0003, abs=0.5e-4)
    assert offsets["leak"] == pytest.approx(0.012, abs=0.5e-3)
