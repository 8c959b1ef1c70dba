"""What the real stacks refuse, the mock refuses: command parameters (NaN, reserved), hover
thrust from the vehicle, the estimate wait on links that stream nothing unasked, and the
summary's timing warnings and final state."""

from __future__ import annotations

import dataclasses
import math

import pytest
from flight_helpers import HOVER, SHORT
from mavlink_helpers import NAN, Client, M, free_udp_port

from sitl_mock.autopilot import Autopilot
from sitl_mock.commands import ACCEPTED, DENIED, FAILED, FloatingPointTrap
from sitl_mock.faults import Fault
from sitl_mock.flavours import ARDUPILOT, FLAVOURS, PX4
from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.commands.output import format_flight
from smc_offboard.mavlink.session import Session
from smc_offboard.offboard.report import ExitCode, FlightReport, timing_warnings
from smc_offboard.sim.scenario import Scenario

SMI = M.MAV_CMD_SET_MESSAGE_INTERVAL
LPN = M.MAVLINK_MSG_ID_LOCAL_POSITION_NED


def _ack(ap: Autopilot, command: int, *params: float) -> int:
    (ack,) = [
        r for r in ap.handle(Client().command(command, *params)) if r.get_type() == "COMMAND_ACK"
    ]
    return ack.result


# --- command parameters ------------------------------------------------------------------------


def test_ardupilot_denies_a_message_interval_whose_param3_is_not_zero() -> None:
    # GIVEN a flight-controller build (no FPE trap) WHEN param3 is anything but 0 THEN DENIED,
    # as GCS_MAVLINK::handle_command_set_message_interval's `!is_zero(param3)`.
    ap = Autopilot(ARDUPILOT, Scenario(), fpe_trap=False)
    assert _ack(ap, SMI, LPN, 10_000, 1.0) == DENIED
    assert _ack(ap, SMI, LPN, 10_000, NAN) == DENIED
    assert _ack(ap, SMI, LPN, 10_000, 0.0, NAN, NAN, NAN, NAN) == ACCEPTED
    assert ap.counters["reserved_params_refused"] == 2


def test_ardupilot_sitl_dies_of_a_nan_it_converts_or_compares() -> None:
    # SITL traps floating-point exceptions: a NaN in a parameter the handler reads aborts it.
    ap = Autopilot(ARDUPILOT, Scenario())
    with pytest.raises(FloatingPointTrap, match="param3"):
        _ack(ap, SMI, LPN, 10_000, NAN)
    with pytest.raises(FloatingPointTrap, match="param2"):
        _ack(ap, M.MAV_CMD_COMPONENT_ARM_DISARM, 1, NAN)
    with pytest.raises(FloatingPointTrap, match="param2"):
        _ack(ap, M.MAV_CMD_DO_SET_MODE, 1, NAN)
    # A NaN where the handler does not look is harmless (arming reads param1 and param2 only).
    assert _ack(ap, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, NAN, NAN, NAN, NAN, NAN) == ACCEPTED
    assert ap.counters["fpe_traps"] == 3


def test_px4_takes_nan_as_unset_but_refuses_reserved_params_that_are_not_zero() -> None:
    ap = Autopilot(PX4, Scenario())
    assert _ack(ap, SMI, LPN, 10_000, NAN, NAN, NAN, NAN, NAN) == ACCEPTED
    assert _ack(ap, M.MAV_CMD_COMPONENT_ARM_DISARM, 0, NAN) == ACCEPTED
    for index in (3, 4, 7):  # mavlink_receiver.cpp: param3, param4 and param7 must be 0
        params = [LPN, 10_000, 0, 0, 0, 0, 0]
        params[index - 1] = 1.0
        assert _ack(ap, SMI, *params) == FAILED
    assert _ack(ap, SMI, LPN, 10_000, 0, 0, 0, 0, 0) == ACCEPTED


def test_the_ardupilot_mock_dies_of_a_nan_over_udp_as_sitl_does() -> None:
    port = free_udp_port()
    server, thread = start_in_thread(
        MockOptions(autopilot="ardupilot", out=f"udpout:127.0.0.1:{port}")
    )
    session = Session(f"udpin:127.0.0.1:{port}")
    try:
        assert session.pump_until(lambda: session.heartbeat is not None, 10.0)
        session.send(
            M.MAVLink_command_long_message(1, 1, SMI, 0, LPN, 10_000, NAN, NAN, NAN, NAN, NAN)
        )
        thread.join(10)
        assert not thread.is_alive()
        assert isinstance(server.trap, FloatingPointTrap)
    finally:
        server.stop()
        thread.join(10)
        session.close()


