"""The paper's full cascade on PX4 SITL (SIH quadrotor): `fly` runs the outer loop (X, Y ERL,
Z STA) and sends attitude and thrust over MAVLink in OFFBOARD, and our PX4 module
smc_att_control (onboard/px4/, the core onboard/core/smc_inner) runs the super-twisting
attitude law on board in place of mc_att_control and mc_rate_control, which are stopped once
PX4's startup script has run. Both sides fly the gains of the same file (`start -g paper` with
Table II, `-g tuned` with configs/gains/tuned.yaml). Stock PX4 under the same `fly` is
test_real_sitl.py's PX4 case.

Opt-in: `PX4_SMC_SITL_BIN`, a PX4 SITL binary (its `etc/` beside `bin/`) built with the module
(EXTERNAL_MODULES_LOCATION, onboard/README.md); or any PX4 SITL binary together with
`PX4_SMC_MODULE`, the module built as a dynamic smc_att_control.px4mod, which PX4's `dyn` loads.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from sitl_helpers import Sitl, fly, record

from smc_offboard.config import bundled_configs_dir

PX4_SMC_ENV, PX4_SMC_MODULE_ENV = "PX4_SMC_SITL_BIN", "PX4_SMC_MODULE"
GAINS = {
    "paper": bundled_configs_dir() / "gains" / "paper.yaml",
    "tuned": bundled_configs_dir() / "gains" / "tuned.yaml",
}


def _module() -> list[str]:
    """How the module is called in PX4's shell: built in, or through `dyn`."""
    path = os.environ.get(PX4_SMC_MODULE_ENV)
    return (
        [
            "dyn",
            str(Path(path).resolve()),
        ]
        if path
        else ["smc_att_control"]
    )


def _options(gains: str) -> dict:
    return {
        "binary_env": PX4_SMC_ENV,
        "commands": [
            ["mc_rate_control", "stop"],
            ["mc_att_control", "stop"],
            [*_module(), "start", "-g", gains],
        ],
    }


def _status(sitl: Sitl) -> str:
    """The module's `status` line (updates, refusals, saturations)."""
    binary = Path(os.environ[PX4_SMC_ENV])
    instance = int(sitl.urls["udp"].rsplit(":", 1)[1]) - 14540
    name, *args = _module()
    run = subprocess.run(
        [str(binary.parent / f"px4-{name}"), "--instance", str(instance), *args, "status"],
        capture_output=True,
        text=True,
        timeout=30.0,
    )
    return run.stdout + run.stderr


@pytest.mark.parametrize(
    ("px4_sitl", "gains"),
    [(_options(gains), gains) for gains in GAINS],
    ids=[f"{gains} gains" for gains in GAINS],
    indirect=["px4_sitl"],
)
def test_the_cascade_on_the_px4_module(px4_sitl: Sitl, tmp_path: Path, gains: str) -> None:
    started = (tmp_path / "px4-commands.log").read_text()
    assert "smc_att_control] started" in started, started
    args = ["--gains", str(GAINS[gains])]
    data = fly(px4_sitl, px4_sitl.urls["udp"], *args, tmp_path=tmp_path)
    status = _status(px4_sitl)
    data["module_status"] = status.strip()
    record(f"px4 udp, {gains} gains, smc_att_control", data, ("module_status",))

    log = px4_sitl.log.read_text(errors="replace")[-3000:]
    assert data.get("status") == "completed", (
        f"{data.get('status')}: {data.get('reason')}\n{data['stderr']}\n{log}"
    )
    assert data["final_state"] == "landed, disarmed"
    assert px4_sitl.alive(), f"px4 died:\n{log}"
    # The module flew (and the stock controllers did not come back), never refusing a sample.
    assert "running:" in status and " 0 refused" in status, status
    for stock in ("mc_rate_control", "mc_att_control"):
        binary = Path(os.environ[PX4_SMC_ENV]).parent / f"px4-{stock}"
        instance = int(px4_sitl.urls["udp"].rsplit(":", 1)[1]) - 14540
        run = subprocess.run(
            [str(binary), "--instance", str(instance), "status"],
            capture_output=True,
            text=True,
            timeout=30.0,
        )
        assert "not running" in run.stdout + run.stderr, run.stdout + run.stderr
