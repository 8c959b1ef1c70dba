"""The unchanged client against real PX4 SITL (SIH) and ArduCopter SITL: the paper square with
`fly`'s defaults, and the same reference through the autopilot's own position controller
(`--controller autopilot`), each from a fresh SITL. Opt-in: see conftest.py."""

from __future__ import annotations

from pathlib import Path

import pytest
from sitl_helpers import Sitl, fly, record


def _completed(sitl: Sitl, data: dict) -> None:
    log = sitl.log.read_text(errors="replace")[-3000:]
    assert data.get("status") == "completed", (
        f"{data.get('status')}: {data.get('reason')}\n{data['stderr']}\n--- {sitl.name} log\n{log}"
    )
    assert data["final_state"] == "landed, disarmed"
    assert data["mean_position_error_m"] is not None
    assert sitl.alive(), f"{sitl.name} died:\n{log}"


@pytest.mark.parametrize("controller", ["smc", "autopilot"])
def test_px4_sih_flies_the_square(px4_sitl: Sitl, tmp_path: Path, controller: str) -> None:
    args = () if controller == "smc" else ("--controller", "autopilot")
    data = fly(px4_sitl, px4_sitl.urls["udp"], *args, tmp_path=tmp_path)
    record(f"px4 udp {controller}", data)
    _completed(px4_sitl, data)
    assert data["hover_thrust_source"] == "MPC_THR_HOVER"


@pytest.mark.parametrize("link,controller", [("udp", "smc"), ("tcp", "smc"), ("udp", "autopilot")])
def test_arducopter_flies_the_square(
    arducopter_sitl: Sitl, tmp_path: Path, link: str, controller: str
) -> None:
    args = ["--set-guid-options"]
    if controller != "smc":
        args += ["--controller", controller]
    data = fly(arducopter_sitl, arducopter_sitl.urls[link], *args, tmp_path=tmp_path)
    record(f"arducopter {link} {controller}", data)
    _completed(arducopter_sitl, data)
    assert data["hover_thrust_source"] == "MOT_THST_HOVER"
