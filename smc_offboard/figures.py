"""`smc-offboard figures`: every deterministic figure the README's tables quote, in one file.

Flies the runs behind the README's measurement tables — the paper's experiment, the
five-controller tracking comparison, the tuned gains' ablation, the held-out validation and the
robustness campaign — in-process or over the mock in lockstep, all seeded, so each figure is
bit-for-bit repeatable. They go to `docs/figures.json`; the README's tables are rendered from
that file between `<!-- figures:NAME begin/end -->` markers. Tests fly samples of the same runs
against the file and check the README against it. Speed is the bench's (`bench.py`), not here.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from smc_offboard.campaign.engine import Task, run_campaign, run_task
from smc_offboard.campaign.report import distribution
from smc_offboard.campaign.spec import Campaign, load_campaign, replace_key
from smc_offboard.config import bundled_configs_dir, default_scenario_path, load
from smc_offboard.controllers import with_gains
from smc_offboard.offboard.config import FlyConfig, load_fly_config
from smc_offboard.offboard.demo import run_demo
from smc_offboard.sim.scenario import DisturbanceParams, NoiseParams, Scenario, SineTerm
from smc_offboard.sim.simulator import SimResult, simulate

METRICS = ("mean_position_error_m", "rms_position_error_m", "max_position_error_m")
MEMBER_METRICS = ("mean_position_error_m", "max_position_error_m", "chattering_p2p_n")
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
        raise RuntimeError(f"demo flight ({name or 'defaults'}) failed: {result.report.reason}")
    truth = result.truth
    return {
        **{key: truth[key] for key in METRICS},
        "chattering_p2p_n": truth["chattering_p2p_n"],
        "exit_status": "completed",
        "sim_time_s": result.report.flight_sim_s,
        "seed": 1,
    }


# The quick start (README, top): `smc-offboard demo` as a user runs it, on each flavour.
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
            raise RuntimeError(f"demo on {flavour} failed: {report.reason}")
        out[flavour] = {
            "gains": Path(report.gains).name,
            "mean_position_error_m": report.mean_position_error_m,
            "max_position_error_m": report.max_position_error_m,
            "switching_share": report.switching_share,
            "switching_outside_layer": report.switching_outside_layer,
            "truth": {key: result.truth[key] for key in (*METRICS, "chattering_p2p_n")},
        }
    return out


def render_quickstart(figures: dict[str, Any]) -> str:
    """The quick start's table: what `demo` prints, on each flavour."""
    lines = [
        "| command | mock hosts | `fly`'s gains | telemetry mean / max (m) | ground truth mean / "
        "max (m) | chattering | switching terms' share of the X, Y feedback (RMS) |",
        "|---|---|---|---|---|---|---|",
    ]
    worlds = {
        "px4": "PX4 SIH: 1 kg, PX4's attitude loop, EKF2's drift",
        "ardupilot": "ArduCopter SITL: 3 kg, AC_AttitudeControl, EKF3's settling error",
    }
    for flavour, command in QUICKSTART.items():
        row = figures[flavour]
        truth = row["truth"]
        lines.append(
            f"| `{command}` | {worlds[flavour]} | `configs/gains/{row['gains']}` | "
            f"{row['mean_position_error_m']:.3f} / {row['max_position_error_m']:.3f} | "
            f"{truth['mean_position_error_m']:.3f} / {truth['max_position_error_m']:.3f} | "
            f"{truth['chattering_p2p_n']:.2f} N | {row['switching_share']:.2f} "
            f"(\\|S\\| beyond the boundary layer {row['switching_outside_layer']:.0%} of steps) |"
        )
    return "\n".join(lines)


# The paper's experiment (README: "The paper's experiment, measured").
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


def render_paper(figures: dict[str, Any]) -> str:
    """The paper table."""
    cols = [figures[c] for c in ("paper_split", "offboard_split", "demo")]
    rows = [
        ("mean position error", "≈ 0.20 m", "mean_position_error_m", "{:.3f} m"),
        ("RMS position error", "—", "rms_position_error_m", "{:.3f} m"),
        ("max position error", "—", "max_position_error_m", "{:.3f} m"),
        (
            "chattering (rotor force p2p minus its 0.5 s moving average)",
            "≈ 2 N",
            "chattering_p2p_n",
            "{:.2f} N",
        ),
    ]
    lines = [
        "| figure | paper | in-process, paper split | in-process, offboard split "
        "| `demo --scenario paper --gains paper`: PX4 mock over UDP, from the ground |",
        "|---|---|---|---|---|",
    ]
    for label, paper, key, fmt in rows:
        lines.append(
            f"| {label} | {paper} | " + " | ".join(fmt.format(c[key]) for c in cols) + " |"
        )
    return "\n".join(lines)


