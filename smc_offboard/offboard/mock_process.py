"""The mock as a process of its own (`sitl-mock`), as `demo` runs it: started with its output
to a log file, waited for until it says it is ready (`--ready-fd`), stopped.

A busy machine can take many seconds to start the mock; the wait for its ready line, not
`fly`'s heartbeat timeout, absorbs that, and it ends at once if the mock exits."""

from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from smc_offboard.offboard.report import ExitCode

# How the mock is started; the arguments follow. (Tests put a launcher that delays or fails
# the start in its place.)
MOCK_COMMAND: tuple[str, ...] = (sys.executable, "-m", "sitl_mock")
# How long the mock may take to say it is ready: generous, for a machine busy with other work
# (a loaded 2-core machine took 15 s to import it before its imports were trimmed).
READY_TIMEOUT_S = 120.0
# The lines of the mock's log a failure shows.
LOG_TAIL_LINES = 20
# The mock's exit code for bad arguments (a --faults file that does not load, for example).
MOCK_USAGE_EXIT = 2


class MockStartError(Exception):
    """The mock did not get ready: `status` and `reason` as a flight report's, `code` the exit
    code."""

    def __init__(self, status: str, reason: str, code: ExitCode) -> None:
        super().__init__(reason)
        self.status, self.reason, self.code = status, reason, code


def log_tail(log: str, lines: int = LOG_TAIL_LINES) -> str:
    """The last `lines` lines of `log`."""
    return "\n".join(log.rstrip().splitlines()[-lines:])


def start_mock_process(
    args: Sequence[str],
    log_path: Path,
    interrupted: Callable[[], bool] = lambda: False,
    ready_timeout_s: float | None = None,
) -> subprocess.Popen:
    """Start the mock with `args`, its output to `log_path`, and wait until it says it is
    ready (`--ready-fd`): at most `ready_timeout_s` (default `READY_TIMEOUT_S`), and no longer
    than it lives. Raises `MockStartError` (the mock stopped) if it does not get ready."""
    timeout_s = READY_TIMEOUT_S if ready_timeout_s is None else ready_timeout_s
    read_end, write_end = os.pipe()
    try:
        with log_path.open("w") as log:
            mock = subprocess.Popen(
                [*MOCK_COMMAND, *args, "--ready-fd", str(write_end)],
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                pass_fds=(write_end,),
            )
    except OSError as exc:
        os.close(read_end)
        raise MockStartError(
            "mock_not_started", f"the mock cannot start: {exc}", ExitCode.LINK_OR_PREFLIGHT
        ) from None
    finally:
        os.close(write_end)  # (the mock's copy is the only one left: its exit ends the wait)
    try:
        _wait_ready(mock, read_end, timeout_s, interrupted)
    except BaseException:
        stop_mock_process(mock)
        raise
    finally:
        os.close(read_end)
    return mock


def _wait_ready(
    mock: subprocess.Popen, ready: int, timeout_s: float, interrupted: Callable[[], bool]
) -> None:
    deadline = time.monotonic() + timeout_s
    line = b""
    while True:
        if interrupted():
            raise MockStartError(
                "interrupted",
                "interrupted (Ctrl-C / SIGTERM) while the mock started",
                ExitCode.INTERRUPTED,
            )
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            raise MockStartError(
                "mock_not_ready",
                f"the mock was not ready within {timeout_s:g} s",
                ExitCode.LINK_OR_PREFLIGHT,
            )
        readable, _, _ = select.select([ready], [], [], min(remaining, 0.1))
        if not readable:
            continue
        chunk = os.read(ready, 64)
        line += chunk
        if line.startswith(b"ready"):
            return
        if not chunk:  # end of file: the mock closed it unready, exiting
            try:
                code = mock.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                code = None
            raise MockStartError(
                "mock_exited",
                "the mock "
                + ("closed its ready pipe" if code is None else f"exited with code {code}")
                + " before it was ready",
                ExitCode.USAGE if code == MOCK_USAGE_EXIT else ExitCode.LINK_OR_PREFLIGHT,
            )


def stop_mock_process(mock: subprocess.Popen) -> None:
    """SIGTERM, then (after 10 s) SIGKILL; waits for it."""
    if mock.poll() is None:
        mock.send_signal(signal.SIGTERM)
    try:
        mock.wait(timeout=10)
    except subprocess.TimeoutExpired:
        mock.kill()
        mock.wait()
