"""`smc-offboard fly` against the mock: the full sequence on both flavours, every safety exit."""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from flight_helpers import CONFIG, HOVER, PAPER, SHORT, SQUARE, modes_of
from mavlink_helpers import NAN, M, free_udp_port
from pinned import assert_pinned, pinned

from sitl_mock.faults import Fault
from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.config import ConfigError
from smc_offboard.controllers import with_gains
from smc_offboard.mavlink.session import Session
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.offboard.demo import run_demo
from smc_offboard.offboard.flight import Flight
from smc_offboard.offboard.report import ExitCode
from smc_offboard.trajectory import TrajectoryParams

# --- the paper square, end to end, over UDP, lockstep, mock in its own process ---------------


def test_px4_flies_the_paper_square(px4_demo) -> None:
    report = px4_demo.report
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    # Once disarmed, PX4 shows the last mode the user chose that allows arming: OFFBOARD.
    assert modes_of(report) == ["LOITER", "OFFBOARD", "LAND", "OFFBOARD"]
    assert report.modes[-1][2] is False  # disarmed at the end
    assert report.final_state == "landed, disarmed"
    assert (report.final_mode, report.final_heartbeat_mode) == ("LAND", "OFFBOARD")
    # The generated file's flight was flown in another process, with other real-time delays
    # before the lockstep engaged: equal to the last bit, so the flight is deterministic.
    assert_pinned(px4_demo.truth, pinned("paper", "demo"))
    assert "failsafe" not in px4_demo.mock_log
    assert "lockstep_misses" not in px4_demo.mock_log


def test_ardupilot_flies_the_paper_square() -> None:
    result = run_demo(CONFIG, SQUARE, autopilot="ardupilot", scenario=PAPER)
    report = result.report
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert modes_of(report) == ["STABILIZE", "GUIDED_NOGPS", "LAND"]
    assert report.final_state == "landed, disarmed" and report.final_mode == "LAND"
    assert report.params["GUID_OPTIONS"] & 8
    # The same physics through GUIDED_NOGPS: the PX4 flavour's figures (docs/results/paper.md).
    assert_pinned(result.truth, pinned("paper", "demo"))
    assert "failsafe" not in result.mock_log


