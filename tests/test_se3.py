"""The geometric SE(3) baseline (Lee, Leok, McClamroch 2010): its laws, batches, and flights."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smc_offboard.config import bundled_configs_dir, default_scenario_path, load
from smc_offboard.control.se3 import (
    Se3AttitudeController,
    Se3AttitudeGains,
    Se3PositionController,
    Se3PositionGains,
)
from smc_offboard.control.state import AttitudeReference, VehicleState, hover_reference
from smc_offboard.frames import euler_to_matrix
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, simulate, simulate_batch
from smc_offboard.vehicle import VehicleParams

VEHICLE = VehicleParams()
ZERO = (0.0, 0.0, 0.0)
HOVER = (0.0, 0.0, -2.0)


def _state(pos=HOVER, vel=ZERO, euler=ZERO, rates=ZERO) -> VehicleState:
    return VehicleState(pos, vel, euler, rates)


def _outer(pos=HOVER, yaw=0.0, euler=ZERO) -> Se3PositionController:
    law = Se3PositionController(Se3PositionGains(), VEHICLE)
    assert law.update(_state(pos, euler=euler), hover_reference(HOVER, yaw), 0.01)
    return law


def test_the_rotation_matrix_of_a_batch_is_each_members() -> None:
    # The laws take R from frames.euler_to_matrix, elementwise over a batch.
    euler = [np.array([0.3, -0.1]), np.array([-0.2, 0.4]), np.array([2.5, -1.0])]
    batch = np.array(euler_to_matrix(*euler))
    for k in range(2):
        single = euler_to_matrix(*(float(a[k]) for a in euler))
        assert np.array_equal(batch[:, :, k], np.array(single))


def test_at_the_reference_it_commands_level_hover() -> None:
    law = _outer(yaw=0.7)
    assert law.setpoint.euler == pytest.approx((0.0, 0.0, 0.7), abs=1e-12)
    assert law.thrust_n == pytest.approx(-VEHICLE.weight_n)


def test_a_target_north_pitches_nose_down_and_east_rolls_right() -> None:
    north = _outer(pos=(-1.0, 0.0, -2.0)).setpoint.euler
    east = _outer(pos=(0.0, -1.0, -2.0)).setpoint.euler
    assert north[1] < 0.0 and abs(north[0]) < 1e-12
    assert east[0] > 0.0 and abs(east[1]) < 1e-12


def test_thrust_is_the_force_projected_on_the_measured_body_axis() -> None:
    # Lee's f = −F · R e3: tilted 0.3 rad in roll at the reference, the vehicle gets m g cos 0.3.
    law = _outer(euler=(0.3, 0.0, 0.0))
    assert law.thrust_n == pytest.approx(-VEHICLE.weight_n * math.cos(0.3))


def test_tilt_and_thrust_stay_within_their_bounds() -> None:
    gains = Se3PositionGains()
    far = _outer(pos=(-50.0, 30.0, -2.0))
    roll, pitch, _ = far.setpoint.euler
    tilt = math.acos(math.cos(roll) * math.cos(pitch))
    assert tilt == pytest.approx(gains.tilt_max_rad)
    assert far.saturated
    climb = _outer(pos=(0.0, 0.0, 40.0))
    assert -climb.thrust_n == pytest.approx(gains.thrust_max * VEHICLE.thrust_max_n)
    sink = _outer(pos=(0.0, 0.0, -60.0))
    assert -sink.thrust_n == pytest.approx(gains.thrust_min * VEHICLE.thrust_max_n)


def test_the_integral_acts_only_with_ki_and_not_while_saturated() -> None:
    gains = Se3PositionGains(ki_xy=1.0)
    law = Se3PositionController(gains, VEHICLE)
    for _ in range(100):
        law.update(_state(pos=(-0.1, 0.0, -2.0)), hover_reference(HOVER), 0.01)
    assert law.integral[0] == pytest.approx(-0.1, rel=1e-9)  # ki ∫e over 1 s
    assert Se3PositionController(Se3PositionGains(), VEHICLE).integral == [0.0, 0.0, 0.0]


def test_non_finite_input_is_refused_and_leaves_the_outputs() -> None:
    law = _outer()
    before = (law.setpoint, law.thrust_n)
    assert not law.update(_state(pos=(math.nan, 0.0, -2.0)), hover_reference(HOVER), 0.01)
    assert (law.setpoint, law.thrust_n) == before
    inner = Se3AttitudeController(Se3AttitudeGains(), VEHICLE)
    forces = inner.forces
    assert not inner.update(ZERO, (math.nan, 0, 0), AttitudeReference(ZERO), -10.0, 0.004)
    assert not inner.update(ZERO, ZERO, AttitudeReference(ZERO), 5.0, 0.004)  # thrust upwards
    assert inner.forces == forces


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_an_attitude_error_gives_the_restoring_torque_j_kr_er(axis: int) -> None:
    gains = Se3AttitudeGains(kw=(0.0, 0.0, 0.0))
    inner = Se3AttitudeController(gains, VEHICLE)
    euler = [0.0, 0.0, 0.0]
    euler[axis] = 0.01
    assert inner.update(tuple(euler), ZERO, AttitudeReference(ZERO), -VEHICLE.weight_n, 0.004)
    f = inner.forces
    l1, l2, c = VEHICLE.l1_m, VEHICLE.l2_m, VEHICLE.yaw_moment_m
    torque = (
        l2 * (f[0] - f[1] - f[2] + f[3]),
        l1 * (f[0] + f[1] - f[2] - f[3]),
        c * (-f[0] + f[1] - f[2] + f[3]),
    )
    j = (VEHICLE.jx, VEHICLE.jy, VEHICLE.jz)
    # e_R of a small rotation about one axis is that angle (sin θ for the exact map).
    expected = -j[axis] * gains.kr[axis] * math.sin(0.01)
    assert torque[axis] == pytest.approx(expected, rel=1e-6)
    assert all(abs(torque[i]) < 1e-9 for i in range(3) if i != axis)


def test_the_rate_damping_and_the_gyroscopic_term() -> None:
    gains = Se3AttitudeGains(kr=(0.0, 0.0, 0.0))
    inner = Se3AttitudeController(gains, VEHICLE)
    rates = (0.1, -0.2, 0.3)
    assert inner.update(ZERO, rates, AttitudeReference(ZERO), -VEHICLE.weight_n, 0.004)
    f = inner.forces
    roll_torque = VEHICLE.l2_m * (f[0] - f[1] - f[2] + f[3])
    p, q, r = rates
    gyro = q * r * (VEHICLE.jz - VEHICLE.jy)
    assert roll_torque == pytest.approx(-VEHICLE.jx * gains.kw[0] * p + gyro, rel=1e-9)


def test_it_flies_the_paper_square_in_process() -> None:
    scenario = dataclasses.replace(load(Scenario, default_scenario_path()), controller_type="se3")
    result = simulate(scenario, duration_s=20.0)
    assert result.exit_status is ExitStatus.COMPLETED, result.reason
    assert result.metrics.max_position_error_m < 0.1  # RotorPy's gains track the square


def test_each_member_of_a_batch_equals_its_single_run() -> None:
    base = dataclasses.replace(load(Scenario, default_scenario_path()), controller_type="se3")
    scenarios = []
    for i in range(3):
        position = dataclasses.replace(base.se3.position, kx_xy=4.0 + i, ki_xy=0.5 * i)
        se3 = dataclasses.replace(base.se3, position=position)
        plant = dataclasses.replace(base.plant, mass_scale=0.9 + 0.1 * i)
        scenarios.append(dataclasses.replace(base, se3=se3, plant=plant, seed=10 + i))
    members = simulate_batch(scenarios, duration_s=6.0)
    errors = set()
    for scenario, member in zip(scenarios, members):
        single = simulate(scenario, duration_s=6.0)
        assert dataclasses.astuple(member.metrics) == dataclasses.astuple(single.metrics)
        errors.add(member.metrics.mean_position_error_m)
    assert len(errors) == 3


def test_the_command_line_flies_it_with_a_gains_file(tmp_path, capsys) -> None:
    import json

    from smc_offboard.cli import main

    gains = tmp_path / "se3.yaml"
    gains.write_text("position: {kx_xy: 3.0}\n", encoding="utf-8")
    runs = {}
    for name, extra in (("defaults", []), ("file", ["--gains", str(gains)])):
        args = ["simulate", "--controller", "se3", "--duration", "6", "--json", "-", *extra]
        assert main(args) == 0
        runs[name] = json.loads(capsys.readouterr().out)
    assert runs["defaults"]["exit_status"] == runs["file"]["exit_status"] == "completed"
    assert runs["defaults"]["mean_position_error_m"] != runs["file"]["mean_position_error_m"]
    out = tmp_path / "campaign"
    campaign = str(bundled_configs_dir() / "campaigns" / "tuning.yaml")
    args = ["campaign", "--config", campaign, "--n", "1"]
    args += ["--controller", "all", "--duration", "6", "--workers", "1", "--out", str(out)]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["controllers"] == ["smc", "pid", "se3"]
    bad = tmp_path / "bad.yaml"
    bad.write_text("position: {kx_xy: -1}\n", encoding="utf-8")
    assert main(["simulate", "--controller", "se3", "--gains", str(bad)]) == 2
    assert "position.kx_xy" in capsys.readouterr().err
