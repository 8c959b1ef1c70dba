"""Opt-in: PX4's arming rule around OFFBOARD, on real PX4 SITL and on the mock's PX4 flavour
by the same sequence (measured on PX4 main of 2024-12-20, SIH): OFFBOARD chosen with no
setpoint is accepted and holds while disarmed; the arm is TEMPORARILY_REJECTED until a setpoint
arrived within COM_OF_LOSS_T; after 1 s of setpoints the same OFFBOARD arms. Waits are on the
autopilot's clock (time_boot_ms), so the mock runs at any speed."""

from __future__ import annotations

from collections.abc import Callable

from mavlink_helpers import free_udp_port
from pymavlink.dialects.v20 import ardupilotmega as mavlink
from sitl_helpers import Sitl

from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.mavlink.session import Session

M = mavlink

OFFBOARD = (1, 6, 0)  # DO_SET_MODE: custom, PX4 main mode 6
ARM = M.MAV_CMD_COMPONENT_ARM_DISARM
# Wall-clock budget for each wait on the autopilot clock (SITL boots in about 5 s).
BUDGET_S = 60.0


def _wait_autopilot_s(
    session: Session, seconds: float, each: Callable[[], None] = lambda: None
) -> None:
    """Pump for `seconds` of the autopilot's clock, calling `each` every 20 ms of it."""
    end = session.time_boot_ms + seconds * 1000.0
    next_at = session.time_boot_ms

    def done() -> bool:
        nonlocal next_at
        if session.time_boot_ms >= next_at:
            each()
            next_at = session.time_boot_ms + 20
        return session.time_boot_ms >= end

    assert session.pump_until(done, BUDGET_S), "the autopilot clock stopped"


def _setpoint(session: Session) -> None:
    # Level, thrust 0.05 (on the ground), body rates ignored, as the probe that measured PX4.
    session.send(
        M.MAVLink_set_attitude_target_message(
            session.time_boot_ms, session.target_system, 1, 0b111, [1, 0, 0, 0], 0, 0, 0, 0.05
        )
    )


def arming_sequence(session: Session) -> list[tuple[str, object]]:
    """What PX4 answers, step by step: the rows the mock must match."""
    ready = lambda: session.position is not None and session.heartbeat is not None  # noqa: E731
    assert session.pump_until(ready, BUDGET_S), "no heartbeat and position"
    # Past SITL's preflight checks (SYS_STATUS healthy from about 4.6 s after boot).
    _wait_autopilot_s(session, max(0.0, 8.0 - session.time_boot_ms / 1000.0))
    rows: list[tuple[str, object]] = [("boot mode", session.mode)]
    rows.append(("OFFBOARD, no setpoint", session.command_wait(M.MAV_CMD_DO_SET_MODE, *OFFBOARD)))
    _wait_autopilot_s(session, 1.5)
    rows.append(("mode 1.5 s later", session.mode))
    rows.append(("base_mode", session.heartbeat.base_mode))
    rows.append(("arm", session.command_wait(ARM, 1)))
    _wait_autopilot_s(session, 1.0)
    rows.append(("armed", session.armed))
    _wait_autopilot_s(session, 1.0, lambda: _setpoint(session))
    rows.append(("arm after 1 s of setpoints", session.command_wait(ARM, 1)))
    _wait_autopilot_s(session, 1.2, lambda: _setpoint(session))
    rows.append(("armed, mode", (session.armed, session.mode)))
    session.command_wait(ARM, 0, 21196)
    return rows


EXPECTED = [
    ("boot mode", "LOITER"),
    ("OFFBOARD, no setpoint", M.MAV_RESULT_ACCEPTED),
    ("mode 1.5 s later", "OFFBOARD"),
    ("base_mode", 1),
    ("arm", M.MAV_RESULT_TEMPORARILY_REJECTED),
    ("armed", False),
    ("arm after 1 s of setpoints", M.MAV_RESULT_ACCEPTED),
    ("armed, mode", (True, "OFFBOARD")),
]


def test_real_px4_refuses_the_arm_in_offboard_without_a_stream(px4_sitl: Sitl) -> None:
    session = Session(px4_sitl.urls["udp"])
    try:
        assert arming_sequence(session) == EXPECTED
    finally:
        session.close()


def test_the_mocks_px4_answers_the_same_sequence_alike() -> None:
    port = free_udp_port()
    server, thread = start_in_thread(
        MockOptions(autopilot="px4", out=f"udpout:127.0.0.1:{port}", speed=4.0)
    )
    session = Session(f"udpin:127.0.0.1:{port}")
    try:
        assert arming_sequence(session) == EXPECTED
    finally:
        session.close()
        server.stop()
        thread.join(10.0)
