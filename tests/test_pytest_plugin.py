"""The mock in someone else's CI: a test file in a fresh directory, run by pytest as a user's
project runs it, gets the `sitl_mock` fixtures from the installed entry point alone; options
come from the marker, indirect parameters and the factory; every mock is stopped at the end."""

from __future__ import annotations

import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path

USERS_TESTS = '''
import threading
import time

import pytest
from pymavlink.dialects.v20 import ardupilotmega as M

from smc_offboard.mavlink.signing import Signing
from smc_offboard.mavlink.links import open_link

KEY = "{key}"


def hears(url, signing=None, kind=None, until=lambda: True):
    """The vehicle's first message (of `kind`) on `url` (we talk first, as a udpout client
    must); the link stays open until `until()` holds too (the mock has read us)."""
    link = open_link(url, 255, 190, signing=signing)
    try:
        link.send(M.MAVLink_heartbeat_message(6, 8, 0, 0, 4, 3))
        deadline = time.monotonic() + 10
        heard = None
        while time.monotonic() < deadline:
            for msg in link.receive():
                if msg.get_srcSystem() in (1, 2) and kind in (None, msg.get_type()):
                    heard = heard or msg
            if heard is not None and until():
                return heard
            time.sleep(0.01)
        raise AssertionError(f"nothing from the mock on {{url}}, or it never read us")
    finally:
        link.close()


def test_the_default_mock_serves_every_link(sitl_mock):
    assert set(sitl_mock.urls) == {{"udp", "tcp", "serial"}}
    for url in (sitl_mock.udp, sitl_mock.tcp, sitl_mock.serial + ",921600"):
        hears(url)
    assert sitl_mock.mavsdk.startswith("tcpout://127.0.0.1:")
    assert sitl_mock.server.options.autopilot == "px4" and not sitl_mock.autopilot.armed


@pytest.mark.sitl_mock(
    "ardupilot", lockstep=True, seed=7, onboard="pid", faults=["gust:1:1:0,5,0"],
    signing_key=KEY, links=("tcp",),
)
def test_marker_options_reach_the_mock(sitl_mock):
    options = sitl_mock.server.options
    assert options.autopilot == "ardupilot" and options.lockstep and options.seed == 7
    assert options.onboard == "pid" and options.faults[0].kind == "gust"
    assert list(sitl_mock.urls) == ["tcp"]
    # Our signed heartbeat, checked by the mock (it may answer before it reads us).
    checked = lambda: sitl_mock.counters().get("signature_ok", 0) >= 1
    assert hears(sitl_mock.tcp, Signing(bytes.fromhex(KEY)), "HEARTBEAT", until=checked)


@pytest.mark.parametrize(
    "sitl_mock", [{{"autopilot": "px4"}}, {{"autopilot": "ardupilot"}}], indirect=True
)
def test_indirect_parameters(sitl_mock):
    heartbeat = hears(sitl_mock.tcp, kind="HEARTBEAT")
    assert heartbeat.autopilot == (12 if sitl_mock.server.options.autopilot == "px4" else 3)


def test_the_factory_starts_several(sitl_mock_factory):
    one = sitl_mock_factory(sysid=1, links=("udp",))
    two = sitl_mock_factory("ardupilot", sysid=2, links=("udp",))
    assert one.udp != two.udp and hears(two.udp).get_srcSystem() == 2
    assert one.alive and two.alive


def test_every_mock_was_stopped():
    assert not [t for t in threading.enumerate() if t.name.startswith("sitl-mock")]
'''


def test_the_entry_point_is_installed() -> None:
    (plugin,) = [e for e in entry_points(group="pytest11") if e.name == "sitl_mock"]
    assert plugin.value == "sitl_mock.pytest_plugin"


def test_a_users_project_gets_the_fixture_from_the_entry_point(tmp_path: Path) -> None:
    (tmp_path / "test_with_mock.py").write_text(USERS_TESTS.format(key=bytes(range(32)).hex()))
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "test_with_mock.py"],
        cwd=tmp_path,  # no conftest, no ini: only what the installed package brings
        capture_output=True,
        text=True,
        timeout=120,
        stdin=subprocess.DEVNULL,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert "6 passed" in run.stdout
