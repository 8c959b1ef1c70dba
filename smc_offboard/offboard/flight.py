"""The flight sequence of `smc-offboard fly` (SPEC §6, §8): connect, preflight, arm, stream,
switch to offboard, fly the mission with the outer loop, land; and every way out of it.

The loop is paced by telemetry: each new LOCAL_POSITION_NED, with the latest attitude, gives one
setpoint; dt comes from the autopilot's time_boot_ms. A command that belongs to a frame is sent
before that frame's setpoint, so a lockstepped autopilot sees both at the same instant.
"""

from __future__ import annotations

import contextlib
import enum
import gc
import math
import statistics
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.control.cascade import OffboardController
from smc_offboard.control.gains import CascadeGains, ErlGains
from smc_offboard.control.pid_position import PidPositionController
from smc_offboard.control.position import PositionLaw
from smc_offboard.control.predict import predict
from smc_offboard.control.reaching import switching_term
from smc_offboard.control.se3 import Se3PositionController
from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.controllers import with_gains
from smc_offboard.frames import euler_to_quat
from smc_offboard.mavlink.autopilots import (
    ARDUPILOT,
    GUID_OPTIONS_THRUST_AS_THRUST,
    PX4,
    ModeCommand,
    modes,
)
from smc_offboard.mavlink.session import Session, SessionError, result_name
from smc_offboard.mavlink.signing import Signing
from smc_offboard.offboard.config import AUTOPILOT, LAND, FlyConfig
from smc_offboard.offboard.mission import Mission, build_mission
from smc_offboard.trajectory import ReferenceTable, Trajectory

if TYPE_CHECKING:
    from smc_offboard.viz.flight_log import FlightRecorder

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
# SET_ATTITUDE_TARGET type_mask: body rates ignored (SPEC §8).
IGNORE_BODY_RATES = 7
METRICS_START_S = 5.0  # SPEC §7: errors after the first 5 s of the trajectory
# The vehicle's hover-thrust parameter (PX4 mc_pos_control, ArduCopter AP_MotorsMulticopter).
HOVER_THRUST_PARAMS = {PX4: "MPC_THR_HOVER", ARDUPILOT: "MOT_THST_HOVER"}
# How long to wait for the STATUSTEXT that says why a command was refused.
REASON_WAIT_S = 0.5
# A refused arm is asked again this often (while `arm_timeout_s` lasts).
ARM_RETRY_S = 1.0
# The mission loop collects the young generations every this many answered frames.
GC_EVERY_FRAMES = 50
# A position frame more than this many periods after the previous one is late (warned about).
LATE_FRAME_PERIODS = 2.0
# A setpoint gap longer than this many periods is long (a period missed, beyond the jitter
# of a stack's stream scheduler: ArduCopter's 100 Hz stream comes at 10–12.5 ms).
LONG_GAP_PERIODS = 1.5
# The summary warns above this telemetry → setpoint latency (p99).
LATENCY_P99_WARN_US = 2000.0
# ... and when the in-flight position rate is below this fraction of the requested one.
RATE_SAG = 0.9
# Within this of the height it armed at (and still), the vehicle is on the ground: a stop
# disarms instead of holding.
ON_GROUND_M = 0.15
# Within this of the height it armed at, a disarmed vehicle is landed.
LANDED_HEIGHT_M = 0.3
# The estimate check: SYS_STATUS requested at 2 Hz; data older than these is not fresh.
SYS_STATUS_INTERVAL_US = 500_000
FRESH_S = 0.5
SYS_STATUS_FRESH_S = 3.0
# A configured hover thrust this far (relative) from the vehicle's is warned about.
HOVER_DISAGREEMENT = 0.15
SPIN_S = 0.002
NAN = math.nan
# SET_POSITION_TARGET_LOCAL_NED type_mask: position, velocity, acceleration and yaw used.
IGNORE_YAW_RATE = 2048
# ArduCopter's takeoff (position-controller flights) is done within this of its height.
TAKEOFF_REACHED_M = 0.2


class ExitCode(enum.IntEnum):
    """Process exit codes of `fly` and `demo`."""

    COMPLETED = 0
    SAFETY_STOP = 1
    USAGE = 2
    LINK_OR_PREFLIGHT = 3
    INTERRUPTED = 130


def outer_controller(
    config: FlyConfig,
) -> OffboardController | PidPositionController | Se3PositionController:
    """The offboard loop `config.controller_type` names (the autopilot's own: the SMC's, unused)."""
    if config.controller_type == "pid":
        return PidPositionController(config.pid.position, config.vehicle)
    if config.controller_type == "se3":
        return Se3PositionController(config.se3.position, config.vehicle)
    return OffboardController(config.controller, config.vehicle)


class FlightAbort(Exception):  # noqa: N818 - a control-flow signal, not only an error
    """Ends the sequence: `status` names how, `position_lost` picks LAND over HOLD."""

    def __init__(self, status: str, reason: str, code: ExitCode, position_lost: bool = False):
        super().__init__(reason)
        self.status, self.reason, self.code = status, reason, code
        self.position_lost = position_lost


