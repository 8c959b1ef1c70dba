"""`smc-offboard bench`: speed of the hot path on this machine (medians over repeats).

Also the PID baseline's law updates, the SMC-vs-PID tracking table, the lockstep flight over
UDP (real-time factor, the mock's cost per frame) and a real-time 100 Hz flight (latency,
missed periods) against the bundled mock.

µs per outer-law update (X, Y ERL → φ*, θ*), per inner-law update (Z + attitude STA + mixer),
per offboard-split update (X, Y, Z), per plant step, and the real-time factor of the in-process
paper scenario. The targets are issue figures, printed beside the measurements.
"""

from __future__ import annotations

import dataclasses
import json
import re
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from smc_offboard.config import bundled_configs_dir, default_scenario_path, load
from smc_offboard.control.cascade import OffboardController
from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.figures.runs import ENTRANTS, tracking_figures, tracking_run
from smc_offboard.figures.tables import render_tracking
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.offboard.demo import DemoFlightError, DemoResult, failure_text, run_demo
from smc_offboard.sim.plant import Plant, hover_state
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import build_cascade, simulate
from smc_offboard.site.pages import page_of, read_pages, replace_block, source_root
from smc_offboard.trajectory import TrajectoryParams

# The gains of the paper's world, which the flights fly.
PAPER_GAINS = "paper"

TARGETS = {
    "outer_law_us": ("≤", 30.0),
    "tuned_outer_law_us": ("≤", 30.0),
    "inner_law_us": ("≤", 30.0),
    "offboard_update_us": ("≤", 30.0),
    "plant_step_us": ("≤", 30.0),
    "paper_scenario_rtf": ("≥", 50.0),
    "pid_outer_law_us": ("≤", 30.0),
    "pid_inner_law_us": ("≤", 30.0),
}


