"""Mixer T, T⁻¹ and per-rotor saturation (SPEC §2)."""

from __future__ import annotations

import numpy as np
import pytest

from smc_offboard.control.mixer import Mixer
from smc_offboard.vehicle import VehicleParams

VEHICLE = VehicleParams(l1_m=0.25, l2_m=0.2, yaw_moment_m=0.05)


def _t_matrix(v: VehicleParams) -> np.ndarray:
    l1, l2, c = v.l1_m, v.l2_m, v.yaw_moment_m
    return np.array([[-1, -1, -1, -1], [l2, -l2, -l2, l2], [l1, l1, -l1, -l1], [-c, c, -c, c]])


def test_round_trip_t_inverse_t_is_identity() -> None:
    mixer = Mixer(VEHICLE)
    rng = np.random.default_rng(0)
    for forces in rng.uniform(0.0, VEHICLE.rotor_force_max_n, size=(200, 4)):
        wrench = mixer.wrench(tuple(forces))
        np.testing.assert_allclose(wrench, _t_matrix(VEHICLE) @ forces, atol=1e-12)
        np.testing.assert_allclose(mixer.forces_unclipped(wrench), forces, atol=1e-12)
        np.testing.assert_allclose(mixer.forces(wrench), forces, atol=1e-12)


def test_inverse_matches_numpy() -> None:
    mixer = Mixer(VEHICLE)
    wrench = (-40.0, 0.3, -0.2, 0.05)
    np.testing.assert_allclose(
        mixer.forces_unclipped(wrench), np.linalg.solve(_t_matrix(VEHICLE), wrench), atol=1e-12
    )


def test_rotor_layout_from_signs() -> None:
    # A roll torque (right side down) comes from the left rotors 1 and 4; a pitch torque (nose
    # up) from the front rotors 1 and 2 (SPEC §2).
    mixer = Mixer(VEHICLE)
    f = mixer.forces_unclipped((-40.0, 0.4, 0.0, 0.0))
    assert f[0] > 10.0 and f[3] > 10.0 and f[1] < 10.0 and f[2] < 10.0
    f = mixer.forces_unclipped((-40.0, 0.0, 0.4, 0.0))
    assert f[0] > 10.0 and f[1] > 10.0 and f[2] < 10.0 and f[3] < 10.0


def test_saturation_is_per_rotor() -> None:
    mixer = Mixer(VEHICLE)
    # A huge roll torque drives rotors 2, 3 negative and 1, 4 above f_max.
    raw = mixer.forces_unclipped((-40.0, 50.0, 0.0, 0.0))
    assert raw[0] > VEHICLE.rotor_force_max_n and raw[1] < 0.0
    clipped = mixer.forces((-40.0, 50.0, 0.0, 0.0))
    assert clipped == (VEHICLE.rotor_force_max_n, 0.0, 0.0, VEHICLE.rotor_force_max_n)
    # Rotors inside the range are left alone when another saturates.
    raw = mixer.forces_unclipped((-30.0, 0.0, 0.0, 0.5))
    clipped = mixer.forces((-30.0, 0.0, 0.0, 0.5))
    for r, c in zip(raw, clipped):
        assert c == pytest.approx(min(max(r, 0.0), VEHICLE.rotor_force_max_n))
