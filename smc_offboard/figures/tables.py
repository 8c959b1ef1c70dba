"""The figure tables as Markdown, one renderer per section, and the prose pins: sentences of
the pages' text that quote the figures."""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from smc_offboard.campaign.report import distribution
from smc_offboard.figures.campaigns import (
    MEMBER_METRICS,
    PAIRING,
    PAIRING_ENTRANTS,
    ROBUSTNESS,
    VALIDATION_SETS,
)
from smc_offboard.figures.runs import (
    ABLATION_CASES,
    ABLATIONS,
    CALIBRATION_BAND,
    CALIBRATION_CASES,
    CALIBRATION_FLAVOURS,
    CALIBRATION_SEEDS,
    ENTRANTS,
    QUICKSTART,
    SITL_LABELS,
    SITL_OUTER,
    TRACKING_LABELS,
    calibration_command,
)


def _mm(value: float) -> str:
    mm = value * 1e3
    return f"{mm:.0f}" if mm >= 100.0 else f"{mm:.1f}"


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
    """Sentences of the pages' text that quote the figures: some page must hold each."""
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
