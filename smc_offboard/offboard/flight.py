"""The flight sequence of `smc-offboard fly` (SPEC §6, §8): connect, preflight, arm, stream,
switch to offboard, fly the mission with the outer loop, land; and every way out of it.

The loop is paced by telemetry: each new LOCAL_POSITION_NED, with the latest attitude, gives one
setpoint; dt comes from the autopilot's time_boot_ms. A command that belongs to a frame is sent
before that frame's setpoint, so a lockstepped autopilot sees both at the same instant.

This module is the glue; its pieces are `preflight` (the checks before a setpoint flies),
`frame_gate` (which frames become a state), `setpoints` (the messages), `metrics` and `report`
(what a flight measured and how it ended), `safety` (the ways out) and `collector` (GC).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.control.loops import OuterLoop
from smc_offboard.control.predict import predict
from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.controllers import controller, switching_law, with_gains
from smc_offboard.mavlink.autopilots import ARDUPILOT, PX4, ModeCommand, modes
from smc_offboard.mavlink.session import Session, SessionError, result_name
from smc_offboard.mavlink.signing import Signing
from smc_offboard.offboard import preflight, safety
from smc_offboard.offboard.collector import YoungCollector, collector_between_setpoints
from smc_offboard.offboard.config import AUTOPILOT, FlyConfig
from smc_offboard.offboard.frame_gate import FrameGate
from smc_offboard.offboard.metrics import FlightMetrics
from smc_offboard.offboard.mission import Mission, build_mission
from smc_offboard.offboard.recorders import FlightLog
from smc_offboard.offboard.report import (
    METRICS_START_S,
    ExitCode,
    FlightAbort,
    FlightReport,
    timing_warnings,
)
from smc_offboard.offboard.setpoints import attitude_target, position_target
from smc_offboard.trajectory import ReferenceTable, Trajectory

M = mavlink
ACCEPTED = M.MAV_RESULT_ACCEPTED
NAN = math.nan
# ArduCopter's takeoff (position-controller flights) is done within this of its height.
TAKEOFF_REACHED_M = 0.2


def outer_controller(config: FlyConfig) -> OuterLoop:
    """The offboard loop `config.controller_type` names (the autopilot's own: the SMC's, unused)."""
    spec = controller("smc" if config.controller_type == AUTOPILOT else config.controller_type)
    return spec.outer(spec.gains_of(config), config.vehicle)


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
        recorder: FlightLog | None = None,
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
        self.report = FlightReport(url=session.url, controller=config.controller_type)
        self._gate = FrameGate(config.link, self.report)
        self._metrics = FlightMetrics(1.0 / config.link.telemetry_hz)
        self._collector = YoungCollector()
        # The frame a setpoint answers: its time_boot_ms is echoed, so a lockstepped
        # simulator pairs each frame with its answer.
        self._answering_ms = 0
        self._airborne = False
        # While the autopilot flies on its own (its takeoff, and once LAND is requested), bad
        # frames are counted, never acted on.
        self._autopilot_flies = False
        self._offboard: ModeCommand | None = None
        self.mission: Mission | None = None
        self._last_setpoint: tuple[str, Any] | None = None
        self._flight_started_at: float | None = None
        self._ground_z: float | None = None

    # --- the sequence --------------------------------------------------------------------------

    def run(self) -> FlightReport:
        """Fly; never raises for a flight problem (the report says what happened)."""
        report = self.report
        try:
            self._connect()
            self._preflight()
            # (Its full collection runs now, before any setpoint stream depends on us.)
            with collector_between_setpoints():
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
        session = self.session
        preflight.wait_heartbeat(session, self.config.link, self.autopilot, self.progress)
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
        session, report, progress = self.session, self.report, self.progress
        sys_status = preflight.request_streams(session, cfg, progress)
        preflight.wait_estimator(session, cfg, sys_status, self._check_interrupt, progress)
        preflight.measure_rates(session, cfg, report, progress)
        preflight.check_params(
            session, report, self._position_targets, self.set_guid_options, progress
        )
        self.thrust_max_n = preflight.choose_hover_thrust(session, self.config, report, progress)

    def _arm(self) -> None:
        self._ground_z = preflight.arm(
            self.session, self.config.link, self._check_interrupt, self.progress
        )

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
            frame_ms = self._gate.last_frame_ms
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
        gate, metrics = self._gate, self._metrics
        start_ms = gate.last_frame_ms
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
        switching = None if self._position_targets else switching_law(cfg, self.controller)
        prev_ms = start_ms
        reference = ReferenceTable(mission.reference)
        errors_from = mission.trajectory_start_s + METRICS_START_S
        horizon_ms = round(cfg.link.latency_s * 1000.0)
        mass, gravity = cfg.vehicle.mass_kg, cfg.vehicle.gravity_mps2
        self.progress(f"flying: {mission.duration_s:.1f} s mission")
        while True:
            t = (gate.last_frame_ms - start_ms) / 1000.0
            if t > mission.duration_s:
                self._airborne = False
                return state
            dt = (gate.last_frame_ms - prev_ms) / 1000.0
            prev_ms = gate.last_frame_ms
            safety.check_geofence(cfg.geofence, state)
            ref = reference.at_ms(gate.last_frame_ms - start_ms)
            if self._position_targets:
                self._send_position_target(ref)
                self._collector.after_setpoint()
                if recorder is not None:
                    ms = gate.last_frame_ms
                    recorder.frame(ms, state, ref, (NAN, NAN, ref.yaw), NAN, (NAN, NAN, NAN))
                    recorder.step(ms, session, self.report, metrics.latency_s)
                if errors_from <= t <= mission.trajectory_end_s:
                    metrics.errors.append(math.dist(state.pos_ned, ref.pos_ned))
                state = self._wait_valid_frame()
                safety.check_takeover(session, self._offboard)
                continue
            planned, planned_ref = state, ref
            if horizon_ms:
                # The setpoint lands one round trip after the frame was measured: plan for
                # the state and the reference of then.
                planned = predict(state, self.controller.thrust_n, mass, gravity, horizon_ms / 1e3)
                planned_ref = reference.at_ms(gate.last_frame_ms - start_ms + horizon_ms)
            if not self.controller.update(planned, planned_ref, dt):
                raise FlightAbort(
                    "controller_refused",
                    f"the controller refused the state at t={t:.2f} s (out of envelope)",
                    ExitCode.SAFETY_STOP,
                )
            setpoint = self.controller.setpoint.euler
            self._send_setpoint(setpoint, self.controller.thrust_norm(self.thrust_max_n))
            self._collector.after_setpoint()
            if recorder is not None:
                ms = gate.last_frame_ms
                recorder.frame(
                    ms, state, ref, setpoint, self.controller.thrust_n, self.controller.surfaces
                )
                recorder.step(ms, session, self.report, metrics.latency_s)
            if errors_from <= t <= mission.trajectory_end_s:
                metrics.errors.append(math.dist(state.pos_ned, ref.pos_ned))
                if switching is not None:
                    metrics.switching.add(switching[0], planned_ref, switching[1])
            state = self._wait_valid_frame()
            safety.check_takeover(session, self._offboard)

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
            safety.check_takeover(session, self._offboard)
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
        gate = self._gate
        pos = session.position
        gate.arrived(pos.time_boot_ms, self._airborne, self._autopilot_flies)
        self._answering_ms = pos.time_boot_ms
        state = gate.admit(pos, session.attitude, self._airborne, self._autopilot_flies)
        if state is None:
            if self._last_setpoint is not None:
                # The frame is unusable: hold the last command (made from valid data) rather
                # than fall silent, until the limit below.
                self._send_again()
                self.report.held_setpoints += 1
            gate.check_invalid_limit(self._autopilot_flies)
        return state

    def _wait_valid_frame(self) -> VehicleState:
        while True:
            state = self._next_frame()
            if state is not None:
                return state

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
        msg = position_target(
            self._answering_ms, session.target_system, session.target_component, ref
        )
        self._count_setpoint()
        session.send(msg)

    def _send_setpoint(self, euler: tuple[float, float, float], thrust_norm: float) -> None:
        self._last_setpoint = ("attitude", (euler, thrust_norm))
        session = self.session
        msg = attitude_target(
            self._answering_ms, session.target_system, session.target_component, euler, thrust_norm
        )
        self._count_setpoint()
        session.send(msg)

    def _count_setpoint(self) -> None:
        """Count a setpoint about to be sent and stamp its latency: from its frame's arrival to
        the hand-over to the socket (on loopback the receiver may run, and take the core, before
        the send returns)."""
        self._metrics.setpoint_sent(
            self.report, time.monotonic(), self.session.position_at, self._airborne
        )

    # --- the way out --------------------------------------------------------------------------

    def _make_safe(self, abort: FlightAbort) -> None:
        safety.make_safe(
            self.session,
            self.config,
            abort,
            self._ground_z,
            self.report.mission_start_ms is not None,
            self.progress,
        )

    def _finish(self) -> None:
        report = self.report
        session = self.session
        session.pump(0.0)
        if self.recorder is not None:
            self.recorder.flush(session, report, self._metrics.latency_s)
        report.modes = list(session.stats.mode_changes)
        safety.final_state(report, session, self._ground_z)
        report.counters = dict(session.stats.counters)
        report.counters.update(session.link.decoder.counters)
        if self._flight_started_at is not None and report.mission_start_ms is not None:
            report.flight_wall_s = time.monotonic() - self._flight_started_at
            report.flight_sim_s = (session.time_boot_ms - report.mission_start_ms) / 1000.0
        self._metrics.fill(report, self._flight_started_at)
        last_mission_ms = self._gate.last_mission_ms
        if last_mission_ms is not None and last_mission_ms > report.mission_start_ms:
            span_s = (last_mission_ms - report.mission_start_ms) / 1000.0
            report.flight_position_hz = report.mission_frames / span_s
        report.warnings = timing_warnings(report, self.config.link.telemetry_hz)
