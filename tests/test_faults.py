"""Faults and bad data: the mock injects them (seeded, reproducible), and the client keeps flying
or fails safe. Flights are lockstepped against the mock."""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections import Counter
from pathlib import Path

import pytest
from flight_helpers import CONFIG, PAPER, SHORT, SQUARE

from sitl_mock.autopilot import Autopilot
from sitl_mock.cli import main as mock_main
from sitl_mock.faults import Fault, FaultPlan, LinkImpairment, parse_fault, parse_impairment
from sitl_mock.flavours import PX4
from sitl_mock.impairment import REORDER_HOLD_S, Channel
from sitl_mock.vehicle import SimVehicle
from smc_offboard.config import ConfigError, bundled_configs_dir, load
from smc_offboard.control.state import AttitudeReference
from smc_offboard.frames import quat_to_euler
from smc_offboard.offboard.demo import run_demo
from smc_offboard.offboard.report import ExitCode
from smc_offboard.sim.plant import hover_state
from smc_offboard.sim.scenario import Scenario

FAULTS_DIR = bundled_configs_dir() / "faults"

# --- one direction of an impaired link --------------------------------------------------------


def _run_channel(
    impairment: LinkImpairment, seed: str = "s", n: int = 10_000, period: float = 0.01
):
    counters: Counter[str] = Counter()
    channel: Channel[int] = Channel(impairment, seed, counters, "down")
    arrivals: list[tuple[float, int]] = []
    for k in range(n):
        channel.submit(k, k * period)
        arrivals += [(k * period, item) for item in channel.release(k * period)]
    arrivals += [(math.inf, item) for item in channel.release(math.inf)]
    return arrivals, counters


def test_loss_is_seeded_and_close_to_its_probability() -> None:
    arrivals, counters = _run_channel(LinkImpairment(loss=0.2))
    assert counters["down_lost"] == 10_000 - len(arrivals)
    assert 0.18 < counters["down_lost"] / 10_000 < 0.22
    again, _ = _run_channel(LinkImpairment(loss=0.2))
    other, _ = _run_channel(LinkImpairment(loss=0.2), seed="t")
    assert again == arrivals and other != arrivals


def test_latency_and_jitter_delay_within_bounds_and_keep_the_order() -> None:
    period = 0.004
    arrivals, _ = _run_channel(LinkImpairment(latency_ms=20.0, jitter_ms=10.0), period=period)
    items = [item for _, item in arrivals]
    assert items == sorted(items) == list(range(10_000))
    delays = [t - item * period for t, item in arrivals if math.isfinite(t)]
    # Released at the first step at or after the due time: up to one period late.
    assert min(delays) >= 0.010 - 1e-9
    assert max(delays) <= 0.030 + period + 1e-9
    assert 0.018 < sum(delays) / len(delays) < 0.026


def test_duplication_and_reordering() -> None:
    arrivals, counters = _run_channel(LinkImpairment(duplicate=0.1, reorder=0.1))
    items = [item for _, item in arrivals]
    assert len(items) == 10_000 + counters["down_duplicated"]
    assert 800 < counters["down_duplicated"] < 1200
    assert 800 < counters["down_reordered"] < 1300
    late = sum(1 for a, b in itertools.pairwise(items) if b < a)
    assert late > 500  # held-back packets arrive after later ones
    held = max(t - item * 0.01 for t, item in arrivals if math.isfinite(t))
    assert held <= REORDER_HOLD_S + 0.01 + 1e-9


def test_impairment_specs_and_their_errors() -> None:
    assert parse_impairment("loss=0.2,latency_ms=20,jitter_ms=10") == LinkImpairment(
        loss=0.2, latency_ms=20.0, jitter_ms=10.0
    )
    for bad, message in [
        ("loss=1.5", "loss=1.5 is outside"),
        ("latency=3", "KEY one of"),
        ("loss=x", "not a number"),
        ("latency_ms=5,jitter_ms=10", "jitter_ms must not exceed"),
    ]:
        with pytest.raises(ValueError, match=message):
            parse_impairment(bad)


def test_fault_specs_with_values() -> None:
    assert parse_fault("gust:10:2:3,-1,0") == Fault("gust", 10.0, 2.0, (3.0, -1.0, 0.0))
    assert parse_fault("rotor_loss:5").value == (1.0, 0.3)
    assert parse_fault("spike_position:1:0.01:25").value == (25.0,)
    for bad, message in [
        ("gust:1:2:3", "expected 3 values"),
        ("rotor_loss:0:1:5,0.5", "ROTOR"),
        ("wind:1", "unknown fault"),
        ("gust:a", "expected numbers"),
    ]:
        with pytest.raises(ValueError, match=message):
            parse_fault(bad)


