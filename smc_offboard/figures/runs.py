"""The runs behind the figure tables, one section each: the quick start's demo flights, the
paper's experiment, the five-controller tracking comparison, the tuned gains' ablation and the
mock against real SITL (the SITL tests' records beside the mock's flights), in-process or over
the mock in lockstep, all seeded and bit-for-bit repeatable. The campaign sections are in
`campaigns`."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from smc_offboard.campaign.spec import replace_key
from smc_offboard.config import bundled_configs_dir, default_scenario_path, load
from smc_offboard.controllers import with_gains
from smc_offboard.figures.store import sitl_path
from smc_offboard.offboard.config import FlyConfig, load_fly_config
from smc_offboard.offboard.demo import DemoFlightError, run_demo
from smc_offboard.sim.scenario import DisturbanceParams, NoiseParams, Scenario, SineTerm
from smc_offboard.sim.simulator import SimResult, simulate

METRICS = ("mean_position_error_m", "rms_position_error_m", "max_position_error_m")

PACKET_LOSS = 0.2


@dataclass(frozen=True)
class Entrant:
    """A controller with its gains file (configs/gains/), as the comparison tables name it."""

    controller_type: str
    gains: str
    label: str

    def gains_path(self) -> Path:
        """The gains file."""
        return bundled_configs_dir() / "gains" / self.gains


ENTRANTS = {
    "smc_paper": Entrant("smc", "paper.yaml", "SMC, Table II"),
    "smc_tuned": Entrant("smc", "tuned.yaml", "SMC tuned"),
    "pid_px4": Entrant("pid", "pid.yaml", "PID, PX4 defaults"),
    "pid_tuned": Entrant("pid", "pid_tuned.yaml", "PID tuned"),
    "se3_tuned": Entrant("se3", "se3_tuned.yaml", "SE(3) tuned"),
}


def entrant_scenario(base: Scenario, name: str) -> Scenario:
    """`base` flown by entrant `name`: its controller with its gains."""
    entrant = ENTRANTS[name]
    scenario = dataclasses.replace(base, controller_type=entrant.controller_type)
    return with_gains(scenario, entrant.controller_type, entrant.gains_path())


def entrant_flight(config: FlyConfig, name: str) -> tuple[FlyConfig, list[str], str]:
    """`fly`'s configuration, the mock's arguments and its onboard loop for entrant `name`:
    the entrant's gains on both sides of the link (the client's outer loop, the mock's inner)."""
    entrant = ENTRANTS[name]
    kind = entrant.controller_type
    config = with_gains(
        dataclasses.replace(config, controller_type=kind), kind, entrant.gains_path()
    )
    return config, ["--gains", str(entrant.gains_path())], kind


def _run_figures(result: SimResult) -> dict[str, Any]:
    m = result.metrics
    return {
        **{key: getattr(m, key) for key in METRICS},
        "chattering_p2p_n": m.chattering_p2p_n,
        "rms_yaw_error_rad": m.rms_yaw_error_rad,
        "exit_status": result.exit_status.value,
        "sim_time_s": result.sim_time_s,
        "seed": result.seed,
    }


def demo_figures(name: str | None = None, mock_args: Sequence[str] = ()) -> dict[str, Any]:
    """The lockstep demo's ground-truth figures in the paper's world (its scenario, the
    super-twisting inner loop): Table II (`demo --scenario paper --gains paper`), or entrant
    `name` on both sides of the link."""
    config, square = load_fly_config(None, None)
    config = with_gains(config, "smc", "paper")
    args, onboard = list(mock_args), "smc"
    if name is not None:
        config, gains_args, onboard = entrant_flight(config, name)
        args += gains_args
    result = run_demo(
        config, square, scenario=default_scenario_path(), mock_args=args, onboard=onboard
    )
    if result.report.exit_code != 0:
        raise DemoFlightError(f"demo flight ({name or 'defaults'})", result)
    truth = result.truth
    return {
        **{key: truth[key] for key in METRICS},
        "chattering_p2p_n": truth["chattering_p2p_n"],
        "exit_status": "completed",
        "sim_time_s": result.report.flight_sim_s,
        "seed": 1,
    }


