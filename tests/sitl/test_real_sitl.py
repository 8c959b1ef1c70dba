"""The unchanged client against real PX4 SITL (SIH) and ArduCopter SITL: the paper square with
`fly`'s defaults (Table II), the tuned gains and the PID outer loop, and the same reference
through the autopilot's own position controller (`--controller autopilot`), each from a fresh
SITL. Opt-in: see conftest.py."""

from __future__ import annotations

from pathlib import Path

import pytest
from sitl_helpers import Sitl, fly, record

from smc_offboard.config import bundled_configs_dir

TUNED = str(bundled_configs_dir() / "gains" / "tuned.yaml")
CASES = {
    "paper gains": (),
    "tuned gains": ("--gains", TUNED),
    "pid": ("--controller", "pid"),
    "autopilot": ("--controller", "autopilot"),
}


def _completed(sitl: Sitl, data: dict) -> None:
    log = sitl.log.read_text(errors="replace")[-3000:]
    assert data.get("status") == "completed", (
        f"{data.get('status')}: {data.get('reason')}\n{data['stderr']}\n--- {sitl.name} log\n{log}"
    )
    assert data["final_state"] == "landed, disarmed"
    assert data["mean_position_error_m"] is not None
    assert sitl.alive(), f"{sitl.name} died:\n{log}"


@pytest.mark.parametrize("case", list(CASES))
def test_px4_sih_flies_the_square(px4_sitl: Sitl, tmp_path: Path, case: str) -> None:
    data = fly(px4_sitl, px4_sitl.urls["udp"], *CASES[case], tmp_path=tmp_path)
    record(f"px4 udp, {case}", data)
    _completed(px4_sitl, data)
    assert data["hover_thrust_source"] == "MPC_THR_HOVER"


@pytest.mark.parametrize(
    "link,case",
    [("udp", case) for case in CASES] + [("tcp", "paper gains")],
)
def test_arducopter_flies_the_square(arducopter_sitl, tmp_path: Path, link: str, case: str) -> None:
    sitl = arducopter_sitl(link)
    args = ("--set-guid-options", *CASES[case])
    data = fly(sitl, sitl.urls[link], *args, tmp_path=tmp_path)
    record(f"arducopter {link}, {case}", data)
    _completed(sitl, data)
    assert data["hover_thrust_source"] == "MOT_THST_HOVER"