def test_fault_plan_yaml_errors_name_the_file_and_key(tmp_path: Path) -> None:
    plan = load(FaultPlan, FAULTS_DIR / "lossy_link.yaml")
    assert plan.uplink == plan.downlink == LinkImpairment(0.2, 20.0, 10.0)
    soak = load(FaultPlan, FAULTS_DIR / "soak.yaml")
    assert {f.kind for f in soak.faults} >= {"spike_position", "gust", "rotor_loss"}
    for text, key in [
        ("downlink: {loss: 2}\n", "downlink.loss"),
        ("faults: [{kind: gust, value: [1]}]\n", "faults[0]"),
        ("faults: [{kind: hail}]\n", "faults[0].kind"),
        ("uplink: {lag_ms: 3}\n", "uplink.lag_ms"),
    ]:
        path = tmp_path / "bad.yaml"
        path.write_text(text)
        with pytest.raises(ConfigError) as err:
            load(FaultPlan, path)
        assert str(path) in str(err.value) and key in str(err.value)


def test_mock_cli_refuses_bad_faults_before_starting(tmp_path: Path, capsys) -> None:
    bad = tmp_path / "faults.yaml"
    bad.write_text("uplink: {loss: -1}\n")
    assert mock_main(["--faults", str(bad), "--out", "udpout:127.0.0.1:9"]) == 2
    assert "uplink.loss" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        mock_main(["--link", "loss=x"])
    assert exit_.value.code == 2


# --- airframe faults ----------------------------------------------------------------------------


def _airborne_vehicle() -> SimVehicle:
    vehicle = SimVehicle(Scenario())
    vehicle.state = hover_state(vehicle.plant.vehicle, (0.0, 0.0, -10.0))
    vehicle.landed = False
    return vehicle


def test_gust_pushes_with_its_force() -> None:
    calm, gusty = _airborne_vehicle(), _airborne_vehicle()
    gusty.gust_ned = (3.0, -2.0, 0.0)
    for vehicle in (calm, gusty):
        for _ in range(250):  # 0.5 s, rotors off: free fall, plus the gust
            vehicle.step(None, 0.0)
    t, mass = 0.5, calm.plant.vehicle.mass_kg
    dx = gusty.state.pos_ned[0] - calm.state.pos_ned[0]
    dy = gusty.state.pos_ned[1] - calm.state.pos_ned[1]
    assert dx == pytest.approx(0.5 * 3.0 / mass * t * t, rel=1e-6)
    assert dy == pytest.approx(0.5 * -2.0 / mass * t * t, rel=1e-6)


class _Recording:
    """A plant that records the rotor commands it is stepped with."""

    def __init__(self, plant) -> None:
        self._plant, self.sent = plant, []

    def __getattr__(self, name: str):
        return getattr(self._plant, name)

    def step(self, state, forces, *rest):
        self.sent.append(forces)
        return self._plant.step(state, forces, *rest)


def test_rotor_loss_scales_that_rotor_only() -> None:
    vehicle = _airborne_vehicle()
    vehicle.plant = plant = _Recording(vehicle.plant)
    vehicle.rotor_gain = (1.0, 0.6, 1.0, 1.0)
    vehicle.step(AttitudeReference((0.0, 0.0, 0.0)), -plant.vehicle.weight_n)
    f = vehicle.forces_cmd
    assert min(f) > 0.0
    assert plant.sent[0] == pytest.approx((f[0], 0.6 * f[1], f[2], f[3]), rel=1e-12)


def test_autopilot_applies_airframe_faults_on_the_flight_clock() -> None:
    faults = (Fault("gust", 1.0, 0.5, (1.0, 2.0, 3.0)), Fault("rotor_loss", 1.2, 0.1, (3.0, 0.25)))
    ap = Autopilot(PX4, Scenario(), faults=faults)
    seen = {}
    while ap.t_s < 2.0:
        ap.step()
        seen[round(ap.t_s, 3)] = (ap.vehicle.gust_ned, ap.vehicle.rotor_gain)
    assert seen[0.9] == (None, None)
    assert seen[1.1] == ((1.0, 2.0, 3.0), None)
    assert seen[1.25] == ((1.0, 2.0, 3.0), (1.0, 1.0, 0.75, 1.0))
    assert seen[1.6] == (None, None)


# --- telemetry glitches ---------------------------------------------------------------------------


def _record_tilts(line: str, server, tilts: list[float]) -> None:
    """At the start of the mission, tap the autopilot's input: every setpoint's tilt."""
    if not line.startswith("flying"):
        return
    handle = server.autopilot.handle

    def recording(msg):
        if msg.get_type() == "SET_ATTITUDE_TARGET":
            roll, pitch, _ = quat_to_euler(tuple(msg.q))
            tilts.append(math.hypot(roll, pitch))
        return handle(msg)

    server.autopilot.handle = recording


