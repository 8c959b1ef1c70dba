"""`fly` configuration, missions and link URLs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from smc_offboard.config import ConfigError
from smc_offboard.mavlink.transport import LinkError, parse_url
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.offboard.mission import build_mission


@pytest.mark.parametrize(
    "url,parsed",
    [
        ("udpin:0.0.0.0:14540", ("udpin", "0.0.0.0", 14540)),
        ("udpout:10.0.0.2:14555", ("udpout", "10.0.0.2", 14555)),
        ("tcp:127.0.0.1:5760", ("tcp", "127.0.0.1", 5760)),
        ("udp://:14540", ("udpin", "127.0.0.1", 14540)),
        ("udpin://0.0.0.0:14540", ("udpin", "0.0.0.0", 14540)),
        ("/dev/ttyACM0,921600", ("serial", "/dev/ttyACM0", 921600)),
        ("/dev/ttyUSB0", ("serial", "/dev/ttyUSB0", 115200)),
    ],
)
def test_link_urls(url: str, parsed) -> None:
    assert parse_url(url) == parsed


@pytest.mark.parametrize("url", ["udp:14540", "udpin:host:port", "http://x:1", "udpout:h:70000"])
def test_bad_link_urls(url: str) -> None:
    with pytest.raises(LinkError):
        parse_url(url)


def test_waypoint_mission_from_yaml(tmp_path: Path) -> None:
    mission = tmp_path / "square.yaml"
    mission.write_text(
        "kind: waypoints\nstart_ned: [0, 0, -3]\nwaypoints:\n"
        "  - {pos_ned: [2, 0, -3], duration_s: 4}\n"
        "  - {pos_ned: [2, 2, -3], duration_s: 4, yaw_deg: 90, yaw_duration_s: 2}\n"
    )
    config, trajectory = load_fly_config(None, str(mission))
    assert config.mission.kind == "waypoints"
    plan = build_mission(
        trajectory, (0.0, 0.0, 0.0), 0.3, config.takeoff_s, config.descend_s, config.land_height_m
    )
    ref = plan.reference
    assert ref.at(config.takeoff_s).pos_ned == pytest.approx((0, 0, -3))
    assert ref.at(plan.trajectory_end_s).pos_ned == pytest.approx((2, 2, -3))
    assert ref.at(plan.duration_s).pos_ned == pytest.approx((2, 2, -config.land_height_m))
    assert ref.at(0.0).yaw == pytest.approx(0.3)


def test_built_in_missions_and_bad_ones(tmp_path: Path) -> None:
    config, hover = load_fly_config(None, "hover")
    assert config.mission.kind == "hover" and hover.duration_s == pytest.approx(5.0)
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: waypoints\nwaypoints:\n  - {pos_ned: [1, 2], duration_s: 3}\n")
    with pytest.raises(ConfigError, match=r"waypoints\[0\]\.pos_ned"):
        load_fly_config(None, str(bad))


def test_thrust_scale_from_hover_thrust() -> None:
    config, _ = load_fly_config(None, None)
    assert config.thrust_max_n() == pytest.approx(4 * config.vehicle.rotor_force_max_n)
    real = dataclasses.replace(config, hover_thrust=0.4)
    assert real.thrust_max_n() == pytest.approx(config.vehicle.weight_n / 0.4)


def test_mission_turns_the_short_way() -> None:
    _, square = load_fly_config(None, None)
    plan = build_mission(square, (0.0, 0.0, 0.0), 6.1, 5.0, 5.0, 0.3)
    # 6.1 rad is 0.18 rad short of a full turn: the climb turns +0.18, not −6.1.
    assert plan.reference.at(0.0).yaw == pytest.approx(6.1 - 2 * 3.141592653589793)
