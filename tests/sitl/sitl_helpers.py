"""What the SITL tests share: a running SITL, a `fly` run as a user runs it, the record of
its figures."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

# Flights are real time: preflight, a 5 s climb, the 50 s square, the descent and LAND.
FLIGHT_TIMEOUT_S = 400.0


@dataclass
class Sitl:
    """A running SITL: where to connect and its log."""

    name: str
    urls: dict[str, str]
    log: Path
    process: subprocess.Popen

    def alive(self) -> bool:
        """Still running."""
        return self.process.poll() is None


def binary(env: str) -> Path:
    """The SITL binary $`env` names; skips (opt-in) when it is not set."""
    value = os.environ.get(env)
    if not value:
        pytest.skip(f"{env} is not set: point it to a built SITL binary to fly real SITL")
    path = Path(value)
    if not path.is_file() or not os.access(path, os.X_OK):
        pytest.fail(f"{env}={value} is not an executable file")
    return path


def fly(sitl: Sitl, url: str, *args: str, tmp_path: Path) -> dict:
    """`smc-offboard fly` as a user runs it; its JSON report (raises with the log tail on a
    timeout)."""
    report = tmp_path / f"fly-{len(list(tmp_path.glob('fly-*.json')))}.json"
    cmd = [sys.executable, "-m", "smc_offboard.cli", "fly", "--connect", url, *args]
    started = time.monotonic()
    run = subprocess.run(
        [*cmd, "--json", str(report)],
        capture_output=True,
        text=True,
        timeout=FLIGHT_TIMEOUT_S,
        stdin=subprocess.DEVNULL,
    )
    data = json.loads(report.read_text()) if report.exists() else {}
    data["command"] = " ".join(["smc-offboard", *cmd[3:]])
    data["wall_s"] = time.monotonic() - started
    data["stdout"], data["stderr"] = run.stdout, run.stderr[-4000:]
    return data


def record(name: str, data: dict, extra: tuple[str, ...] = ()) -> None:
    """Print a flight's figures (and the `extra` keys of `data`) and append them to
    $SITL_RESULTS."""
    keys = (
        "status",
        "reason",
        "mean_position_error_m",
        "max_position_error_m",
        "hover_thrust",
        "hover_thrust_source",
        "final_state",
        "latency_p50_us",
        "latency_p99_us",
        "late_frames",
        "mission_frames",
        "longest_setpoint_gap_ms",
        "warnings",
        "gains",
        "command",
        *extra,
    )
    row = {"case": name, **{k: data.get(k) for k in keys}}
    print(json.dumps(row, indent=1))
    target = os.environ.get("SITL_RESULTS")
    if target:
        path = Path(target)
        rows = json.loads(path.read_text()) if path.exists() else []
        rows.append(row)
        path.write_text(json.dumps(rows, indent=1) + "\n")