def test_demo_flies_a_gains_file_on_both_sides(px4_demo, capsys) -> None:
    # GIVEN the tuned gains for the client's outer loop and the mock's onboard loop WHEN the
    # demo flies the square THEN the ground truth shows them: the generated 7 mm, not the
    # paper gains' 0.142 m.
    from smc_offboard.cli import main
    from smc_offboard.config import bundled_configs_dir

    tuned = str(bundled_configs_dir() / "gains" / "tuned.yaml")
    assert main(["demo", "--scenario", "paper", "--gains", tuned, "--json", "-"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert_pinned(data["ground_truth"], pinned("paper", "demo_tuned"))
    assert main(["demo", "--gains", "missing.yaml"]) == 2


# --- safety exits, mock in a thread so the test can read its state -----------------------


def test_short_hover_completes_in_lockstep(flying) -> None:
    report, ap = flying()
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert not ap.armed and ap.vehicle.landed


def test_stale_position_stops_and_holds(flying) -> None:
    report, ap = flying(faults=[Fault("position_blackout", 4.0)])
    assert report.exit_code == ExitCode.SAFETY_STOP
    assert report.status == "stale_telemetry"
    assert ap.mode.name == "LOITER" and ap.armed


def test_non_finite_telemetry_is_never_a_setpoint_and_stops(flying) -> None:
    report, ap = flying(faults=[Fault("nan_position", 4.0)])
    assert report.status == "invalid_telemetry" and report.exit_code == ExitCode.SAFETY_STOP
    assert report.invalid_frames == SHORT.link.invalid_limit
    assert ap.counters["setpoint_non_finite"] == 0
    assert ap.mode.name == "LOITER"


def test_ardupilot_lands_when_position_is_lost(flying) -> None:
    report, ap = flying(autopilot="ardupilot", faults=[Fault("nan_position", 4.0)])
    assert report.status == "invalid_telemetry"
    assert ap.mode.name == "LAND"


def test_geofence_breach_stops_and_holds(flying) -> None:
    fence = dataclasses.replace(CONFIG, geofence=dataclasses.replace(CONFIG.geofence, radius_m=1.5))
    report, ap = flying(config=fence, trajectory=SQUARE)
    assert report.status == "geofence" and report.exit_code == ExitCode.SAFETY_STOP
    assert "geofence breach" in report.reason
    assert ap.mode.name == "LOITER"
    assert abs(ap.vehicle.state.pos_ned[0]) < 3.0


@pytest.mark.parametrize("action,mode", [("hold", "LOITER"), ("land", "LAND")])
def test_interrupt_leaves_the_vehicle_in_hold_or_land(flying, action: str, mode: str) -> None:
    config = dataclasses.replace(SHORT, interrupt_action=action)
    report, ap = flying(
        config=config,
        interrupted=lambda flight: (
            flight.report.mission_start_ms is not None and flight.report.setpoints_sent > 400
        ),
    )
    assert report.exit_code == ExitCode.INTERRUPTED
    assert ap.mode.name == mode
    assert ap.mode.name != "OFFBOARD"


def test_interrupt_on_the_ground_disarms(flying) -> None:
    report, ap = flying(interrupted=lambda flight: flight.session.armed)
    assert report.exit_code == ExitCode.INTERRUPTED
    assert not ap.armed


def test_pilot_takeover_is_respected(flying) -> None:
    from pymavlink import mavutil

    gcs = mavutil.mavlink_connection(
        "udpin:127.0.0.1:0", source_system=255, dialect="ardupilotmega"
    )
    try:

        def take_over(line: str, server) -> None:
            if line.startswith("flying"):
                # A pilot on the GCS link selects position control mid-flight.
                gcs.wait_heartbeat(timeout=5)
                gcs.mav.command_long_send(
                    1, 1, M.MAV_CMD_DO_SET_MODE, 0, 1, 3, 0, NAN, NAN, NAN, NAN
                )

        report, ap = flying(
            gcs=f"udpout:127.0.0.1:{gcs.port.getsockname()[1]}", on_progress=take_over
        )
    finally:
        gcs.close()
    assert report.status == "takeover" and report.exit_code == ExitCode.SAFETY_STOP
    assert "POSCTL" in report.reason
    assert ap.mode.name == "POSCTL"  # not fought: no hold or land commanded over it


def test_offboard_refused_reports_the_result_and_disarms(flying) -> None:
    report, ap = flying(faults=[Fault("refuse_offboard")])
    assert report.status == "offboard_refused"
    assert report.exit_code == ExitCode.LINK_OR_PREFLIGHT
    assert "DENIED (2)" in report.reason
    assert not ap.armed


def test_ardupilot_without_thrust_as_thrust_refuses_to_fly(flying) -> None:
    report, ap = flying(autopilot="ardupilot", set_guid_options=False)
    assert report.status == "preflight" and "GUID_OPTIONS" in report.reason
    assert not ap.armed


def test_slow_telemetry_is_refused_with_the_figures(flying) -> None:
    config = dataclasses.replace(SHORT, link=dataclasses.replace(SHORT.link, telemetry_hz=20.0))
    report, ap = flying(config=config)
    assert report.status == "preflight" and "telemetry too slow" in report.reason
    assert "LOCAL_POSITION_NED 20" in report.reason
    assert not ap.armed


def test_no_heartbeat_names_the_url() -> None:
    config = dataclasses.replace(
        SHORT, link=dataclasses.replace(SHORT.link, heartbeat_timeout_s=0.3)
    )
    session = Session("udpin:127.0.0.1:0")
    try:
        report = Flight(session, config, HOVER).run()
    finally:
        session.close()
    assert report.exit_code == ExitCode.LINK_OR_PREFLIGHT
    assert "no autopilot heartbeat on udpin:127.0.0.1:0" in report.reason


def test_short_real_time_flight(flying) -> None:
    report, ap = flying(lockstep=False)
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert report.latency_p99_us is not None and not ap.armed


# --- the command line ------------------------------------------------------------------------


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_fly_cli_interrupted_exits_130_and_leaves_hold(sig, tmp_path) -> None:
    port = free_udp_port()
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "smc_offboard.cli",
            "fly",
            "--connect",
            f"udpin:127.0.0.1:{port}",
            "--mission",
            "hover",
            "--json",
            str(tmp_path / "r.json"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    server, thread = start_in_thread(
        MockOptions(out=f"udpout:127.0.0.1:{port}", estimator_ready_s=0.5, speed=2.0)
    )
    try:
        deadline = time.monotonic() + 60
        for line in proc.stderr:
            if "flying" in line:
                break
            assert time.monotonic() < deadline
        # Airborne, so the stop holds (on the ground it disarms, and PX4 then shows OFFBOARD,
        # the mode last chosen).
        vehicle = server.autopilot.vehicle
        while vehicle.state.pos_ned[2] > -0.5:
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.01)
        proc.send_signal(sig)
        proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        server.stop()
        thread.join(10)
    assert proc.returncode == 130
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["status"] == "interrupted"
    assert server.autopilot.mode.name == "LOITER"


def test_fly_cli_bad_url_is_a_usage_error() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "smc_offboard.cli", "fly", "--connect", "bogus:thing"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 2
    assert "expected udpin:HOST:PORT" in result.stderr


def test_pid_outer_loop_flies_the_short_mission(flying) -> None:
    config = dataclasses.replace(
        SHORT, controller_type="pid", mission=TrajectoryParams(kind="hover", hover_s=7.0)
    )
    report, ap = flying(config=config, trajectory=config.mission.build())
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert not ap.armed
    assert report.max_position_error_m < 0.5  # flies and stays near the hover point


def test_se3_outer_loop_flies_the_short_mission_over_its_attitude_law(flying) -> None:
    config = dataclasses.replace(
        SHORT, controller_type="se3", mission=TrajectoryParams(kind="hover", hover_s=7.0)
    )
    report, ap = flying(config=config, trajectory=config.mission.build(), mock={"onboard": "se3"})
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert ap.vehicle.onboard.__class__.__name__ == "Se3AttitudeController"
    assert report.max_position_error_m < 0.5


def test_telemetry_from_another_system_is_ignored() -> None:
    session = Session("udpin:127.0.0.1:0")
    try:
        vehicle = M.MAVLink(None, srcSystem=1, srcComponent=1)
        stranger = M.MAVLink(None, srcSystem=2, srcComponent=1)
        decode = M.MAVLink(None)

        def wire(mav, msg):
            (decoded,) = decode.parse_buffer(msg.pack(mav))
            return decoded

        session.dispatch(wire(vehicle, M.MAVLink_heartbeat_message(2, 12, 29, 0, 3, 3)))
        session.dispatch(wire(vehicle, M.MAVLink_local_position_ned_message(10, 1, 2, 3, 0, 0, 0)))
        session.dispatch(wire(stranger, M.MAVLink_heartbeat_message(2, 12, 29, 6 << 16, 4, 3)))
        session.dispatch(wire(stranger, M.MAVLink_local_position_ned_message(20, 9, 9, 9, 0, 0, 0)))
        assert session.target_system == 1
        assert session.position.x == 1.0 and session.position.time_boot_ms == 10
        assert session.mode != "OFFBOARD"
        assert session.stats.counters["foreign_messages"] == 1
        assert session.stats.counters["foreign_heartbeats"] == 1
        assert not session.armed
    finally:
        session.close()


# --- per-autopilot gains ------------------------------------------------------------------------


def test_fly_defaults_to_the_gains_tuned_for_each_autopilot(flying) -> None:
    # GIVEN fly's bundled configuration (not the paper-world CONFIG of these tests) WHEN it
    # flies each flavour THEN the SMC flies that autopilot's gains file, and reports it.
    from smc_offboard.config import bundled_configs_dir

    default, _ = load_fly_config(None, None)
    # (A hover long enough for the metrics' window, which opens 5 s into the trajectory.)
    short = dataclasses.replace(
        default,
        mission=TrajectoryParams(kind="hover", hover_s=6.0),
        takeoff_s=SHORT.takeoff_s,
        descend_s=SHORT.descend_s,
    )
    gains = bundled_configs_dir() / "gains"
    for autopilot, name in (("px4", "px4.yaml"), ("ardupilot", "ardupilot.yaml")):
        report, _ = flying(config=short, autopilot=autopilot, trajectory=short.mission.build())
        assert report.exit_code == ExitCode.COMPLETED, report.reason
        assert Path(report.gains) == (gains / name).resolve()
        assert 0.0 < report.switching_share < 1.0
    # A gains file (here by a bundled set's name) flies on every autopilot.
    report, _ = flying(config=with_gains(short, "smc", "paper"), autopilot="px4")
    assert report.exit_code == ExitCode.COMPLETED and report.gains == ""


def test_gains_by_name_and_bad_names() -> None:
    from smc_offboard.config import bundled_configs_dir
    from smc_offboard.controllers import gains_path

    assert gains_path("paper") == bundled_configs_dir() / "gains" / "paper.yaml"
    assert gains_path("configs/gains/px4.yaml") == Path("configs/gains/px4.yaml")
    with pytest.raises(ConfigError, match=r"nor a bundled set .*ardupilot, .*paper, .*px4"):
        gains_path("no_such_gains")


def test_a_bad_autopilot_gains_file_names_the_key(tmp_path: Path) -> None:
    path = tmp_path / "fly.yaml"
    path.write_text("autopilot_gains: {px4: missing.yaml}\n")
    with pytest.raises(ConfigError, match=r"fly.yaml: autopilot_gains.px4: .*missing.yaml"):
        load_fly_config(str(path), None)


def test_the_pid_outer_loop_reports_no_switching_share(flying) -> None:
    report, _ = flying(config=dataclasses.replace(SHORT, controller_type="pid"))
    assert report.exit_code == ExitCode.COMPLETED and report.switching_share is None
