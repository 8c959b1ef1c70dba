"""YAML configuration: the bundled files match the paper; bad input names file and key."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from smc_offboard.config import ConfigError, bundled_configs_dir, load
from smc_offboard.control.gains import ControllerParams
from smc_offboard.sim.scenario import Scenario
from smc_offboard.vehicle import VehicleParams


def test_paper_vehicle_is_table_one() -> None:
    vehicle = load(VehicleParams, bundled_configs_dir() / "vehicle" / "paper.yaml")
    assert (vehicle.mass_kg, vehicle.jx, vehicle.jy, vehicle.jz) == (
        4.0,
        0.111132,
        0.13282,
        0.249039,
    )
    assert (vehicle.l1_m, vehicle.l2_m, vehicle.gravity_mps2) == (0.2, 0.2, 9.81)
    assert vehicle.rotor_force_max_n == pytest.approx(2 * 4.0 * 9.81 / 4)
    assert vehicle == VehicleParams()


def test_paper_gains_are_table_two() -> None:
    params = load(ControllerParams, bundled_configs_dir() / "gains" / "paper.yaml")
    g = params.gains
    assert (g.x.k1, g.x.k2, g.y.k1, g.y.k2) == (0.1, 0.5, 0.1, 0.5)
    assert (g.x.delta0, g.x.a, g.x.p) == (0.1, 2.0, 3.0)
    assert (g.z.k1, g.z.k2, g.z.k3, g.z.k4) == (2, 2, 2, 2)
    assert (g.roll.k1, g.roll.k2, g.roll.k3, g.roll.k4) == (1.5, 7.5, 7.5, 7.5)
    assert (g.pitch.k1, g.pitch.k2, g.pitch.k3, g.pitch.k4) == (0.1, 1, 1, 1)
    assert (g.yaw.k1, g.yaw.k2, g.yaw.k3, g.yaw.k4) == (1, 5, 5, 5)
    assert [c.kp for c in (g.x, g.y, g.z, g.roll, g.pitch, g.yaw)] == [1, 1, 1, 5, 5, 5]
    assert params.thrust_delay_s == 0.006
    assert params.limits.tilt_max_rad == pytest.approx(math.radians(35.0))


def test_paper_scenario_is_spec_seven(paper_scenario: Scenario) -> None:
    s = paper_scenario
    assert s.trajectory.build().duration_s == pytest.approx(50.0)
    assert (s.rates.outer_hz, s.rates.inner_hz, s.rates.split) == (100.0, 250.0, "paper")
    noise = s.disturbances.noise
    assert (noise.position_m, noise.velocity_mps, noise.angle_rad, noise.rate_radps) == (
        0.01,
        0.01,
        0.002,
        0.005,
    )
    terms = {(t.axis, t.amplitude, t.omega_radps) for t in s.disturbances.force_n}
    assert terms == {("x", 0.5, 0.5), ("y", 0.5, 0.3), ("z", 0.3, 0.7)}
    assert s.plant.vehicle.rotor_time_constant_s == 0.02


def _write(tmp_path: Path, text: str, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "text,key,fragment",
    [
        ("mass_kg: 4\nmas_kg: 3\n", "mas_kg", "unknown key"),
        ("mass_kg: -1\n", "mass_kg", "outside the valid range"),
        ("mass_kg: heavy\n", "mass_kg", "expected a number"),
        ("mass_kg: .nan\n", "mass_kg", "finite"),
        ("mass_kg: true\n", "mass_kg", "expected a number"),
        ("- 1\n- 2\n", "", "expected a mapping"),
    ],
)
def test_bad_vehicle_names_file_and_key(tmp_path: Path, text: str, key: str, fragment: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load(VehicleParams, path)
    assert info.value.key == key
    assert info.value.file == str(path)
    assert fragment in str(info.value) and str(path) in str(info.value)


def test_nested_key_paths_and_choices(tmp_path: Path) -> None:
    path = _write(tmp_path, "gains:\n  pitch: {k1: 1, integral_form: magic}\n")
    with pytest.raises(ConfigError, match=r"gains\.pitch\.integral_form: 'magic' is not one of"):
        load(ControllerParams, path)
    path = _write(tmp_path, "disturbances:\n  force_n:\n    - {axis: q}\n")
    with pytest.raises(ConfigError, match=r"disturbances\.force_n\[0\]\.axis"):
        load(Scenario, path)
    path = _write(tmp_path, "trajectory: {start_ned: [0, 0]}\n")
    with pytest.raises(ConfigError, match=r"trajectory\.start_ned: expected 3 values"):
        load(Scenario, path)
    path = _write(tmp_path, "seed: 1.5\n")
    with pytest.raises(ConfigError, match="seed: expected a whole number"):
        load(Scenario, path)


def test_malformed_yaml_names_the_file_and_line(tmp_path: Path) -> None:
    path = _write(tmp_path, "mass_kg: 4\njx: [0.1\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: not valid YAML at line \d+"):
        load(VehicleParams, path)


def test_referenced_file_errors_name_that_file(tmp_path: Path) -> None:
    _write(tmp_path, "mass_kg: 4\nbogus: 1\n", "vehicle.yaml")
    path = _write(tmp_path, "vehicle: vehicle.yaml\n", "scenario.yaml")
    with pytest.raises(ConfigError) as info:
        load(Scenario, path)
    assert info.value.file.endswith("vehicle.yaml") and info.value.key == "bogus"
    path = _write(tmp_path, "vehicle: missing.yaml\n", "scenario2.yaml")
    with pytest.raises(ConfigError, match=r"scenario2\.yaml: vehicle: cannot read .*missing"):
        load(Scenario, path)


def test_empty_file_gives_defaults(tmp_path: Path) -> None:
    assert load(Scenario, _write(tmp_path, "")) == Scenario()


def test_every_bundled_yaml_loads() -> None:
    for path in sorted((bundled_configs_dir() / "scenarios").glob("*.yaml")):
        load(Scenario, path)