# The tracking comparison (README: "Sliding mode against PID and SE(3)").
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


def render_tracking(figures: dict[str, Any]) -> str:
    """The tracking table: mean / max (mm) per entrant, then chattering."""
    first = figures["paper/smc_paper"]
    names = list(ENTRANTS)
    header = " | ".join(f"{ENTRANTS[n].label} mean / max (mm)" for n in names)
    lines = [
        f"| case (SPEC §7 scenario, seed {first['seed']}, {first['sim_time_s']:.0f} s) | {header} "
        "| chattering (N), same order |",
        "|---|" + "---|" * (len(names) + 1),
    ]
    for case in TRACKING_LABELS:
        if f"{case}/{names[0]}" not in figures:
            continue
        cells = [figures[f"{case}/{n}"] for n in names]
        errors = " | ".join(
            f"{c['mean_position_error_m'] * 1e3:.1f} / {c['max_position_error_m'] * 1e3:.0f}"
            for c in cells
        )
        chattering = " / ".join(f"{c['chattering_p2p_n']:.2f}" for c in cells)
        lines.append(f"| {TRACKING_LABELS[case]} | {errors} | {chattering} |")
    return "\n".join(lines)


# The tuned gains' ablation (README: "Making the sliding mode win").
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


def _mm(value: float) -> str:
    mm = value * 1e3
    return f"{mm:.0f}" if mm >= 100.0 else f"{mm:.1f}"


def render_ablation(figures: dict[str, Any]) -> str:
    """The ablation table: mean / max (mm) per case, chattering on the paper case."""
    lines = [
        "| tuned gains | nominal | paper | mass +20 %, inertia +30 % | + 4 N north "
        "| chattering, paper case |",
        "|---|---|---|---|---|---|",
    ]
    for variant, (label, _) in ABLATIONS.items():
        cells = [figures[f"{variant}/{c}"] for c in ABLATION_CASES]
        errors = " | ".join(
            f"{_mm(c['mean_position_error_m'])} / {c['max_position_error_m'] * 1e3:.0f}"
            for c in cells
        )
        chattering = figures[f"{variant}/paper"]["chattering_p2p_n"]
        lines.append(f"| {label} | {errors} | {chattering:.2f} N |")
    return "\n".join(lines)


# Campaigns: held-out validation and the robustness campaign, per member.
VALIDATION_SETS = {
    "square": ("campaigns/validation_square.yaml", "held-out seeds, square"),
    "curves": ("campaigns/validation_curves.yaml", "held-out shapes, circle and figure-eight"),
    "wide": (
        "campaigns/validation_wide.yaml",
        "outside training: wider mass, inertia, wind, gusts, rotor lag; waypoints and curves",
    ),
}
VALIDATION_MEMBERS = 100
ROBUSTNESS = "campaigns/robustness.yaml"
ROBUSTNESS_MEMBERS = 1000


def entrant_campaign(path: str, name: str) -> Campaign:
    """A bundled campaign with entrant `name`'s gains in its base scenario."""
    campaign = load_campaign(bundled_configs_dir() / path)
    return dataclasses.replace(campaign, base=entrant_scenario(campaign.base, name))


def campaign_members(
    path: str, name: str, n: int, workers: int | None = None, members: Sequence[int] = ()
) -> dict[str, list]:
    """Members 0..n-1 (or `members`) of a campaign flown by entrant `name`, column-wise."""
    return flown_columns(
        entrant_campaign(path, name), ENTRANTS[name].controller_type, n, workers, members
    )