def _recording_commands(monkeypatch) -> list[tuple[int, tuple[float, ...]]]:
    sent: list[tuple[int, tuple[float, ...]]] = []
    original = Session._send_command

    def record(self, command, params, confirmation):
        sent.append((command, tuple(params)))
        original(self, command, params, confirmation)

    monkeypatch.setattr(Session, "_send_command", record)
    return sent


@pytest.mark.parametrize("autopilot", ["px4", "ardupilot"])
def test_every_command_the_client_sends_passes_both_stacks_rules(
    flying, monkeypatch, autopilot: str
) -> None:
    # GIVEN every COMMAND_LONG of a completed flight and of one stopped in the air (hold) and
    # on the ground (disarm) THEN each is finite everywhere and neither stack refuses or traps
    # its parameters.
    sent = _recording_commands(monkeypatch)
    report, _ = flying(autopilot=autopilot)
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    in_air, _ = flying(
        autopilot=autopilot,
        interrupted=lambda f: (
            f.report.mission_start_ms is not None and f.report.setpoints_sent > 300
        ),
    )
    assert in_air.exit_code == ExitCode.INTERRUPTED
    on_ground, _ = flying(autopilot=autopilot, interrupted=lambda f: f.session.armed)
    assert on_ground.exit_code == ExitCode.INTERRUPTED
    assert not flying.server.autopilot.armed
    commands = {command for command, _ in sent}
    assert {SMI, M.MAV_CMD_COMPONENT_ARM_DISARM, M.MAV_CMD_DO_SET_MODE} <= commands
    for flavour in FLAVOURS.values():
        judge = Autopilot(flavour, Scenario(), fpe_trap=True)
        for command, params in sent:
            assert all(math.isfinite(p) for p in params), (command, params)
            refusal = judge.commands.check_params(command, list(params))
            assert refusal is None, (flavour.name, command)


# --- hover thrust from the vehicle ---------------------------------------------------------------


@pytest.mark.parametrize(
    "autopilot,name", [("px4", "MPC_THR_HOVER"), ("ardupilot", "MOT_THST_HOVER")]
)
def test_fly_takes_the_vehicles_hover_thrust_and_says_so(flying, autopilot: str, name: str) -> None:
    lines: list[str] = []

    def tune_vehicle(line: str, server) -> None:
        lines.append(line)
        if line.startswith("connected"):
            # A vehicle that hovers at 0.42 (its parameter, as the real stacks publish it).
            ap = server.autopilot
            ap.params[name] = dataclasses.replace(ap.params[name], value=0.42)

    report, _ = flying(autopilot=autopilot, on_progress=tune_vehicle)
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert report.hover_thrust == pytest.approx(0.42, rel=1e-6)
    assert report.hover_thrust_source == name
    assert any(f"hover thrust 0.420 from {name}" in line for line in lines)


def test_the_mock_publishes_its_airframes_hover_thrust() -> None:
    for flavour, name in ((PX4, "MPC_THR_HOVER"), (ARDUPILOT, "MOT_THST_HOVER")):
        ap = Autopilot(flavour, Scenario())
        model = ap.vehicle.model
        assert ap.param(name) == pytest.approx(model.weight_n / model.thrust_max_n)


def test_a_configured_hover_thrust_wins_and_a_big_disagreement_is_warned(flying) -> None:
    lines: list[str] = []
    config = dataclasses.replace(SHORT, hover_thrust=0.3)
    report, _ = flying(config=config, on_progress=lambda line, server: lines.append(line))
    assert report.hover_thrust == 0.3 and report.hover_thrust_source == "config hover_thrust"
    assert any("disagrees with the vehicle's MPC_THR_HOVER 0.5 by 40%" in line for line in lines)
    quiet: list[str] = []
    close = dataclasses.replace(SHORT, hover_thrust=0.55)
    flying(config=close, on_progress=lambda line, server: quiet.append(line))
    assert not any("disagrees" in line for line in quiet)


# --- the estimate wait ---------------------------------------------------------------------------


def test_the_estimate_wait_asks_for_sys_status_and_names_what_is_missing(flying) -> None:
    # GIVEN an ArduCopter mock (its link streams no SYS_STATUS unasked) whose estimate never
    # becomes valid THEN the wait asks for SYS_STATUS, and its lines and its error say what
    # is missing.
    lines: list[str] = []
    config = dataclasses.replace(
        SHORT, link=dataclasses.replace(SHORT.link, estimator_timeout_s=1.0)
    )
    report, ap = flying(
        config=config,
        autopilot="ardupilot",
        mock={"estimator_ready_s": 1e6},
        on_progress=lambda line, server: lines.append(line),
    )
    assert report.exit_code == ExitCode.LINK_OR_PREFLIGHT
    assert "no valid position estimate after 1 s" in report.reason
    assert "GPS health (SYS_STATUS)" in report.reason
    assert any(line.startswith("waiting for the position estimate: no ") for line in lines)
    assert ap.streams.intervals[M.MAVLINK_MSG_ID_SYS_STATUS] == pytest.approx(0.5)
    assert not ap.armed


