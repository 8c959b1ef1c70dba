"""The mock's flight stack driven directly (no sockets, simulated clock): PX4 and ArduCopter
rules for modes, arming, offboard/guided setpoints, failsafes, parameters and streams."""

from __future__ import annotations

import itertools
import math
import struct
from pathlib import Path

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
    set_mode_ap,
    set_mode_px4,
)
from mavlink_helpers import NAN, M

from sitl_mock.autopilot import Autopilot
from sitl_mock.flavours import ARDUPILOT, PX4
from smc_offboard.config import ConfigError
from smc_offboard.frames import euler_to_quat
from smc_offboard.sim.scenario import Scenario

# --- identity ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "flavour,autopilot,mode", [(PX4, 12, "LOITER"), (ARDUPILOT, 3, "STABILIZE")]
)
def test_heartbeat_identity_and_mode_names(flavour, autopilot: int, mode: str) -> None:
    ap = make(flavour)
    hb = heartbeat(ap)
    assert (hb.type, hb.autopilot) == (M.MAV_TYPE_QUADROTOR, autopilot)
    assert hb.base_mode & M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert not hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.system_status == M.MAV_STATE_STANDBY
    assert mode_name(ap) == mode


@pytest.mark.parametrize(
    "name,main,sub",
    [
        ("OFFBOARD", 6, 0),
        ("LOITER", 4, 3),
        ("LAND", 4, 6),
        ("TAKEOFF", 4, 2),
        ("POSCTL", 3, 0),
        ("RTL", 4, 5),
    ],
)
def test_px4_custom_mode_encoding_and_pymavlink_names(name: str, main: int, sub: int) -> None:
    mode = PX4.mode(name)
    assert mode.custom_mode == (main << 16) | (sub << 24)
    ap = make()
    ap.set_mode(mode)
    assert mode_name(ap) == name


@pytest.mark.parametrize(
    "name,number",
    [("GUIDED", 4), ("LOITER", 5), ("LAND", 9), ("BRAKE", 17), ("GUIDED_NOGPS", 20), ("RTL", 6)],
)
def test_ardupilot_mode_numbers_and_names(name: str, number: int) -> None:
    ap = make(ARDUPILOT)
    assert set_mode_ap(ap, number) == M.MAV_RESULT_ACCEPTED
    assert heartbeat(ap).custom_mode == number
    assert mode_name(ap) == name


def test_unknown_mode_is_refused() -> None:
    assert set_mode_px4(make(), 42) == M.MAV_RESULT_DENIED
    assert set_mode_ap(make(ARDUPILOT), 99) == M.MAV_RESULT_FAILED


# --- arming ----------------------------------------------------------------------------------


def test_arming_is_refused_until_the_estimator_is_ready() -> None:
    px4, ap = make(ready_s=1.0), make(ARDUPILOT, ready_s=1.0)
    ack(ap, CLIENT.command(M.MAV_CMD_DO_SET_MODE, 1, 4))
    assert arm(px4) == M.MAV_RESULT_TEMPORARILY_REJECTED
    assert arm(ap) == M.MAV_RESULT_FAILED
    run(px4, 1.1)
    run(ap, 1.1)
    assert arm(px4) == M.MAV_RESULT_ACCEPTED and arm(ap) == M.MAV_RESULT_ACCEPTED
    assert heartbeat(px4).base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
    assert heartbeat(px4).system_status == M.MAV_STATE_ACTIVE


def test_duplicate_arm_and_disarm_are_idempotent() -> None:
    ap = make()
    run(ap, 0.3)
    assert arm(ap) == arm(ap) == M.MAV_RESULT_ACCEPTED
    assert [e for _, e in ap.events].count("armed") == 1
    disarm = CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0)
    assert ack(ap, disarm) == ack(ap, disarm) == M.MAV_RESULT_ACCEPTED
    assert not ap.armed


