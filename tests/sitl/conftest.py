"""Opt-in: real PX4 SITL (SIH) and ArduCopter SITL, started headless on loopback from clean
parameters. Skipped, with the reason, unless the binaries are given:

- `PX4_SITL_BIN`: PX4's `build/px4_sitl_default/bin/px4` (its `etc/` beside `bin/`);
- `ARDUCOPTER_SITL_BIN`: ArduPilot's `build/sitl/bin/arducopter`; its defaults file is
  `Tools/autotest/default_params/copter.parm` of the same tree, or `ARDUCOPTER_DEFAULTS`;
- `ARDUCOPTER_CC_SITL_BIN`: the same with our custom controller compiled in (onboard/README.md),
  for tests/sitl/test_custom_controller.py; the defaults file is found the same way;
- `PX4_SMC_SITL_BIN`: a PX4 SITL build with our smc_att_control module (onboard/README.md), for
  tests/sitl/test_px4_module.py (`PX4_SMC_MODULE`: the module as a `dyn`-loadable .px4mod
  instead, for a binary without it);
- `SITL_RESULTS`: a JSON file the flights' figures are appended to (optional);
- `SITL_LOGS`: a folder ArduCopter SITL's dataflash logs are copied to when it stops, one
  `TEST-N.BIN` per SITL started (optional; `smc-offboard fit-estimate` reads them).

Every process started here is stopped (its whole process group) in the fixture's finally.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import pytest
from sitl_helpers import Sitl
from sitl_helpers import binary as _binary

PX4_ENV, ARDUCOPTER_ENV = "PX4_SITL_BIN", "ARDUCOPTER_SITL_BIN"
# The stock defaults, relative to the ArduPilot tree the binary was built in.
COPTER_PARM = Path("Tools/autotest/default_params/copter.parm")


def _free(port: int, kind: int = socket.SOCK_DGRAM) -> bool:
    """Nothing holds 127.0.0.1:`port` (UDP; TCP with `kind=socket.SOCK_STREAM`)."""
    with socket.socket(socket.AF_INET, kind) as sock:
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


def _keep_logs(tmp_path: Path, test: str) -> None:
    """ArduCopter SITL's dataflash logs (each SITL's `logs/`) into `SITL_LOGS`, if it is set."""
    folder = os.environ.get("SITL_LOGS")
    if not folder:
        return
    dest = Path(folder)
    dest.mkdir(parents=True, exist_ok=True)
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in test)
    for n, log in enumerate(sorted(tmp_path.glob("arducopter-*/logs/*.BIN"))):
        shutil.copy2(log, dest / f"{safe}-{n}.BIN")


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


def _px4_commands(
    binary: Path, instance: int, log: Path, commands: Sequence[Sequence[str]], out: Path
) -> None:
    """Once PX4's startup script has run, each command as `bin/px4-NAME --instance I ARGS`
    (PX4's client, like its shell); their output goes to `out`."""
    deadline = time.monotonic() + 60.0
    while "Startup script returned" not in log.read_text(errors="replace"):
        if time.monotonic() > deadline:
            pytest.fail(f"PX4 did not finish its startup script:\n{log.read_text()[-3000:]}")
        time.sleep(0.25)
    with out.open("a") as sink:
        for name, *args in commands:
            client = [str(binary.parent / f"px4-{name}"), "--instance", str(instance), *args]
            run = subprocess.run(client, capture_output=True, text=True, timeout=30.0)
            sink.write(f"$ {' '.join(client)}\n{run.stdout}{run.stderr}")
            if run.returncode != 0:
                pytest.fail(
                    f"{' '.join(client)} returned {run.returncode}:\n{run.stdout}{run.stderr}"
                )


@pytest.fixture
def px4_sitl(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Sitl]:
    """PX4 SITL with the SIH quadrotor (airframe 10040), fresh parameters, real time. Its
    offboard link sends to 127.0.0.1:14540 + instance; the instance is the first whose ports
    are free. Options, by indirect parametrization (none: the stock build as is): a dict with
    `binary_env` (another build's variable, PX4_SMC_SITL_BIN) and `commands` (PX4 commands such
    as `["mc_rate_control", "stop"]`, run through PX4's client once its startup script has run;
    their output in `px4-commands.log`)."""
    options = getattr(request, "param", None) or {}
    binary = _binary(options.get("binary_env", PX4_ENV))
    etc = binary.parent.parent / "etc"
    instance = next(i for i in range(10) if _free(14540 + i) and _free(14580 + i))
    process, log = _start(
        "px4",
        [str(binary), "-d", "-i", str(instance), "-w", str(tmp_path / "rootfs"), str(etc)],
        tmp_path,
        {"PX4_SIM_MODEL": "sihsim_quadx", "PX4_SIM_SPEED_FACTOR": "1", "HEADLESS": "1"},
    )
    try:
        if options.get("commands"):
            _px4_commands(binary, instance, log, options["commands"], tmp_path / "px4-commands.log")
        yield Sitl("px4", {"udp": f"udpin:127.0.0.1:{14540 + instance}"}, log, process)
    finally:
        _stop(process)


@pytest.fixture
def arducopter_sitl(
    tmp_path: Path, request: pytest.FixtureRequest
) -> Iterator[Callable[[str], Sitl]]:
    """A factory: `arducopter_sitl("udp" | "tcp")` starts ArduCopter SITL, quad frame, the
    stock copter.parm defaults, wiped parameters, real time, as the first instance (`-I`)
    whose ports are free. serial0 is SITL's TCP server (5760 + 10 I; SITL binds it on every
    interface and waits for a connection), or for "udp" a stream to a free loopback port.
    Options: `binary_env` names another build's variable (ARDUCOPTER_CC_SITL_BIN), `defaults` are
    more defaults files after the stock one, `gcs=True` adds serial1 as a UDP stream to another
    free loopback port (url "gcs", for a second ground station)."""
    started: list[subprocess.Popen] = []

    def start(
        link: str,
        *,
        binary_env: str = ARDUCOPTER_ENV,
        defaults: Sequence[Path] = (),
        gcs: bool = False,
    ) -> Sitl:
        binary = _binary(binary_env)
        given = os.environ.get("ARDUCOPTER_DEFAULTS")
        tree = binary.resolve().parents
        stock = Path(given) if given else tree[min(3, len(tree) - 1)] / COPTER_PARM
        if not stock.is_file():
            pytest.fail(f"ArduCopter defaults {stock} not found (set ARDUCOPTER_DEFAULTS)")
        instance = next(
            i
            for i in range(20)
            if all(_free(5760 + 10 * i + k, socket.SOCK_STREAM) for k in range(3))
            and all(_free(p + 10 * i) for p in (5501, 5502, 5503, 9005))
        )
        cmd = [
            str(binary),
            "--model",
            "quad",
            "--speedup",
            "1",
            "--wipe",
            "--defaults",
            ",".join(str(path) for path in (stock, *defaults)),
            "-I",
            str(instance),
            "--sim-address",
            "127.0.0.1",
        ]
        if link == "udp":
            port = next(p for p in range(14650, 14750) if _free(p))
            cmd += ["--serial0", f"udpclient:127.0.0.1:{port}"]
            url = f"udpin:127.0.0.1:{port}"
        else:
            url = f"tcp:127.0.0.1:{5760 + 10 * instance}"
        urls = {link: url}
        if gcs:
            taken = {int(url.rsplit(":", 1)[1])}
            port = next(p for p in range(14650, 14750) if p not in taken and _free(p))
            cmd += ["--serial1", f"udpclient:127.0.0.1:{port}"]
            urls["gcs"] = f"udpin:127.0.0.1:{port}"
        workdir = tmp_path / f"arducopter-{len(started)}"
        workdir.mkdir()
        process, log = _start("arducopter", cmd, workdir, {})
        started.append(process)
        return Sitl("arducopter", urls, log, process)

    try:
        yield start
    finally:
        for process in started:
            _stop(process)
        _keep_logs(tmp_path, request.node.name)