# --- the summary ---------------------------------------------------------------------------------


def test_timing_warnings_carry_the_figures() -> None:
    report = FlightReport(
        mission_frames=1000,
        late_frames=250,
        flight_position_hz=80.0,
        long_setpoint_gaps=12,
        longest_setpoint_gap_ms=165.0,
        latency_p50_us=400.0,
        latency_p99_us=9500.0,
    )
    warnings = timing_warnings(report, 100.0)
    assert warnings == [
        "telemetry sagged: LOCAL_POSITION_NED at 80.0 Hz in flight (asked 100 Hz)",
        "250 of 1000 position frames (25.0%) came more than 20 ms after the previous one",
        "12 setpoint gaps longer than 1.5 periods (15 ms); longest 165.0 ms",
        "telemetry → setpoint latency p99 9.50 ms (over 2 ms; p50 0.40 ms)",
    ]
    fine = FlightReport(mission_frames=1000, flight_position_hz=99.5, latency_p99_us=1900.0)
    assert timing_warnings(fine, 100.0) == []


def test_the_summary_shows_the_final_state_not_the_mode_after_disarm() -> None:
    report = FlightReport(
        status="completed",
        modes=[
            (0, "LOITER", False),
            (10, "LOITER", True),
            (20, "OFFBOARD", True),
            (80, "LAND", True),
            (90, "OFFBOARD", False),
        ],
        final_state="landed, disarmed",
        warnings=["12 setpoint gaps longer than 1.5 periods (15 ms); longest 165.0 ms"],
    )
    text = format_flight(report.as_dict())
    assert "modes: LOITER → OFFBOARD → LAND → disarmed\n" in text
    assert "final state: landed, disarmed" in text
    assert "warning: 12 setpoint gaps longer than 1.5 periods (15 ms); longest 165.0 ms" in text


def test_a_flight_reports_its_in_flight_rate(flying) -> None:
    # Measured on the autopilot clock over the mission's frames (100 Hz asked).
    report, _ = flying(trajectory=HOVER)
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert report.flight_position_hz == pytest.approx(100.0, rel=0.02)
    assert report.mission_frames > 500
    assert report.late_frames == 0


# --- arming a stack that has just booted ---------------------------------------------------------


@pytest.mark.parametrize(
    "autopilot,refusal",
    [("px4", "TEMPORARILY_REJECTED (1)"), ("ardupilot", "FAILED (4)")],
)
def test_arming_is_asked_again_while_preflight_checks_run(
    flying, autopilot: str, refusal: str
) -> None:
    # GIVEN a stack that refuses to arm for its first 3 s (as PX4 SITL does after boot) THEN
    # the client asks again, says why, and flies; with a shorter patience it reports the refusal
    # with the autopilot's own text.
    lines: list[str] = []
    report, ap = flying(
        autopilot=autopilot,
        faults=[Fault("refuse_arm", 0.0, 3.0)],
        on_progress=lambda line, server: lines.append(line),
    )
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert ap.counters["fault_refused_arm"] >= 1
    assert any(f"arming refused: {refusal}" in line and "trying again" in line for line in lines)
    impatient = dataclasses.replace(SHORT, link=dataclasses.replace(SHORT.link, arm_timeout_s=0.0))
    report, ap = flying(
        config=impatient, autopilot=autopilot, faults=[Fault("refuse_arm", 0.0, 1e6)]
    )
    assert report.status == "arm_refused" and report.exit_code == ExitCode.LINK_OR_PREFLIGHT
    assert refusal in report.reason and (
        "Preflight Fail" in report.reason or "PreArm" in report.reason
    )
    assert not ap.armed


def test_the_client_joins_the_chunks_of_a_long_statustext() -> None:
    # PX4 sends a text over 50 bytes in chunks (one id, chunk_seq counting); the arming
    # refusal's reason must reach the report whole.
    ap = Autopilot(PX4, Scenario(), estimator_ready_s=0.0)
    ap.event("Arming denied: Resolve system health failures first\t", M.MAV_SEVERITY_CRITICAL)
    ap.event("armed")
    encoder = M.MAVLink(None, srcSystem=1, srcComponent=1)
    session = Session("udpin:127.0.0.1:0")
    try:
        session.target_system = 1
        for msg in ap.due():
            if msg.get_type() == "STATUSTEXT":
                (decoded,) = session.link.decoder.decode(msg.pack(encoder))
                session.dispatch(decoded)
        assert session.stats.statustexts == [
            "Arming denied: Resolve system health failures first\t",
            "armed",
        ]
    finally:
        session.close()
