"""Before a setpoint flies: the heartbeat and the autopilot, the telemetry streams and their
rates, a valid position estimate, the parameters that change what a setpoint means, T_max on the
wire, and arming (SPEC §8). Each step raises `FlightAbort` with the reason a pilot reads."""

from __future__ import annotations

import time
from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.autopilots import ARDUPILOT, GUID_OPTIONS_THRUST_AS_THRUST, PX4
from smc_offboard.mavlink.session import Session, SessionError, result_name
from smc_offboard.offboard.config import FlyConfig, LinkParams
from smc_offboard.offboard.report import ExitCode, FlightAbort, FlightReport

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
# The vehicle's hover-thrust parameter (PX4 mc_pos_control, ArduCopter AP_MotorsMulticopter).
HOVER_THRUST_PARAMS = {PX4: "MPC_THR_HOVER", ARDUPILOT: "MOT_THST_HOVER"}
# How long to wait for the STATUSTEXT that says why a command was refused.
REASON_WAIT_S = 0.5
# A refused arm is asked again this often (while `arm_timeout_s` lasts).
ARM_RETRY_S = 1.0
# The estimate check: SYS_STATUS requested at 2 Hz; data older than these is not fresh.
SYS_STATUS_INTERVAL_US = 500_000
FRESH_S = 0.5
SYS_STATUS_FRESH_S = 3.0
# A configured hover thrust this far (relative) from the vehicle's is warned about.
HOVER_DISAGREEMENT = 0.15

Progress = Callable[[str], None]


def wait_heartbeat(session: Session, cfg: LinkParams, autopilot: str, progress: Progress) -> None:
    """The first autopilot heartbeat, and the flavour to fly as (`autopilot`, or detected)."""
    progress(f"waiting for an autopilot heartbeat on {session.url}")
    if not session.pump_until(lambda: session.heartbeat is not None, cfg.heartbeat_timeout_s):
        raise FlightAbort(
            "no_heartbeat",
            f"no autopilot heartbeat on {session.url} within {cfg.heartbeat_timeout_s:g} s",
            ExitCode.LINK_OR_PREFLIGHT,
        )
    detected = session.flavour
    if autopilot != "auto":
        if detected is not None and detected != autopilot:
            progress(f"note: heartbeat says {detected}, flying as {autopilot}")
        session.flavour = autopilot
    elif detected is None:
        raise FlightAbort(
            "unknown_autopilot",
            f"autopilot id {session.heartbeat.autopilot} "
            "is neither PX4 nor ArduPilot; pass --autopilot",
            ExitCode.LINK_OR_PREFLIGHT,
        )


def request_streams(session: Session, cfg: LinkParams, progress: Progress) -> bool:
    """ATTITUDE and LOCAL_POSITION_NED at the telemetry rate, SYS_STATUS at 2 Hz; whether
    SYS_STATUS was granted."""
    interval_us = 1e6 / cfg.telemetry_hz
    for msg_id in (M.MAVLINK_MSG_ID_ATTITUDE, M.MAVLINK_MSG_ID_LOCAL_POSITION_NED):
        result = session.command_wait(M.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, interval_us)
        if result != ACCEPTED:
            raise FlightAbort(
                "preflight",
                f"SET_MESSAGE_INTERVAL for message {msg_id} refused: {result_name(result)}",
                ExitCode.LINK_OR_PREFLIGHT,
            )
    # The estimate check reads SYS_STATUS's health bits: ask for it rather than hope that
    # the link streams it (ArduPilot's TCP serial0 streams nothing unasked).
    result = session.command_wait(
        M.MAV_CMD_SET_MESSAGE_INTERVAL, M.MAVLINK_MSG_ID_SYS_STATUS, SYS_STATUS_INTERVAL_US
    )
    sys_status_requested = result == ACCEPTED
    if not sys_status_requested:
        progress(
            f"warning: SYS_STATUS refused ({result_name(result)}): the estimate check "
            "goes by the position stream alone"
        )
    return sys_status_requested


