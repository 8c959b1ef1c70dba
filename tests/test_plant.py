"""The plant (SPEC §3): free fall, hover, torque response, momentum, rotor lag."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smc_offboard.frames import quat_to_matrix
from smc_offboard.sim.plant import Plant, PlantState, hover_state
from smc_offboard.vehicle import VehicleParams

VEHICLE = VehicleParams()
NO_LAG = dataclasses.replace(VEHICLE, rotor_time_constant_s=0.0)
DT = 0.002


def _run(plant: Plant, state: PlantState, forces, seconds: float, **kw) -> PlantState:
    for _ in range(round(seconds / plant.dt_s)):
        state = plant.step(state, forces, **kw)
    return state


def test_step_above_two_ms_is_rejected() -> None:
    with pytest.raises(ValueError, match="2 ms"):
        Plant(VEHICLE, 0.004)


def test_free_fall_accelerates_at_g() -> None:
    plant = Plant(NO_LAG, DT)
    state = hover_state(NO_LAG, (0.0, 0.0, -100.0))._replace(rotor_forces=(0.0,) * 4)
    state = _run(plant, state, (0.0,) * 4, 2.0)
    g = NO_LAG.gravity_mps2
    assert state.vel_ned[2] == pytest.approx(g * 2.0, rel=1e-12)
    assert state.pos_ned[2] == pytest.approx(-100.0 + 0.5 * g * 4.0, rel=1e-12)
    assert state.vel_ned[0] == 0.0 and state.vel_ned[1] == 0.0


def test_hover_with_weight_over_four_holds_position() -> None:
    plant = Plant(VEHICLE, DT)
    start = hover_state(VEHICLE, (1.0, 2.0, -3.0), yaw=0.7)
    hover = VEHICLE.weight_n / 4.0
    state = _run(plant, start, (hover,) * 4, 10.0)
    np.testing.assert_allclose(state.pos_ned, start.pos_ned, atol=1e-9)
    np.testing.assert_allclose(state.q_wxyz, start.q_wxyz, atol=1e-12)


def test_pure_roll_torque_gives_roll_acceleration_tau_over_jx() -> None:
    plant = Plant(NO_LAG, DT)
    hover = NO_LAG.weight_n / 4.0
    tau = 0.4
    d = tau / (4.0 * NO_LAG.l2_m)
    # Rotors 1, 4 (left) up, 2, 3 (right) down: right side down, no net thrust change.
    forces = (hover + d, hover - d, hover - d, hover + d)
    assert plant.mixer.wrench(forces)[1] == pytest.approx(tau)
    start = hover_state(NO_LAG, (0.0, 0.0, -5.0))._replace(rotor_forces=forces)
    state = _run(plant, start, forces, 0.1)
    assert state.rates_frd[0] == pytest.approx(tau / NO_LAG.jx * 0.1, rel=1e-9)
    assert state.rates_frd[1] == pytest.approx(0.0, abs=1e-12)
    assert state.rates_frd[2] == pytest.approx(0.0, abs=1e-12)


def test_external_force_accelerates_at_f_over_m() -> None:
    plant = Plant(VEHICLE, DT)
    hover = VEHICLE.weight_n / 4.0
    state = _run(plant, hover_state(VEHICLE), (hover,) * 4, 1.0, force_ext_ned=(2.0, -1.0, 0.0))
    assert state.vel_ned[0] == pytest.approx(2.0 / VEHICLE.mass_kg, rel=1e-9)
    assert state.vel_ned[1] == pytest.approx(-1.0 / VEHICLE.mass_kg, rel=1e-9)


def test_torque_free_spin_conserves_angular_momentum() -> None:
    # GIVEN an asymmetric body spinning about a general axis with no torque
    plant = Plant(NO_LAG, DT)
    hover = NO_LAG.weight_n / 4.0
    start = PlantState(
        (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (1.0, 0.5, -0.8), (hover,) * 4
    )
    inertia = np.diag([NO_LAG.jx, NO_LAG.jy, NO_LAG.jz])

    def momentum_world(s: PlantState) -> np.ndarray:
        return np.array(quat_to_matrix(s.q_wxyz)) @ inertia @ np.array(s.rates_frd)

    def energy(s: PlantState) -> float:
        w = np.array(s.rates_frd)
        return 0.5 * w @ inertia @ w

    l0, e0 = momentum_world(start), energy(start)
    # Equal rotor forces give no torque; gravity and thrust act at the centre of mass only.
    state = _run(plant, start, (hover,) * 4, 10.0)
    assert np.max(np.abs(momentum_world(state) - l0)) < 1e-6
    assert abs(energy(state) - e0) < 1e-6
    assert abs(math.sqrt(sum(q * q for q in state.q_wxyz)) - 1.0) < 1e-12


def test_rotor_lag_is_first_order_and_commands_saturate() -> None:
    plant = Plant(VEHICLE, DT)
    lag = VEHICLE.rotor_time_constant_s
    state = hover_state(VEHICLE)._replace(rotor_forces=(0.0,) * 4)
    # A command above f_max is clipped to f_max, then approached as 1 − exp(−t/τ).
    state = _run(plant, state, (100.0, 5.0, -3.0, 5.0), lag)
    f_max = VEHICLE.rotor_force_max_n
    assert state.rotor_forces[0] == pytest.approx(f_max * (1 - math.exp(-1.0)), rel=1e-9)
    assert state.rotor_forces[1] == pytest.approx(5.0 * (1 - math.exp(-1.0)), rel=1e-9)
    assert state.rotor_forces[2] == 0.0
    state = _run(plant, state, (100.0, 5.0, -3.0, 5.0), 20 * lag)
    assert state.rotor_forces[0] == pytest.approx(f_max, rel=1e-6)


def test_plant_parameters_are_independent_of_the_controller() -> None:
    heavy = VEHICLE.scaled(mass=1.2, inertia=1.3)
    assert heavy.mass_kg == pytest.approx(4.8) and heavy.jz == pytest.approx(0.249039 * 1.3)
    plant = Plant(heavy, DT)
    hover = VEHICLE.weight_n / 4.0  # the nominal vehicle's hover force: the heavy one sinks
    state = _run(plant, hover_state(heavy)._replace(rotor_forces=(hover,) * 4), (hover,) * 4, 1.0)
    assert state.vel_ned[2] == pytest.approx(VEHICLE.gravity_mps2 * (1 - 1 / 1.2), rel=1e-9)


def test_linear_drag_and_angular_damping_decay_exponentially() -> None:
    """SIH's drag (F = −k v) and damping (M = −k ω): rotors off, the horizontal velocity and a
    single-axis rate decay as exp(−k t / m) and exp(−k t / J), to the integrator's accuracy."""
    vehicle = dataclasses.replace(
        NO_LAG, mass_kg=1.0, jx=0.025, jy=0.025, jz=0.03, drag_ns_m=1.0, angular_drag_nms=0.025
    )
    state = hover_state(vehicle)._replace(vel_ned=(1.0, -0.5, 0.0), rates_frd=(1.0, 0.0, 0.0))
    end = _run(Plant(vehicle, DT), state, (0.0,) * 4, 1.0)
    assert end.vel_ned[0] == pytest.approx(math.exp(-1.0), rel=1e-9)
    assert end.vel_ned[1] == pytest.approx(-0.5 * math.exp(-1.0), rel=1e-9)
    assert end.rates_frd[0] == pytest.approx(math.exp(-1.0), rel=1e-9)


def test_quadratic_drag_slows_as_one_over_one_plus_k_v0_t_over_m() -> None:
    vehicle = dataclasses.replace(NO_LAG, mass_kg=1.0, quadratic_drag_ns2_m2=1.0)
    state = hover_state(vehicle)._replace(vel_ned=(2.0, 0.0, 0.0))
    hover = vehicle.weight_n / 4.0
    end = _run(Plant(vehicle, DT), state, (hover,) * 4, 1.5)
    assert end.vel_ned[0] == pytest.approx(2.0 / (1.0 + 2.0 * 1.5), rel=1e-9)


def test_a_plant_without_drag_steps_as_before_drag_existed() -> None:
    """Zero drag takes the dragless arithmetic: the same bits as a plant built without it."""
    state = hover_state(VEHICLE)._replace(vel_ned=(0.3, -0.2, 0.1), rates_frd=(0.2, -0.1, 0.3))
    forces = (9.0, 10.0, 11.0, 9.5)
    plain, zero = Plant(VEHICLE, DT), Plant(dataclasses.replace(VEHICLE, drag_ns_m=0.0), DT)
    assert plain._drag is None and zero._drag is None
    assert _run(plain, state, forces, 0.2) == _run(zero, state, forces, 0.2)
