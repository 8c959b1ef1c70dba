"""The unchanged client against real PX4 SITL (SIH) and ArduCopter SITL: the paper square with
`fly`'s defaults (the gains tuned over that autopilot's loop), Table II, the gains tuned on the
paper model and the PID outer loop, and the same reference through the autopilot's own position
controller (`--controller autopilot`), each from a fresh SITL; then, from the same session's
flights, the defaults against the autopilot's own controller (issue: mean ≤ 0.5×, max below).
Opt-in: see conftest.py."""

from __future__ import annotations

from pathlib import Path

import pytest
from sitl_helpers import Sitl, binary, fly, record

TUNED = "tuned"
CASES = {
    "default gains": (),
    "paper gains": ("--gains", "paper"),
    "tuned gains": ("--gains", TUNED),
    "pid": ("--controller", "pid"),
    "autopilot": ("--controller", "autopilot"),
}
DEFAULT_GAINS = {"px4": "px4.yaml", "arducopter": "ardupilot.yaml"}
# This session's completed flights, by "stack link, case".
FLOWN: dict[str, dict] = {}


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
    _flown("px4 udp", case, data)


@pytest.mark.parametrize(
    "link,case",
    [("udp", case) for case in CASES] + [("tcp", "default gains")],
)
def test_arducopter_flies_the_square(arducopter_sitl, tmp_path: Path, link: str, case: str) -> None:
    sitl = arducopter_sitl(link)
    args = ("--set-guid-options", *CASES[case])
    data = fly(sitl, sitl.urls[link], *args, tmp_path=tmp_path)
    record(f"arducopter {link}, {case}", data)
    _completed(sitl, data)
    assert data["hover_thrust_source"] == "MOT_THST_HOVER"
    _flown(f"arducopter {link}", case, data)


def _flown(head: str, case: str, data: dict) -> None:
    stack = head.split(" ")[0]
    # The report names the gains file flown: the autopilot's own by default, the one --gains
    # names otherwise; none for the baselines' and the autopilot's own loops.
    args = CASES[case]
    if case == "default gains":
        assert data["gains"].endswith(f"/{DEFAULT_GAINS[stack]}"), data["gains"]
    elif args[0] == "--gains":
        assert data["gains"].endswith(f"/configs/gains/{args[1]}.yaml"), data["gains"]
    else:
        assert data["gains"] == "", data["gains"]
    FLOWN[f"{head}, {case}"] = data


@pytest.mark.parametrize(
    "head,env", [("px4 udp", "PX4_SITL_BIN"), ("arducopter udp", "ARDUCOPTER_SITL_BIN")]
)
def test_the_defaults_beat_the_autopilots_own_controller(head: str, env: str) -> None:
    """From this session's flights above (run the module whole): fly's defaults against the
    autopilot's own position controller given the same reference."""
    binary(env)  # opt-in, as the flights are
    missing = [c for c in ("default gains", "autopilot") if f"{head}, {c}" not in FLOWN]
    assert not missing, f"{head}: {missing} not flown in this session (run the whole module)"
    ours, theirs = FLOWN[f"{head}, default gains"], FLOWN[f"{head}, autopilot"]
    ratio = ours["mean_position_error_m"] / theirs["mean_position_error_m"]
    print(
        f"{head}: mean {ours['mean_position_error_m']:.3f} against "
        f"{theirs['mean_position_error_m']:.3f} m ({ratio:.2f}x), max "
        f"{ours['max_position_error_m']:.3f} against {theirs['max_position_error_m']:.3f} m"
    )
    assert ratio <= 0.5
    assert ours["max_position_error_m"] < theirs["max_position_error_m"]
