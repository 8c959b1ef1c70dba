"""`smc-offboard bench`: speed of the hot path on this machine (medians over repeats).

µs per outer-law update (X, Y ERL → φ*, θ*), per inner-law update (Z + attitude STA + mixer),
per offboard-split update (X, Y, Z), per plant step, and the real-time factor of the in-process
paper scenario. The targets are issue figures, printed beside the measurements.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from smc_offboard.config import default_scenario_path, load
from smc_offboard.control.cascade import OffboardController, PaperCascade
from smc_offboard.control.state import PositionReference, VehicleState
from smc_offboard.sim.plant import Plant, hover_state
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import simulate

TARGETS = {
    "outer_law_us": ("≤", 30.0),
    "inner_law_us": ("≤", 30.0),
    "offboard_update_us": ("≤", 30.0),
    "plant_step_us": ("≤", 30.0),
    "paper_scenario_rtf": ("≥", 50.0),
}


def _per_call_us(fn: Callable[[int], None], n: int, repeats: int) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn(n)
        samples.append((time.perf_counter() - start) / n * 1e6)
    return statistics.median(samples)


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

    cascade = PaperCascade(scenario.controller, vehicle)

    def outer(count: int) -> None:
        update = cascade.update_outer
        for i in range(count):
            update(i * 0.01, state, ref)

    def inner(count: int) -> None:
        update = cascade.update_inner
        for i in range(count):
            update(i * 0.004, state, ref, 0.004)

    offboard = OffboardController(scenario.controller, vehicle)

    def offboard_update(count: int) -> None:
        update = offboard.update
        for _ in range(count):
            update(state, ref, 0.01)

    plant = Plant(scenario.plant.resolved(), scenario.rates.plant_dt_s)
    plant_state = hover_state(plant.vehicle, (0.0, 0.0, -2.0))
    forces = (9.9, 9.7, 9.8, 9.85)

    def plant_steps(count: int) -> None:
        step = plant.step
        s = plant_state
        for _ in range(count):
            s = step(s, forces, (0.1, 0.2, 0.3))

    figures: dict[str, Any] = {
        "outer_law_us": _per_call_us(outer, n, repeats),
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


def format_table(figures: dict[str, Any]) -> str:
    """The figures against their targets."""
    labels = {
        "outer_law_us": "outer law update (X, Y ERL)",
        "inner_law_us": "inner law update (Z + att STA + mixer)",
        "offboard_update_us": "offboard update (X, Y ERL + Z STA)",
        "plant_step_us": "plant step (RK4, 2 ms)",
        "paper_scenario_rtf": "paper scenario real-time factor",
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


def main(quick: bool = False, json_path: str | None = None, repeats: int = 5) -> int:
    """Measure, print the table, optionally write JSON; exit code 0."""
    figures = measure(quick=quick, repeats=max(repeats, 1))
    out = sys.stderr if json_path == "-" else sys.stdout
    print(format_table(figures), file=out)
    if json_path == "-":
        print(json.dumps(figures, indent=2))
    elif json_path:
        Path(json_path).write_text(json.dumps(figures, indent=2) + "\n", encoding="utf-8")
    return 0