@dataclass
class FlightReport:
    """What happened, for the table and `--json`."""

    exit_code: int = 0
    status: str = "completed"
    reason: str = ""
    url: str = ""
    autopilot: str = ""
    gains: str = ""  # the per-autopilot gains file flown (empty: the configuration's)
    modes: list[tuple[int, str, bool]] = field(default_factory=list)
    telemetry_hz: dict[str, float] = field(default_factory=dict)
    params: dict[str, float] = field(default_factory=dict)
    setpoints_sent: int = 0
    mission_setpoints: int = 0
    invalid_frames: int = 0
    held_setpoints: int = 0
    frozen_frames: int = 0
    glitch_frames: int = 0
    missed_periods: int = 0
    late_frames: int = 0
    mission_frames: int = 0
    flight_position_hz: float | None = None
    late_setpoints: int = 0
    long_setpoint_gaps: int = 0
    longest_setpoint_gap_ms: float | None = None
    mission_start_ms: int | None = None
    trajectory_window_ms: tuple[int, int] | None = None
    mean_position_error_m: float | None = None
    max_position_error_m: float | None = None
    # The SMC's X, Y command over the same window: RMS of the reaching laws' switching terms
    # (K1/N(S))·sign(S) over RMS of the whole feedback acceleration (command − reference
    # feed-forward), and the fraction of steps with |S| beyond the boundary layer.
    switching_share: float | None = None
    switching_outside_layer: float | None = None
    flight_sim_s: float | None = None
    flight_wall_s: float | None = None
    mission_wall_s: float | None = None
    latency_p50_us: float | None = None
    latency_p99_us: float | None = None
    hover_thrust: float | None = None
    hover_thrust_source: str = ""
    final_mode: str = ""
    final_armed: bool = False
    final_state: str = ""
    final_heartbeat_mode: str = ""
    final_height_m: float | None = None
    warnings: list[str] = field(default_factory=list)
    counters: dict[str, int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {k: v for k, v in self.__dict__.items()}


class SwitchingShare:
    """How much of the X, Y command the reaching laws' discontinuous terms make (README)."""

    def __init__(self) -> None:
        self.switching2 = self.feedback2 = 0.0
        self.outside = self.steps = 0

    def add(self, law: PositionLaw, ref: PositionReference, gains: CascadeGains) -> None:
        """One step of `law`, just updated against `ref` with `gains`."""
        self._axis(law.surface_x, gains.x, law.acc_cmd[0] - ref.acc_ned[0])
        self._axis(law.surface_y, gains.y, law.acc_cmd[1] - ref.acc_ned[1])

    def _axis(self, surface: float, gains: ErlGains, feedback: float) -> None:
        self.switching2 += switching_term(surface, gains) ** 2
        self.feedback2 += feedback**2
        self.outside += abs(surface) > gains.boundary_layer
        self.steps += 1

    def share(self) -> float:
        """RMS of the switching terms over RMS of the feedback acceleration."""
        return math.sqrt(self.switching2 / self.feedback2) if self.feedback2 > 0.0 else 0.0


@contextlib.contextmanager
def _collector_between_setpoints() -> Iterator[None]:
    """Arming to the mission's end without automatic garbage collection: profiled in the
    100 Hz loop, a generation-1 pass took 1–1.5 ms and a full one 4–120 ms, inside the
    telemetry → setpoint path. What exists before is frozen out of every pass; the mission
    loop collects the young generations itself, after a setpoint (`Flight._collect_young`)."""
    gc.collect()
    gc.freeze()
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()


def timing_warnings(report: FlightReport, telemetry_hz: float) -> list[str]:
    """The link-timing figures a pilot should see in the summary (not only in the JSON)."""
    warnings = []
    period_ms = 1000.0 / telemetry_hz
    rate = report.flight_position_hz
    if rate is not None and rate < RATE_SAG * telemetry_hz:
        warnings.append(
            f"telemetry sagged: LOCAL_POSITION_NED at {rate:.1f} Hz in flight "
            f"(asked {telemetry_hz:g} Hz)"
        )
    if report.late_frames:
        share = report.late_frames / max(report.mission_frames, 1)
        warnings.append(
            f"{report.late_frames} of {report.mission_frames} position frames ({share:.1%}) "
            f"came more than {LATE_FRAME_PERIODS * period_ms:.0f} ms after the previous one"
        )
    if report.long_setpoint_gaps:
        warnings.append(
            f"{report.long_setpoint_gaps} setpoint gaps longer than {LONG_GAP_PERIODS:g} periods "
            f"({LONG_GAP_PERIODS * period_ms:.0f} ms); longest "
            f"{report.longest_setpoint_gap_ms:.1f} ms"
        )
    p99 = report.latency_p99_us
    if p99 is not None and p99 > LATENCY_P99_WARN_US:
        warnings.append(
            f"telemetry → setpoint latency p99 {p99 / 1000:.2f} ms "
            f"(over {LATENCY_P99_WARN_US / 1000:g} ms; p50 {report.latency_p50_us / 1000:.2f} ms)"
        )
    return warnings


def open_session(url: str, config: FlyConfig, signing: Signing | None = None) -> Session:
    """A session on `url` with the identity and command timing of `config.link`, signing with
    `signing` if given."""
    link = config.link
    return Session(
        url, link.sysid, link.compid, link.command_timeout_s, link.command_retries, signing
    )


class Flight:
    """One run of the sequence over a `Session`."""

    def __init__(
        self,
        session: Session,
        config: FlyConfig,
        trajectory: Trajectory,
        autopilot: str = "auto",
        set_guid_options: bool = False,
        interrupted: Callable[[], bool] = lambda: False,
        progress: Callable[[str], None] = lambda line: None,
        recorder: FlightRecorder | None = None,
    ) -> None:
        self.session = session
        self.recorder = recorder
        self.config = config
        self.trajectory = trajectory
        self.autopilot = autopilot
        self.set_guid_options = set_guid_options
        self.interrupted = interrupted
        self.progress = progress
        self.controller = outer_controller(config)
        # `autopilot`: no outer loop here; the reference goes to the autopilot's own position
        # controller (the baseline every offboard controller must beat).
        self._position_targets = config.controller_type == AUTOPILOT
        self.thrust_max_n = config.thrust_max_n()
        self.report = FlightReport(url=session.url)
        self._frames_seen = 0
        self._last_frame_ms: int | None = None
        # The frame a setpoint answers: its time_boot_ms is echoed, so a lockstepped
        # simulator pairs each frame with its answer.
        self._answering_ms = 0
        self._previous_values: tuple[float, ...] | None = None
        # The last frame that passed every check: (time_boot_ms, position, velocity).
        self._last_valid: tuple[int, tuple[float, ...], tuple[float, ...]] | None = None
        self._airborne = False
        # While the autopilot flies on its own (its takeoff, and once LAND is requested), bad
        # frames are counted, never acted on.
        self._autopilot_flies = False
        self._invalid_in_row = 0
        self._latency_s: list[float] = []
        self._last_sent_at: float | None = None
        self._longest_gap_s = 0.0
        self._errors: list[float] = []
        self._switching = SwitchingShare()
        self._offboard: ModeCommand | None = None
        self.mission: Mission | None = None
        self._frame_at = -math.inf
        self._last_setpoint: tuple[tuple[float, float, float], float] | None = None
        self._frame_gap_s = math.inf
        self._flight_started_at: float | None = None
        self._sys_status_requested = False
        self._period_s = 1.0 / config.link.telemetry_hz
        self._ground_z: float | None = None
        self._last_mission_ms: int | None = None
        self._frames_answered = 0

    # --- the sequence --------------------------------------------------------------------------

    def run(self) -> FlightReport:
        """Fly; never raises for a flight problem (the report says what happened)."""
        report = self.report
        try:
            self._connect()
            self._preflight()
            # (Its full collection runs now, before any setpoint stream depends on us.)
            with _collector_between_setpoints():
                self._arm()
                self._switch_to_offboard()
                state = self._fly()
            self._land(state)
        except FlightAbort as abort:
            report.status, report.reason, report.exit_code = abort.status, abort.reason, abort.code
            self._make_safe(abort)
        except SessionError as exc:
            report.status, report.reason = "link_error", str(exc)
            report.exit_code = ExitCode.LINK_OR_PREFLIGHT
            self._make_safe(FlightAbort("link_error", str(exc), ExitCode.LINK_OR_PREFLIGHT))
        finally:
            self._finish()
        return report

    def _autopilot_gains(self, flavour: str) -> None:
        """The SMC flies the gains tuned for this autopilot's own loop, if the configuration has
        them and no gains file was given (configs/fly/default.yaml: configs/gains/px4.yaml,
        ardupilot.yaml)."""
        path = self.config.autopilot_gains.for_autopilot(flavour)
        if self.config.controller_type != "smc" or not path:
            return
        self.config = with_gains(self.config, "smc", path)
        self.controller = outer_controller(self.config)
        self.report.gains = path
        self.progress(f"gains: {path} ({flavour}'s; --gains paper flies Table II)")

    def _connect(self) -> None:
        cfg = self.config.link
        session = self.session
        self.progress(f"waiting for an autopilot heartbeat on {session.url}")
        if not session.pump_until(lambda: session.heartbeat is not None, cfg.heartbeat_timeout_s):
            raise FlightAbort(
                "no_heartbeat",
                f"no autopilot heartbeat on {session.url} within {cfg.heartbeat_timeout_s:g} s",
                ExitCode.LINK_OR_PREFLIGHT,
            )
        detected = session.flavour
        if self.autopilot != "auto":
            if detected is not None and detected != self.autopilot:
                self.progress(f"note: heartbeat says {detected}, flying as {self.autopilot}")
            session.flavour = self.autopilot
        elif detected is None:
            raise FlightAbort(
                "unknown_autopilot",
                f"autopilot id {session.heartbeat.autopilot} "
                "is neither PX4 nor ArduPilot; pass --autopilot",
                ExitCode.LINK_OR_PREFLIGHT,
            )
        self.report.autopilot = session.flavour
        self._autopilot_gains(session.flavour)
        table = modes(session.flavour)
        if session.flavour == PX4:
            self._offboard = table["OFFBOARD"]
        else:
            # Position targets need GUIDED: GUIDED_NOGPS takes attitude targets only.
            self._offboard = table[
                "GUIDED" if self._position_targets else self.config.ardupilot_mode
            ]
        self.progress(
            f"connected: {session.flavour} system {session.target_system}, "
            f"mode {session.mode}, {'armed' if session.armed else 'disarmed'}"
        )
        if session.armed:
            raise FlightAbort(
                "already_armed",
                "the vehicle is already armed; land and disarm it first",
                ExitCode.LINK_OR_PREFLIGHT,
            )

    def _preflight(self) -> None:
        cfg = self.config.link
        session = self.session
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
        self._sys_status_requested = result == ACCEPTED
        if not self._sys_status_requested:
            self.progress(
                f"warning: SYS_STATUS refused ({result_name(result)}): the estimate check "
                "goes by the position stream alone"
            )
        self._wait_estimator()
        self._measure_rates()
        self._check_params()

    def _estimate_missing(self) -> list[str]:
        """What the position estimate check still waits for (empty: ready)."""
        session = self.session
        now = time.monotonic()
        missing = []
        if now - session.position_at >= FRESH_S:
            missing.append(
                "LOCAL_POSITION_NED" if session.position is None else "a fresh LOCAL_POSITION_NED"
            )
        if session.attitude is None:
            missing.append("ATTITUDE")
        if self._sys_status_requested:
            status = session.sys_status
            if status is None or now - session.sys_status_at >= SYS_STATUS_FRESH_S:
                missing.append("SYS_STATUS" if status is None else "a fresh SYS_STATUS")
            elif not status.onboard_control_sensors_health & M.MAV_SYS_STATUS_SENSOR_GPS:
                missing.append("GPS health (SYS_STATUS)")
        return missing

    def _wait_estimator(self) -> None:
        cfg = self.config.link
        session = self.session
        start = time.monotonic()
        next_note = start
        while missing := self._estimate_missing():
            self._check_interrupt()
            now = time.monotonic()
            if now - start > cfg.estimator_timeout_s:
                raise FlightAbort(
                    "preflight",
                    f"no valid position estimate after {cfg.estimator_timeout_s:g} s: "
                    f"no {', no '.join(missing)}",
                    ExitCode.LINK_OR_PREFLIGHT,
                )
            if now >= next_note:
                self.progress(
                    f"waiting for the position estimate: no {', no '.join(missing)} "
                    f"({now - start:.0f} s of {cfg.estimator_timeout_s:g} s)"
                )
                next_note = now + 2.0
            session.pump(0.05)

    def _measure_rates(self) -> None:
        cfg = self.config.link
        session = self.session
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
        self.report.telemetry_hz = rates
        slow = {k: v for k, v in rates.items() if v < cfg.min_telemetry_hz}
        self.progress("telemetry: " + ", ".join(f"{k} {v:.0f} Hz" for k, v in rates.items()))
        if slow:
            figures = ", ".join(f"{k} {v:.1f} Hz" for k, v in slow.items())
            raise FlightAbort(
                "preflight",
                f"telemetry too slow: {figures} (need "
                f"{cfg.min_telemetry_hz:g} Hz, asked {cfg.telemetry_hz:g} Hz)",
                ExitCode.LINK_OR_PREFLIGHT,
            )

    def _check_params(self) -> None:
        session = self.session
        params = self.report.params
        if session.flavour == ARDUPILOT:
            options = int(session.param_read("GUID_OPTIONS"))
            if not options & GUID_OPTIONS_THRUST_AS_THRUST and not self._position_targets:
                if not self.set_guid_options:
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
                self.progress(f"GUID_OPTIONS set to {options}")
            params["GUID_OPTIONS"] = options
            params["GUID_TIMEOUT"] = session.param_read("GUID_TIMEOUT")
            self.progress(f"GUID_TIMEOUT {params['GUID_TIMEOUT']:g} s")
        else:
            try:
                params["COM_OF_LOSS_T"] = session.param_read("COM_OF_LOSS_T")
                self.progress(f"COM_OF_LOSS_T {params['COM_OF_LOSS_T']:g} s")
            except SessionError as exc:
                self.progress(f"warning: {exc}")
        self._choose_hover_thrust()

    def _choose_hover_thrust(self) -> None:
        """T_max on the wire (SPEC §6) from the hover thrust: the configured one if set, else
        the vehicle's own parameter; a big disagreement between the two is warned about."""
        name = HOVER_THRUST_PARAMS[self.session.flavour]
        report = self.report
        try:
            vehicle = self.session.param_read(name)
            report.params[name] = vehicle
        except SessionError as exc:
            vehicle = None
            self.progress(f"warning: {exc}")
        if vehicle is not None and not 0.0 < vehicle < 1.0:
            self.progress(f"warning: {name} {vehicle:g} is not a hover thrust; ignored")
            vehicle = None
        configured = self.config.hover_thrust
        if configured > 0.0:
            report.hover_thrust, report.hover_thrust_source = configured, "config hover_thrust"
            if vehicle is not None and abs(configured - vehicle) > HOVER_DISAGREEMENT * vehicle:
                self.progress(
                    f"warning: configured hover_thrust {configured:g} disagrees with the "
                    f"vehicle's {name} {vehicle:g} by {abs(configured / vehicle - 1):.0%}"
                )
        elif vehicle is not None:
            report.hover_thrust, report.hover_thrust_source = vehicle, name
        else:
            report.hover_thrust_source = "model (T_max = 4 f_max)"
        self.thrust_max_n = self.config.thrust_max_n(report.hover_thrust)
        hover = self.config.vehicle.weight_n / self.thrust_max_n
        self.progress(
            f"hover thrust {hover:.3f} from {report.hover_thrust_source} "
            f"(T_max {self.thrust_max_n:.1f} N for the model's {self.config.vehicle.mass_kg:g} kg)"
        )

    def _arm(self) -> None:
        """Arm; a refusal is retried (a stack that just booted refuses until its preflight
        checks pass: PX4 TEMPORARILY_REJECTED, ArduCopter FAILED with a PreArm text), and so is
        a command whose every try went unanswered, for `arm_timeout_s`; then the refusal is
        reported with the autopilot's last words."""
        session = self.session
        cfg = self.config.link
        deadline = time.monotonic() + cfg.arm_timeout_s
        texts = session.stats.statustexts
        texts_before = len(texts)
        while True:
            self._check_interrupt()
            try:
                result = session.command_wait(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
            except SessionError:
                # Every try lost on a lossy link: arming is idempotent, so ask again while the
                # patience lasts.
                if time.monotonic() > deadline:
                    raise
                self.progress("no answer to arming; trying again")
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
            self.progress(f"{why}; trying again")
            session.pump_until(lambda: False, ARM_RETRY_S)
        if not session.pump_until(lambda: session.armed, self.config.link.mode_timeout_s):
            raise FlightAbort(
                "arm_refused",
                "arming acknowledged but the heartbeat never showed armed",
                ExitCode.LINK_OR_PREFLIGHT,
            )
        if session.position is not None:
            self._ground_z = session.position.z
        self.progress("armed")

    def _switch_to_offboard(self) -> None:
        """Stream ground-idle setpoints for `prestream_s`, then request the offboard mode."""
        cfg = self.config.link
        session = self.session
        target = self._offboard
        answered = 0
        first_ms: int | None = None
        requested = False
        deadline: float | None = None
        while True:
            state = self._next_frame()
            frame_ms = self._last_frame_ms
            if answered == 1 and first_ms is None:
                first_ms = frame_ms
            # Request on the frame after the first heartbeat past `prestream_s` of streaming:
            # heartbeats keep the autopilot's own schedule, so with a lockstepped simulator the
            # request lands on the same step however the stream's start was timed.
            if (
                not requested
                and first_ms is not None
                and session.heartbeat_ms >= first_ms + cfg.prestream_s * 1000.0
            ):
                session.command(M.MAV_CMD_DO_SET_MODE, *target.params)
                requested = True
                deadline = (
                    time.monotonic()
                    + cfg.command_timeout_s * (cfg.command_retries + 1)
                    + cfg.mode_timeout_s
                )
            if state is not None:
                self._send_idle(state)
                answered += 1
            if requested:
                result = session.command_result(M.MAV_CMD_DO_SET_MODE)
                if result is not None and result != ACCEPTED:
                    raise FlightAbort(
                        "offboard_refused",
                        f"{target.name} refused: {result_name(result)}",
                        ExitCode.LINK_OR_PREFLIGHT,
                    )
                if result == ACCEPTED and session.mode == target.name:
                    self.progress(f"mode {target.name}")
                    return
                if time.monotonic() > deadline:
                    raise FlightAbort(
                        "offboard_refused",
                        f"{target.name} not confirmed by the heartbeat (mode {session.mode})",
                        ExitCode.LINK_OR_PREFLIGHT,
                    )

    def _fly(self) -> VehicleState:
        """Fly the mission; returns the first frame past its end (not yet answered)."""
        session = self.session
        cfg = self.config
        state = self._wait_valid_frame()
        if self._position_targets:
            state = self._take_off(state)
        start_ms = self._last_frame_ms
        self.report.mission_start_ms = start_ms
        mission = build_mission(
            self.trajectory,
            state.pos_ned,
            state.euler[2],
            cfg.takeoff_s,
            cfg.descend_s,
            cfg.land_height_m,
        )
        self.report.trajectory_window_ms = (
            start_ms + round(mission.trajectory_start_s * 1000),
            start_ms + round(mission.trajectory_end_s * 1000),
        )
        self.mission = mission
        recorder = self.recorder
        if recorder is not None:
            times = np.linspace(0.0, mission.duration_s, 1000)
            recorder.reference_path(mission.reference.sample(times).pos_ned)
        self._flight_started_at = time.monotonic()
        self._airborne = True
        self.controller.reset(state)
        prev_ms = start_ms
        reference = ReferenceTable(mission.reference)
        errors_from = mission.trajectory_start_s + METRICS_START_S
        horizon_ms = round(cfg.link.latency_s * 1000.0)
        mass, gravity = cfg.vehicle.mass_kg, cfg.vehicle.gravity_mps2
        self.progress(f"flying: {mission.duration_s:.1f} s mission")
        while True:
            t = (self._last_frame_ms - start_ms) / 1000.0
            if t > mission.duration_s:
                self._airborne = False
                return state
            dt = (self._last_frame_ms - prev_ms) / 1000.0
            prev_ms = self._last_frame_ms
            self._check_geofence(state)
            ref = reference.at_ms(self._last_frame_ms - start_ms)
            if self._position_targets:
                self._send_position_target(ref)
                self._collect_young()
                if recorder is not None:
                    ms = self._last_frame_ms
                    recorder.frame(ms, state, ref, (NAN, NAN, ref.yaw), NAN, (NAN, NAN, NAN))
                    recorder.step(ms, session, self.report, self._latency_s)
                if errors_from <= t <= mission.trajectory_end_s:
                    self._errors.append(math.dist(state.pos_ned, ref.pos_ned))
                state = self._wait_valid_frame()
                self._check_takeover()
                continue
            planned, planned_ref = state, ref
            if horizon_ms:
                # The setpoint lands one round trip after the frame was measured: plan for
                # the state and the reference of then.
                planned = predict(state, self.controller.thrust_n, mass, gravity, horizon_ms / 1e3)
                planned_ref = reference.at_ms(self._last_frame_ms - start_ms + horizon_ms)
            if not self.controller.update(planned, planned_ref, dt):
                raise FlightAbort(
                    "controller_refused",
                    f"the controller refused the state at t={t:.2f} s (out of envelope)",
                    ExitCode.SAFETY_STOP,
                )
            setpoint = self.controller.setpoint.euler
            self._send_setpoint(setpoint, self.controller.thrust_norm(self.thrust_max_n))
            self._collect_young()
            if recorder is not None:
                ms = self._last_frame_ms
                recorder.frame(
                    ms, state, ref, setpoint, self.controller.thrust_n, self.controller.surfaces
                )
                recorder.step(ms, session, self.report, self._latency_s)
            if errors_from <= t <= mission.trajectory_end_s:
                self._errors.append(math.dist(state.pos_ned, ref.pos_ned))
                if isinstance(self.controller, OffboardController):
                    self._switching.add(
                        self.controller.position, planned_ref, self.config.controller.gains
                    )
            state = self._wait_valid_frame()
            self._check_takeover()

    def _collect_young(self) -> None:
        """Every `GC_EVERY_FRAMES` answered frames, right after the setpoint went out (and a
        period before the next frame), collect the young generations."""
        self._frames_answered += 1
        if self._frames_answered % GC_EVERY_FRAMES == 0:
            gc.collect(1)

    def _check_takeover(self) -> None:
        session = self.session
        if session.mode != self._offboard.name or not session.armed:
            raise FlightAbort(
                "takeover",
                f"mode changed to {session.mode}"
                f"{'' if session.armed else ' (disarmed)'} by the pilot or a failsafe; "
                "not fighting it",
                ExitCode.SAFETY_STOP,
            )

    def _take_off(self, state: VehicleState) -> VehicleState:
        """ArduCopter's GUIDED position controller stays on the ground until a takeoff: climb
        with NAV_TAKEOFF to the mission's start height, then hand over to the reference. PX4's
        offboard position control takes off by itself."""
        session = self.session
        if session.flavour != ARDUPILOT:
            return state
        climb_m = max(state.pos_ned[2] - self.trajectory.start_ned[2], 0.5)
        result = session.command_wait(M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, climb_m)
        if result != ACCEPTED:
            raise FlightAbort(
                "takeoff_refused",
                f"NAV_TAKEOFF refused: {result_name(result)}",
                ExitCode.SAFETY_STOP,
            )
        self.progress(f"taking off to {climb_m:.1f} m")
        target_z = state.pos_ned[2] - climb_m
        # The autopilot flies its takeoff (no setpoints: one would end it), as it flies LAND.
        self._autopilot_flies = True
        deadline = time.monotonic() + self.config.link.land_timeout_s
        while abs(state.pos_ned[2] - target_z) > TAKEOFF_REACHED_M:
            if time.monotonic() > deadline:
                raise FlightAbort(
                    "takeoff_timeout",
                    f"not at {climb_m:.1f} m after {self.config.link.land_timeout_s:g} s",
                    ExitCode.SAFETY_STOP,
                )
            state = self._next_frame() or state
            self._check_takeover()
        self._autopilot_flies = False
        return state

    def _land(self, state: VehicleState | None) -> None:
        """Request LAND with the current frame, then answer each frame with a level, idle
        setpoint until the autopilot has landed and disarmed."""
        session = self.session
        land = modes(session.flavour)["LAND"]
        self._autopilot_flies = True
        session.command(M.MAV_CMD_DO_SET_MODE, *land.params)
        self.progress(f"mode {land.name} requested")
        deadline = time.monotonic() + self.config.link.land_timeout_s
        while True:
            if state is not None:
                # Level and idle: harmless outside offboard, and it keeps a lockstepped
                # simulator stepping while the autopilot lands.
                self._send_idle(state)
            if not session.armed:
                break
            if time.monotonic() > deadline:
                raise FlightAbort(
                    "land_timeout",
                    f"still armed after {self.config.link.land_timeout_s:g} s of landing",
                    ExitCode.SAFETY_STOP,
                )
            state = self._next_frame()
            result = session.command_result(M.MAV_CMD_DO_SET_MODE)
            if result is not None and result != ACCEPTED:
                raise FlightAbort(
                    "land_refused", f"LAND refused: {result_name(result)}", ExitCode.SAFETY_STOP
                )
        self.progress("landed and disarmed")

    # --- frames -------------------------------------------------------------------------------

    def _next_frame(self) -> VehicleState | None:
        """Wait for the next position frame; None when it is invalid (counted, and answered
        with the last setpoint). Stale or persistently invalid data, and interrupts, end the
        flight — except once LAND is requested: the autopilot lands on its own, and telemetry
        problems are only counted (None) while the client waits for the disarm."""
        session = self.session
        cfg = self.config.link
        before = session.stats.counters["position_frames"]
        deadline = time.monotonic() + cfg.stale_timeout_s
        while session.stats.counters["position_frames"] == before:
            self._check_interrupt()
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                if self._autopilot_flies:
                    return None  # the autopilot lands on its own: keep watching for the disarm
                raise FlightAbort(
                    "stale_telemetry",
                    f"no position for {cfg.stale_timeout_s:g} s",
                    ExitCode.SAFETY_STOP,
                    position_lost=True,
                )
            session.pump(min(remaining, 0.05))
        self._check_interrupt()
        pos = session.position
        # (The session keeps only ever-newer frames: duplicates and late ones never get here.)
        if self._last_frame_ms is not None:
            gap_ms = pos.time_boot_ms - self._last_frame_ms
            if gap_ms > 1500.0 / cfg.telemetry_hz:
                self.report.missed_periods += 1
            if self._airborne:
                self.report.mission_frames += 1
                self._last_mission_ms = pos.time_boot_ms
                if gap_ms > LATE_FRAME_PERIODS * 1000.0 / cfg.telemetry_hz:
                    self.report.late_frames += 1
            if gap_ms > cfg.stale_timeout_s * 1000.0 and not self._autopilot_flies:
                # Stale on the autopilot's clock: frames stopped and resumed (a link blackout
                # that a lockstepped simulator passes through in no wall time at all).
                raise FlightAbort(
                    "stale_telemetry",
                    f"no position for {gap_ms / 1000:.2f} s of autopilot time",
                    ExitCode.SAFETY_STOP,
                    position_lost=True,
                )
        self._answering_ms = pos.time_boot_ms
        state = self._state(pos)
        if state is None:
            self.report.invalid_frames += 1
            self._invalid_in_row += 1
            if self._last_setpoint is not None:
                # The frame is unusable: hold the last command (made from valid data) rather
                # than fall silent, until the limit below.
                self._send_again()
                self.report.held_setpoints += 1
            if self._invalid_in_row >= cfg.invalid_limit and not self._autopilot_flies:
                raise FlightAbort(
                    "invalid_telemetry",
                    f"{self._invalid_in_row} invalid telemetry frames in a row",
                    ExitCode.SAFETY_STOP,
                    position_lost=True,
                )
            return None
        self._invalid_in_row = 0
        self._last_frame_ms = pos.time_boot_ms
        return state

    def _wait_valid_frame(self) -> VehicleState:
        while True:
            state = self._next_frame()
            if state is not None:
                return state

    def _state(self, pos: mavlink.MAVLink_message) -> VehicleState | None:
        """The frame as a VehicleState, or None if anything in it is non-finite, it repeats the
        previous frame exactly (frozen), it jumps away from the last valid frame (a glitch), or
        the attitude is older than the stale timeout."""
        att = self.session.attitude
        if (
            att is None
            or pos.time_boot_ms - att.time_boot_ms > self.config.link.stale_timeout_s * 1e3
        ):
            return None
        values = (pos.x, pos.y, pos.z, pos.vx, pos.vy, pos.vz)
        # In flight a real estimator's output never repeats to the last bit from frame to
        # frame; a stuck one does. Frozen frames count as invalid. (On the ground an estimator
        # may legitimately hold still, so the check runs during the mission only.)
        frozen = self._airborne and values == self._previous_values
        self._previous_values = values
        if frozen:
            self.report.frozen_frames += 1
            return None
        state = VehicleState(values[:3], values[3:], att.euler, att.rates_frd)
        if not state.is_finite():
            return None
        # (A touchdown stops the vehicle more abruptly than any glitch gate allows.)
        if not self._autopilot_flies and self._is_glitch(pos.time_boot_ms, values):
            self.report.glitch_frames += 1
            return None
        self._last_valid = (pos.time_boot_ms, values[:3], values[3:])
        return state

    def _is_glitch(self, stamp_ms: int, values: tuple[float, ...]) -> bool:
        """A jump no vehicle makes: position off the last valid frame's p + v dt, or velocity
        off its v, by more than the gates, widened by the acceleration bound over the gap."""
        if self._last_valid is None:
            return False
        cfg = self.config.link
        last_ms, p0, v0 = self._last_valid
        dt = (stamp_ms - last_ms) / 1000.0
        a = cfg.glitch_accel_mps2
        predicted = (p0[0] + v0[0] * dt, p0[1] + v0[1] * dt, p0[2] + v0[2] * dt)
        return (
            math.dist(values[:3], predicted) > cfg.glitch_gate_m + 0.5 * a * dt * dt
            or math.dist(values[3:], v0) > cfg.glitch_gate_mps + a * dt
        )

    def _check_geofence(self, state: VehicleState) -> None:
        fence = self.config.geofence
        x, y, z = state.pos_ned
        if math.hypot(x, y) > fence.radius_m or -z > fence.max_altitude_m:
            raise FlightAbort(
                "geofence",
                f"geofence breach at ({x:.1f}, {y:.1f}, {z:.1f}) m "
                f"(radius {fence.radius_m:g} m, altitude {fence.max_altitude_m:g} m)",
                ExitCode.SAFETY_STOP,
            )

    def _check_interrupt(self) -> None:
        if self.interrupted():
            raise FlightAbort("interrupted", "interrupted (Ctrl-C / SIGTERM)", ExitCode.INTERRUPTED)

    # --- setpoints ----------------------------------------------------------------------------

    def _send_idle(self, state: VehicleState) -> None:
        self._send_setpoint((0.0, 0.0, state.euler[2]), self.config.idle_thrust)

    def _send_again(self) -> None:
        """The last setpoint once more, answering the current frame."""
        kind, value = self._last_setpoint
        if kind == "position":
            self._send_position_target(value)
        else:
            self._send_setpoint(*value)

    def _send_position_target(self, ref: PositionReference) -> None:
        """SET_POSITION_TARGET_LOCAL_NED: position, velocity, acceleration and yaw."""
        self._last_setpoint = ("position", ref)
        session = self.session
        msg = M.MAVLink_set_position_target_local_ned_message(
            self._answering_ms,
            session.target_system,
            session.target_component,
            M.MAV_FRAME_LOCAL_NED,
            IGNORE_YAW_RATE,
            *ref.pos_ned,
            *ref.vel_ned,
            *ref.acc_ned,
            ref.yaw,
            0.0,
        )
        self._count_setpoint()
        session.send(msg)

    def _send_setpoint(self, euler: tuple[float, float, float], thrust_norm: float) -> None:
        self._last_setpoint = ("attitude", (euler, thrust_norm))
        session = self.session
        msg = M.MAVLink_set_attitude_target_message(
            self._answering_ms,
            session.target_system,
            session.target_component,
            IGNORE_BODY_RATES,
            list(euler_to_quat(*euler)),
            0.0,
            0.0,
            0.0,
            thrust_norm,
        )
        self._count_setpoint()
        session.send(msg)

    def _count_setpoint(self) -> None:
        """Count a setpoint about to be sent and stamp its latency: from its frame's arrival to
        the hand-over to the socket (on loopback the receiver may run, and take the core, before
        the send returns)."""
        session = self.session
        self.report.setpoints_sent += 1
        now = time.monotonic()
        self._latency_s.append(now - session.position_at)
        if self._airborne:
            self.report.mission_setpoints += 1
            if self._last_sent_at is not None:
                gap = now - self._last_sent_at
                self._longest_gap_s = max(self._longest_gap_s, gap)
                if gap > LONG_GAP_PERIODS * self._period_s:
                    self.report.long_setpoint_gaps += 1
            self._last_sent_at = now

    # --- the way out --------------------------------------------------------------------------

    def _make_safe(self, abort: FlightAbort) -> None:
        """Leave the vehicle safe: takeover → touch nothing; on the ground → disarm; in the
        air → hold (or land), confirmed by ACK."""
        session = self.session
        if abort.status == "takeover" or session.target_system == 0:
            return
        try:
            if not session.armed:
                return
            if self._on_ground():
                session.command_wait(M.MAV_CMD_COMPONENT_ARM_DISARM, 0)
                session.pump_until(lambda: not session.armed, self.config.link.mode_timeout_s)
                self.progress("disarmed on the ground")
                return
            action = (
                self.config.interrupt_action
                if abort.code == ExitCode.INTERRUPTED
                else self.config.failsafe_action
            )
            table = modes(session.flavour)
            lost = abort.position_lost and session.flavour == ARDUPILOT
            wanted = table["LAND"] if action == LAND or lost else table["HOLD"]
            for mode in (wanted, table["LAND"]):
                result = session.command_wait(M.MAV_CMD_DO_SET_MODE, *mode.params)
                if result == ACCEPTED:
                    session.pump_until(
                        lambda m=mode: session.mode == m.name, self.config.link.mode_timeout_s
                    )
                    self.progress(f"safety: {abort.reason}; vehicle left in {session.mode}")
                    return
                self.progress(f"safety: {mode.name} refused: {result_name(result)}")
        except SessionError as exc:
            self.progress(f"safety: could not command a safe mode: {exc}")

    def _on_ground(self) -> bool:
        pos = self.session.position
        if pos is None or self._ground_z is None:
            return self.report.mission_start_ms is None
        return abs(pos.z - self._ground_z) < ON_GROUND_M and abs(pos.vz) < 0.2

    def _finish(self) -> None:
        report = self.report
        session = self.session
        session.pump(0.0)
        if self.recorder is not None:
            self.recorder.flush(session, report, self._latency_s)
        report.modes = list(session.stats.mode_changes)
        self._final_state()
        report.counters = dict(session.stats.counters)
        report.counters.update(session.link.decoder.counters)
        if self._flight_started_at is not None and report.mission_start_ms is not None:
            report.flight_wall_s = time.monotonic() - self._flight_started_at
            report.flight_sim_s = (session.time_boot_ms - report.mission_start_ms) / 1000.0
        if self._last_sent_at is not None:
            report.longest_setpoint_gap_ms = self._longest_gap_s * 1e3
            report.mission_wall_s = self._last_sent_at - self._flight_started_at
        if self._errors:
            report.mean_position_error_m = statistics.fmean(self._errors)
            report.max_position_error_m = max(self._errors)
        if self._switching.steps:
            report.switching_share = self._switching.share()
            report.switching_outside_layer = self._switching.outside / self._switching.steps
        if self._latency_s:
            period = 1.0 / self.config.link.telemetry_hz
            report.late_setpoints = sum(1 for lat in self._latency_s if lat > period)
            ordered = sorted(self._latency_s)
            report.latency_p50_us = ordered[len(ordered) // 2] * 1e6
            report.latency_p99_us = ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))] * 1e6
        if self._last_mission_ms is not None and self._last_mission_ms > report.mission_start_ms:
            span_s = (self._last_mission_ms - report.mission_start_ms) / 1000.0
            report.flight_position_hz = report.mission_frames / span_s
        report.warnings = timing_warnings(report, self.config.link.telemetry_hz)

    def _final_state(self) -> None:
        """The vehicle as it is: armed in a mode, or disarmed (landed or not). A stack may show
        another mode once disarmed (PX4 falls back to OFFBOARD's last owner): that is kept
        apart, as `final_heartbeat_mode`."""
        report, session = self.report, self.session
        report.final_armed = session.armed
        report.final_heartbeat_mode = session.mode
        report.final_mode = session.mode
        if session.armed or not report.modes:
            report.final_state = f"armed, {session.mode}" if session.armed else "disarmed"
            return
        # The mode it was in when it disarmed (the heartbeat that shows the disarm may show
        # the mode it falls back to already).
        for i, (_, _, armed) in enumerate(report.modes):
            if i and not armed and report.modes[i - 1][2]:
                report.final_mode = report.modes[i - 1][1]
        pos = session.position
        if pos is not None and self._ground_z is not None:
            report.final_height_m = self._ground_z - pos.z
        # Disarmed by the stack's own land detector in LAND, or back at its arming height.
        landed = report.final_mode == modes(session.flavour)["LAND"].name or (
            report.final_height_m is not None and abs(report.final_height_m) < LANDED_HEIGHT_M
        )
        report.final_state = "landed, disarmed" if landed else "disarmed"