# The quick start (README.md): `smc-offboard demo` as a user runs it, on each flavour.
QUICKSTART = {"px4": "smc-offboard demo", "ardupilot": "smc-offboard demo --autopilot ardupilot"}


def quickstart_figures() -> dict[str, Any]:
    """`demo` with every default: the flavour's SITL world on the mock, `fly`'s gains for that
    autopilot; the client's (telemetry) figures, the mock's ground truth and the share of the
    X, Y command from the reaching laws' switching terms."""
    out = {}
    for flavour in QUICKSTART:
        config, square = load_fly_config(None, None)
        result = run_demo(config, square, autopilot=flavour)
        report = result.report
        if report.exit_code != 0:
            raise DemoFlightError(f"demo on {flavour}", result)
        out[flavour] = {
            "gains": Path(report.gains).name,
            "mean_position_error_m": report.mean_position_error_m,
            "max_position_error_m": report.max_position_error_m,
            "switching_share": report.switching_share,
            "switching_outside_layer": report.switching_outside_layer,
            "truth": {key: result.truth[key] for key in (*METRICS, "chattering_p2p_n")},
        }
    return out


# The paper's experiment (docs/results/paper.md).
PAPER_COLUMNS = {
    "paper_split": "scenarios/paper.yaml",
    "offboard_split": "scenarios/paper_offboard.yaml",
}


def paper_figures() -> dict[str, Any]:
    """SPEC §7 with Table II: in-process in both splits, and the lockstep demo over UDP."""
    out = {
        column: _run_figures(simulate(load(Scenario, bundled_configs_dir() / path)))
        for column, path in PAPER_COLUMNS.items()
    }
    out["demo"] = demo_figures()
    out["demo_tuned"] = demo_figures("smc_tuned")
    return out


# The tracking comparison (docs/results/comparisons.md).
TRACKING_CASES = ("nominal", "paper", "heavy", "side_force")

TRACKING_LABELS = {
    "nominal": "nominal (no noise, no disturbance)",
    "paper": "paper disturbances (SPEC §7)",
    "heavy": "paper + plant mass +20 %, inertia +30 %",
    "side_force": "paper + constant 4 N north",
    "packet_loss": "paper + 20 % packet loss each way: over the mock (lockstep), from the ground",
}


def tracking_scenario(base: Scenario, case: str, name: str) -> Scenario:
    """The paper scenario under one of the comparison's cases, flown by entrant `name`."""
    scenario = entrant_scenario(base, name)
    if case == "nominal":
        return dataclasses.replace(
            scenario, disturbances=DisturbanceParams(noise=NoiseParams(0.0, 0.0, 0.0, 0.0))
        )
    if case == "heavy":
        plant = dataclasses.replace(base.plant, mass_scale=1.2, inertia_scale=1.3)
        return dataclasses.replace(scenario, plant=plant)
    if case == "side_force":
        push = SineTerm(axis="x", offset=4.0)
        disturbances = dataclasses.replace(
            base.disturbances, force_n=(*base.disturbances.force_n, push)
        )
        return dataclasses.replace(scenario, disturbances=disturbances)
    return scenario


def tracking_run(case: str, name: str, duration_s: float | None = None) -> dict[str, Any]:
    """One cell of the tracking table."""
    if case == "packet_loss":
        return demo_figures(name, ["--loss", str(PACKET_LOSS)])
    base = load(Scenario, default_scenario_path())
    return _run_figures(simulate(tracking_scenario(base, case, name), duration_s=duration_s))


def tracking_figures(duration_s: float | None = None, lossy: bool = True) -> dict[str, Any]:
    """Every case × every entrant (`lossy`: with the lockstep flights under packet loss)."""
    cases = (*TRACKING_CASES, "packet_loss") if lossy else TRACKING_CASES
    return {
        f"{case}/{name}": tracking_run(case, name, duration_s)
        for case in cases
        for name in ENTRANTS
    }


