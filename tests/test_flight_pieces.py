"""The flight's pure pieces, each on its own: the frame gate, the setpoint encoders, the
metrics and the exit path's judgements (the sequence itself flies in test_fly.py)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.control.state import PositionReference
from smc_offboard.frames import quat_to_euler
from smc_offboard.mavlink.session import Attitude
from smc_offboard.offboard.config import LinkParams
from smc_offboard.offboard.frame_gate import FrameGate
from smc_offboard.offboard.metrics import FlightMetrics
from smc_offboard.offboard.report import ExitCode, FlightAbort, FlightReport
from smc_offboard.offboard.safety import final_state, on_ground
from smc_offboard.offboard.setpoints import (
    IGNORE_BODY_RATES,
    IGNORE_YAW_RATE,
    attitude_target,
    position_target,
)

LINK = LinkParams()


def _pos(ms: int, x: float = 0.0, vx: float = 0.0, z: float = -2.0) -> SimpleNamespace:
    return SimpleNamespace(time_boot_ms=ms, x=x, y=0.0, z=z, vx=vx, vy=0.0, vz=0.0)


def _att(ms: int) -> Attitude:
    return Attitude(ms, (0.0, 0.0, 0.1), (0.0, 0.0, 0.0))


def _gate() -> tuple[FrameGate, FlightReport]:
    report = FlightReport()
    return FrameGate(LINK, report), report


def test_a_clean_frame_becomes_the_state_and_sets_the_clock() -> None:
    gate, report = _gate()
    state = gate.admit(_pos(100, x=1.0), _att(100), airborne=True, autopilot_flies=False)
    assert state is not None and state.pos_ned == (1.0, 0.0, -2.0)
    assert state.euler == (0.0, 0.0, 0.1)
    assert gate.last_frame_ms == 100 and report.invalid_frames == 0


@pytest.mark.parametrize(
    "pos, att",
    [
        (_pos(100, x=math.nan), _att(100)),  # non-finite
        (_pos(100), None),  # no attitude yet
        (_pos(100_000), _att(0)),  # the attitude is stale
    ],
)
def test_nan_or_stale_input_never_becomes_a_state(pos, att) -> None:
    gate, report = _gate()
    assert gate.admit(pos, att, airborne=True, autopilot_flies=False) is None
    assert report.invalid_frames == 1 and gate.invalid_in_row == 1
    assert gate.last_frame_ms is None


def test_a_frozen_frame_is_refused_in_flight_only() -> None:
    gate, report = _gate()
    assert gate.admit(_pos(100), _att(100), airborne=False, autopilot_flies=False) is not None
    # GIVEN the same values on the ground: an estimator may hold still there.
    assert gate.admit(_pos(110), _att(110), airborne=False, autopilot_flies=False) is not None
    # WHEN they repeat in the air THEN the frame is frozen.
    assert gate.admit(_pos(120), _att(120), airborne=True, autopilot_flies=False) is None
    assert report.frozen_frames == 1


def test_a_jump_is_a_glitch_unless_the_autopilot_flies() -> None:
    gate, report = _gate()
    gate.admit(_pos(100), _att(100), airborne=True, autopilot_flies=False)
    assert gate.admit(_pos(110, x=50.0), _att(110), airborne=True, autopilot_flies=False) is None
    assert report.glitch_frames == 1
    # (A touchdown stops the vehicle more abruptly than any gate allows.)
    jump = gate.admit(_pos(120, x=50.0, vx=0.1), _att(120), airborne=True, autopilot_flies=True)
    assert jump is not None


def test_invalid_frames_in_a_row_end_the_flight() -> None:
    gate, _ = _gate()
    for k in range(LINK.invalid_limit):
        gate.check_invalid_limit(autopilot_flies=False)
        gate.admit(_pos(100 + k, x=math.nan), _att(100), airborne=True, autopilot_flies=False)
    gate.check_invalid_limit(autopilot_flies=True)  # the autopilot lands: counted only
    with pytest.raises(FlightAbort) as abort:
        gate.check_invalid_limit(autopilot_flies=False)
    assert abort.value.status == "invalid_telemetry" and abort.value.position_lost


def test_a_gap_on_the_autopilot_clock_counts_and_a_long_one_is_stale() -> None:
    gate, report = _gate()
    gate.admit(_pos(1000), _att(1000), airborne=True, autopilot_flies=False)
    gate.arrived(1030, airborne=True, autopilot_flies=False)  # three periods at 100 Hz
    assert (report.missed_periods, report.late_frames, report.mission_frames) == (1, 1, 1)
    assert gate.last_mission_ms == 1030
    with pytest.raises(FlightAbort) as abort:
        gate.arrived(1000 + round(LINK.stale_timeout_s * 1000) + 1, False, False)
    assert abort.value.code == ExitCode.SAFETY_STOP and abort.value.status == "stale_telemetry"


def test_the_attitude_target_carries_the_frame_stamp_quaternion_and_thrust() -> None:
    msg = attitude_target(1234, 1, 1, (0.1, -0.2, 1.5), 0.4)
    assert msg.time_boot_ms == 1234 and msg.type_mask == IGNORE_BODY_RATES
    assert tuple(quat_to_euler(tuple(msg.q))) == pytest.approx((0.1, -0.2, 1.5))
    assert msg.thrust == pytest.approx(0.4)


def test_the_position_target_carries_position_velocity_acceleration_and_yaw() -> None:
    ref = PositionReference((1.0, 2.0, -3.0), (0.1, 0.2, 0.3), (0.01, 0.02, 0.03), 0.5, 0.0, 0.0)
    msg = position_target(99, 1, 1, ref)
    assert msg.type_mask == IGNORE_YAW_RATE and msg.coordinate_frame == mavlink.MAV_FRAME_LOCAL_NED
    assert (msg.x, msg.y, msg.z, msg.vx, msg.afz, msg.yaw) == pytest.approx(
        (1.0, 2.0, -3.0, 0.1, 0.03, 0.5)
    )


def test_setpoint_gaps_and_latency_count_in_the_mission_only() -> None:
    report = FlightReport()
    metrics = FlightMetrics(period_s=0.01)
    metrics.setpoint_sent(report, 1.000, 0.999, airborne=False)
    metrics.setpoint_sent(report, 1.010, 1.009, airborne=True)
    metrics.setpoint_sent(report, 1.040, 1.039, airborne=True)  # a 30 ms gap
    assert (report.setpoints_sent, report.mission_setpoints, report.long_setpoint_gaps) == (3, 2, 1)
    metrics.fill(report, flight_started_at=1.0)
    assert report.longest_setpoint_gap_ms == pytest.approx(30.0)
    assert report.mission_wall_s == pytest.approx(0.04)
    assert report.latency_p50_us == pytest.approx(1000.0) and report.late_setpoints == 0


def test_on_the_ground_is_near_the_arming_height_and_still() -> None:
    session = SimpleNamespace(position=SimpleNamespace(z=-0.05, vz=0.0))
    assert on_ground(session, 0.0, mission_started=True)
    session.position.z = -1.0
    assert not on_ground(session, 0.0, mission_started=True)
    session.position = None
    assert on_ground(session, None, mission_started=False)
    assert not on_ground(session, None, mission_started=True)


def test_the_final_state_names_the_mode_it_disarmed_in() -> None:
    report = FlightReport(modes=[(0, "OFFBOARD", True), (10, "LAND", True), (20, "HOLD", False)])
    session = SimpleNamespace(
        armed=False, mode="HOLD", flavour="px4", position=SimpleNamespace(z=0.0)
    )
    final_state(report, session, 0.0)
    assert (report.final_mode, report.final_heartbeat_mode) == ("LAND", "HOLD")
    assert report.final_state == "landed, disarmed" and report.final_height_m == 0.0
