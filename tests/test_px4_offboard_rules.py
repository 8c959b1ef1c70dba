"""The mock's PX4 flavour around OFFBOARD, as PX4 SITL (main of 2024-12-20, SIH) answers: the
stream it needs to arm and stay, COM_OF_LOSS_T, the failsafe, the texts it sends."""

from __future__ import annotations

import math
import struct

import pytest
from autopilot_helpers import (
    CLIENT,
    HOVER_SETPOINT,
    ack,
    arm,
    heartbeat,
    make,
    mode_name,
    run,
    set_mode_px4,
)
from mavlink_helpers import M

from smc_offboard.frames import euler_to_quat


def test_px4_offboard_needs_a_stream_while_armed() -> None:
    ap = make()
    run(ap, 0.3)
    assert arm(ap) == M.MAV_RESULT_ACCEPTED
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert mode_name(ap) == "LOITER"
    run(ap, 1.0, HOVER_SETPOINT)
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    assert mode_name(ap) == "OFFBOARD"


def test_px4_disarmed_may_select_offboard_but_not_arm_in_it_without_a_stream() -> None:
    ap = make()
    run(ap, 0.3)
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    assert arm(ap) == M.MAV_RESULT_TEMPORARILY_REJECTED
    run(ap, 1.0, HOVER_SETPOINT)
    assert arm(ap) == M.MAV_RESULT_ACCEPTED


def test_the_offboard_signal_is_a_setpoint_within_com_of_loss_t() -> None:
    # OffboardChecks: the signal is there while the last setpoint is under COM_OF_LOSS_T old
    # (1 s), whatever the stream's rate.
    ap = make()
    run(ap, 0.3)
    arm(ap)
    run(ap, 2.6, HOVER_SETPOINT, rate_hz=0.5)  # setpoints at 0.3 and 2.3 s; now 2.9 s
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    set_mode_px4(ap, 4, 3)
    run(ap, 0.5)  # the last setpoint is 1.1 s old
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_TEMPORARILY_REJECTED
    ap.handle(HOVER_SETPOINT())
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED


def _statustexts(messages: list) -> list[tuple[int, int, int, str]]:
    return [
        (m.severity, m.id, m.chunk_seq, m.text) for m in messages if m.get_type() == "STATUSTEXT"
    ]


def test_px4_offboard_chosen_without_a_stream_holds_and_refuses_the_arm_as_sitl_does() -> None:
    # Measured on PX4 SITL (SIH, main of 2024-12-20): DO_SET_MODE OFFBOARD with no setpoint is
    # accepted and holds while disarmed, with no control flags in base_mode; the arm 1.5 s
    # later is TEMPORARILY_REJECTED with Commander's text in two 50-byte chunks; setpoints
    # for 1 s then let the same mode arm, the heartbeat's base_mode 145.
    ap = make()
    run(ap, 0.3)
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    run(ap, 1.5)
    assert mode_name(ap) == "OFFBOARD" and heartbeat(ap).base_mode == 1
    assert ap.counters["failsafe_offboard_loss"] == 0
    assert arm(ap) == M.MAV_RESULT_TEMPORARILY_REJECTED
    out = run(ap, 0.1)
    (first, second) = _statustexts(out)
    assert first[0] == second[0] == M.MAV_SEVERITY_CRITICAL
    assert first[1] == second[1] and (first[2], second[2]) == (0, 1)
    assert first[3] + second[3] == "Arming denied: Resolve system health failures first\t"
    assert len(first[3]) == 50
    run(ap, 1.0, HOVER_SETPOINT)
    assert heartbeat(ap).base_mode == 17
    assert arm(ap) == M.MAV_RESULT_ACCEPTED
    assert mode_name(ap) == "OFFBOARD" and heartbeat(ap).base_mode == 145