def estimate_missing(session: Session, sys_status_requested: bool, now: float) -> list[str]:
    """What the position estimate check still waits for at `now` (monotonic s; empty:
    ready)."""
    missing = []
    if now - session.position_at >= FRESH_S:
        missing.append(
            "LOCAL_POSITION_NED" if session.position is None else "a fresh LOCAL_POSITION_NED"
        )
    if session.attitude is None:
        missing.append("ATTITUDE")
    if sys_status_requested:
        status = session.sys_status
        if status is None or now - session.sys_status_at >= SYS_STATUS_FRESH_S:
            missing.append("SYS_STATUS" if status is None else "a fresh SYS_STATUS")
        elif not status.onboard_control_sensors_health & M.MAV_SYS_STATUS_SENSOR_GPS:
            missing.append("GPS health (SYS_STATUS)")
    return missing


def wait_estimator(
    session: Session,
    cfg: LinkParams,
    sys_status_requested: bool,
    check_interrupt: Callable[[], None],
    progress: Progress,
) -> None:
    """Until `estimate_missing` is empty, for `estimator_timeout_s`."""
    start = time.monotonic()
    next_note = start
    while missing := estimate_missing(session, sys_status_requested, time.monotonic()):
        check_interrupt()
        now = time.monotonic()
        if now - start > cfg.estimator_timeout_s:
            raise FlightAbort(
                "preflight",
                f"no valid position estimate after {cfg.estimator_timeout_s:g} s: "
                f"no {', no '.join(missing)}",
                ExitCode.LINK_OR_PREFLIGHT,
            )
        if now >= next_note:
            progress(
                f"waiting for the position estimate: no {', no '.join(missing)} "
                f"({now - start:.0f} s of {cfg.estimator_timeout_s:g} s)"
            )
            next_note = now + 2.0
        session.pump(0.05)


def measure_rates(
    session: Session, cfg: LinkParams, report: FlightReport, progress: Progress
) -> None:
    """The telemetry rates over `rate_check_s` of autopilot time, into `report`; too slow
    ends the flight."""
    counters = session.stats.counters
    start_ms = session.time_boot_ms
    base = {k: counters[k] for k in ("position_frames", "attitude_frames")}
    if not session.pump_until(
        lambda: session.time_boot_ms - start_ms >= cfg.rate_check_s * 1000.0,
        cfg.rate_check_s * 5 + 2.0,
    ):
        raise FlightAbort(
            "preflight", "telemetry stopped during the rate check", ExitCode.LINK_OR_PREFLIGHT
        )
    span = (session.time_boot_ms - start_ms) / 1000.0
    rates = {
        "LOCAL_POSITION_NED": (counters["position_frames"] - base["position_frames"]) / span,
        "ATTITUDE": (counters["attitude_frames"] - base["attitude_frames"]) / span,
    }
    report.telemetry_hz = rates
    slow = {k: v for k, v in rates.items() if v < cfg.min_telemetry_hz}
    progress("telemetry: " + ", ".join(f"{k} {v:.0f} Hz" for k, v in rates.items()))
    if slow:
        figures = ", ".join(f"{k} {v:.1f} Hz" for k, v in slow.items())
        raise FlightAbort(
            "preflight",
            f"telemetry too slow: {figures} (need "
            f"{cfg.min_telemetry_hz:g} Hz, asked {cfg.telemetry_hz:g} Hz)",
            ExitCode.LINK_OR_PREFLIGHT,
        )


def check_params(
    session: Session,
    report: FlightReport,
    position_targets: bool,
    set_guid_options: bool,
    progress: Progress,
) -> None:
    """ArduCopter: thrust must mean thrust (GUID_OPTIONS bit 3, set if `set_guid_options`),
    unless it flies position targets; the offboard timeouts are read into `report.params`."""
    params = report.params
    if session.flavour == ARDUPILOT:
        options = int(session.param_read("GUID_OPTIONS"))
        if not options & GUID_OPTIONS_THRUST_AS_THRUST and not position_targets:
            if not set_guid_options:
                raise FlightAbort(
                    "preflight",
                    f"GUID_OPTIONS is {options}: bit 3 (8, thrust as thrust) "
                    "is not set, so ArduCopter would read thrust as a climb rate; set it, "
                    "or pass --set-guid-options",
                    ExitCode.LINK_OR_PREFLIGHT,
                )
            echoed = int(
                session.param_set(
                    "GUID_OPTIONS",
                    options | GUID_OPTIONS_THRUST_AS_THRUST,
                    M.MAV_PARAM_TYPE_INT32,
                )
            )
            if not echoed & GUID_OPTIONS_THRUST_AS_THRUST:
                raise FlightAbort(
                    "preflight",
                    f"GUID_OPTIONS set to {echoed}, bit 3 still clear",
                    ExitCode.LINK_OR_PREFLIGHT,
                )
            options = echoed
            progress(f"GUID_OPTIONS set to {options}")
        params["GUID_OPTIONS"] = options
        params["GUID_TIMEOUT"] = session.param_read("GUID_TIMEOUT")
        progress(f"GUID_TIMEOUT {params['GUID_TIMEOUT']:g} s")
    else:
        try:
            params["COM_OF_LOSS_T"] = session.param_read("COM_OF_LOSS_T")
            progress(f"COM_OF_LOSS_T {params['COM_OF_LOSS_T']:g} s")
        except SessionError as exc:
            progress(f"warning: {exc}")