def test_ardupilot_refuses_to_arm_in_land_and_rtl() -> None:
    ap = make(ARDUPILOT)
    run(ap, 0.3)
    for number in (9, 6):
        set_mode_ap(ap, number)
        assert arm(ap) == M.MAV_RESULT_FAILED
    set_mode_ap(ap, 20)
    assert arm(ap) == M.MAV_RESULT_ACCEPTED


def test_commands_for_other_systems_are_ignored() -> None:
    ap = make()
    run(ap, 0.3)
    assert ap.handle(CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=(7, 1))) == []
    assert ap.handle(CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=(1, 42))) == []
    assert not ap.armed and ap.counters["not_for_me"] == 2
    # Component 0 addresses the autopilot too.
    assert ack(ap, CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=(1, 0))) == 0


def test_unsupported_command_is_acked_unsupported() -> None:
    assert ack(make(), CLIENT.command(M.MAV_CMD_DO_SET_SERVO, 1, 1500)) == M.MAV_RESULT_UNSUPPORTED


# --- setpoint validation ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "q,thrust,counter",
    [
        ((NAN, 0.0, 0.0, 0.0), 0.5, "setpoint_non_finite"),
        ((1.0, 0.0, 0.0, 0.0), NAN, "setpoint_non_finite"),
        ((1.0, 0.0, 0.0, 0.0), 1.5, "setpoint_out_of_range"),
        ((0.0, 0.0, 0.0, 0.0), 0.5, "setpoint_bad_quaternion"),
    ],
)
def test_bad_setpoints_are_counted_and_never_flown(q, thrust, counter) -> None:
    ap = make()
    ap.handle(CLIENT.attitude_target(q=q, thrust=thrust))
    assert ap.counters[counter] == 1
    assert ap.counters["setpoints"] == 0


def test_ardupilot_accepts_attitude_targets_only_in_guided_and_rejects_non_unit_q() -> None:
    ap = make(ARDUPILOT)
    ap.handle(HOVER_SETPOINT())
    assert ap.counters["setpoint_wrong_mode"] == 1
    set_mode_ap(ap, 20)
    ap.handle(CLIENT.attitude_target(q=(0.9, 0.0, 0.0, 0.0)))
    assert ap.counters["setpoint_bad_quaternion"] == 1
    ap.handle(HOVER_SETPOINT())
    assert ap.counters["setpoints"] == 1


def _ardupilot_airborne(guid_options: int) -> Autopilot:
    ap = make(ARDUPILOT)
    ap.handle(
        CLIENT.wire(
            M.MAVLink_param_set_message(
                1, 1, b"GUID_OPTIONS", float(guid_options), M.MAV_PARAM_TYPE_INT32
            )
        )
    )
    run(ap, 0.3)
    set_mode_ap(ap, 20)
    arm(ap)
    return ap


def test_ardupilot_thrust_is_a_climb_rate_unless_guid_options_bit_3() -> None:
    ap = _ardupilot_airborne(0)
    # 0.7 → (0.7 − 0.5) · 2 · WPNAV_SPEED_UP = 1 m/s up.
    run(ap, 4.0, lambda: CLIENT.attitude_target(thrust=0.7))
    assert -ap.vehicle.state.vel_ned[2] == pytest.approx(1.0, abs=0.15)
    run(ap, 3.0, HOVER_SETPOINT)  # 0.5 holds altitude
    z = ap.vehicle.state.pos_ned[2]
    run(ap, 2.0, HOVER_SETPOINT)
    assert ap.vehicle.state.pos_ned[2] == pytest.approx(z, abs=0.1)
    # With bit 3 the same 0.7 is 70 % of T_max: 55 N against 39 N of weight, a hard climb.
    thrust_ap = _ardupilot_airborne(8)
    run(thrust_ap, 1.0, lambda: CLIENT.attitude_target(thrust=0.7))
    assert -thrust_ap.vehicle.state.vel_ned[2] > 2.5