# The tuned gains' ablation (docs/results/tuning.md).
ABLATIONS = {
    "as_tuned": ("as tuned", ()),
    "no_integral_surface": (
        "without the integral surface (X, Y `ki: 0`)",
        (("controller.gains.x.ki", 0.0), ("controller.gains.y.ki", 0.0)),
    ),
    "leak": (
        "with the paper's leak in Z, φ, θ, ψ",
        tuple(
            (f"controller.gains.{c}.integral_form", "leak") for c in ("z", "roll", "pitch", "yaw")
        ),
    ),
    "no_boundary_layer": (
        "without the boundary layer",
        (("controller.gains.x.boundary_layer", 0.0), ("controller.gains.y.boundary_layer", 0.0)),
    ),
}

ABLATION_CASES = {
    "nominal": (
        ("disturbances.noise", NoiseParams(0.0, 0.0, 0.0, 0.0)),
        ("disturbances.force_n", ()),
    ),
    "paper": (),
    "heavy": (("plant.mass_scale", 1.2), ("plant.inertia_scale", 1.3)),
    "wind": (("disturbances.wind_n", 4.0),),
}


def ablation_run(variant: str, case: str) -> dict[str, Any]:
    """The tuned SMC (configs/scenarios/paper_tuned.yaml) with one option removed, in a case."""
    scenario = load(Scenario, bundled_configs_dir() / "scenarios" / "paper_tuned.yaml")
    for key, value in (*ABLATIONS[variant][1], *ABLATION_CASES[case]):
        scenario = replace_key(scenario, key, value)
    return _run_figures(simulate(scenario))


def ablation_figures() -> dict[str, Any]:
    """Every option × every case."""
    return {f"{v}/{c}": ablation_run(v, c) for v in ABLATIONS for c in ABLATION_CASES}


# The mock against the real SITLs (docs/results/mock-vs-sitl.md).
CALIBRATION_FLAVOURS = {
    # flavour → (label, SITL scenario, onboard loop, the SITL tests' record prefix)
    "px4": ("PX4 SIH", "px4_sih.yaml", "pid", "px4 udp"),
    "ardupilot": ("ArduCopter", "arducopter_sitl.yaml", "atc", "arducopter udp"),
}

CALIBRATION_CASES = {
    # case → (label, fly/demo arguments, the SITL tests' case name)
    "default": (
        "SMC, `fly`'s default (gains tuned over this autopilot's loop)",
        (),
        "default gains",
    ),
    "paper": ("SMC, Table II", ("--gains", "paper"), "paper gains"),
    "tuned": ("SMC tuned on the paper model", ("--gains", "tuned"), "tuned gains"),
    "pid": ("PID outer loop (PX4 defaults)", ("--controller", "pid"), "pid"),
    "autopilot": (
        "the autopilot's own position controller (on the mock: PX4's mc_pos_control at its "
        "defaults; for ArduCopter the SMC, not AC_PosControl)",
        ("--controller", "autopilot"),
        "autopilot",
    ),
}

CALIBRATION_BAND = 0.3


# The mock's side is the median of its flights at these noise seeds (the SITL side, of the
# SITL tests' flights: real time, never the same twice).
CALIBRATION_SEEDS = (1, 2, 3)


def calibration_command(flavour: str, case: str) -> str:
    """The `smc-offboard demo` command of one mock flight of the calibration table."""
    args = ["smc-offboard demo"]
    if flavour != "px4":
        args += ["--autopilot", flavour]
    return " ".join([*args, *CALIBRATION_CASES[case][1]])


