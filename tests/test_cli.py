"""`smc-offboard simulate` and `bench` from the command line."""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from sitl_mock.cli import build_parser as mock_parser
from smc_offboard.bench import bench_path
from smc_offboard.cli import build_parser, main
from smc_offboard.figures.runs import ENTRANTS

REQUIRED_KEYS = {
    "mean_position_error_m",
    "rms_position_error_m",
    "max_position_error_m",
    "rms_yaw_error_rad",
    "chattering_p2p_n",
    "sim_time_s",
    "wall_time_s",
    "real_time_factor",
    "exit_status",
}


def test_simulate_writes_json_with_every_key(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run.json"
    assert main(["simulate", "--duration", "7", "--seed", "3", "--json", str(out)]) == 0
    report = json.loads(out.read_text())
    assert set(report) >= REQUIRED_KEYS
    assert report["exit_status"] == "completed"
    assert report["sim_time_s"] == pytest.approx(7.0)
    assert report["seed"] == 3
    table = capsys.readouterr().out
    assert "mean position error" in table and "exit status: completed" in table


def test_simulate_json_to_stdout_keeps_stdout_clean(capsys) -> None:
    assert main(["simulate", "--duration", "6", "--json", "-"]) == 0
    captured = capsys.readouterr()
    report = json.loads(captured.out)
    assert report["exit_status"] == "completed"
    assert "mean position error" in captured.err


def test_short_run_has_null_not_nan_metrics(capsys) -> None:
    # Shorter than the 5 s metric start: no error samples; JSON says null, not NaN.
    assert main(["simulate", "--duration", "1", "--json", "-"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["mean_position_error_m"] is None


def test_simulate_set_overrides_a_key_and_refuses_bad_ones(capsys) -> None:
    # GIVEN the same run with and without a 4 N steady wind THEN the error differs.
    assert main(["simulate", "--duration", "7", "--json", "-"]) == 0
    calm = json.loads(capsys.readouterr().out)
    args = ["simulate", "--duration", "7", "--json", "-", "--set", "disturbances.wind_n=4"]
    assert main(args) == 0
    windy = json.loads(capsys.readouterr().out)
    assert windy["mean_position_error_m"] > calm["mean_position_error_m"]
    for bad, says in (
        ("controller.gains.x.ki=-1", "outside the valid range"),
        ("controller.gains.x=1", "group of keys"),
        ("nope=1", "no key 'nope'"),
        ("seed", "KEY=VALUE"),
        ("trajectory.kind=spiral", "is not one of"),
    ):
        assert main(["simulate", "--duration", "1", "--set", bad]) == 2
        assert says in capsys.readouterr().err


def test_bad_config_exits_2_naming_file_and_key(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("trajectory:\n  kind: paper_sqare\n")
    assert main(["simulate", "--config", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "trajectory.kind" in err and "paper_square" in err


def test_rates_that_do_not_fit_the_plant_step_are_a_config_error(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "rates.yaml"
    bad.write_text("rates: {inner_hz: 300}\n")
    assert main(["simulate", "--config", str(bad)]) == 2
    assert "rates.inner_hz" in capsys.readouterr().err


def test_diverged_run_exits_1(tmp_path: Path, capsys) -> None:
    cfg = tmp_path / "weak.yaml"
    cfg.write_text("plant: {vehicle: {rotor_force_max_n: 2.0}}\nmax_position_error_m: 3.0\n")
    assert main(["simulate", "--config", str(cfg), "--json", "-"]) == 1
    assert json.loads(capsys.readouterr().out)["exit_status"] == "diverged"


def test_bench_quick_reports_every_figure(tmp_path: Path) -> None:
    # (How long it takes is the bench's business, not an assertion: CI's machine is shared.)
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--repeats", "1", "--json", str(out)]) == 0
    figures = json.loads(out.read_text())
    for key in (
        "outer_law_us",
        "inner_law_us",
        "offboard_update_us",
        "plant_step_us",
        "paper_scenario_rtf",
        "pid_outer_law_us",
        "pid_inner_law_us",
        "lockstep_flight_rtf",
        "mock_frame_cost_us",
        "realtime_latency_p50_us",
        "realtime_latency_p99_us",
        "rerun_sim_overhead",
        "rerun_lockstep_rtf_ratio",
        "rerun_realtime_recorder_us_per_frame",
    ):
        assert math.isfinite(figures[key]) and figures[key] > 0.0, key
    assert figures["realtime_missed_periods"] >= 0
    rows = figures["tracking"]
    # Quick: the paper case for the five controllers, 10 s each (the full table: `figures`).
    assert set(rows) == {f"paper/{name}" for name in ENTRANTS}
    for row in rows.values():
        assert row["exit_status"] == "completed"
        for key in ("mean_position_error_m", "max_position_error_m", "chattering_p2p_n"):
            assert math.isfinite(row[key]) and row[key] >= 0.0


def test_bench_quick_never_writes_the_docs(capsys) -> None:
    before = bench_path().read_bytes()
    assert main(["bench", "--quick", "--docs"]) == 2
    assert "--quick" in capsys.readouterr().err
    assert bench_path().read_bytes() == before


def test_console_help_runs() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "smc_offboard.cli", "simulate", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 0
    assert "--json" in result.stdout and "--seed" in result.stdout


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _option(parser: argparse.ArgumentParser, flag: str) -> argparse.Action:
    return next(a for a in parser._actions if flag in a.option_strings)


def test_every_command_explains_every_option() -> None:
    commands = _subparsers(build_parser())
    assert len(commands) == 13
    for name, parser in [*commands.items(), ("sitl-mock", mock_parser())]:
        text = parser.format_help()
        assert parser.description, name
        for action in parser._actions:
            assert action.help, (name, action.dest)
            for flag in action.option_strings:
                assert flag in text, (name, flag)


def test_shared_options_read_the_same_in_both_command_lines() -> None:
    # GIVEN every command line that takes a signing key or writes JSON
    commands = _subparsers(build_parser())
    signing = [commands[name] for name in ("fly", "watch", "demo")] + [mock_parser()]
    # THEN the key file's help is one text, and --json always says where '-' puts it
    assert len({_option(p, "--signing-key-file").help for p in signing}) == 1
    for name, parser in commands.items():
        if any("--json" in a.option_strings for a in parser._actions):
            assert "to stdout with '-'" in _option(parser, "--json").help, name
