"""The soak, short: real time against the mock under a fault mix that hits early; the loop holds
and the figures add up."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from flight_helpers import CONFIG

from smc_offboard.cli import main as cli_main
from smc_offboard.offboard.soak import run_soak, soak_config

# The spike's window is longer than the longest gap between position frames on the PX4 world's
# 8 ms estimator grid (16 ms), so it always holds one; 10 ms could fall between two.
MIX = """
seed: 3
uplink: {loss: 0.05, latency_ms: 10.0, jitter_ms: 5.0, duplicate: 0.01, reorder: 0.01}
downlink: {loss: 0.05, latency_ms: 10.0, jitter_ms: 5.0, duplicate: 0.01, reorder: 0.01}
faults:
  - {kind: spike_position, start_s: 8.005, duration_s: 0.02}
  - {kind: nan_position, start_s: 9.0, duration_s: 0.025}
  - {kind: frozen_position, start_s: 10.0, duration_s: 0.025}
  - {kind: gust, start_s: 11.0, duration_s: 1.0, value: [3.0, -2.0, 0.0]}
  - {kind: rotor_loss, start_s: 12.0, duration_s: 2.0, value: [2, 0.1]}
"""


def test_soak_mission_fills_the_duration() -> None:
    long = soak_config(CONFIG, 600.0)
    assert long.mission.kind == "paper_square" and long.mission.laps == 14
    assert 560.0 < long.mission.build().duration_s + long.takeoff_s + long.descend_s <= 600.0
    short = soak_config(CONFIG, 16.0)
    assert short.mission.kind == "hover" and short.mission.hover_s == 6.0


def test_short_soak_holds_under_the_fault_mix(tmp_path: Path) -> None:
    mix = tmp_path / "mix.yaml"
    mix.write_text(MIX)
    config = dataclasses.replace(CONFIG, link=dataclasses.replace(CONFIG.link, latency_s=0.02))
    result, figures = run_soak(config, 16.0, mix)
    assert figures["status"] == "completed", (figures["reason"], result.mock_log[-1500:])
    assert figures["failsafes"] == {}
    injected = figures["faults_injected"]
    for kind in ("spike_position", "nan_position", "frozen_position"):
        assert injected[f"fault_{kind}"] >= 1
    client = figures["client_invalid"]
    assert client["glitch_frames"] >= 1 and client["frozen_frames"] >= 1
    assert client["invalid_frames"] >= 3 and client["held_setpoints"] == client["invalid_frames"]
    dropped = figures["mock_dropped"]
    assert dropped["uplink_lost"] > 0 and dropped["downlink_lost"] > 0
    # The stream never stopped for as long as the stale timeout, and ran near its rate.
    assert figures["longest_setpoint_gap_ms"] < 1000 * CONFIG.link.stale_timeout_s
    assert figures["setpoint_rate_hz"] > 80.0
    # The window scored is the hover's last second, just after a 3.6 N gust and during the weak
    # rotor: with no integral action the outer loop gives way about as far as under a steady
    # 4 N push (1.07 m in the README's table), and no further.
    assert figures["tracking_truth"]["max_position_error_m"] < 1.2


def test_soak_cli_refuses_a_bad_mix_at_once(tmp_path: Path, capsys) -> None:
    mix = tmp_path / "mix.yaml"
    mix.write_text("uplink: {loss: 3}\n")
    assert cli_main(["soak", "--duration", "5", "--faults", str(mix)]) == 2
    assert "uplink.loss" in capsys.readouterr().err