def test_ardupilot_guided_timeout_levels_and_holds_altitude() -> None:
    ap = _ardupilot_airborne(8)
    tilted = lambda: CLIENT.attitude_target(q=euler_to_quat(0.1, 0.0, 0.0), thrust=0.52)  # noqa
    run(ap, 2.0, tilted)
    run(ap, ap.param("GUID_TIMEOUT") - 0.05)
    assert ap.counters["failsafe_guided_timeout"] == 0
    run(ap, 0.1)
    assert ap.counters["failsafe_guided_timeout"] == 1
    z = ap.vehicle.state.pos_ned[2]
    run(ap, 5.0)
    # Level, no longer climbing, near the altitude where the timeout struck (after braking).
    assert abs(ap.vehicle.measured.euler[0]) < 0.02
    assert abs(ap.vehicle.state.vel_ned[2]) < 0.1
    assert ap.vehicle.state.pos_ned[2] == pytest.approx(z, abs=1.0)
    assert mode_name(ap) == "GUIDED_NOGPS"


# --- built-in takeoff, hold, land ----------------------------------------------------------


def test_px4_takeoff_hold_land_disarm() -> None:
    ap = make()
    run(ap, 0.3)
    arm(ap)
    assert ack(ap, CLIENT.command(M.MAV_CMD_NAV_TAKEOFF)) == M.MAV_RESULT_ACCEPTED
    assert mode_name(ap) == "TAKEOFF"
    run(ap, 6.0)
    assert mode_name(ap) == "LOITER"
    assert -ap.vehicle.state.pos_ned[2] == pytest.approx(ap.param("MIS_TAKEOFF_ALT"), abs=0.15)
    assert ack(ap, CLIENT.command(M.MAV_CMD_NAV_LAND)) == M.MAV_RESULT_ACCEPTED
    assert mode_name(ap) == "LAND"
    run(ap, 8.0)
    assert ap.vehicle.landed and not ap.armed
    assert "disarmed (landed)" in [e for _, e in ap.events]


def test_px4_disarms_when_armed_and_never_taking_off() -> None:
    ap = make()
    run(ap, 0.3)
    arm(ap)
    run(ap, ap.param("COM_DISARM_PRFLT") + 0.1)
    assert not ap.armed


def test_ardupilot_guided_takeoff_then_land() -> None:
    ap = make(ARDUPILOT)
    run(ap, 0.3)
    set_mode_ap(ap, 4)
    assert ack(ap, CLIENT.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 3.0)) == 4  # disarmed
    arm(ap)
    assert ack(ap, CLIENT.command(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 3.0)) == 0
    run(ap, 6.0)
    assert -ap.vehicle.state.pos_ned[2] == pytest.approx(3.0, abs=0.15)
    assert mode_name(ap) == "GUIDED"
    set_mode_ap(ap, 9)
    run(ap, 9.0)
    assert ap.vehicle.landed and not ap.armed


def test_disarm_in_the_air_needs_force() -> None:
    ap = make()
    run(ap, 0.3)
    arm(ap)
    ack(ap, CLIENT.command(M.MAV_CMD_NAV_TAKEOFF))
    run(ap, 3.0)
    assert ack(ap, CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0)) == M.MAV_RESULT_DENIED
    assert ack(ap, CLIENT.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 0, 21196)) == 0
    assert not ap.armed


# --- parameters --------------------------------------------------------------------------------


def _read(ap: Autopilot, name: str):
    (reply,) = ap.handle(CLIENT.wire(M.MAVLink_param_request_read_message(1, 1, name.encode(), -1)))
    return reply


def test_params_read_set_and_list() -> None:
    ap = make()
    value = _read(ap, "COM_OF_LOSS_T")
    assert (value.param_id, value.param_value, value.param_type) == ("COM_OF_LOSS_T", 1.0, 9)
    (echo,) = ap.handle(
        CLIENT.wire(
            M.MAVLink_param_set_message(1, 1, b"COM_OF_LOSS_T", 0.5, M.MAV_PARAM_TYPE_REAL32)
        )
    )
    assert echo.param_value == 0.5 and ap.param("COM_OF_LOSS_T") == 0.5
    listing = ap.handle(CLIENT.wire(M.MAVLink_param_request_list_message(1, 1)))
    assert {p.param_id for p in listing} >= {"COM_OF_LOSS_T", "MPC_THR_HOVER", "MIS_TAKEOFF_ALT"}
    assert all(p.param_count == len(listing) for p in listing)
    assert sorted(p.param_index for p in listing) == list(range(len(listing)))
    assert ap.handle(CLIENT.wire(M.MAVLink_param_request_read_message(1, 1, b"NOPE", -1))) == []


