"""Opt-in: real PX4 SITL (SIH) and ArduCopter SITL, started headless on loopback from clean
parameters. Skipped, with the reason, unless the binaries are given:

- `PX4_SITL_BIN`: PX4's `build/px4_sitl_default/bin/px4` (its `etc/` beside `bin/`);
- `ARDUCOPTER_SITL_BIN`: ArduPilot's `build/sitl/bin/arducopter`; its defaults file is
  `Tools/autotest/default_params/copter.parm` of the same tree, or `ARDUCOPTER_DEFAULTS`;
- `SITL_RESULTS`: a JSON file the flights' figures are appended to (optional).

Every process started here is stopped (its whole process group) in the fixture's finally.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from sitl_helpers import Sitl

PX4_ENV, ARDUCOPTER_ENV = "PX4_SITL_BIN", "ARDUCOPTER_SITL_BIN"


def _binary(env: str) -> Path:
    value = os.environ.get(env)
    if not value:
        pytest.skip(f"{env} is not set: point it to a built SITL binary to fly real SITL")
    path = Path(value)
    if not path.is_file() or not os.access(path, os.X_OK):
        pytest.fail(f"{env}={value} is not an executable file")
    return path


def _udp_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def _tcp_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        try:
            sock.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def _stop(process: subprocess.Popen) -> None:
    if process.poll() is not None:
        return
    for sig, wait_s in ((signal.SIGINT, 5.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(process.pid, sig)
        except ProcessLookupError:
            return
        try:
            process.wait(wait_s)
            return
        except subprocess.TimeoutExpired:
            continue


def _start(
    name: str, cmd: list[str], cwd: Path, env: dict[str, str]
) -> tuple[subprocess.Popen, Path]:
    log = cwd / f"{name}.log"
    with log.open("wb") as out:
        process = subprocess.Popen(
            cmd,
            cwd=cwd,
            env={**os.environ, **env},
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    return process, log


@pytest.fixture
def px4_sitl(tmp_path: Path) -> Iterator[Sitl]:
    """PX4 SITL with the SIH quadrotor (airframe 10040), fresh parameters, real time. Its
    offboard link sends to 127.0.0.1:14540 + instance; the instance is the first whose ports
    are free."""
    binary = _binary(PX4_ENV)
    etc = binary.parent.parent / "etc"
    instance = next(i for i in range(10) if _udp_free(14540 + i) and _udp_free(14580 + i))
    process, log = _start(
        "px4",
        [str(binary), "-d", "-i", str(instance), "-w", str(tmp_path / "rootfs"), str(etc)],
        tmp_path,
        {"PX4_SIM_MODEL": "sihsim_quadx", "PX4_SIM_SPEED_FACTOR": "1", "HEADLESS": "1"},
    )
    try:
        yield Sitl("px4", {"udp": f"udpin:127.0.0.1:{14540 + instance}"}, log, process)
    finally:
        _stop(process)


@pytest.fixture
def arducopter_sitl(tmp_path: Path) -> Iterator[Sitl]:
    """ArduCopter SITL, quad frame, the stock copter.parm defaults, wiped parameters, real
    time. serial0 is TCP (as SITL's 5760, on a free port), serial1 a UDP stream to a free
    loopback port."""
    binary = _binary(ARDUCOPTER_ENV)
    defaults = Path(
        os.environ.get(
            "ARDUCOPTER_DEFAULTS",
            binary.parents[3] / "Tools" / "autotest" / "default_params" / "copter.parm",
        )
    )
    if not defaults.is_file():
        pytest.fail(f"ArduCopter defaults {defaults} not found (set ARDUCOPTER_DEFAULTS)")
    base = next(p for p in range(5760, 6760, 10) if all(_tcp_free(p + k) for k in range(3)))
    udp = next(p for p in range(14650, 14750) if _udp_free(p))
    process, log = _start(
        "arducopter",
        [
            str(binary),
            "--model",
            "quad",
            "--speedup",
            "1",
            "--wipe",
            "--defaults",
            str(defaults),
            "--base-port",
            str(base),
            "--serial1",
            f"udpclient:127.0.0.1:{udp}",
            "--sim-address",
            "127.0.0.1",
        ],
        tmp_path,
        {},
    )
    try:
        yield Sitl(
            "arducopter",
            {"tcp": f"tcp:127.0.0.1:{base}", "udp": f"udpin:127.0.0.1:{udp}"},
            log,
            process,
        )
    finally:
        _stop(process)
