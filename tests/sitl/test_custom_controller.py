"""The paper's full cascade on ArduCopter SITL: `fly` runs the outer loop (X, Y ERL, Z STA) and
sends attitude and thrust over MAVLink in GUIDED_NOGPS, and our custom-controller backend
(onboard/ardupilot/AC_CustomControl_SMC, CC_TYPE 3) runs the super-twisting attitude law on
board; against the same flight on ArduCopter's own attitude controller (the switch left low).
Both inner laws get the gains of the same file as the outer loop (the CC3_ parameters written
from it). A ground station as system 255 (cc_gcs.py) throws the switch, RC channel 6, once the
vehicle is 1 m up, and records SERVO_OUTPUT_RAW for the chattering.

Opt-in: `ARDUCOPTER_CC_SITL_BIN` (a SITL build with the backend, onboard/README.md) and
`ARDUCOPTER_DEFAULTS` if the binary is not in its ArduPilot tree (conftest.py)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cc_gcs import CustomControlGcs, cc3_params, chattering
from sitl_helpers import fly, record

from smc_offboard.config import bundled_configs_dir

ARDUCOPTER_CC_ENV = "ARDUCOPTER_CC_SITL_BIN"

GAINS = {
    "paper gains": bundled_configs_dir() / "gains" / "paper.yaml",
    "tuned gains": bundled_configs_dir() / "gains" / "tuned.yaml",
}
# The custom controller: ours, on roll, pitch and yaw, on RC channel 6; the ground station's
# link (serial1) fast enough for SERVO_OUTPUT_RAW at 200 Hz.
SWITCH_ON = {"CC_TYPE": 3, "CC_AXIS_MASK": 7, "RC6_OPTION": 109, "SERIAL1_BAUD": 921}
ON_HEIGHT_M = 1.0
FIGURES = (
    "chattering_p2p_n",
    "chattering_p2p_thrust",
    "chattering_p2p_pwm_us",
    "servo_hz",
    "switched_on_ms",
    "trajectory_window_ms",
)


def write_parm(path: Path, gains_file: Path) -> Path:
    """The defaults file added after copter.parm."""
    lines = [
        f"{name} {value:.9g}" for name, value in {**SWITCH_ON, **cc3_params(gains_file)}.items()
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("inner", ["smc onboard", "arducopter attitude controller"])
@pytest.mark.parametrize("gains", list(GAINS))
def test_the_cascade_on_the_custom_controller(
    arducopter_sitl, tmp_path: Path, gains: str, inner: str
) -> None:
    smc = inner == "smc onboard"
    parm = write_parm(tmp_path / "custom_controller.parm", GAINS[gains])
    sitl = arducopter_sitl("udp", binary_env=ARDUCOPTER_CC_ENV, defaults=[parm], gcs=True)
    args = ["--set-guid-options", "--gains", str(GAINS[gains])]
    gcs = CustomControlGcs(sitl.urls["gcs"], on_height_m=ON_HEIGHT_M if smc else None)
    with gcs:
        data = fly(sitl, sitl.urls["udp"], *args, tmp_path=tmp_path)
        gcs.wait_disarmed(10.0)
    (tmp_path / "gcs.json").write_text(json.dumps(gcs.record.as_dict()) + "\n")
    window = data.get("trajectory_window_ms")
    data |= chattering(gcs.record, tuple(window) if window else None)
    data["switched_on_ms"] = gcs.record.switched_on_ms
    record(f"arducopter udp, {gains}, {inner}", data, FIGURES)

    log = sitl.log.read_text(errors="replace")[-3000:]
    texts = gcs.texts()
    assert data.get("status") == "completed", (
        f"{data.get('status')}: {data.get('reason')}\n{data['stderr']}\n--- texts {texts}\n{log}"
    )
    assert data["final_state"] == "landed, disarmed"
    assert sitl.alive(), f"arducopter died:\n{log}"
    # The backend never refused its input nor its parameters ("CC SMC: ..." says so).
    assert not [t for t in texts if t.startswith("CC SMC")], texts
    if smc:
        # On before the trajectory, and on until the disarm (the station lowers the switch after).
        assert "Custom controller is ON" in texts, texts
        assert gcs.record.switched_on_ms < window[0]
        on = texts.index("Custom controller is ON")
        disarm = next((i for i in range(on, len(texts)) if texts[i] == "Disarming motors"), None)
        assert "Custom controller is OFF" not in texts[on:disarm], texts
    else:
        assert "Custom controller is ON" not in texts, texts
    assert data["servo_hz"] > 100.0
    assert data["mean_position_error_m"] < 0.3
    assert data["max_position_error_m"] < 1.0
    assert data["chattering_p2p_n"] is not None
