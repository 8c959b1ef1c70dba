"""`smc-offboard watch`: a watcher on a second link (TCP) of a mock that `fly` flies over a
serial device (the mock's pty) records the flight on the dashboard and sends not a byte; what a
vehicle reports (setpoints, battery, estimator, STATUSTEXT, lost frames) lands where the
dashboard shows it; only the announced messages go out (a udpout heartbeat, --request-rates);
bad input and silence."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk as rrc
from mavlink_helpers import M

from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.api import watch
from smc_offboard.cli import main as cli_main
from smc_offboard.frames import euler_to_quat
from smc_offboard.offboard.watch import Watcher, open_watch_link
from smc_offboard.viz import layout
from smc_offboard.viz.plot import read_series
from smc_offboard.viz.recording import open_recording
from smc_offboard.viz.watch_log import WatchRecorder

TIMEOUT_S = 120.0
SHORT = "takeoff_s: 2.0\ndescend_s: 1.5\nmission: {kind: hover, hover_s: 2.0}\n"


def _rows(path: Path) -> Counter[str]:
    rows: Counter[str] = Counter()
    for chunk in rrc.RrdReader(path).stream():
        rows[chunk.entity_path.lstrip("/")] += chunk.num_rows
    return rows


def _events(path: Path) -> list[str]:
    texts = []
    for chunk in rrc.RrdReader(path).stream():
        if chunk.entity_path.lstrip("/") == "events":
            batch = chunk.to_record_batch()
            texts += [v[0] for v in batch.column("TextLog:text").to_pylist() if v]
    return texts


def test_watch_records_a_flight_flown_by_another_client(tmp_path: Path) -> None:
    server, thread = start_in_thread(
        MockOptions(
            out="pty",
            serve=("tcpin:127.0.0.1:0",),
            lockstep=True,
            estimator_ready_s=0.5,
        )
    )
    device, watch_url = (link.client_url for link in server.links)
    fly_url = f"{device},921600"  # `fly` on a serial device, end to end
    recording, watch_json = tmp_path / "watch.rrd", tmp_path / "watch.json"
    config, fly_json = tmp_path / "short.yaml", tmp_path / "fly.json"
    config.write_text(SHORT)
    watcher = subprocess.Popen(
        [
            *(sys.executable, "-m", "smc_offboard.cli", "watch", "--connect", watch_url),
            *("--rerun", f"save:{recording}", "--json", str(watch_json)),
        ],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        for line in watcher.stderr:  # until it has found the vehicle
            if "watching px4 system 1" in line:
                break
        else:
            pytest.fail("the watcher never saw the vehicle")
        flight = subprocess.run(
            [
                *(sys.executable, "-m", "smc_offboard.cli", "fly", "--connect", fly_url),
                *("--config", str(config), "--json", str(fly_json)),
            ],
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S,
            stdin=subprocess.DEVNULL,
        )
        assert flight.returncode == 0, flight.stderr[-2000:]
        watcher.send_signal(signal.SIGINT)
        _, err = watcher.communicate(timeout=30)
    finally:
        if watcher.poll() is None:
            watcher.kill()
            watcher.communicate()
        server.stop()
        thread.join(10)
    assert not thread.is_alive()
    assert watcher.returncode == 0, err[-2000:]
    flown = json.loads(fly_json.read_text())
    seen = json.loads(watch_json.read_text())
    # Passive: nothing sent, not a byte reached the mock on the watcher's link.
    assert seen["sent"] == {}
    assert server.links[1].counters["bytes_received"] == 0
    assert seen["status"] == "watched" and seen["autopilot"] == "px4" and seen["system"] == 1
    modes = [mode for _, mode, _ in seen["modes"]]
    assert "OFFBOARD" in modes and "LAND" in modes and any(a for _, _, a in seen["modes"])
    assert "armed" in [text for _, _, text in seen["statustexts"]]
    assert seen["lost_frames"] == 0  # TCP: every frame of the flight came through

    rows = _rows(recording)
    frames = seen["messages"]["LOCAL_POSITION_NED"]
    assert frames >= flown["mission_frames"]  # the whole flight, and the time around it
    for name in (
        *(layout.position(a, "measured") for a in layout.AXES),
        *(f"velocity/{a}/measured" for a in layout.AXES),
        "world/vehicle",
        "world/vehicle/thrust",
    ):
        assert rows[name] == frames, name
    # Every ATTITUDE (and an ATTITUDE_QUATERNION that came before the first of them).
    extra = rows[layout.attitude("roll", "measured")] - seen["messages"]["ATTITUDE"]
    assert 0 <= extra <= 1
    targets = seen["messages"]["ATTITUDE_TARGET"]
    assert targets > 10
    assert rows[layout.attitude("pitch", "reference")] == targets
    assert rows["thrust/setpoint_norm"] == targets
    assert rows["world/flown_path/0"] == 1 and rows["world/vehicle/airframe"] == 1
    for name in ("link/position_hz", "link/messages_per_s", "link/loss_pct"):
        assert rows[name] >= 3, name
    series = read_series(recording)
    np.testing.assert_allclose(series["battery/voltage_v"][1], 16.2)  # the mock's 16200 mV
    np.testing.assert_allclose(series["battery/remaining_pct"][1], 90.0)
    assert series["estimator/unhealthy_sensors"][1][-1] == 0.0
    _, thrust = series["thrust/setpoint_norm"]
    assert 0.3 < thrust.max() < 0.9  # the flyer's setpoints, about hover (0.5)
    _, z = series[layout.position("z", "measured")]
    assert z.min() < -1.5  # it saw the climb to 2 m
    events = _events(recording)
    assert any("OFFBOARD" in e for e in events) and "[INFO] armed" in events


def _wire():
    """Messages as a PX4 (system 1) sends them and the watcher decodes them."""
    vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
    stranger = M.MAVLink(None, srcSystem=2, srcComponent=1)
    decoder = M.MAVLink(None)

    def wire(msg, mav=vehicle):
        (decoded,) = decoder.parse_buffer(msg.pack(mav))
        mav.seq = (mav.seq + 1) % 256  # (as send() counts them)
        return decoded

    return wire, vehicle, stranger


def test_the_dashboard_holds_what_the_vehicle_reports(tmp_path: Path) -> None:
    path = tmp_path / "watch.rrd"
    rec, _ = open_recording(f"save:{path}", watch=True)
    link = open_watch_link("udpin:127.0.0.1:0")
    watcher = Watcher(link, WatchRecorder(rec))
    wire, vehicle, stranger = _wire()
    nan = math.nan
    try:
        feed = [
            M.MAVLink_heartbeat_message(2, 12, 157, 6 << 16, 4, 3),  # PX4 quad, OFFBOARD, armed
            M.MAVLink_attitude_message(1000, 0.1, -0.2, 0.3, 0, 0, 0),
            M.MAVLink_local_position_ned_message(1000, 1.0, 2.0, -3.0, 0.1, 0.2, 0.3),
            # Position and yaw tracked, velocity and acceleration ignored (type_mask bits).
            M.MAVLink_position_target_local_ned_message(
                1010, 1, 0b0000_1111_1111_1000, 1.5, 2.5, -3.5, nan, nan, nan, 0, 0, 0, 0.5, 0
            ),
            # Attitude and thrust tracked (body rates ignored).
            M.MAVLink_attitude_target_message(
                1020, 7, list(euler_to_quat(0.05, -0.1, 0.5)), 0, 0, 0, 0.42
            ),
            M.MAVLink_sys_status_message(1, 1, 1, 250, 15800, 1234, 77, 0, 0, 0, 0, 0, 0, 0, 0, 0),
            M.MAVLink_battery_status_message(
                0, 0, 0, 2500, [4000] * 4 + [65535] * 6, 1500, 321, -1, 76
            ),
            M.MAVLink_estimator_status_message(
                1_030_000, 0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8
            ),
            M.MAVLink_statustext_message(M.MAV_SEVERITY_WARNING, b"Preflight Fail: test"),
        ]
        for msg in feed:
            watcher.handle(wire(msg))
        # Three frames lost on the way (their sequence numbers never arrive), then one more.
        vehicle.seq += 3
        watcher.handle(wire(M.MAVLink_attitude_message(1050, 0.1, -0.2, 0.3, 0, 0, 0)))
        # Another vehicle on the same link: left alone.
        watcher.handle(wire(M.MAVLink_heartbeat_message(2, 12, 29, 0, 4, 3), stranger))
        watcher.handle(wire(M.MAVLink_local_position_ned_message(1060, 9, 9, 9, 0, 0, 0), stranger))
        watcher.recorder.close()
    finally:
        link.close()
    assert watcher.target_system == 1 and watcher.mode == "OFFBOARD" and watcher.armed
    assert watcher._lost == 3 and watcher.messages["foreign"] == 2
    series = read_series(path)

    def value(name: str) -> float:
        (v,) = series[name][1]
        return float(v)

    assert value(layout.position("x", "measured")) == 1.0
    assert value(layout.position("z", "reference")) == pytest.approx(-3.5)
    assert "velocity/x/reference" not in series  # ignored by the type_mask
    assert value("velocity/z/measured") == pytest.approx(0.3)
    assert value(layout.attitude("yaw", "reference")) == pytest.approx(0.5, abs=1e-6)
    assert value("thrust/setpoint_norm") == pytest.approx(0.42)
    assert value("battery/voltage_v") == pytest.approx(15.8)
    assert value("battery/current_a") == pytest.approx(12.34)
    assert value("battery/remaining_pct") == 77.0
    assert value("battery/0/voltage_v") == pytest.approx(16.0)
    assert value("battery/0/consumed_mah") == 321.0
    assert value("estimator/pos_horiz_ratio") == pytest.approx(0.2)
    assert value("estimator/pos_vert_accuracy_m") == pytest.approx(0.8)
    t, _ = series[layout.position("x", "measured")]
    assert t[0] == pytest.approx(1.0)  # the autopilot's clock
    rows = _rows(path)
    assert rows["world/target"] == 1 and rows["world/vehicle"] == 1
    assert rows[layout.attitude("roll", "measured")] == 2
    assert _events(path) == ["mode OFFBOARD, armed", "[WARNING] Preflight Fail: test"]


def test_only_the_announced_messages_go_out() -> None:
    # ArduPilot streams nothing until asked; the mock listens (udpin), so the watcher's
    # udpout link must announce itself before it hears anything.
    server, thread = start_in_thread(
        MockOptions(autopilot="ardupilot", out="udpin:127.0.0.1:0", estimator_ready_s=0.0)
    )
    lines: list[str] = []
    try:
        report = watch(
            server.links[0].client_url,
            duration_s=2.5,
            request_rates_hz=20.0,
            progress=lines.append,
        )
    finally:
        server.stop()
        thread.join(10)
    assert not thread.is_alive()
    assert any("announcing" in line and "MAV_TYPE_GENERIC" in line for line in lines)
    assert any("asking for message intervals" in line for line in lines)
    assert set(report.sent) == {"HEARTBEAT", "COMMAND_LONG"}
    assert report.sent["COMMAND_LONG"] == len(report.rate_requests) == 9
    assert report.rate_requests["ATTITUDE"] == "ACCEPTED (0)"
    assert report.messages["ATTITUDE"] >= 10  # asked for, and streamed
    ap = server.autopilot
    assert not ap.armed and ap.mode.name == "STABILIZE"
    assert not [e for _, e in ap.events if e.startswith("mode ")]


def test_bad_input_and_silence(tmp_path: Path, capsys) -> None:
    assert cli_main(["watch", "--connect", "carrier:pigeon"]) == 2
    assert "expected udpin:HOST:PORT" in capsys.readouterr().err
    report = tmp_path / "silent.json"
    code = cli_main(
        ["watch", "--connect", "udpin:127.0.0.1:0", "--duration", "0.3", "--json", str(report)]
    )
    assert code == 3
    assert "no autopilot heartbeat" in capsys.readouterr().out
    assert json.loads(report.read_text())["status"] == "no_heartbeat"