def _per_call_us(fn: Callable[[int], None], n: int, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn(n)
        samples.append((time.perf_counter() - start) / n * 1e6)
    return statistics.median(samples)


def _outer_updates(cascade, state: VehicleState, ref: PositionReference) -> Callable[[int], None]:
    """`count` outer-loop updates (100 Hz clock)."""

    def run(count: int) -> None:
        update = cascade.update_outer
        for i in range(count):
            update(i * 0.01, state, ref)

    return run


def _inner_updates(cascade, state: VehicleState, ref: PositionReference) -> Callable[[int], None]:
    """`count` inner-loop updates (250 Hz clock)."""

    def run(count: int) -> None:
        update = cascade.update_inner
        for i in range(count):
            update(i * 0.004, state, ref, 0.004)

    return run


def measure(quick: bool = False, repeats: int = 5) -> dict[str, Any]:
    """The figures, each a median over `repeats`."""
    scenario = load(Scenario, default_scenario_path())
    vehicle = scenario.vehicle
    n = 2_000 if quick else 20_000
    # A state off the reference so every branch of the laws does real work.
    state = VehicleState(
        (0.1, -0.2, -1.9), (0.05, 0.02, -0.01), (0.01, -0.02, 0.3), (0.01, 0.02, -0.03)
    )
    ref = PositionReference((0.0, 0.0, -2.0), (0.1, 0.0, 0.0), (0.01, 0.0, 0.0), 0.2, 0.1, 0.0)

    smc = build_cascade(scenario, 0.01)
    tuned = build_cascade(
        load(Scenario, bundled_configs_dir() / "scenarios" / "paper_tuned.yaml"), 0.01
    )
    pid = build_cascade(dataclasses.replace(scenario, controller_type="pid"), 0.01)
    offboard = OffboardController(scenario.controller, vehicle)

    def offboard_update(count: int) -> None:
        update = offboard.update
        for _ in range(count):
            update(state, ref, 0.01)

    plant = Plant(scenario.plant.resolved(), scenario.rates.plant_dt_s, scenario.plant.thrust_scale)
    plant_state = hover_state(plant.vehicle, (0.0, 0.0, -2.0))
    forces = (9.9, 9.7, 9.8, 9.85)

    def plant_steps(count: int) -> None:
        step = plant.step
        s = plant_state
        for _ in range(count):
            s = step(s, forces, (0.1, 0.2, 0.3))

    outer, inner = _outer_updates(smc, state, ref), _inner_updates(smc, state, ref)
    pid_outer, pid_inner = _outer_updates(pid, state, ref), _inner_updates(pid, state, ref)

    figures: dict[str, Any] = {
        "pid_outer_law_us": _per_call_us(pid_outer, n, repeats),
        "pid_inner_law_us": _per_call_us(pid_inner, n, repeats),
        "outer_law_us": _per_call_us(outer, n, repeats),
        "tuned_outer_law_us": _per_call_us(_outer_updates(tuned, state, ref), n, repeats),
        "inner_law_us": _per_call_us(inner, n, repeats),
        "offboard_update_us": _per_call_us(offboard_update, n, repeats),
        "plant_step_us": _per_call_us(plant_steps, n, repeats),
    }
    duration = 10.0 if quick else None
    rtfs = []
    for _ in range(repeats):
        start = time.perf_counter()
        result = simulate(scenario, duration_s=duration)
        rtfs.append(result.sim_time_s / (time.perf_counter() - start))
    figures["paper_scenario_rtf"] = statistics.median(rtfs)
    figures["paper_scenario_sim_time_s"] = result.sim_time_s
    figures["repeats"] = repeats
    figures["quick"] = quick
    return figures


def measure_tracking(quick: bool = False) -> dict[str, Any]:
    """The five-controller tracking table of `figures` (SMC Table II and tuned, PID at PX4's
    defaults and tuned, SE(3) tuned), its in-process cases in this run (the packet-loss row is
    `figures`'); quick: the paper case only, 10 s."""
    if quick:
        rows = {f"paper/{name}": tracking_run("paper", name, 10.0) for name in ENTRANTS}
    else:
        rows = tracking_figures(lossy=False)
    return {"tracking": rows, "tracking_quick": quick}


def _mock_counter(log: str, name: str) -> float | None:
    match = re.search(rf"\b{name}=([0-9.]+)", log)
    return float(match.group(1)) if match else None


def _paper_flight(what: str, config, trajectory, **options) -> DemoResult:
    """A demo flight in the paper's world (its scenario, Table II), as the docs quote it;
    raises `DemoFlightError` naming `what` if it does not complete."""
    result = run_demo(
        config, trajectory, scenario=default_scenario_path(), gains=PAPER_GAINS, **options
    )
    if result.report.exit_code != 0:
        raise DemoFlightError(what, result)
    return result


def measure_flights(quick: bool = False, repeats: int = 3) -> dict[str, Any]:
    """The lockstep demo over UDP (real-time factor, the mock's per-frame cost, ground-truth
    error) and a real-time 100 Hz flight (telemetry → setpoint latency, missed periods)."""
    config, square = load_fly_config(None, None)
    if quick:  # a 10 s hover instead of the square
        config = dataclasses.replace(config, mission=TrajectoryParams(kind="hover", hover_s=10.0))
        square = config.mission.build()
    rtf, frame_cost, sim_s, truth = [], [], 0.0, None
    for _ in range(repeats):
        result = _paper_flight("the lockstep flight", config, square)
        report = result.report
        rtf.append(report.flight_sim_s / report.flight_wall_s)
        sim_s = report.flight_sim_s
        cost = _mock_counter(result.mock_log, "frame_cost_us")
        if cost is not None:
            frame_cost.append(cost)
        truth = result.truth["mean_position_error_m"]
    hover_s = 1.0 if quick else 50.0
    realtime = dataclasses.replace(config, mission=TrajectoryParams(kind="hover", hover_s=hover_s))
    report = _paper_flight(
        "the real-time flight", realtime, realtime.mission.build(), lockstep=False
    ).report
    return {
        "lockstep_flight_rtf": statistics.median(rtf),
        "lockstep_flight_rtf_runs": rtf,
        "lockstep_flight_sim_s": sim_s,
        "mock_frame_cost_us": statistics.median(frame_cost) if frame_cost else None,
        "lockstep_truth_mean_error_m": truth,
        "realtime_flight_s": report.flight_sim_s,
        "realtime_latency_p50_us": report.latency_p50_us,
        "realtime_latency_p99_us": report.latency_p99_us,
        "realtime_missed_periods": report.missed_periods,
        "realtime_late_setpoints": report.late_setpoints,
        "realtime_setpoints": report.setpoints_sent,
    }


def format_flights(figures: dict[str, Any]) -> str:
    """The flight benchmarks against their targets."""
    rtf = figures["lockstep_flight_rtf"]
    p99 = figures["realtime_latency_p99_us"]
    cost = figures["mock_frame_cost_us"]
    return "\n".join(
        [
            f"lockstep flight over UDP: {figures['lockstep_flight_sim_s']:.0f} s simulated at "
            f"{rtf:.1f}x real time (median of {len(figures['lockstep_flight_rtf_runs'])}; target "
            f"≥ 20x: {'yes' if rtf >= 20 else 'NO'}); mock {cost:.0f} µs per frame"
            if cost is not None
            else f"lockstep flight: {rtf:.1f}x real time",
            f"real-time 100 Hz flight, {figures['realtime_flight_s']:.0f} s: latency telemetry → "
            f"setpoint p50 {figures['realtime_latency_p50_us']:.0f} µs, p99 {p99:.0f} µs (target "
            f"≤ 2000 µs: {'yes' if p99 <= 2000 else 'NO'}); missed periods "
            f"{figures['realtime_missed_periods']}, late setpoints "
            f"{figures['realtime_late_setpoints']} of {figures['realtime_setpoints']}",
        ]
    )


def format_table(figures: dict[str, Any]) -> str:
    """The figures against their targets."""
    labels = {
        "outer_law_us": "outer law update (X, Y ERL)",
        "tuned_outer_law_us": "the same, tuned (integral surface, layer)",
        "inner_law_us": "inner law update (Z + att STA + mixer)",
        "offboard_update_us": "offboard update (X, Y ERL + Z STA)",
        "plant_step_us": "plant step (RK4, 2 ms)",
        "paper_scenario_rtf": "paper scenario real-time factor",
        "pid_outer_law_us": "PID baseline: position cascade update",
        "pid_inner_law_us": "PID baseline: attitude + rate + mixer",
    }
    lines = [f"{'measurement':<42}{'median':>10}  {'target':>8}  met", "-" * 68]
    for key, label in labels.items():
        op, target = TARGETS[key]
        value = figures[key]
        met = value <= target if op == "≤" else value >= target
        unit = "µs" if key.endswith("_us") else "x"
        lines.append(
            f"{label:<42}{value:>8.1f}{unit:>2}  {op}{target:>6.0f}{unit:<2} "
            f"{'yes' if met else 'NO'}"
        )
    lines.append(
        f"(median of {figures['repeats']} repeats; scenario "
        f"{figures['paper_scenario_sim_time_s']:.0f} s simulated)"
    )
    return "\n".join(lines)


def measure_rerun(quick: bool = False, repeats: int = 3) -> dict[str, Any]:
    """What Rerun logging costs: in-process (the paper scenario's batch, against the run), the
    lockstep flight (real-time factor with and without, same run), and the real-time 100 Hz
    loop (the recorder's own time per frame against the period, and the latency with it)."""
    from smc_offboard.viz import flight_log
    from smc_offboard.viz.log import log_simulation
    from smc_offboard.viz.recording import open_recording

    scenario = load(Scenario, default_scenario_path())
    config, square = load_fly_config(None, None)
    with tempfile.TemporaryDirectory(prefix="smc-bench-") as tmp:
        sim_overhead = []
        for k in range(repeats):
            start = time.perf_counter()
            result = simulate(scenario, duration_s=5.0 if quick else None)
            run_s = time.perf_counter() - start
            rec, _ = open_recording(f"save:{tmp}/sim{k}.rrd")
            start = time.perf_counter()
            log_simulation(rec, result.records, scenario.vehicle, scenario.trajectory.build())
            rec.flush()
            sim_overhead.append((time.perf_counter() - start) / run_s)
        spent = [0.0]

        class Timed(flight_log.FlightRecorder):
            def frame(self, *args) -> None:
                start = time.perf_counter()
                super().frame(*args)
                spent[0] += time.perf_counter() - start

            def step(self, *args) -> None:
                start = time.perf_counter()
                super().step(*args)
                spent[0] += time.perf_counter() - start

            def flush(self, *args) -> None:
                start = time.perf_counter()
                super().flush(*args)
                spent[0] += time.perf_counter() - start

        if quick:  # a short hover, and no real-time flight: the per-frame cost from lockstep
            config = dataclasses.replace(
                config, mission=TrajectoryParams(kind="hover", hover_s=2.0)
            )
            square = config.mission.build()
        ratios = []
        for k in range(repeats):
            plain = _paper_flight("the lockstep flight", config, square).report
            rec, _ = open_recording(f"save:{tmp}/demo{k}.rrd", link=True)
            spent[0] = 0.0
            logged = _paper_flight(
                "the logged lockstep flight", config, square, recorder=Timed(rec, config.vehicle)
            ).report
            ratios.append(
                (logged.flight_sim_s / logged.flight_wall_s)
                / (plain.flight_sim_s / plain.flight_wall_s)
            )
        report = logged
        if not quick:
            realtime = dataclasses.replace(
                config, mission=TrajectoryParams(kind="hover", hover_s=50.0)
            )
            rec, _ = open_recording(f"save:{tmp}/realtime.rrd", link=True)
            spent[0] = 0.0
            report = _paper_flight(
                "the logged real-time flight",
                realtime,
                realtime.mission.build(),
                lockstep=False,
                recorder=Timed(rec, config.vehicle),
            ).report
    per_frame_s = spent[0] / max(report.setpoints_sent, 1)
    realtime_figures = {
        "rerun_realtime_latency_p50_us": None if quick else report.latency_p50_us,
        "rerun_realtime_latency_p99_us": None if quick else report.latency_p99_us,
        "rerun_realtime_late_setpoints": None if quick else report.late_setpoints,
        "rerun_realtime_setpoints": None if quick else report.setpoints_sent,
    }
    return {
        "rerun_sim_overhead": statistics.median(sim_overhead),
        "rerun_lockstep_rtf_ratio": statistics.median(ratios),
        "rerun_realtime_recorder_us_per_frame": per_frame_s * 1e6,
        "rerun_realtime_period_fraction": per_frame_s * config.link.telemetry_hz,
        **realtime_figures,
    }


def format_rerun(figures: dict[str, Any]) -> str:
    """The logging overheads against the ≤ 10 % target."""
    sim = figures["rerun_sim_overhead"]
    frac = figures["rerun_realtime_period_fraction"]
    ratio = figures["rerun_lockstep_rtf_ratio"]
    per_frame = figures["rerun_realtime_recorder_us_per_frame"]
    latency = ""
    if figures["rerun_realtime_latency_p50_us"] is not None:
        latency = (
            f"; latency with it p50 {figures['rerun_realtime_latency_p50_us']:.0f} µs, p99 "
            f"{figures['rerun_realtime_latency_p99_us']:.0f} µs; late setpoints "
            f"{figures['rerun_realtime_late_setpoints']} of {figures['rerun_realtime_setpoints']}"
        )
    return "\n".join(
        [
            f"rerun logging, paper scenario in-process: +{sim * 100:.1f} % of the run "
            f"(target ≤ 10 %: {'yes' if sim <= 0.10 else 'NO'})",
            f"rerun logging, lockstep flight: real-time factor x{ratio:.2f} "
            "(same-run ratio, logged / not)",
            "rerun logging, 100 Hz loop"
            + (" (cost per frame from the lockstep flight): " if not latency else ": ")
            + f"{per_frame:.0f} µs per frame = {frac * 100:.2f} % "
            f"of the period (target ≤ 10 %: {'yes' if frac <= 0.10 else 'NO'})" + latency,
        ]
    )


def render_speed(figures: dict[str, Any]) -> str:
    """The speed table (docs/results/speed.md): this run's medians against their targets."""
    rows = [
        ("outer law update (X, Y ERL → φ*, θ*)", f"{figures['outer_law_us']:.1f} µs", "≤ 30 µs"),
        (
            "the same with the tuned gains (integral surface, boundary layer)",
            f"{figures['tuned_outer_law_us']:.1f} µs",
            "≤ 30 µs",
        ),
        (
            "inner law update (Z + attitude STA + mixer)",
            f"{figures['inner_law_us']:.1f} µs",
            "≤ 30 µs",
        ),
        (
            "offboard update (X, Y ERL + Z STA)",
            f"{figures['offboard_update_us']:.1f} µs",
            "≤ 30 µs",
        ),
        ("plant step (RK4, 2 ms)", f"{figures['plant_step_us']:.1f} µs", "≤ 30 µs"),
        (
            "paper scenario in-process (`simulate`), real-time factor",
            f"{figures['paper_scenario_rtf']:.0f}×",
            "≥ 50×",
        ),
        (
            "PID baseline: position cascade update / attitude + rate + mixer",
            f"{figures['pid_outer_law_us']:.1f} µs / {figures['pid_inner_law_us']:.1f} µs",
            "≤ 30 µs",
        ),
        (
            f"lockstep paper-square flight over UDP ({figures['lockstep_flight_sim_s']:.0f} s "
            "simulated), real-time factor",
            f"{figures['lockstep_flight_rtf']:.1f}× (runs "
            + ", ".join(f"{r:.1f}" for r in figures["lockstep_flight_rtf_runs"])
            + ")",
            "≥ 20×",
        ),
        (
            "the mock's own time per lockstep frame (10 ms simulated)",
            f"{figures['mock_frame_cost_us']:.0f} µs",
            "—",
        ),
        (
            f"real-time 100 Hz flight ({figures['realtime_flight_s']:.0f} s): telemetry → "
            "setpoint latency p50 / p99 (frame decoded → setpoint handed to the socket)",
            f"{figures['realtime_latency_p50_us']:.0f} µs / "
            f"{figures['realtime_latency_p99_us']:.0f} µs",
            "p99 ≤ 2 ms",
        ),
        (
            "real-time 100 Hz flight: missed periods / late (> 10 ms) setpoints",
            f"{figures['realtime_missed_periods']} / {figures['realtime_late_setpoints']} of "
            f"{figures['realtime_setpoints']}",
            "—",
        ),
        (
            "Rerun logging: paper scenario in-process / lockstep flight (real-time factor, "
            "logged ÷ not) / 100 Hz loop (recorder's time per frame)",
            f"+{figures['rerun_sim_overhead'] * 100:.1f} % / "
            f"×{figures['rerun_lockstep_rtf_ratio']:.2f} / "
            f"{figures['rerun_realtime_recorder_us_per_frame']:.0f} µs = "
            f"{figures['rerun_realtime_period_fraction'] * 100:.2f} % of the period",
            "≤ 10 %",
        ),
    ]
    lines = [
        f"| measurement (median of {figures['repeats']}) | this machine | target |",
        "|---|---|---|",
    ]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines)