def test_a_position_spike_is_gated_held_and_the_flight_goes_on(flying) -> None:
    tilts: list[float] = []
    report, ap = flying(
        # A window one frame period long, between frame times: exactly one frame (at 4.01 s).
        faults=[Fault("spike_position", 4.005, 0.01, (10.0,))],
        on_progress=lambda line, server: _record_tilts(line, server, tilts),
    )
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert ap.counters["fault_spike_position"] == 1
    assert report.glitch_frames == 1 and report.held_setpoints >= 1
    # A 10 m jump turned into a setpoint would command the tilt limit; the hover never tilts.
    assert len(tilts) > 300 and max(tilts) < 0.05


def test_persistent_spikes_stop_the_flight(flying) -> None:
    report, ap = flying(faults=[Fault("spike_position", 4.0)])
    assert report.status == "invalid_telemetry" and report.exit_code == ExitCode.SAFETY_STOP
    assert report.glitch_frames == SHORT.link.invalid_limit
    assert ap.mode.name == "LOITER" and ap.armed


def test_frozen_telemetry_is_detected_and_stops(flying) -> None:
    report, ap = flying(faults=[Fault("frozen_position", 4.0)])
    assert report.status == "invalid_telemetry" and report.exit_code == ExitCode.SAFETY_STOP
    assert report.frozen_frames == SHORT.link.invalid_limit
    assert ap.counters["fault_frozen_position"] >= SHORT.link.invalid_limit
    assert ap.mode.name == "LOITER"


# --- the link -----------------------------------------------------------------------------------


def test_paper_square_with_20_percent_loss_and_20_ms_latency_each_way(px4_demo) -> None:
    # 20 ms ± 10 ms each way: the client predicts across the 40 ms round trip.
    config = dataclasses.replace(CONFIG, link=dataclasses.replace(CONFIG.link, latency_s=0.04))
    lossy = run_demo(
        config,
        SQUARE,
        scenario=PAPER,
        mock_args=["--faults", str(FAULTS_DIR / "lossy_link.yaml")],
    )
    assert lossy.report.exit_code == ExitCode.COMPLETED, lossy.report.reason
    log = lossy.mock_log
    assert "uplink_lost=" in log and "downlink_lost=" in log and "lockstep_misses" not in log
    assert lossy.truth["mean_position_error_m"] <= 2 * px4_demo.truth["mean_position_error_m"]


def test_duplicated_and_reordered_packets_are_harmless(flying) -> None:
    messy = LinkImpairment(duplicate=0.1, reorder=0.1)
    report, _ = flying(mock={"uplink": messy, "downlink": messy, "link_seed": 3})
    counters = flying.server.counters
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert counters["downlink_duplicated"] > 50 and counters["uplink_reordered"] > 50
    # Duplicated and overtaken frames are dropped, never answered as new; lockstep still
    # pairs every frame with its answer.
    assert report.counters["duplicate_frames"] > 20
    assert report.counters["late_position_frames"] > 20
    assert report.glitch_frames == 0 and report.invalid_frames == 0
    assert flying.misses_in_flight == 0


@pytest.mark.parametrize(
    "kind, status, failsafe",
    [
        ("link_blackout", "stale_telemetry", 1),
        ("uplink_blackout", "takeover", 1),
        ("downlink_blackout", "stale_telemetry", 0),
    ],
)
def test_two_second_blackout_both_sides_fail_safe(flying, kind, status, failsafe) -> None:
    report, ap = flying(faults=[Fault(kind, 4.0, 2.0)])
    assert report.status == status and report.exit_code == ExitCode.SAFETY_STOP, report.reason
    # Without setpoints the autopilot takes its offboard-loss action in COM_OF_LOSS_T (only the
    # client's own HOLD, sent up a working uplink, gets there first) …
    assert ap.counters["failsafe_offboard_loss"] == failsafe
    entered = [t for t, e in ap.events if e.startswith("mode LOITER")]
    start = ap._clock_origin_s + 4.0
    assert start < entered[0] <= start + ap.param("COM_OF_LOSS_T") + 0.05
    # … and the client, once the link was back, never asked for OFFBOARD again.
    modes = [e for _, e in ap.events if e.startswith("mode ")]
    assert modes.count("mode OFFBOARD (commanded)") == 1
    assert ap.mode.name == "LOITER" and ap.armed


def test_bad_frames_during_the_autopilots_landing_do_not_interrupt_it(flying) -> None:
    # As LAND is requested, the position turns NaN for 0.5 s, far past the invalid limit. The
    # autopilot is landing on its own: the client must not switch it away.
    landing_at = []

    def on_progress(line: str, server) -> None:
        ap = server.autopilot
        if line.endswith("requested") and "LAND" in line:
            landing_at.append(ap.t_s)
            ap.faults = (Fault("nan_position", ap.flight_t_s, 0.5),)

    report, ap = flying(on_progress=on_progress)
    assert landing_at and ap.counters["fault_nan_position"] > SHORT.link.invalid_limit
    assert report.exit_code == ExitCode.COMPLETED, report.reason
    assert report.invalid_frames > SHORT.link.invalid_limit
    assert not ap.armed and ap.vehicle.landed
    assert not any(e.startswith("mode LOITER") for t, e in ap.events if t > landing_at[0])