def test_px4_ints_are_bytewise_and_ardupilot_ints_are_cast() -> None:
    px4 = _read(make(), "COM_OBL_RC_ACT")
    assert struct.unpack("<i", struct.pack("<f", px4.param_value))[0] == 5
    ap = make(ARDUPILOT)
    assert _read(ap, "GUID_OPTIONS").param_value == 0.0
    assert _read(ap, "GUID_TIMEOUT").param_value == 3.0
    (echo,) = ap.handle(
        CLIENT.wire(M.MAVLink_param_set_message(1, 1, b"GUID_OPTIONS", 8.0, M.MAV_PARAM_TYPE_INT32))
    )
    assert echo.param_value == 8.0 and ap.param("GUID_OPTIONS") == 8


def test_arducopter_names_its_system_id_mav_sysid_as_4_7_does() -> None:
    ap = Autopilot(ARDUPILOT, Scenario(), sysid=7)
    reply = ap.handle(CLIENT.wire(M.MAVLink_param_request_read_message(7, 1, b"MAV_SYSID", -1)))
    assert [(r.param_id, r.param_value) for r in reply] == [("MAV_SYSID", 7.0)]
    # The 4.6 name is unknown to 4.7: no answer, as for any unknown name.
    old = M.MAVLink_param_request_read_message(7, 1, b"SYSID_THISMAV", -1)
    assert ap.handle(CLIENT.wire(old)) == []
    assert ap.counters["unknown_params"] == 1


# --- streams -----------------------------------------------------------------------------------


def _rates(messages, seconds: float) -> dict[str, float]:
    counts: dict[str, int] = {}
    for msg in messages:
        counts[msg.get_type()] = counts.get(msg.get_type(), 0) + 1
    return {k: v / seconds for k, v in counts.items()}


def test_px4_streams_unasked_like_its_offboard_link() -> None:
    ap = make()
    run(ap, 0.3)
    rates = _rates(run(ap, 4.0), 4.0)
    assert rates["ATTITUDE"] == pytest.approx(100, rel=0.03)
    assert rates["LOCAL_POSITION_NED"] == pytest.approx(30, rel=0.05)
    assert rates["HEARTBEAT"] == pytest.approx(1, rel=0.3)
    for name in (
        "SYS_STATUS",
        "EXTENDED_SYS_STATE",
        "GLOBAL_POSITION_INT",
        "HOME_POSITION",
        "ATTITUDE_QUATERNION",
        "GPS_RAW_INT",
    ):
        assert name in rates


def test_ardupilot_streams_nothing_but_heartbeat_and_timesync_until_asked() -> None:
    ap = make(ARDUPILOT)
    assert set(_rates(run(ap, 12.0), 12.0)) <= {"HEARTBEAT", "TIMESYNC", "STATUSTEXT"}
    result = ack(
        ap,
        CLIENT.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 10_000),
    )
    assert result == M.MAV_RESULT_ACCEPTED
    rates = _rates(run(ap, 2.0), 2.0)
    assert rates["LOCAL_POSITION_NED"] == pytest.approx(100, rel=0.03)
    ack(ap, CLIENT.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_LOCAL_POSITION_NED, -1))
    assert "LOCAL_POSITION_NED" not in _rates(run(ap, 1.0), 1.0)


def test_position_is_not_streamed_before_the_estimator_is_ready() -> None:
    ap = make(ready_s=1.0)
    early = _rates(run(ap, 0.9), 0.9)
    assert "LOCAL_POSITION_NED" not in early and "ATTITUDE" in early
    assert "LOCAL_POSITION_NED" in _rates(run(ap, 0.5), 0.5)


