"""One flight path (`offboard.run.run_flight`) under `fly`, `api.fly` and `demo`: explicit
gains win on every autopilot and the report names the file flown; a lockstep flight is judged
on the autopilot's clock and says so."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from flight_helpers import PAPER

from sitl_mock.api import start_mock
from smc_offboard import api
from smc_offboard.cli import main as cli_main
from smc_offboard.commands.output import format_flight
from smc_offboard.config import ConfigError
from smc_offboard.controllers import with_gains
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.offboard.report import ExitCode, FlightReport, timing_warnings
from smc_offboard.trajectory import TrajectoryParams

ROOT = Path(__file__).resolve().parents[1]
PAPER_GAINS = str((ROOT / "configs" / "gains" / "paper.yaml").resolve())
PX4_GAINS = str((ROOT / "configs" / "gains" / "px4.yaml").resolve())
# fly's own configuration (per-autopilot gains), on a hover long enough for the SPEC §7 window.
DEFAULTS, _ = load_fly_config(None, None)
HOVER = dataclasses.replace(
    DEFAULTS, mission=TrajectoryParams(kind="hover", hover_s=7.0), takeoff_s=2.0, descend_s=1.5
)


@pytest.fixture
def mock_url():
    """A PX4 mock in lockstep in the paper's world, for one flight: its client URL."""
    mocks = []

    def start() -> str:
        mock = start_mock("px4", lockstep=True, links=("udp",), config=PAPER, estimator_ready_s=0.5)
        mocks.append(mock)
        return mock.udp

    yield start
    for mock in mocks:
        mock.stop()


def test_api_fly_flies_the_gains_it_is_given(mock_url, monkeypatch) -> None:
    monkeypatch.chdir(ROOT)
    # GIVEN the same deterministic lockstep hover flown three ways WHEN api.fly is given Table II
    # as a file THEN it flies them, not px4.yaml, and its report names the file
    given = api.fly(mock_url(), config=HOVER, gains="configs/gains/paper.yaml", lockstep=True)
    default = api.fly(mock_url(), config=HOVER, lockstep=True)
    configured = api.fly(mock_url(), config=with_gains(HOVER, "smc", "paper"), lockstep=True)
    for report in (given, default, configured):
        assert report.exit_code == ExitCode.COMPLETED, report.reason
        assert report.lockstep
    assert given.gains == PAPER_GAINS
    assert default.gains == PX4_GAINS
    # Table II through the configuration flies the very same flight, bit for bit ...
    assert given.mean_position_error_m == configured.mean_position_error_m
    assert given.switching_share == configured.switching_share
    # ... and px4.yaml another one.
    assert given.mean_position_error_m != default.mean_position_error_m


def test_api_fly_refuses_gains_for_the_autopilots_own_controller() -> None:
    with pytest.raises(ConfigError, match="takes no gains file"):
        api.fly("udpin:127.0.0.1:0", config=HOVER, controller="autopilot", gains="paper")
    with pytest.raises(ConfigError, match="no such gains file"):
        api.fly("udpin:127.0.0.1:0", config=HOVER, gains="nonesuch")


def test_fly_cli_names_the_gains_in_the_summary_and_the_json(mock_url, tmp_path, capsys) -> None:
    report_path = tmp_path / "fly.json"
    url = mock_url()
    code = cli_main(
        [
            "fly",
            "--connect",
            url,
            "--mission",
            "hover",
            "--gains",
            "paper",
            "--json",
            str(report_path),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0, out
    assert f"; gains {PAPER_GAINS}" in out
    report = json.loads(report_path.read_text())
    assert report["gains"] == PAPER_GAINS
    # fly on a vehicle is never lockstep: its timing is the wall's.
    assert report["lockstep"] is False and "clock: lockstep" not in out


def test_demo_cli_names_the_gains_and_says_it_was_lockstep(tmp_path, capsys) -> None:
    report_path = tmp_path / "demo.json"
    gains = tmp_path / "mine.yaml"
    gains.write_text((ROOT / "configs" / "gains" / "paper.yaml").read_text())
    args = ["demo", "--mission", "hover", "--gains", str(gains), "--json", str(report_path)]
    assert cli_main(args) == 0
    out = capsys.readouterr().out
    client = json.loads(report_path.read_text())["client"]
    assert client["gains"] == str(gains.resolve())
    assert f"; gains {gains.resolve()}" in out
    assert client["lockstep"] is True
    assert "clock: lockstep" in out


def test_lockstep_judges_timing_on_the_autopilots_clock() -> None:
    # GIVEN a flight whose wall-clock setpoint gaps and latency are over the limits, and whose
    # frames (on time_boot_ms) came late
    report = FlightReport(
        mission_frames=1000,
        late_frames=3,
        long_setpoint_gaps=12,
        longest_setpoint_gap_ms=40.0,
        latency_p50_us=900.0,
        latency_p99_us=9000.0,
        flight_position_hz=100.0,
    )
    wall = timing_warnings(report, 100.0)
    assert len(wall) == 3
    # WHEN it was lockstep THEN only the frames' figures are judged: on the autopilot's clock
    # each setpoint came with its frame
    report.lockstep = True
    assert timing_warnings(report, 100.0) == [wall[0]]
    assert "position frames" in wall[0]
    assert "clock: lockstep" in format_flight(report.as_dict())
    report.lockstep = False
    assert "clock: lockstep" not in format_flight(report.as_dict())