def test_px4_one_setpoint_arms_then_the_offboard_loss_failsafe_takes_over() -> None:
    # Measured on PX4 SITL: one SET_ATTITUDE_TARGET, OFFBOARD, the arm 0.3 s after it is
    # accepted; about COM_OF_LOSS_T after that setpoint "Failsafe activated" and, at PX4's
    # default COM_OBL_RC_ACT 0, POSCTL; after the disarm the heartbeat shows OFFBOARD again.
    ap = make()
    ap.handle(_param_set_int("COM_OBL_RC_ACT", 0))
    run(ap, 0.3)
    ap.handle(HOVER_SETPOINT())
    run(ap, 0.1)
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    run(ap, 0.2)
    assert arm(ap) == M.MAV_RESULT_ACCEPTED
    run(ap, 0.65)
    assert mode_name(ap) == "OFFBOARD"
    out = run(ap, 0.1)
    assert mode_name(ap) == "POSCTL" and ap.armed
    assert (M.MAV_SEVERITY_CRITICAL, "Failsafe activated\t") in [
        (severity, text) for severity, _, _, text in _statustexts(out)
    ]
    assert ack(ap, CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0)) == M.MAV_RESULT_ACCEPTED
    assert mode_name(ap) == "OFFBOARD"


def test_px4_disarmed_in_offboard_after_the_stream_stopped_refuses_the_arm() -> None:
    # Measured on PX4 SITL: stream 1 s, stop, 1.5 s later OFFBOARD is accepted (base_mode 17:
    # a setpoint has said what it controls), the arm refused.
    ap = make()
    run(ap, 0.3)
    run(ap, 1.0, HOVER_SETPOINT)
    run(ap, 1.5)
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    assert heartbeat(ap).base_mode == 17
    assert arm(ap) == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert not ap.armed


def _param_set_int(name: str, value: int):
    return CLIENT.wire(
        M.MAVLink_param_set_message(
            1,
            1,
            name.encode(),
            struct.unpack("<f", struct.pack("<i", value))[0],
            M.MAV_PARAM_TYPE_INT32,
        )
    )


@pytest.mark.parametrize(
    "action,expected",
    [(0, "POSCTL"), (1, "ALTCTL"), (2, "STABILIZED"), (3, "RTL"), (4, "LAND"), (5, "LOITER")],
)
def test_px4_offboard_loss_takes_the_configured_failsafe(action: int, expected: str) -> None:
    ap = make()
    ap.handle(_param_set_int("COM_OBL_RC_ACT", action))
    run(ap, 0.3)
    arm(ap)
    climb = lambda: CLIENT.attitude_target(thrust=0.56)  # noqa: E731
    run(ap, 1.0, climb)
    assert set_mode_px4(ap, 6) == M.MAV_RESULT_ACCEPTED
    run(ap, 2.0, climb)
    assert not ap.vehicle.landed
    loss_t = ap.param("COM_OF_LOSS_T")
    run(ap, loss_t - 0.1)
    assert mode_name(ap) == "OFFBOARD"
    run(ap, 0.2)
    assert mode_name(ap) == expected
    assert ap.counters["failsafe_offboard_loss"] == 1
    assert heartbeat(ap).system_status == M.MAV_STATE_CRITICAL


def test_px4_offboard_flies_the_attitude_setpoint() -> None:
    ap = make()
    run(ap, 0.3)
    arm(ap)
    tilt = math.radians(5.0)
    forward = lambda: CLIENT.attitude_target(q=euler_to_quat(0.0, -tilt, 0.0), thrust=0.55)  # noqa
    run(ap, 1.0, forward)
    set_mode_px4(ap, 6)
    run(ap, 2.0, forward)
    pitch = ap.vehicle.measured.euler[1]
    assert pitch == pytest.approx(-tilt, abs=0.01)
    assert ap.vehicle.state.vel_ned[0] > 0.3  # nose down flies north
    assert ap.vehicle.state.pos_ned[2] < -0.3  # thrust above hover climbs