def test_request_message_and_message_interval_queries() -> None:
    ap = make()
    run(ap, 0.3)
    replies = ap.handle(
        CLIENT.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    )
    assert [r.get_type() for r in replies] == ["COMMAND_ACK", "AUTOPILOT_VERSION"]
    assert replies[1].capabilities & M.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    replies = ap.handle(CLIENT.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_HOME_POSITION))
    assert replies[1].get_type() == "HOME_POSITION"
    assert ack(ap, CLIENT.command(M.MAV_CMD_REQUEST_MESSAGE, 9999)) == M.MAV_RESULT_UNSUPPORTED
    replies = ap.handle(CLIENT.command(M.MAV_CMD_GET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_ATTITUDE))
    assert replies[1].interval_us == 10_000


def test_one_clock_for_every_message() -> None:
    ap = make()
    msgs = run(ap, 1.0)
    stamps = [m.time_boot_ms for m in msgs if hasattr(m, "time_boot_ms")]
    assert stamps == sorted(stamps)
    assert max(stamps) <= ap.time_boot_ms


def test_timesync_request_is_answered() -> None:
    ap = make()
    run(ap, 0.5)
    (reply,) = ap.handle(CLIENT.wire(M.MAVLink_timesync_message(0, 123456)))
    assert reply.ts1 == 123456 and reply.tc1 == ap.time_boot_ms * 1_000_000


def test_px4_style_pid_onboard_loop_flies_takeoff_and_hold() -> None:
    from sitl_mock.autopilot import Autopilot as Ap

    ap = Ap(PX4, Scenario(), onboard="pid", estimator_ready_s=0.2)
    run(ap, 0.3)
    arm(ap)
    ack(ap, CLIENT.command(M.MAV_CMD_NAV_TAKEOFF))
    run(ap, 8.0)
    assert mode_name(ap) == "LOITER"
    assert -ap.vehicle.state.pos_ned[2] == pytest.approx(ap.param("MIS_TAKEOFF_ALT"), abs=0.2)
    assert max(abs(a) for a in ap.vehicle.measured.euler[:2]) < 0.05


def _sitl_scenario(name: str) -> Scenario:
    from smc_offboard.config import bundled_configs_dir, load

    return load(Scenario, bundled_configs_dir() / "scenarios" / name)


def test_px4s_onboard_gains_are_its_mc_parameters_and_setting_one_retunes_the_loop() -> None:
    ap = Autopilot(PX4, _sitl_scenario("px4_sih.yaml"), "pid", estimator_ready_s=0.2)
    assert _read(ap, "MC_ROLL_P").param_value == pytest.approx(6.5)
    assert _read(ap, "MC_YAW_WEIGHT").param_value == pytest.approx(0.4)
    assert _read(ap, "MC_ROLLRATE_MAX").param_value == pytest.approx(220.0, rel=1e-4)  # deg/s
    assert _read(ap, "IMU_GYRO_CUTOFF").param_value == pytest.approx(40.0)
    before = ap.vehicle.onboard.gains
    (echo,) = ap.handle(
        CLIENT.wire(M.MAVLink_param_set_message(1, 1, b"MC_PITCHRATE_MAX", 90.0, 9))
    )
    assert echo.param_value == pytest.approx(90.0)
    gains = ap.vehicle.onboard.gains
    assert gains.rate_max_radps[1] == pytest.approx(math.radians(90.0))
    assert gains.rate_max_radps[0] == before.rate_max_radps[0]
    # A value outside the gain's range is refused, and the loop keeps its gains.
    (echo,) = ap.handle(CLIENT.wire(M.MAVLink_param_set_message(1, 1, b"MC_YAW_WEIGHT", 2.0, 9)))
    assert echo.param_value == pytest.approx(0.4) and ap.vehicle.onboard.gains == gains


