"""Real clients against the mock, unchanged: MAVSDK-Python (PX4 flavour) and MAVProxy."""

from __future__ import annotations

import asyncio
import queue
import shutil
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest
from mavlink_helpers import free_tcp_port, free_udp_port

from sitl_mock.server import MockOptions, start_in_thread

TIMEOUT_S = 60.0


@pytest.fixture
def mock():
    servers = []

    def start(**kw):
        server, thread = start_in_thread(MockOptions(**kw))
        servers.append((server, thread))
        return server

    yield start
    for server, thread in servers:
        server.stop()
        thread.join(10)
        assert not thread.is_alive()


def test_mavsdk_arms_flies_offboard_and_lands(mock) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # mavsdk 3.x announces its rename
        from mavsdk import System
        from mavsdk.offboard import Attitude
        from mavsdk.telemetry import FlightMode

    port = free_udp_port()
    server = mock(autopilot="px4", out=f"udpout:127.0.0.1:{port}", speed=2.0, estimator_ready_s=1.0)

    async def fly() -> list[str]:
        drone = System(port=free_tcp_port())
        log = []
        try:
            await drone.connect(system_address=f"udpin://127.0.0.1:{port}")
            async for state in drone.core.connection_state():
                if state.is_connected:
                    break
            async for health in drone.telemetry.health():
                if (
                    health.is_global_position_ok
                    and health.is_home_position_ok
                    and health.is_local_position_ok
                    and health.is_armable
                ):
                    log.append("healthy")
                    break
            await drone.action.arm()
            async for armed in drone.telemetry.armed():
                if armed:
                    log.append("armed")
                    break
            # Slightly above hover (0.5 of T_max) to climb, then hover.
            await drone.offboard.set_attitude(Attitude(0.0, 0.0, 0.0, 0.55))
            await drone.offboard.start()
            async for mode in drone.telemetry.flight_mode():
                if mode == FlightMode.OFFBOARD:
                    log.append("offboard")
                    break
            async for position in drone.telemetry.position():
                if position.relative_altitude_m > 1.5:
                    log.append("climbed")
                    break
            await drone.offboard.set_attitude(Attitude(0.0, 0.0, 0.0, 0.5))
            await drone.offboard.stop()
            async for mode in drone.telemetry.flight_mode():
                if mode == FlightMode.HOLD:
                    log.append("hold")
                    break
            await drone.action.land()
            async for mode in drone.telemetry.flight_mode():
                if mode == FlightMode.LAND:
                    log.append("land")
                    break
            async for armed in drone.telemetry.armed():
                if not armed:
                    log.append("disarmed")
                    break
        finally:
            drone._stop_mavsdk_server()
        return log

    log = asyncio.run(asyncio.wait_for(fly(), TIMEOUT_S))
    assert log == ["healthy", "armed", "offboard", "climbed", "hold", "land", "disarmed"]
    modes = [e for _, e in server.autopilot.events if e.startswith("mode ")]
    assert modes == [
        "mode OFFBOARD (commanded)",
        "mode LOITER (commanded)",
        "mode LAND (commanded)",
        # Disarmed, PX4 goes back to the last mode the user chose that allows arming.
        "mode LOITER (disarmed)",
    ]
    assert server.autopilot.counters["failsafe_offboard_loss"] == 0


class _Lines:
    """Lines of a subprocess' stdout, read by a thread, waited for by content."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.seen: list[str] = []
        self._queue: queue.Queue[str] = queue.Queue()
        threading.Thread(target=self._read, args=(proc,), daemon=True).start()

    def _read(self, proc: subprocess.Popen) -> None:
        for line in proc.stdout:
            self._queue.put(line.rstrip())

    def wait(self, fragment: str, timeout: float = TIMEOUT_S) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self._queue.get(timeout=0.2)
            except queue.Empty:
                continue
            self.seen.append(line)
            if fragment in line:
                return line
        pytest.fail(f"MAVProxy never printed {fragment!r}; it printed: {self.seen[-30:]}")


def _mavproxy() -> str:
    found = shutil.which("mavproxy.py") or str(Path(sys.executable).parent / "mavproxy.py")
    assert Path(found).exists(), "MAVProxy is a dev dependency: pip install -e '.[dev]'"
    return found


@pytest.mark.parametrize("autopilot,mode", [("ardupilot", "STABILIZE"), ("px4", "LOITER")])
def test_mavproxy_sees_heartbeat_and_mode_and_arms(
    mock, tmp_path, autopilot: str, mode: str
) -> None:
    port = free_udp_port()
    server = mock(autopilot=autopilot, out=f"udpout:127.0.0.1:{port}", estimator_ready_s=0.5)
    proc = subprocess.Popen(
        [
            sys.executable,
            _mavproxy(),
            f"--master=udpin:127.0.0.1:{port}",
            f"--state-basedir={tmp_path}",
            "--nowait",
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=tmp_path,
    )
    try:
        lines = _Lines(proc)
        lines.wait("online system 1")
        lines.wait(f"Mode {mode}")
        proc.stdin.write("arm throttle\n")
        proc.stdin.flush()
        lines.wait("ARMED")
        assert server.autopilot.armed
    finally:
        proc.kill()
        proc.communicate(timeout=10)