def calibration_run(flavour: str, case: str, seed: int = 1) -> dict[str, Any]:
    """One mock flight of the calibration table: the SITL scenario at noise seed `seed`, the
    stack's onboard loop, `fly`'s client with the case's gains, in lockstep; the client's
    (telemetry-side) figures."""
    _, scenario, onboard, _ = CALIBRATION_FLAVOURS[flavour]
    config, square = load_fly_config(None, None)
    extra = CALIBRATION_CASES[case][1]
    if extra[:1] == ("--gains",):
        config = with_gains(config, "smc", extra[1])
    elif extra[:1] == ("--controller",):
        config = dataclasses.replace(config, controller_type=extra[1])
    result = run_demo(
        config,
        square,
        autopilot=flavour,
        scenario=bundled_configs_dir() / "scenarios" / scenario,
        seed=seed,
        onboard=onboard,
    )
    report = result.report
    if report.exit_code != 0:
        raise DemoFlightError(f"calibration flight {flavour}/{case}", result)
    return {
        "mean_position_error_m": report.mean_position_error_m,
        "max_position_error_m": report.max_position_error_m,
        "truth_mean_position_error_m": result.truth["mean_position_error_m"],
    }


def calibration_figures() -> dict[str, Any]:
    """Every flavour × case on the mock, beside the median of the SITL tests' flights of the
    same case (real SITL runs in real time and varies from flight to flight)."""
    records = json.loads(sitl_path().read_text())
    out: dict[str, Any] = {}
    for flavour, (_, _, _, prefix) in CALIBRATION_FLAVOURS.items():
        for case, (_, _, sitl_case) in CALIBRATION_CASES.items():
            flights = [
                r
                for r in records
                if r["case"] == f"{prefix}, {sitl_case}" and r["status"] == "completed"
            ]
            if not flights:
                raise RuntimeError(f"{sitl_path()}: no completed flight '{prefix}, {sitl_case}'")
            means = [r["mean_position_error_m"] for r in flights]
            maxes = [r["max_position_error_m"] for r in flights]
            runs = [calibration_run(flavour, case, seed) for seed in CALIBRATION_SEEDS]
            mock_means = [r["mean_position_error_m"] for r in runs]
            out[f"{flavour}/{case}"] = {
                "mock": {
                    "mean_position_error_m": float(np.median(mock_means)),
                    "max_position_error_m": float(
                        np.median([r["max_position_error_m"] for r in runs])
                    ),
                    "mean_range_m": [min(mock_means), max(mock_means)],
                    "runs": {str(seed): r for seed, r in zip(CALIBRATION_SEEDS, runs)},
                },
                "sitl": {
                    "mean_position_error_m": float(np.median(means)),
                    "max_position_error_m": float(np.median(maxes)),
                    "mean_range_m": [min(means), max(means)],
                    "flights": len(flights),
                },
            }
    return out


# Real SITL as the SITL tests flew it (docs/results/mock-vs-sitl.md).
SITL_LABELS = {
    "px4": "PX4 SIH",
    "arducopter": "ArduCopter",
}

SITL_OUTER = {
    "default gains": "SMC, `fly`'s default: gains tuned over this autopilot's loop",
    "paper gains": "SMC, Table II gains",
    "tuned gains": "SMC, gains tuned on the paper model",
    "pid": "PX4-style PID outer loop",
    "autopilot": "the autopilot's own position controller",
}


def sitl_figures() -> dict[str, Any]:
    """The SITL tests' flights (docs/sitl.json), each case's medians over its flights."""
    records = json.loads(sitl_path().read_text())
    cases: dict[str, list[dict]] = {}
    for r in records:
        if r["status"] == "completed":
            cases.setdefault(r["case"], []).append(r)
    out = {}
    for case, flights in cases.items():
        med = {
            key: float(np.median([f[key] for f in flights]))
            for key in (
                "mean_position_error_m",
                "max_position_error_m",
                "latency_p50_us",
                "latency_p99_us",
            )
        }
        out[case] = {
            **med,
            "flights": len(flights),
            "hover_thrust": flights[-1]["hover_thrust"],
            "hover_thrust_source": flights[-1]["hover_thrust_source"],
            "command": flights[-1]["command"],
        }
    return out
