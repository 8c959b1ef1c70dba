"""`smc-offboard watch`: passive live inspection of any PX4 or ArduPilot vehicle, flying or not,
ours or not, over any link kind (`links.open_link`).

Passive means it never arms, changes modes, sends setpoints or writes parameters. It sends
nothing at all, with two exceptions, each announced when it starts:

- on `udpout:` it must be heard before the far end (a router's UDP server, an autopilot's
  udpin port) knows where to send, so it sends a HEARTBEAT once a second — of MAV_TYPE_GENERIC,
  from system 246: PX4 tracks GCS and onboard-controller heartbeats for its data-link-loss
  failsafes, and ArduPilot the GCS's system id (MAV_GCS_SYSID, 255), so a watcher that comes
  and goes is neither;
- with `request_rates_hz` it asks for message intervals (MAV_CMD_SET_MESSAGE_INTERVAL, SPEC §8),
  which changes what the autopilot streams on that link for everyone on it.

Telemetry comes from the autopilot component of the first autopilot heartbeat (or of
`system`); everything else is counted and left alone. With a signing key every frame is checked
as `fly` checks it (bad signatures and replays dropped; unsigned ones too with
`require_signed`); without one, signed frames are shown unverified. What each message feeds
the recorder is `watch_feed`'s; the report and its summary are `watch_report`'s.
"""

from __future__ import annotations

import math
import select
import time
from collections import Counter
from collections.abc import Callable

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from smc_offboard.mavlink.autopilots import (
    ARDUPILOT,
    flavour_of,
    is_autopilot_heartbeat,
    mode_name,
)
from smc_offboard.mavlink.links import AnyLink, open_link
from smc_offboard.mavlink.session import result_name
from smc_offboard.mavlink.signing import Signing
from smc_offboard.mavlink.transport import parse_url
from smc_offboard.offboard.recorders import WatchLog
from smc_offboard.offboard.watch_feed import FEEDS, Feed
from smc_offboard.offboard.watch_report import WatchReport

M = mavlink
WATCH_SYSID = 246
WATCH_COMPID = M.MAV_COMP_ID_MISSIONPLANNER
HEALTH_PERIOD_S = 1.0
STATUS_PERIOD_S = 10.0
REQUEST_TIMEOUT_S = 1.0
# What --request-rates asks for: the pose and setpoints at the rate given, the rest at 2 Hz.
FAST = (
    M.MAVLINK_MSG_ID_ATTITUDE,
    M.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
    M.MAVLINK_MSG_ID_ATTITUDE_TARGET,
    M.MAVLINK_MSG_ID_POSITION_TARGET_LOCAL_NED,
)
SLOW = (
    M.MAVLINK_MSG_ID_SYS_STATUS,
    M.MAVLINK_MSG_ID_BATTERY_STATUS,
    M.MAVLINK_MSG_ID_GPS_RAW_INT,
    M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE,
)
ESTIMATOR = {ARDUPILOT: M.MAVLINK_MSG_ID_EKF_STATUS_REPORT}  # PX4 (and others): ESTIMATOR_STATUS
SLOW_HZ = 2.0
# A sequence number this far behind the last is a duplicate or a reordered frame, not a loss.
SEQ_REORDER = 128


