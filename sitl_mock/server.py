"""The mock's I/O edge: its links (UDP, TCP, serial or a pseudo-terminal), MAVLink framing, the
clock (real time, scaled, or lockstep), the truth log, clean shutdown. The flight stack itself
is `sitl_mock.autopilot`.

Lockstep: while a client streams SET_ATTITUDE_TARGET, each LOCAL_POSITION_NED frame the mock
sends is a barrier — the simulation advances past it only once the client's next setpoint has
arrived (or a bounded wall-clock wait has passed: a counted miss). Before the stream starts, and
after it stops, the clock runs in (scaled) real time.
"""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import selectors
import threading
import time
import traceback
from collections import Counter, deque
from dataclasses import dataclass
from pathlib import Path

from pymavlink.dialects.v20 import ardupilotmega as mavlink

from sitl_mock.autopilot import Autopilot
from sitl_mock.commands import FloatingPointTrap
from sitl_mock.faults import Fault, LinkImpairment
from sitl_mock.flavours import FLAVOURS
from sitl_mock.impairment import Channel
from sitl_mock.stack import Home
from sitl_mock.truth_log import TruthLog
from smc_offboard.config import load, scenario_path, sitl_scenario_path
from smc_offboard.control.atc_attitude import AtcAttitudeGains
from smc_offboard.controllers import ONBOARD_ALIASES, gains_path, with_gains
from smc_offboard.mavlink.links import AnyLink, open_link
from smc_offboard.mavlink.signing import Signing
from smc_offboard.mavlink.stream import StreamLink
from smc_offboard.mavlink.transport import LinkError, parse_url
from smc_offboard.sim.scenario import Scenario

LPN_ID = mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED
# What answers a lockstep frame: attitude or position setpoints.
SETPOINTS = frozenset({"SET_ATTITUDE_TARGET", "SET_POSITION_TARGET_LOCAL_NED"})
# The lockstep wait polls for the answer this long before it blocks, while answers come
# within half of it (a running mean): on a loaded machine the answer is late because the
# client waits for a CPU, and a spinning mock would take that CPU from it.
SPIN_S = 0.002


@dataclass(frozen=True)
class MockOptions:
    """How to start the mock (the `sitl-mock` flags)."""

    autopilot: str = "px4"
    config: Path | None = None
    gains: Path | None = None
    out: str = "udpout:127.0.0.1:14540"
    gcs: str | None = None
    # More links, of any kind (`tcpin:127.0.0.1:5760`, `pty`, `udpin:127.0.0.1:0` …): every link
    # carries the same streams and is answered on its own.
    serve: tuple[str, ...] = ()
    sysid: int = 1
    lockstep: bool = False
    speed: float = 1.0
    truth_log: Path | None = None
    # auto: the scenario's `onboard` (pid, atc) if it names a stack's loop, else sta
    onboard: str = "auto"
    seed: int | None = None
    home: Home = Home()
    estimator_ready_s: float = 2.0
    lockstep_wait_s: float = 0.25
    lockstep_max_misses: int = 3
    duration_s: float | None = None
    faults: tuple[Fault, ...] = ()
    fault_repeat_s: float = 0.0
    uplink: LinkImpairment = LinkImpairment()
    downlink: LinkImpairment = LinkImpairment()
    link_seed: int = 0
    signing_key: bytes | None = None
    signing_allow_unsigned: bool = False
    # None: as the flavour's SITL does (ArduPilot's traps a NaN and aborts)
    fpe_trap: bool | None = None


def resolve_onboard(onboard: str, scenario: Scenario) -> str:
    """The onboard loop `--onboard` names, `auto` resolved against the scenario."""
    if onboard != "auto":
        return onboard
    return scenario.onboard if scenario.onboard != "own" else "sta"