def flown_columns(
    campaign: Campaign,
    kind: str,
    n: int,
    workers: int | None = None,
    members: Sequence[int] = (),
) -> dict[str, list]:
    """Members 0..n-1 (or `members`) of `campaign` flown by controller `kind`, column-wise."""
    if members:
        rows = run_task(campaign, Task(kind, tuple(members)), None, 1.0)
    else:
        # One batch per worker: a batch's cost per step is mostly fixed, so bigger is faster.
        workers = workers or os.cpu_count() or 1
        rows = run_campaign(campaign, n, (kind,), workers=workers, batch_size=-(-n // workers))
    return {
        "member": [row["member"] for row in rows],
        "seed": [row["seed"] for row in rows],
        "failure": [row["failure"] for row in rows],
        **{key: [row[key] for row in rows] for key in MEMBER_METRICS},
    }


def campaign_figures(
    sets: dict[str, str], n: int, workers: int | None = None
) -> dict[str, dict[str, Any]]:
    """Per set and entrant: the members' figures."""
    return {
        f"{key}/{name}": campaign_members(path, name, n, workers)
        for key, path in sets.items()
        for name in ENTRANTS
    }


# The per-autopilot gains on held-out members of their pairing (README: "Gains per autopilot"):
# autopilot → (label, {set: (campaign, label)}, members).
PAIRING = {
    "px4": (
        "PX4 SIH",
        {
            "square": ("campaigns/px4_validation.yaml", "square, seeds 9100 on"),
            "curves": ("campaigns/px4_curves.yaml", "circles and figure-eights"),
        },
        100,
    ),
    "ardupilot": (
        "ArduCopter SITL",
        {
            "square": ("campaigns/ardupilot_validation.yaml", "square, seeds 9600 on"),
            "curves": ("campaigns/ardupilot_curves.yaml", "circles and figure-eights"),
        },
        20,
    ),
}
# entrant → (label, controller_type, gains file; None: the scenario's own, PX4's defaults)
PAIRING_ENTRANTS = {
    "default": ("SMC, `fly`'s default for it", "smc", "{autopilot}.yaml"),
    "tuned": ("SMC tuned on the paper model", "smc", "tuned.yaml"),
    "pid": ("PID outer loop, PX4 defaults", "pid", None),
}


def pairing_members(
    autopilot: str,
    key: str,
    entrant: str,
    workers: int | None = None,
    members: Sequence[int] = (),
) -> dict[str, list]:
    """A pairing validation set flown by one entrant, column-wise (`members`: only those)."""
    _, sets, n = PAIRING[autopilot]
    campaign = load_campaign(bundled_configs_dir() / sets[key][0])
    _, kind, gains = PAIRING_ENTRANTS[entrant]
    base = dataclasses.replace(campaign.base, controller_type=kind)
    if gains is not None:
        path = bundled_configs_dir() / "gains" / gains.format(autopilot=autopilot)
        base = with_gains(base, kind, path)
    return flown_columns(dataclasses.replace(campaign, base=base), kind, n, workers, members)


def pairing_figures(workers: int | None = None) -> dict[str, dict[str, Any]]:
    """Every autopilot × validation set × entrant."""
    return {
        f"{autopilot}/{key}/{entrant}": pairing_members(autopilot, key, entrant, workers)
        for autopilot, (_, sets, _) in PAIRING.items()
        for key in sets
        for entrant in PAIRING_ENTRANTS
    }


def render_pairing(figures: dict[str, Any]) -> str:
    """The pairing validation table: p50 / p95 / max per autopilot, set and entrant."""
    lines = [
        "| pairing | held-out set | controller | members | mean error p50 / p95 / max (mm) "
        "| max error p50 / p95 / max (mm) | chattering p50 / p95 (N) | failed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for autopilot, (label, sets, _) in PAIRING.items():
        for key, (_, set_label) in sets.items():
            for entrant, (entrant_label, _, _) in PAIRING_ENTRANTS.items():
                cells = member_cells(figures[f"{autopilot}/{key}/{entrant}"], ("p50", "p95"))
                lines.append(f"| {label} | {set_label} | {entrant_label} | {cells} |")
    return "\n".join(lines)


def stats(columns: dict[str, list], key: str) -> dict[str, float | None]:
    """mean, p50, p95, p99 and max of a metric over the members that did not fail."""
    values = [v for v, failure in zip(columns[key], columns["failure"]) if not failure]
    return distribution(np.array(values, dtype=float))


def member_cells(
    columns: dict[str, list], chattering: Sequence[str] = ("p50", "p95", "max")
) -> str:
    """A campaign table's cells of one set and controller: members, the mean and max errors'
    p50 / p95 / max, chattering's `chattering` statistics, failures."""
    mean, worst = stats(columns, MEMBER_METRICS[0]), stats(columns, MEMBER_METRICS[1])
    chat = stats(columns, MEMBER_METRICS[2])
    failed = sum(bool(f) for f in columns["failure"])
    return (
        f"{len(columns['seed'])} | "
        + " / ".join(_mm(mean[s]) for s in ("p50", "p95", "max"))
        + " | "
        + " / ".join(f"{worst[s] * 1e3:.0f}" for s in ("p50", "p95", "max"))
        + " | "
        + " / ".join(f"{chat[s]:.2f}" for s in chattering)
        + f" | {failed}"
    )


def render_validation(figures: dict[str, Any]) -> str:
    """The validation table: p50 / p95 / max of each metric per set and entrant."""
    lines = [
        "| validation set | controller | members | mean error p50 / p95 / max (mm) "
        "| max error p50 / p95 / max (mm) | chattering p50 / p95 / max (N) | failed |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, (_, label) in VALIDATION_SETS.items():
        for name, entrant in ENTRANTS.items():
            cells = member_cells(figures[f"{key}/{name}"])
            lines.append(f"| {label} | {entrant.label} | {cells} |")
    return "\n".join(lines)


def render_robustness(figures: dict[str, Any]) -> str:
    """The robustness table: mean / p50 / p95 / p99 / max per entrant and metric, then the
    worst member of each with its replay command."""
    labels = {
        "mean_position_error_m": "mean position error (m)",
        "max_position_error_m": "max position error (m)",
        "chattering_p2p_n": "chattering p2p (N)",
    }
    lines = [
        "| controller | figure | mean | p50 | p95 | p99 | max | failed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    worst = []
    for name, entrant in ENTRANTS.items():
        columns = figures[f"robustness/{name}"]
        failed = sum(bool(f) for f in columns["failure"])
        for key, label in labels.items():
            s = stats(columns, key)
            cells = " | ".join(f"{s[k]:.3f}" for k in ("mean", "p50", "p95", "p99", "max"))
            lines.append(f"| {entrant.label} | {label} | {cells} | {failed} |")
        i = int(np.nanargmax(columns["max_position_error_m"]))
        worst.append(
            f"{entrant.label}: seed {columns['seed'][i]}, max "
            f"{columns['max_position_error_m'][i]:.3f} m (`smc-offboard simulate --config "
            f"configs/{ROBUSTNESS} --seed {columns['seed'][i]} --controller "
            f"{entrant.controller_type} --gains configs/gains/{entrant.gains}`)"
        )
    return "\n".join(lines) + "\n\nWorst members: " + "; ".join(worst) + "."


# The mock against the real SITLs (README: "The mock against real SITL").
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


def sitl_path() -> Path:
    """The real SITLs' figures: the opt-in SITL tests' SITL_RESULTS file, kept in docs/."""
    return figures_path().parent / "sitl.json"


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
        raise RuntimeError(f"calibration flight {flavour}/{case} failed: {report.reason}")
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


def render_calibration(figures: dict[str, Any]) -> str:
    """The calibration table: mock against SITL, telemetry-side mean / max, their ratio."""
    lines = [
        "| SITL | `fly`'s outer loop | mock mean / max (m), median (mean's range, seeds "
        f"{', '.join(map(str, CALIBRATION_SEEDS))}) | SITL mean / max (m), median (mean's "
        "range, flights) | mock / SITL (mean) | the mock's flight (`--seed N`) |",
        "|---|---|---|---|---|---|",
    ]
    keys = [f"{f}/{c}" for f in CALIBRATION_FLAVOURS for c in CALIBRATION_CASES]
    for key in (k for k in keys if k in figures):
        flavour, case = key.split("/")
        row = figures[key]
        mock, sitl = row["mock"], row["sitl"]
        ratio = mock["mean_position_error_m"] / sitl["mean_position_error_m"]
        band = "" if abs(ratio - 1.0) <= CALIBRATION_BAND else " (outside ±30 %)"
        lines.append(
            f"| {CALIBRATION_FLAVOURS[flavour][0]} | {CALIBRATION_CASES[case][0]} | "
            f"{mock['mean_position_error_m']:.3f} / {mock['max_position_error_m']:.3f} "
            f"({mock['mean_range_m'][0]:.3f}–{mock['mean_range_m'][1]:.3f}) | "
            f"{sitl['mean_position_error_m']:.3f} / {sitl['max_position_error_m']:.3f} "
            f"({sitl['mean_range_m'][0]:.3f}–{sitl['mean_range_m'][1]:.3f}, {sitl['flights']}) | "
            f"{ratio:.2f}{band} | `{calibration_command(flavour, case)}` |"
        )
    return "\n".join(lines)


# Real SITL as the SITL tests flew it (README: "Flying real PX4 and ArduPilot").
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


def render_sitl(figures: dict[str, Any]) -> str:
    """The SITL table: per autopilot, link and outer loop, the medians of its flights."""
    lines = [
        "| SITL | link | outer loop | mean / max error (m), median | flights | hover thrust "
        "read | latency p50 / p99 (ms) | `fly` arguments |",
        "|---|---|---|---|---|---|---|---|",
    ]
    order = {name: i for i, name in enumerate(SITL_OUTER)}

    def rank(case: str) -> tuple:
        head, outer = case.split(", ", 1)
        return (head.split(" ")[0] != "px4", head, order.get(outer, len(order)))

    for case in sorted(figures, key=rank):
        row = figures[case]
        head, outer = case.split(", ", 1)
        stack, link = head.split(" ")
        # The SITL tests pass the bundled gains by the absolute path of the checkout that
        # flew them; the table names them as a user's checkout does.
        args = re.sub(r"\S*/configs/", "configs/", row["command"].split(" fly ", 1)[1])
        if outer == "paper gains" and "--gains" not in args:
            # Flown when Table II was `fly`'s default, before the per-autopilot gains.
            args += " --gains paper"
        label = SITL_LABELS.get(stack, stack)
        lines.append(
            f"| {label} | {link.upper()} | {SITL_OUTER.get(outer, outer)} | "
            f"{row['mean_position_error_m']:.3f} / {row['max_position_error_m']:.3f} | "
            f"{row['flights']} | {row['hover_thrust']:.2f} ({row['hover_thrust_source']}) | "
            f"{row['latency_p50_us'] / 1e3:.2f} / {row['latency_p99_us'] / 1e3:.1f} | `{args}` |"
        )
    return "\n".join(lines)


def prose(figures: dict[str, Any]) -> list[str]:
    """Sentences of the README's text that quote the figures: the README must hold each."""
    paper = figures["paper"]
    tuned, demo = paper["demo_tuned"], paper["demo"]
    out = []
    if "tracking" in figures:
        tr = figures["tracking"]
        mean = {k: row["mean_position_error_m"] for k, row in tr.items()}
        ratios = ", ".join(
            f"{mean[f'{c}/smc_tuned'] / mean[f'{c}/pid_tuned']:.2f}" for c in TRACKING_LABELS
        )
        out.append(f"the tuned SMC's mean error is {ratios} of the tuned PID's")
    if "validation" in figures:
        va = figures["validation"]
        p95 = {n: stats(va[f"wide/{n}"], MEMBER_METRICS[0])["p95"] * 1e3 for n in ENTRANTS}
        out.append(
            f"p95 of the mean error {p95['smc_tuned']:.0f} mm for the tuned SMC, "
            f"{p95['pid_tuned']:.0f} mm for the tuned PID, {p95['se3_tuned']:.0f} mm for the "
            f"tuned SE(3) and {p95['pid_px4']:.0f} mm for PX4's defaults"
        )
    if "calibration" in figures:
        ca = figures["calibration"]

        def ratios(flavour: str) -> str:
            rows = [ca[f"{flavour}/{c}"] for c in ("paper", "tuned", "pid")]
            key = "mean_position_error_m"
            return ", ".join(f"{r['mock'][key] / r['sitl'][key]:.2f}" for r in rows)

        out.append(
            f"mock / SITL of the mean error, Table II, tuned, PID: PX4 {ratios('px4')}; "
            f"ArduCopter {ratios('ardupilot')}"
        )
    if "sitl" in figures:
        si = figures["sitl"]

        def own(stack: str, case: str) -> str:
            a, b = si[f"{stack} udp, {case}"], si[f"{stack} udp, autopilot"]
            return f"{a['mean_position_error_m'] / b['mean_position_error_m']:.2f}×"

        def peak(stack: str) -> str:
            a, b = si[f"{stack} udp, default gains"], si[f"{stack} udp, autopilot"]
            return f"{a['max_position_error_m']:.3f} against {b['max_position_error_m']:.3f} m"

        out.append(
            f"`fly`'s defaults fly {own('px4', 'default gains')} PX4's own mean error (max "
            f"{peak('px4')}) and {own('arducopter', 'default gains')} ArduCopter's (max "
            f"{peak('arducopter')}); Table II's gains {own('px4', 'paper gains')} and "
            f"{own('arducopter', 'paper gains')}, the gains tuned on the paper model "
            f"{own('px4', 'tuned gains')} and {own('arducopter', 'tuned gains')}"
        )
    out += [
        f"ground truth mean {tuned['mean_position_error_m']:.3f} m, max "
        f"{tuned['max_position_error_m']:.3f} m, chattering {tuned['chattering_p2p_n']:.2f} N, "
        f"against {demo['mean_position_error_m']:.3f} m, {demo['max_position_error_m']:.3f} m "
        f"and {demo['chattering_p2p_n']:.2f} N with the paper's gains",
        f"yaw error, {paper['offboard_split']['rms_yaw_error_rad']:.3f} rad RMS against "
        f"{paper['paper_split']['rms_yaw_error_rad']:.4f} rad",
    ]
    return out


SECTIONS: dict[str, tuple[Callable[..., dict[str, Any]], Callable[[dict[str, Any]], str]]] = {
    "quickstart": (quickstart_figures, render_quickstart),
    "paper": (paper_figures, render_paper),
    "tracking": (tracking_figures, render_tracking),
    "ablation": (ablation_figures, render_ablation),
    "validation": (
        lambda workers=None: campaign_figures(
            {k: p for k, (p, _) in VALIDATION_SETS.items()}, VALIDATION_MEMBERS, workers
        ),
        render_validation,
    ),
    "robustness": (
        lambda workers=None: campaign_figures(
            {"robustness": ROBUSTNESS}, ROBUSTNESS_MEMBERS, workers
        ),
        render_robustness,
    ),
    "calibration": (calibration_figures, render_calibration),
    "sitl": (sitl_figures, render_sitl),
    "pairing": (pairing_figures, render_pairing),
}
CAMPAIGN_SECTIONS = ("validation", "robustness", "pairing")


def figures_path() -> Path:
    """The generated file: docs/figures.json of the source tree (a wheel ships no docs/)."""
    return Path(__file__).resolve().parent.parent / "docs" / "figures.json"


def compute(sections: Sequence[str], workers: int | None = None) -> dict[str, Any]:
    """The figures of `sections`."""
    out = {}
    for name in sections:
        fn = SECTIONS[name][0]
        out[name] = fn(workers) if name in CAMPAIGN_SECTIONS else fn()
    return out


def render(figures: dict[str, Any]) -> dict[str, str]:
    """Every section's README table, from the figures."""
    return {name: SECTIONS[name][1](figures[name]) for name in SECTIONS if name in figures}


def markers(name: str) -> tuple[str, str]:
    """The README markers around section `name`'s table."""
    return f"<!-- figures:{name} begin -->", f"<!-- figures:{name} end -->"


def readme_tables(text: str) -> dict[str, str]:
    """The tables between the README's figure markers, by section."""
    out = {}
    for name in SECTIONS:
        begin, end = markers(name)
        if begin in text and end in text:
            start = text.index(begin) + len(begin)
            out[name] = text[start : text.index(end)].strip("\n")
    return out


def write_readme(path: Path, figures: dict[str, Any]) -> list[str]:
    """Rewrite the tables between the README's markers; the sections written."""
    text = path.read_text(encoding="utf-8")
    written = []
    for name, table in render(figures).items():
        begin, end = markers(name)
        if begin not in text or end not in text:
            raise ValueError(f"{path}: no {begin} … {end} markers")
        start, stop = text.index(begin), text.index(end)
        text = text[:start] + f"{begin}\n{table}\n" + text[stop:]
        written.append(name)
    path.write_text(text, encoding="utf-8")
    return written


def read(path: Path | None = None) -> dict[str, Any]:
    """The generated figures."""
    return json.loads((path or figures_path()).read_text(encoding="utf-8"))


def dumps(figures: dict[str, Any]) -> str:
    """The figures as JSON, floats to the last bit, a list of members' values on one line."""
    text = json.dumps(figures, indent=1, sort_keys=True)
    return re.sub(r"\[\n\s+([^\[\]{}]*?)\n\s*\]", lambda m: f"[{' '.join(m[1].split())}]", text)


def write(path: Path, figures: dict[str, Any]) -> None:
    """Write the figures, merged into the file's other sections."""
    old = read(path) if path.exists() else {}
    old.update(figures)
    path.write_text(dumps(old) + "\n", encoding="utf-8")