class Watcher:
    """Reads a link, keeps the vehicle's state and feeds a `WatchLog` recorder (if any)."""

    def __init__(
        self,
        link: AnyLink,
        recorder: WatchLog | None = None,
        system: int | None = None,
        request_rates_hz: float | None = None,
        announce: bool | None = None,
        progress: Callable[[str], None] = lambda line: None,
    ) -> None:
        self.link = link
        self.recorder = recorder
        self.progress = progress
        self.request_rates_hz = request_rates_hz
        self.announce = parse_url(link.url)[0] == "udpout" if announce is None else announce
        self.report = WatchReport(url=link.url)
        self.target_system = system or 0
        self.target_component = 0
        self.time_boot_ms = 0
        self.mode = ""
        self.armed: bool | None = None
        self.messages: Counter[str] = Counter()
        self.sent: Counter[str] = Counter()
        self._seq: dict[int, int] = {}
        self._lost = 0
        self._requests: list[int] = []
        self._request_sent_at: float | None = None
        self._last_heartbeat_sent = -math.inf
        self._health_at: float | None = None
        self._health_counts: dict[str, float] = {}
        self._status_at = time.monotonic()

    # --- incoming ------------------------------------------------------------------------------

    def handle(self, msg: mavlink.MAVLink_message) -> None:
        """Take in one decoded message."""
        kind = msg.get_type()
        src, comp = msg.get_srcSystem(), msg.get_srcComponent()
        if kind == "HEARTBEAT":
            wanted = not self.target_system or src == self.target_system
            if not self.target_component and wanted and is_autopilot_heartbeat(msg):
                self._take(msg)
            if src == self.target_system and comp == self.target_component:
                self._on_heartbeat(msg)
                self._count(msg)
            else:
                self.messages["foreign"] += 1
            return
        if src != self.target_system or not self.target_component:
            self.messages["foreign"] += 1
            return
        if kind == "STATUSTEXT":
            # (Any component of the vehicle may speak: a companion, a gimbal, a camera.)
            self._on_statustext(msg)
        if comp != self.target_component:
            self.messages["other_components"] += 1
            return
        self._count(msg)
        stamp = getattr(msg, "time_boot_ms", None)
        if isinstance(stamp, int):
            self.time_boot_ms = stamp
        feed = FEEDS.get(kind)
        if feed is not None:
            self._feed(feed, kind, msg)
        elif kind == "COMMAND_ACK":
            self._on_ack(msg)

    def _feed(self, feed: Feed, kind: str, msg: mavlink.MAVLink_message) -> None:
        # ATTITUDE_QUATERNION, the twin of ATTITUDE: used only while no ATTITUDE comes.
        if self.recorder is None or (kind == "ATTITUDE_QUATERNION" and self.messages["ATTITUDE"]):
            return
        feed(self.recorder, self.t_s, msg)

    def _take(self, msg: mavlink.MAVLink_message) -> None:
        self.target_system = msg.get_srcSystem()
        self.target_component = msg.get_srcComponent()
        report = self.report
        report.system, report.autopilot = self.target_system, flavour_of(msg) or "other"
        report.status, report.exit_code = "watched", 0
        self.progress(
            f"watching {report.autopilot} system {self.target_system} (component "
            f"{self.target_component}) on {self.link.url}: mode {mode_name(msg)}, "
            f"{'armed' if msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED else 'disarmed'}"
        )
        if self.request_rates_hz:
            estimator = ESTIMATOR.get(report.autopilot, M.MAVLINK_MSG_ID_ESTIMATOR_STATUS)
            self._requests = [*FAST, *SLOW, estimator]
            self.progress(
                f"asking for message intervals (--request-rates): {len(self._requests)} "
                f"messages, pose and setpoints at {self.request_rates_hz:g} Hz, the rest at "
                f"{SLOW_HZ:g} Hz; this changes what the vehicle streams on this link"
            )

    def _count(self, msg: mavlink.MAVLink_message) -> None:
        self.messages[msg.get_type()] += 1
        # Frames lost on the way, from the gaps in the component's sequence numbers.
        seq, comp = msg.get_seq(), msg.get_srcComponent()
        last = self._seq.get(comp)
        if last is not None:
            gap = (seq - last - 1) % 256
            if gap < SEQ_REORDER:
                self._lost += gap
            else:
                return  # a duplicate or late frame: the newest stays the reference
        self._seq[comp] = seq

    @property
    def t_s(self) -> float:
        """The autopilot's clock as last seen, seconds."""
        return self.time_boot_ms / 1000.0

    def _on_heartbeat(self, msg: mavlink.MAVLink_message) -> None:
        mode = mode_name(msg)
        armed = bool(msg.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
        if mode == self.mode and armed == self.armed:
            return
        text = f"mode {mode}, {'armed' if armed else 'disarmed'}"
        if self.armed is not None and armed != self.armed:
            text = f"{'armed' if armed else 'disarmed'}, mode {mode}"
        first = self.armed is None
        self.mode, self.armed = mode, armed
        self.report.modes.append((self.time_boot_ms, mode, armed))
        if not first:  # (the first state was told when the vehicle was found)
            self.progress(text)
        if self.recorder is not None:
            self.recorder.event(self.t_s, text, M.MAV_SEVERITY_NOTICE)

    def _on_statustext(self, msg: mavlink.MAVLink_message) -> None:
        text = msg.text if isinstance(msg.text, str) else msg.text.decode(errors="replace")
        entry = M.enums["MAV_SEVERITY"].get(msg.severity)
        name = entry.name.removeprefix("MAV_SEVERITY_") if entry else str(msg.severity)
        self.report.statustexts.append((self.time_boot_ms, msg.severity, text))
        self.progress(f"[{name}] {text}")
        if self.recorder is not None:
            self.recorder.event(self.t_s, f"[{name}] {text}", msg.severity)

    def _on_ack(self, msg: mavlink.MAVLink_message) -> None:
        if msg.command != M.MAV_CMD_SET_MESSAGE_INTERVAL or not self._requests:
            return
        if msg.result == M.MAV_RESULT_IN_PROGRESS:
            return
        msg_id = self._requests.pop(0)
        self.report.rate_requests[_message_name(msg_id)] = result_name(msg.result)
        self._request_sent_at = None

    # --- the loop ------------------------------------------------------------------------------

    def poll(self, timeout_s: float) -> None:
        """Wait up to `timeout_s` for data, handle what came, and do what is due."""
        select.select([self.link.fileno()], [], [], max(timeout_s, 0.0))
        # (Unconditionally: a stream link that is down reconnects from here.)
        for msg in self.link.receive():
            self.handle(msg)
        self._housekeeping(time.monotonic())

    def _housekeeping(self, now: float) -> None:
        if self.announce and now - self._last_heartbeat_sent >= 1.0:
            self._last_heartbeat_sent = now
            self._send(
                M.MAVLink_heartbeat_message(
                    M.MAV_TYPE_GENERIC, M.MAV_AUTOPILOT_INVALID, 0, 0, M.MAV_STATE_ACTIVE, 3
                )
            )
        if self._requests and (
            self._request_sent_at is None or now - self._request_sent_at >= REQUEST_TIMEOUT_S
        ):
            if self._request_sent_at is not None:  # no ACK: say so, and go on
                self.report.rate_requests[_message_name(self._requests.pop(0))] = "no ACK"
            if self._requests:
                msg_id = self._requests[0]
                hz = self.request_rates_hz if msg_id in FAST else SLOW_HZ
                self._send(
                    M.MAVLink_command_long_message(
                        self.target_system,
                        self.target_component,
                        M.MAV_CMD_SET_MESSAGE_INTERVAL,
                        0,
                        msg_id,
                        1e6 / hz,
                        0,
                        0,
                        0,
                        0,
                        0,
                    )
                )
                self._request_sent_at = now
            else:
                self._request_sent_at = None
        if self._health_at is None:
            self._health_at = now
            self._health_counts = self._health_totals()
        elif now - self._health_at >= HEALTH_PERIOD_S:
            self._log_health(now)
        if self.recorder is not None and self.target_component:
            self.recorder.tick(self.t_s)
        if now - self._status_at >= STATUS_PERIOD_S and self.target_component:
            self._status_at = now
            total = sum(v for k, v in self.messages.items() if k.isupper())
            lost = 100.0 * self._lost / max(total + self._lost, 1)
            self.progress(
                f"{total} messages so far (position {self.messages['LOCAL_POSITION_NED']}, "
                f"attitude {self.messages['ATTITUDE']}), {lost:.1f} % lost; mode {self.mode}, "
                f"{'armed' if self.armed else 'disarmed'}"
            )

    def _send(self, msg: mavlink.MAVLink_message) -> None:
        self.sent[msg.get_type()] += 1
        self.link.send(msg)

    def _health_totals(self) -> dict[str, float]:
        decoder = self.link.decoder.counters
        return {
            "messages": sum(v for k, v in self.messages.items() if k.isupper()),
            "position": self.messages["LOCAL_POSITION_NED"],
            "attitude": self.messages["ATTITUDE"] or self.messages["ATTITUDE_QUATERNION"],
            "lost": self._lost,
            "bad": decoder["bad_frames"],
            "signing": sum(
                decoder[k]
                for k in ("bad_signature", "replayed", "stale_timestamp", "unsigned_rejected")
            ),
        }

    def _log_health(self, now: float) -> None:
        totals = self._health_totals()
        span = now - self._health_at
        before = self._health_counts
        self._health_at, self._health_counts = now, totals
        if self.recorder is None or not self.target_component:
            return

        def per_s(key: str) -> float:
            return (totals[key] - before[key]) / span

        got = totals["messages"] - before["messages"]
        lost = totals["lost"] - before["lost"]
        for name, value in (
            ("link/messages_per_s", per_s("messages")),
            ("link/position_hz", per_s("position")),
            ("link/attitude_hz", per_s("attitude")),
            ("link/lost_per_s", per_s("lost")),
            ("link/loss_pct", 100.0 * lost / (got + lost) if got + lost else 0.0),
            ("link/bad_frames_per_s", per_s("bad")),
            ("link/signing_rejected_per_s", per_s("signing")),
        ):
            self.recorder.scalar(name, self.t_s, value)

    def run(self, stop: Callable[[], bool], duration_s: float | None = None) -> WatchReport:
        """Watch until `stop()` holds or `duration_s` (wall clock) has passed."""
        started = time.monotonic()
        if self.announce:
            self.progress(
                f"announcing on {self.link.url}: a heartbeat (MAV_TYPE_GENERIC, system "
                f"{self.link.encoder.srcSystem}) once a second, so the far end knows where to "
                "send; nothing else is sent"
            )
        try:
            while not stop():
                if duration_s is not None and time.monotonic() - started >= duration_s:
                    break
                self.poll(0.05)
        finally:
            if self.recorder is not None:
                self.recorder.close()
        report = self.report
        report.wall_s = time.monotonic() - started
        report.messages = dict(self.messages)
        report.sent = dict(self.sent)
        report.lost_frames = self._lost
        report.counters = {**self.link.counters, **self.link.decoder.counters}
        return report


def _message_name(msg_id: int) -> str:
    cls = M.mavlink_map.get(msg_id)
    return cls.msgname if cls is not None else str(msg_id)


def open_watch_link(url: str, signing: Signing | None = None, sysid: int = WATCH_SYSID) -> AnyLink:
    """The watcher's link: every message decoded (a watcher reads them all)."""
    return open_link(url, sysid, WATCH_COMPID, None, signing)