def choose_hover_thrust(
    session: Session, config: FlyConfig, report: FlightReport, progress: Progress
) -> float:
    """T_max on the wire (SPEC §6) from the hover thrust: the configured one if set, else
    the vehicle's own parameter; a big disagreement between the two is warned about."""
    name = HOVER_THRUST_PARAMS[session.flavour]
    try:
        vehicle = session.param_read(name)
        report.params[name] = vehicle
    except SessionError as exc:
        vehicle = None
        progress(f"warning: {exc}")
    if vehicle is not None and not 0.0 < vehicle < 1.0:
        progress(f"warning: {name} {vehicle:g} is not a hover thrust; ignored")
        vehicle = None
    configured = config.hover_thrust
    if configured > 0.0:
        report.hover_thrust, report.hover_thrust_source = configured, "config hover_thrust"
        if vehicle is not None and abs(configured - vehicle) > HOVER_DISAGREEMENT * vehicle:
            progress(
                f"warning: configured hover_thrust {configured:g} disagrees with the "
                f"vehicle's {name} {vehicle:g} by {abs(configured / vehicle - 1):.0%}"
            )
    elif vehicle is not None:
        report.hover_thrust, report.hover_thrust_source = vehicle, name
    else:
        report.hover_thrust_source = "model (T_max = 4 f_max)"
    thrust_max_n = config.thrust_max_n(report.hover_thrust)
    hover = config.vehicle.weight_n / thrust_max_n
    progress(
        f"hover thrust {hover:.3f} from {report.hover_thrust_source} "
        f"(T_max {thrust_max_n:.1f} N for the model's {config.vehicle.mass_kg:g} kg)"
    )
    return thrust_max_n


def arm(
    session: Session,
    cfg: LinkParams,
    check_interrupt: Callable[[], None],
    progress: Progress,
) -> float | None:
    """Arm; a refusal is retried (a stack that just booted refuses until its preflight
    checks pass: PX4 TEMPORARILY_REJECTED, ArduCopter FAILED with a PreArm text), and so is
    a command whose every try went unanswered, for `arm_timeout_s`; then the refusal is
    reported with the autopilot's last words. Returns the height armed at (NED z), if
    known."""
    deadline = time.monotonic() + cfg.arm_timeout_s
    texts = session.stats.statustexts
    texts_before = len(texts)
    while True:
        check_interrupt()
        try:
            result = session.command_wait(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        except SessionError:
            # Every try lost on a lossy link: arming is idempotent, so ask again while the
            # patience lasts.
            if time.monotonic() > deadline:
                raise
            progress("no answer to arming; trying again")
            continue
        if result == ACCEPTED:
            break
        # The stack's reason (a STATUSTEXT) may come just after its ACK.
        session.pump_until(lambda: len(texts) > texts_before, REASON_WAIT_S)
        said = texts[texts_before:]
        why = f"arming refused: {result_name(result)}" + (f" ({said[-1]})" if said else "")
        retry = result in (M.MAV_RESULT_TEMPORARILY_REJECTED, M.MAV_RESULT_FAILED)
        if not retry or time.monotonic() > deadline:
            raise FlightAbort("arm_refused", why, ExitCode.LINK_OR_PREFLIGHT)
        progress(f"{why}; trying again")
        session.pump_until(lambda: False, ARM_RETRY_S)
    if not session.pump_until(lambda: session.armed, cfg.mode_timeout_s):
        raise FlightAbort(
            "arm_refused",
            "arming acknowledged but the heartbeat never showed armed",
            ExitCode.LINK_OR_PREFLIGHT,
        )
    ground_z = session.position.z if session.position is not None else None
    progress("armed")
    return ground_z