def bench_path() -> Path:
    """The bench's figures behind the speed table: docs/bench.json."""
    return source_root() / "docs" / "bench.json"


def write_docs(root: Path, figures: dict[str, Any]) -> Path:
    """Keep the run's figures in docs/bench.json and rewrite the speed table in the page that
    holds its `<!-- bench:speed begin/end -->` markers; that page."""
    bench_path().write_text(json.dumps(figures, indent=1, sort_keys=True) + "\n", "utf-8")
    texts = read_pages(root)
    path = page_of(texts, "bench", "speed")
    path.write_text(replace_block(texts[path], "bench", "speed", render_speed(figures)), "utf-8")
    return path


def main(
    quick: bool = False,
    json_path: str | None = None,
    repeats: int = 5,
    docs: bool = False,
) -> int:
    """Measure, print the tables, optionally write JSON and (never with `quick`) the docs'
    speed table with docs/bench.json; exit code 0, or a failed flight's (what failed and the
    mock's log on stderr, nothing written)."""
    if quick and docs:
        raise ValueError("--quick never writes the docs: its figures are seconds-long samples")
    figures = measure(quick=quick, repeats=max(repeats, 1))
    out = sys.stderr if json_path == "-" else sys.stdout
    print(format_table(figures), file=out)
    figures.update(measure_tracking(quick=quick))
    print(render_tracking(figures["tracking"]), file=out)
    try:
        flight_figures = measure_flights(quick=quick, repeats=max(min(repeats, 5), 1))
        print(format_flights(flight_figures), file=out)
        figures.update(flight_figures)
        rerun_figures = measure_rerun(quick=quick, repeats=1 if quick else max(min(repeats, 3), 1))
    except DemoFlightError as exc:
        print(f"bench: {failure_text(exc.result, exc.what)}", file=sys.stderr)
        return exc.exit_code
    print(format_rerun(rerun_figures), file=out)
    figures.update(rerun_figures)
    if docs:
        print(f"bench: rewrote {write_docs(source_root(), figures)}", file=sys.stderr)
    if json_path == "-":
        print(json.dumps(figures, indent=2))
    elif json_path:
        Path(json_path).write_text(json.dumps(figures, indent=2) + "\n", encoding="utf-8")
    return 0
