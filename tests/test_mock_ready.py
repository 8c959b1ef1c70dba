"""The demo starts the mock as a process and flies once the mock says it is ready
(`sitl-mock --ready-fd`): a slow start never eats `fly`'s heartbeat timeout, and a mock that
never gets ready, exits, or never answers ends the run with what failed, the mock's log and the
documented exit code, never a traceback."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import pytest
from flight_helpers import HOVER, PAPER, SHORT

from smc_offboard.cli import main as cli_main
from smc_offboard.offboard import mock_process
from smc_offboard.offboard.demo import run_demo
from smc_offboard.offboard.report import ExitCode

# Launchers put in place of `python -m sitl_mock` (arguments follow, `--ready-fd FD` among
# them): the real mock after a delay longer than fly's heartbeat timeout, one that dies at
# once, one that never says it is ready, one that says so and then never answers.
DELAYED_S = 11.0
DELAYED = (
    f"import sys, time; time.sleep({DELAYED_S}); from sitl_mock.cli import main; "
    "sys.exit(main(sys.argv[1:]))"
)
DIES = "import sys; print('mock: cannot open the truth log', file=sys.stderr); sys.exit(4)"
HANGS = "import time; time.sleep(600)"
SILENT = (
    "import os, sys, time; fd = int(sys.argv[sys.argv.index('--ready-fd') + 1]); "
    "os.write(fd, b'ready\\n'); print('mock: up, but deaf', file=sys.stderr, flush=True); "
    "time.sleep(600)"
)


def launcher(monkeypatch: pytest.MonkeyPatch, code: str) -> None:
    monkeypatch.setattr(mock_process, "MOCK_COMMAND", (sys.executable, "-c", code))


def test_a_mock_slower_to_start_than_the_heartbeat_timeout_still_flies(monkeypatch) -> None:
    # GIVEN a mock that takes longer to start than fly waits for a heartbeat
    assert SHORT.link.heartbeat_timeout_s < DELAYED_S
    launcher(monkeypatch, DELAYED)
    # WHEN the demo flies it THEN it waits for the mock's ready line, flies and lands
    result = run_demo(SHORT, HOVER, scenario=PAPER)
    report = result.report
    assert report.exit_code == ExitCode.COMPLETED, (report.reason, result.mock_log_tail)
    assert report.final_state == "landed, disarmed"
    assert result.sim_time_s >= report.flight_sim_s > 0.0  # the mock's truth log spans it


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = cli_main(["demo", "--mission", "hover", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_a_mock_that_exits_at_once_is_reported_with_its_log(monkeypatch, capsys, tmp_path):
    launcher(monkeypatch, DIES)
    report_path = tmp_path / "demo.json"
    code, out, err = run_cli(capsys, "--json", str(report_path))
    assert code == ExitCode.LINK_OR_PREFLIGHT
    assert "the mock exited with code 4 before it was ready" in err
    assert "mock log (last 20 lines):\nmock: cannot open the truth log" in err
    assert "status: mock_exited" in out
    assert "Traceback" not in out + err
    client = json.loads(report_path.read_text())["client"]
    assert (client["status"], client["exit_code"]) == ("mock_exited", 3)


def test_figures_report_a_failed_demo_flight_and_keep_the_file(monkeypatch, capsys, tmp_path):
    # GIVEN a mock that dies at once, and a figures file from before
    launcher(monkeypatch, DIES)
    out = tmp_path / "figures.json"
    out.write_text('{"paper": {"kept": 1}}\n', encoding="utf-8")
    # WHEN `figures` flies a section of demo flights
    code = cli_main(["figures", "--only", "quickstart", "--out", str(out)])
    err = capsys.readouterr().err
    # THEN it says which flight failed, with the mock's log, exits 3 and writes nothing
    assert code == ExitCode.LINK_OR_PREFLIGHT
    assert "figures: quickstart: demo on px4 did not complete: mock_exited" in err
    assert "mock: cannot open the truth log" in err
    assert "Traceback" not in err
    assert json.loads(out.read_text(encoding="utf-8")) == {"paper": {"kept": 1}}


def test_a_mock_that_never_gets_ready_ends_at_the_limit(monkeypatch, capsys) -> None:
    launcher(monkeypatch, HANGS)
    monkeypatch.setattr(mock_process, "READY_TIMEOUT_S", 1.0)
    code, out, err = run_cli(capsys, "--json", "-")
    assert code == ExitCode.LINK_OR_PREFLIGHT
    assert "the mock was not ready within 1 s" in err
    assert "Traceback" not in out + err


def test_a_mock_refusing_its_arguments_is_bad_input(capsys, tmp_path) -> None:
    # The real mock, given a fault mix that is not there: its own message, and exit 2.
    code, out, err = run_cli(capsys, "--faults", str(tmp_path / "missing.yaml"))
    assert code == ExitCode.USAGE
    assert "the mock exited with code 2 before it was ready" in err
    assert "missing.yaml" in err.split("mock log")[1]
    assert "Traceback" not in out + err


def test_a_mock_that_never_answers_is_a_heartbeat_timeout(monkeypatch) -> None:
    # Ready, then deaf: fly's own heartbeat timeout ends it, with no truth log to read.
    launcher(monkeypatch, SILENT)
    quick = dataclasses.replace(SHORT, link=dataclasses.replace(SHORT.link, heartbeat_timeout_s=1))
    result = run_demo(quick, HOVER, scenario=PAPER)
    assert result.report.exit_code == ExitCode.LINK_OR_PREFLIGHT
    assert result.report.status == "no_heartbeat"
    assert result.truth["mean_position_error_m"] is None
    assert "mock: up, but deaf" in result.mock_log_tail


def test_interrupted_while_the_mock_starts(monkeypatch) -> None:
    launcher(monkeypatch, HANGS)
    result = run_demo(SHORT, HOVER, scenario=PAPER, interrupted=lambda: True)
    assert (result.report.status, result.report.exit_code) == ("interrupted", 130)


def test_the_mock_refuses_a_ready_fd_it_cannot_write() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "sitl_mock", "--ready-fd", "987"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert run.returncode == 2
    assert "--ready-fd: not a writable descriptor: 987" in run.stderr
