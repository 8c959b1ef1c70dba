"""examples/ run as a user runs them, each against the mock it starts: a MAVSDK-Python mission
(TCP), a pymavlink script (ArduCopter over TCP) and our client as a library (signed, over a
serial pty, lockstep)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TIMEOUT_S = 150.0


@pytest.mark.parametrize(
    "script,last_line",
    [
        ("mavsdk_mission.py", "armed False"),
        ("pymavlink_takeoff.py", "landed and disarmed"),
        ("fly_library.py", "armed False"),
    ],
)
def test_example_runs(script: str, last_line: str) -> None:
    run = subprocess.run(
        [sys.executable, str(EXAMPLES / script)],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        stdin=subprocess.DEVNULL,
        cwd=EXAMPLES.parent,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-3000:]
    lines = run.stdout.strip().splitlines()
    assert lines and last_line in lines[-1], run.stdout[-2000:]
    if script == "mavsdk_mission.py":
        assert "mavsdk: reached 1.5,1.5,-2" in lines and "mavsdk: landed and disarmed" in lines
    if script == "fly_library.py":
        assert lines[-2].startswith("status completed")
        assert "0 unsigned rejected" in lines[-1]