def test_arducopters_onboard_gains_are_its_atc_parameters_in_its_units() -> None:
    ap = Autopilot(ARDUPILOT, _sitl_scenario("arducopter_sitl.yaml"), "atc", estimator_ready_s=0.2)
    assert _read(ap, "ATC_ANG_RLL_P").param_value == pytest.approx(4.5)
    assert _read(ap, "ATC_ACCEL_R_MAX").param_value == pytest.approx(110000.0, rel=1e-6)  # cdeg/s²
    assert _read(ap, "ATC_RAT_YAW_P").param_value == pytest.approx(0.3)
    assert _read(ap, "ATC_ANGLE_BOOST").param_value == 1.0
    ap.handle(CLIENT.wire(M.MAVLink_param_set_message(1, 1, b"ATC_INPUT_TC", 0.3, 9)))
    assert ap.vehicle.onboard.gains.input_tc_s == pytest.approx(0.3)
    # Another flavour's names are not there, and the STA loop has none.
    assert "MC_ROLL_P" not in ap.params
    assert "ATC_ANG_RLL_P" not in make(ARDUPILOT).params


def test_px4_sih_sends_the_position_on_ekf2s_8_ms_grid() -> None:
    """At a 100 Hz request, LOCAL_POSITION_NED waits for EKF2's next 8 ms publication: one
    frame in four comes 16 ms after the one before (as PX4 on SIH), 100 Hz on average."""
    ap = Autopilot(PX4, _sitl_scenario("px4_sih.yaml"), "pid", estimator_ready_s=0.2)
    ack(
        ap,
        CLIENT.command(M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 10_000),
    )
    run(ap, 0.5)
    frames = [m for m in run(ap, 4.0) if m.get_type() == "LOCAL_POSITION_NED"]
    gaps = [b.time_boot_ms - a.time_boot_ms for a, b in itertools.pairwise(frames)]
    assert set(gaps) == {8, 16}
    assert gaps.count(16) / len(gaps) == pytest.approx(0.25, abs=0.01)
    assert len(frames) == pytest.approx(400, abs=2)


def test_each_flavour_hosts_its_sitl_by_default() -> None:
    """No --config: PX4 hosts PX4 SIH's world with PX4's loop, ArduPilot ArduCopter SITL's with
    AC_AttitudeControl; `--config paper` (a bundled scenario's name) the paper's."""
    from sitl_mock.server import MockOptions, load_scenario, resolve_onboard
    from smc_offboard.config import bundled_configs_dir, load

    scenarios = bundled_configs_dir() / "scenarios"
    for flavour, name, onboard in (
        ("px4", "px4_sih.yaml", "pid"),
        ("ardupilot", "arducopter_sitl.yaml", "atc"),
    ):
        hosted = load_scenario(MockOptions(autopilot=flavour))
        assert hosted == load(Scenario, scenarios / name)
        assert resolve_onboard("auto", hosted) == onboard
    paper = load_scenario(MockOptions(config=Path("paper")))
    assert paper == load(Scenario, scenarios / "paper.yaml")
    assert resolve_onboard("auto", paper) == "sta"
    with pytest.raises(ConfigError, match="nor a bundled one"):
        load_scenario(MockOptions(config=Path("no_such_world")))


def test_mock_gains_go_to_the_onboard_loop_auto_names() -> None:
    """`sitl-mock --gains FILE` with the default --onboard (auto): the paper scenario's STA
    takes an SMC gains file; a SITL scenario's stack loop takes its own kind's."""
    from sitl_mock.server import MockOptions, load_scenario
    from smc_offboard.config import bundled_configs_dir

    configs = bundled_configs_dir()
    tuned = load_scenario(MockOptions(config=Path("paper"), gains=configs / "gains" / "tuned.yaml"))
    assert (
        tuned.controller
        == load_scenario(MockOptions(config=configs / "scenarios" / "paper_tuned.yaml")).controller
    )
    pid = load_scenario(
        MockOptions(
            config=configs / "scenarios" / "px4_sih.yaml",
            gains=configs / "gains" / "pid_tuned.yaml",
        )
    )
    assert pid.pid.attitude.rate_p != Scenario().pid.attitude.rate_p