def load_scenario(options: MockOptions) -> Scenario:
    """The scenario the mock hosts: `--config` (a file or a bundled scenario's name) or the
    flavour's SITL scenario (PX4 SIH, ArduCopter SITL), its controller with the onboard
    attitude loop's gains read from `--gains` when given (a gains file of the controller
    `--onboard` names)."""
    path = scenario_path(options.config) if options.config else None
    scenario = load(Scenario, path or sitl_scenario_path(options.autopilot))
    if options.gains is None:
        return scenario
    onboard = resolve_onboard(options.onboard, scenario)
    if onboard == "atc":
        return dataclasses.replace(scenario, atc=load(AtcAttitudeGains, gains_path(options.gains)))
    return with_gains(scenario, ONBOARD_ALIASES.get(onboard, onboard), options.gains)


class MockServer:
    """Runs an `Autopilot` on its clock and links until stopped (or `duration_s` elapses)."""

    def __init__(self, options: MockOptions, scenario: Scenario | None = None) -> None:
        if options.autopilot not in FLAVOURS:
            raise ValueError(f"autopilot must be one of {', '.join(FLAVOURS)}")
        if not options.speed > 0.0:
            raise ValueError("speed must be > 0")
        self.options = options
        scenario = scenario or load_scenario(options)
        if options.seed is not None:
            scenario = dataclasses.replace(scenario, seed=options.seed)
        self.autopilot = Autopilot(
            FLAVOURS[options.autopilot],
            scenario,
            resolve_onboard(options.onboard, scenario),
            options.sysid,
            1,
            options.home,
            options.estimator_ready_s,
            options.faults,
            options.fault_repeat_s,
            options.fpe_trap,
        )
        self.trap: FloatingPointTrap | None = None
        urls = [options.out] + ([options.gcs] if options.gcs else []) + list(options.serve)
        self.links: list[AnyLink] = []
        try:
            for link_id, url in enumerate(urls):
                if parse_url(url)[0] == "tcp":
                    # An autopilot serves TCP; it does not dial out to its ground station.
                    raise LinkError(
                        f"{url!r}: the mock listens for TCP clients, as SITL's 5760 does: "
                        "tcpin:HOST:PORT (its links: udpout:, udpin:, tcpin:, pty[:PATH], "
                        "DEVICE[,BAUD])"
                    )
                self.links.append(open_link(url, options.sysid, 1, signing=self._signing(link_id)))
        except Exception:
            for link in self.links:
                link.close()
            raise
        self.truth = TruthLog(options.truth_log) if options.truth_log else None
        self.counters: Counter[str] = Counter()
        self._stop = threading.Event()
        self._selector = selectors.DefaultSelector()
        # What the selector watches per link: (descriptor, generation). A stream link's
        # descriptor changes as clients come and go (a listening socket, then the connection).
        self._watched: dict[int, tuple[int, int]] = {}
        for link in self.links:
            self._watch(link)
        # Links whose connection a failed write may close (checked after each step's sends).
        self._streams = [link for link in self.links if isinstance(link, StreamLink)]
        self._streaming = False
        self._lockstep_started = False
        self._misses_in_row = 0
        self._got_setpoint = False
        self._barrier_ms = -1
        # Running mean of how long the client takes to answer a frame (s).
        self._answer_s = 0.0
        self._recent_frames: deque[int] = deque(maxlen=64)
        # Impairments each way, seeded: the same flight loses and delays the same packets.
        # The client's heartbeats, sent on its own wall clock, draw from a channel of their
        # own, so the flight's draws depend only on the flight.
        self._impaired = options.uplink.active or options.downlink.active
        # Downlink items: (the link a reply goes to, or None for all; the message).
        self._down: Channel[tuple[AnyLink | None, mavlink.MAVLink_message]] = Channel(
            options.downlink, "", self.counters, "downlink"
        )
        self._up: Channel[tuple[AnyLink, mavlink.MAVLink_message]] = Channel(
            options.uplink, "", self.counters, "uplink"
        )
        self._up_heartbeats: Channel[tuple[AnyLink, mavlink.MAVLink_message]] = Channel(
            options.uplink, "", self.counters, "uplink"
        )
        # Setpoints draw apart from commands too: a retry more or less must not move which
        # setpoints are lost.
        self._up_setpoints: Channel[tuple[AnyLink, mavlink.MAVLink_message]] = Channel(
            options.uplink, "", self.counters, "uplink"
        )
        self._reseed_links()
        self.wait_s = 0.0
        self.run_s = 0.0
        self.frames = 0

    def _signing(self, link_id: int) -> Signing | None:
        """Each link signs with the key and keeps its own streams (MAVLink 2 signing)."""
        key = self.options.signing_key
        if key is None:
            return None
        return Signing(key, not self.options.signing_allow_unsigned, link_id)

    def stop(self) -> None:
        """Ask the loop to end (safe from signal handlers and other threads)."""
        self._stop.set()

    @property
    def stopped(self) -> bool:
        """True once stop() was called."""
        return self._stop.is_set()

    def run(self) -> None:
        """The main loop; returns when stopped. Sockets close and the truth log flushes."""
        ap = self.autopilot
        vehicle = ap.vehicle
        dt = vehicle.plant.dt_s
        speed = self.options.speed
        duration = self.options.duration_s
        clock = time.perf_counter
        started = clock()
        wall0, sim0 = started, ap.t_s
        # What exists now (pymavlink's dialect, numpy, the model; in a test run, everything the
        # process made before) lives as long as the mock: out of every collection. A full pass
        # over it took 40-90 ms alone and, under load, outlasted a client's 0.2 s wait for a frame.
        gc.freeze()
        try:
            while not self._stop.is_set():
                # While no frame can get out, nothing paces a lockstepped clock: it runs in real
                # time, so the blackout lasts as long for the client as for the vehicle.
                dark = bool(ap.faults) and (
                    ap.fault("link_blackout") or ap.fault("downlink_blackout")
                )
                lockstepped = self._streaming and not dark
                if not lockstepped and vehicle.onboard_due:
                    # (While lockstepped, input is read at each frame's barrier instead.)
                    self._poll(0.0)
                if lockstepped:
                    wall0, sim0 = clock(), ap.t_s
                else:
                    ahead = (ap.t_s - sim0) / speed - (clock() - wall0)
                    if ahead > 0.0:
                        waited = clock()
                        self._poll(ahead)
                        self.wait_s += clock() - waited
                        if self._streaming and not dark:
                            continue
                if self._impaired:
                    self._deliver_uplink()
                ap.step()
                if self.truth is not None and vehicle.onboard_due:
                    self.truth.record(ap)
                barrier = False
                out = ap.due()
                if dark:
                    self.counters["fault_dropped_out"] += len(out)
                    out = []
                if self._impaired:
                    now = ap.t_s
                    for msg in out:
                        self._down.submit((None, msg), now)
                    # One position frame per step at most: two frames bunched by jitter would
                    # reach the client together, and which it answers would be down to timing.
                    for target, msg in self._down.release(now, _is_frame):
                        barrier |= self._send(msg, target)
                elif out:
                    for link in self.links:
                        link.send_burst(out)
                    for msg in out:
                        barrier |= self._is_barrier(msg)
                if out and self._streams:
                    for link in self._streams:
                        self._watch(link)
                if barrier and self._streaming:
                    self.frames += 1
                    waited = clock()
                    self._await_setpoint()
                    wall0, sim0 = clock(), ap.t_s
                    self.wait_s += wall0 - waited
                if duration is not None and ap.t_s >= duration - 0.5 * dt:
                    break
        finally:
            gc.unfreeze()
            self.run_s = clock() - started
            self.close()

    def run_until_trap(self) -> None:
        """`run()`, a floating-point trap kept in `trap` instead of raised (the server is then
        as dead as the SITL it copies)."""
        try:
            self.run()
        except FloatingPointTrap as trap:
            self.trap = trap

    def frame_cost_us(self) -> float | None:
        """The mock's own time per lockstep frame (µs): running minus waiting, over frames.
        Counts all work done while not waiting, so it is an upper bound."""
        if not self.frames:
            return None
        return (self.run_s - self.wait_s) / self.frames * 1e6

    def _poll(self, timeout: float) -> None:
        """Handle whatever arrives within `timeout` seconds (0: only what is waiting)."""
        deadline = time.perf_counter() + timeout
        while True:
            events = self._selector.select(max(timeout, 0.0))
            for key, _ in events:
                self._receive(key.data)
            timeout = deadline - time.perf_counter()
            if timeout <= 0.0 or self._stop.is_set() or (self._streaming and events):
                return

    def _watch(self, link: AnyLink) -> None:
        """Keep the selector on the link's current descriptor."""
        now = (link.fileno(), link.generation)
        before = self._watched.get(id(link))
        if before == now:
            return
        if before is not None:
            # (A closed descriptor has left the selector's epoll already.)
            with contextlib.suppress(KeyError, ValueError, OSError):
                self._selector.unregister(before[0])
        self._selector.register(now[0], selectors.EVENT_READ, link)
        self._watched[id(link)] = now

    def _receive(self, link: AnyLink) -> None:
        ap = self.autopilot
        msgs = link.receive()
        self._watch(link)  # (a client may have come or gone)
        if ap.faults and (ap.fault("link_blackout") or ap.fault("uplink_blackout")):
            self.counters["fault_dropped_in"] += len(msgs)
            for msg in msgs:
                # Lost, but answered: the frame's wait ends (as with a lost packet).
                if msg.get_type() in SETPOINTS and msg.target_system == ap.sysid:
                    self._on_setpoint(msg.time_boot_ms)
            return
        for msg in msgs:
            if msg.get_srcSystem() == ap.sysid and msg.get_srcComponent() == ap.compid:
                self.counters["own_echo"] += 1
                continue
            # Any setpoint addressed to us answers the frame when it reaches us — even one that
            # is lost or delayed on the way in, or that the flight stack ignores (ArduCopter
            # outside GUIDED): lockstep pacing is the link's business.
            if msg.get_type() in SETPOINTS and msg.target_system == ap.sysid:
                self._on_setpoint(msg.time_boot_ms)
            if not self._impaired:
                self._handle(link, msg)
                continue
            kind = msg.get_type()
            channel = (
                self._up_setpoints
                if kind in SETPOINTS
                else self._up_heartbeats
                if kind == "HEARTBEAT"
                else self._up
            )
            channel.submit((link, msg), ap.t_s)
        if self._impaired:
            self._deliver_uplink()

    def _deliver_uplink(self) -> None:
        now = self.autopilot.t_s
        for channel in (self._up_heartbeats, self._up, self._up_setpoints):
            for link, msg in channel.release(now):
                self._handle(link, msg)

    def _send(self, msg: mavlink.MAVLink_message, target: AnyLink | None) -> bool:
        """Send to `target` (None: every link); True if `msg` is the next lockstep barrier."""
        if target is not None:
            target.send(msg)
            return False
        for link in self.links:
            link.send(msg)
        return self._is_barrier(msg)

    def _is_barrier(self, msg: mavlink.MAVLink_message) -> bool:
        """Whether `msg`, just sent to every link, is the next lockstep barrier."""
        # A frame newer than the last barrier is the next barrier; a duplicate or a reordered
        # older frame is not (an answer to it pairs with the old frame).
        if msg.get_msgId() == LPN_ID and msg.time_boot_ms > self._barrier_ms:
            self._barrier_ms = msg.time_boot_ms
            self._recent_frames.append(msg.time_boot_ms)
            return True
        return False

    def _handle(self, link: AnyLink, msg: mavlink.MAVLink_message) -> None:
        ap = self.autopilot
        try:
            replies = ap.handle(msg)
        except FloatingPointTrap:
            raise  # SITL dies of it: so does the mock
        except Exception:  # a message the stack cannot digest is counted, never fatal
            self.counters["handler_errors"] += 1
            if self.counters["handler_errors"] == 1:
                traceback.print_exc()
            return
        if ap.faults and (ap.fault("link_blackout") or ap.fault("downlink_blackout")):
            self.counters["fault_dropped_out"] += len(replies)
            return
        for reply in replies:
            if self._impaired:
                self._down.submit((link, reply), ap.t_s)
            else:
                link.send(reply)

    def _drop_in_flight(self) -> None:
        """Drop what is still in flight from before the lockstep: its timing came from the wall
        clock, and must not reach into the flight."""
        for channel in (self._down, self._up, self._up_heartbeats, self._up_setpoints):
            self.counters["lockstep_dropped_in_flight"] += channel.clear()

    def _reseed_links(self) -> None:
        seed = self.options.link_seed
        self._down.reseed(f"{seed}/down")
        self._up.reseed(f"{seed}/up")
        self._up_heartbeats.reseed(f"{seed}/heartbeats")
        self._up_setpoints.reseed(f"{seed}/setpoints")

    def _on_setpoint(self, stamp_ms: int) -> None:
        if not self.options.lockstep:
            return
        ap = self.autopilot
        self._misses_in_row = 0
        if not self._streaming:
            self._streaming = True
            self.counters["lockstep_engaged"] += 1
            if not self._lockstep_started and ap.vehicle.landed:
                # The flight's clocks (noise, disturbances, onboard phase, stream schedules)
                # start with the first lockstep frame, so a run is the same however long the
                # client took to connect and arm in real time.
                ap.restart_clocks()
                self._drop_in_flight()
                self._reseed_links()
            self._lockstep_started = True
        # A client that echoes the frame's time_boot_ms in its setpoint (as ours does) answers
        # a particular frame: one answering an older frame, still in flight, is applied but
        # does not release this frame's barrier, so frames and answers pair up exactly.
        if stamp_ms in self._recent_frames and stamp_ms != self._barrier_ms:
            self.counters["lockstep_late_answers"] += 1
            return
        self._got_setpoint = True

    def _await_setpoint(self) -> None:
        """Block until the client's next setpoint, or count a miss after a bounded wait."""
        self._got_setpoint = False
        now = time.perf_counter()
        deadline = now + self.options.lockstep_wait_s
        # Spin briefly before sleeping while the answer usually comes within a few hundred µs:
        # waking from a blocking wait costs about as much again.
        spin_until = now + SPIN_S if self._answer_s < 0.5 * SPIN_S else now
        while not self._got_setpoint and not self._stop.is_set():
            remaining = deadline - time.perf_counter()
            if remaining <= 0.0:
                self.counters["lockstep_misses"] += 1
                self._misses_in_row += 1
                if self._misses_in_row >= self.options.lockstep_max_misses:
                    self._streaming = False
                    self.counters["lockstep_released"] += 1
                return
            spinning = time.perf_counter() < spin_until
            for key, _ in self._selector.select(0.0 if spinning else remaining):
                self._receive(key.data)
        self._answer_s += 0.05 * (time.perf_counter() - now - self._answer_s)

    def all_counters(self) -> dict[str, int | float]:
        """Every counter: the flight stack's, the links' and the server's own."""
        counters: dict[str, int | float] = {
            **self.autopilot.counters,
            **self.link_counters(),
            **self.counters,
        }
        if self.frame_cost_us() is not None:
            counters["lockstep_frames"] = self.frames
            counters["frame_cost_us"] = round(self.frame_cost_us(), 1)
        return counters

    def link_counters(self) -> Counter[str]:
        """Counters of all links (sent, send errors, datagrams, bad frames), summed."""
        total: Counter[str] = Counter()
        for link in self.links:
            total.update(link.counters)
            total.update(link.decoder.counters)
        return total

    def close(self) -> None:
        """Close sockets and flush the truth log (idempotent)."""
        if self.truth is not None:
            self.truth.close()
        for link in self.links:
            watched = self._watched.pop(id(link), None)
            if watched is not None:
                with contextlib.suppress(KeyError, ValueError, OSError):
                    self._selector.unregister(watched[0])
            link.close()
        self._selector.close()


def _is_frame(item: tuple[AnyLink | None, mavlink.MAVLink_message]) -> bool:
    return item[1].get_msgId() == LPN_ID


def start_in_thread(
    options: MockOptions, scenario: Scenario | None = None
) -> tuple[MockServer, threading.Thread]:
    """Start a mock in a daemon thread (for tests and the demo); stop it with `server.stop()`
    then `thread.join()`."""
    server = MockServer(options, scenario)
    thread = threading.Thread(target=server.run_until_trap, name="sitl-mock", daemon=True)
    thread.start()
    return server, thread
