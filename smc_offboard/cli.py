"""`smc-offboard`: the command line on top of the controller and the simulator."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smc_offboard.argtypes import (
    non_negative_float,
    non_negative_int,
    positive_float,
    positive_int,
)
from smc_offboard.config import (
    ConfigError,
    default_scenario_path,
    load,
    scenario_path,
    sitl_scenario_path,
)
from smc_offboard.controllers import CONTROLLER_TYPES, gains_path, with_gains
from smc_offboard.mavlink.signing import KEY_ENV, Signing, SigningError, load_key
from smc_offboard.mavlink.transport import LinkError
from smc_offboard.offboard.config import (
    AUTOPILOT,
    FlyConfig,
    default_fly_config_path,
    load_fly_config,
)
from smc_offboard.offboard.demo import run_demo
from smc_offboard.offboard.flight import Flight, open_session
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, SimResult, check_scenario, simulate
from smc_offboard.trajectory import Trajectory
from smc_offboard.viz.recording import HELP as RERUN_HELP
from smc_offboard.viz.recording import RerunSpecError

PAPER_FIGURES = {"mean_position_error_m": 0.20, "chattering_p2p_n": 2.0}


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def simulation_report(result: SimResult, wall_time_s: float, config: Path) -> dict[str, Any]:
    """The JSON object of `simulate --json` (non-finite figures become null)."""
    report: dict[str, Any] = {
        **result.metrics.as_dict(),
        "sim_time_s": result.sim_time_s,
        "wall_time_s": wall_time_s,
        "real_time_factor": result.sim_time_s / wall_time_s if wall_time_s > 0 else None,
        "exit_status": result.exit_status.value,
        "reason": result.reason,
        "seed": result.seed,
        "config": str(config),
    }
    return {key: _finite_or_none(value) for key, value in report.items()}


def format_table(report: dict[str, Any]) -> str:
    """A readable table of a simulation report, beside the paper's figures."""
    rows = [
        ("mean position error", "mean_position_error_m", "m", "{:.3f}"),
        ("RMS position error", "rms_position_error_m", "m", "{:.3f}"),
        ("max position error", "max_position_error_m", "m", "{:.3f}"),
        ("RMS yaw error", "rms_yaw_error_rad", "rad", "{:.4f}"),
        ("chattering (p2p)", "chattering_p2p_n", "N", "{:.2f}"),
        ("simulated time", "sim_time_s", "s", "{:.2f}"),
        ("wall time", "wall_time_s", "s", "{:.2f}"),
        ("real-time factor", "real_time_factor", "x", "{:.1f}"),
    ]
    lines = [f"{'metric':<22}{'value':>10}  {'unit':<5}{'paper':>7}", "-" * 46]
    for label, key, unit, fmt in rows:
        value = report.get(key)
        text = "n/a" if value is None else fmt.format(value)
        paper = PAPER_FIGURES.get(key)
        paper_text = f"≈{paper:.2f}" if paper is not None else ""
        lines.append(f"{label:<22}{text:>10}  {unit:<5}{paper_text:>7}")
    status = report["exit_status"]
    lines.append(f"exit status: {status}" + (f" ({report['reason']})" if report["reason"] else ""))
    return "\n".join(lines)


def load_scenario(path: Path) -> Scenario:
    """Load and check a scenario; problems are `ConfigError`s naming the file and key."""
    scenario = load(Scenario, path)
    for key, message in check_scenario(scenario):
        raise ConfigError(path, key, message)
    return scenario


def _scenario_for(config: Path, seed: int | None) -> Scenario:
    """The scenario a file describes; for a campaign file (one with `draws`), its member `seed`
    (default: the campaign's first member)."""
    from smc_offboard.campaign.spec import is_campaign, load_campaign

    if not is_campaign(config):
        return load_scenario(config)
    campaign = load_campaign(config)
    scenario, _ = campaign.member(campaign.seed if seed is None else seed)
    return scenario


def _set_key(scenario: Scenario, item: str) -> Scenario:
    """`scenario` with `--set KEY=VALUE` applied (VALUE in YAML syntax, validated as in a file)."""
    import yaml

    from smc_offboard.campaign.spec import replace_key
    from smc_offboard.config import convert, field_at

    key, sep, text = item.partition("=")
    if not sep or not key:
        raise ConfigError(None, "--set", f"expected KEY=VALUE, got {item!r}")
    tp, meta = field_at(Scenario, key, None, f"--set {key}")
    if dataclasses.is_dataclass(tp):
        raise ConfigError(None, f"--set {key}", f"{key!r} is a group of keys; set its members")
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(None, f"--set {key}", f"not a YAML value: {exc}") from None
    return replace_key(scenario, key, convert(tp, raw, meta, None, f"--set {key}"))


def _cmd_simulate(args: argparse.Namespace) -> int:
    config = Path(args.config) if args.config else default_scenario_path()
    scenario = _scenario_for(config, args.seed)
    if args.controller:
        scenario = dataclasses.replace(scenario, controller_type=args.controller)
    if args.gains:
        scenario = with_gains(scenario, scenario.controller_type, args.gains)
    if args.set:
        for item in args.set:
            scenario = _set_key(scenario, item)
        problems = check_scenario(scenario)  # keys that are valid alone may clash together
        if problems:
            key, message = problems[0]
            raise ConfigError(None, f"--set {key}", message)
    rec = None
    if args.rerun:
        from smc_offboard.viz.log import log_simulation
        from smc_offboard.viz.recording import open_recording

        rec, where = open_recording(args.rerun)  # a bad spec fails before the run
    start = time.perf_counter()
    result = simulate(scenario, seed=args.seed, duration_s=args.duration)
    wall = time.perf_counter() - start
    report = simulation_report(result, wall, config)
    if rec is not None:
        logged = time.perf_counter()
        log_simulation(rec, result.records, scenario.vehicle, scenario.trajectory.build())
        rec.flush()
        report["rerun_log_s"] = time.perf_counter() - logged
        print(f"rerun: {where}", file=sys.stderr)
    table_out = sys.stderr if args.json == "-" else sys.stdout
    print(format_table(report), file=table_out)
    if args.json:
        text = json.dumps(report, indent=2)
        if args.json == "-":
            print(text)
        else:
            Path(args.json).write_text(text + "\n", encoding="utf-8")
    return 0 if result.exit_status is ExitStatus.COMPLETED else 1


def _cmd_tune(args: argparse.Namespace) -> int:
    from smc_offboard.campaign import tune

    spec = tune.load_tune(args.config)
    out = Path(args.out)
    if not out.parent.is_dir():
        raise ConfigError(None, "--out", f"directory {out.parent} does not exist")
    workers = args.workers or os.cpu_count() or 1
    population = max(5, spec.optimizer.popsize * len(spec.parameters))  # scipy's floor
    where = f"Dask ({args.dask})" if args.dask else f"{workers} local process(es)"
    print(
        f"tune: {len(spec.parameters)} parameters, population {population}, "
        f"{len(spec.members)} training members, up to {spec.optimizer.maxiter} generations "
        f"({population * len(spec.members)} runs each) on {where}",
        file=sys.stderr,
    )
    total = spec.optimizer.maxiter

    def progress(gen: tune.Generation) -> None:
        print(tune.format_generation(gen, total), file=sys.stderr, flush=True)

    try:
        result = tune.tune(spec, workers, args.dask, args.batch_size, progress)
    except RuntimeError as exc:
        print(f"smc-offboard: {exc}", file=sys.stderr)
        return 2
    command = f"smc-offboard tune --config {args.config} --out {args.out}"
    tune.write_gains(out, spec, result, command)
    for p, x in zip(spec.parameters, result.x):
        print(f"{p.name:<40} {p.from_search(float(x)):.6g}")
    print(
        f"best cost {result.cost:.5f} after {result.generations} generations, {result.runs} "
        f"runs in {result.wall_s:.0f} s; wrote {out}",
        file=sys.stderr,
    )
    return 0


def _with_gains(campaign, controller_type: str, path: str | None):
    """The campaign with `controller_type`'s gains in its base scenario read from `path`."""
    if path is None:
        return campaign
    return dataclasses.replace(campaign, base=with_gains(campaign.base, controller_type, path))


CAMPAIGN_CONTROLLERS = {"both": ("smc", "pid"), "all": CONTROLLER_TYPES} | {
    name: (name,) for name in CONTROLLER_TYPES
}


def _cmd_campaign(args: argparse.Namespace) -> int:
    from smc_offboard.campaign import engine, report
    from smc_offboard.campaign.spec import load_campaign

    controllers = CAMPAIGN_CONTROLLERS[args.controller]
    campaign = _with_gains(load_campaign(args.config), controllers[0], args.gains)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    total = args.n * len(controllers)
    workers = args.workers or os.cpu_count() or 1
    where = f"Dask ({args.dask})" if args.dask else f"{workers} local process(es)"
    print(
        f"campaign: {args.n} members × {', '.join(controllers)} = {total} runs on {where}",
        file=sys.stderr,
    )
    start = time.perf_counter()
    try:
        rows = engine.run_campaign(
            campaign,
            args.n,
            controllers,
            workers=workers,
            dask=args.dask,
            batch_size=args.batch_size,
            duration_s=args.duration,
            max_saturated_s=args.max_saturated_s,
            progress=engine.Progress(total),
        )
    except RuntimeError as exc:
        print(f"smc-offboard: {exc}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    report.write_table(rows, out / "members.csv")
    parquet = report.write_parquet(
        rows,
        out / "members.parquet",
        {"config": str(args.config), "first_seed": campaign.seed, "gains": args.gains},
    )
    replay = (
        f"smc-offboard simulate --config {args.config} --seed {{seed}} --controller {{controller}}"
    )
    if args.duration is not None:
        replay += f" --duration {args.duration:g}"
    if args.gains:
        replay += f" --gains {args.gains}"
    summary = report.summarize(rows, replay)
    summary_doc = {
        "config": str(args.config),
        "members": args.n,
        "first_seed": campaign.seed,
        "controllers": list(controllers),
        "wall_s": wall,
        "runs_per_s": total / wall if wall > 0 else None,
        "workers": None if args.dask else workers,
        "dask": args.dask,
        "summary": summary,
    }
    (out / "summary.json").write_text(json.dumps(summary_doc, indent=2) + "\n", encoding="utf-8")
    figure = report.write_figure(rows, out / "errors.png")
    print(report.format_summary(summary))
    print(
        f"\n{total} runs in {wall:.1f} s ({total / wall:.1f} runs/s); wrote {out / 'members.csv'}, "
        + (f"{out / 'members.parquet'}, " if parquet else "")
        + f"{out / 'summary.json'}"
        + (
            f", {out / 'errors.png'}"
            if figure
            else " (no figure: pip install 'smc_offboard[plot]')"
        ),
        file=sys.stderr,
    )
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from smc_offboard import bench

    if args.quick and args.readme:
        raise ConfigError(
            None,
            "--readme",
            "--quick never writes the README: its figures are seconds-long samples",
        )
    return bench.main(
        quick=args.quick,
        json_path=args.json,
        repeats=args.repeats,
        readme=args.readme,
    )


def _cmd_figures(args: argparse.Namespace) -> int:
    from smc_offboard import figures

    path = Path(args.out) if args.out else figures.figures_path()
    if args.check:
        tables = figures.readme_tables(Path(args.check).read_text(encoding="utf-8"))
        stale = [
            name
            for name, table in figures.render(figures.read(path)).items()
            if tables.get(name) != table
        ]
        for name in stale:
            print(f"figures: {args.check}'s {name} table differs from {path}", file=sys.stderr)
        return 1 if stale else 0
    sections = [] if args.render_only else args.only or list(figures.SECTIONS)
    for name in sections:
        start = time.perf_counter()
        figures.write(path, figures.compute([name], args.workers))
        print(f"figures: {name} in {time.perf_counter() - start:.0f} s → {path}", file=sys.stderr)
    if args.readme:
        written = figures.write_readme(Path(args.readme), figures.read(path))
        print(f"figures: {args.readme}: rewrote {', '.join(written)}", file=sys.stderr)
    return 0


def _interrupt_flag() -> threading.Event:
    """An event that Ctrl-C and SIGTERM set (the flight then leaves the vehicle safe)."""
    flag = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: flag.set())
    return flag


def _progress(line: str) -> None:
    print(f"smc-offboard: {line}", file=sys.stderr, flush=True)


def format_flight(report: dict[str, Any]) -> str:
    """A readable summary of a flight report."""

    def fmt(value: Any, spec: str) -> str:
        return "n/a" if value is None else format(value, spec)

    modes = " → ".join(_mode_sequence(report["modes"]))
    rates = ", ".join(f"{k} {v:.0f} Hz" for k, v in report["telemetry_hz"].items())
    lines = [
        f"status: {report['status']}" + (f" ({report['reason']})" if report["reason"] else ""),
        f"autopilot: {report['autopilot'] or 'n/a'} on {report['url']}"
        + (f"; gains {report['gains']}" if report.get("gains") else ""),
        f"modes: {modes or 'n/a'}",
        f"telemetry: {rates or 'n/a'}; setpoints sent {report['setpoints_sent']}, "
        f"invalid frames {report['invalid_frames']}",
        f"tracking (telemetry): mean {fmt(report['mean_position_error_m'], '.3f')} m, "
        f"max {fmt(report['max_position_error_m'], '.3f')} m",
        f"latency telemetry → setpoint: p50 {fmt(report['latency_p50_us'], '.0f')} µs, "
        f"p99 {fmt(report['latency_p99_us'], '.0f')} µs",
    ]
    if report.get("switching_share") is not None:
        lines.append(
            f"sliding mode (X, Y): switching terms {report['switching_share']:.2f} of the "
            f"feedback acceleration (RMS); |S| beyond the boundary layer "
            f"{report['switching_outside_layer']:.0%} of steps"
        )
    if report.get("hover_thrust_source"):
        lines.append(
            f"hover thrust: {fmt(report['hover_thrust'], '.3f')} from "
            f"{report['hover_thrust_source']}"
        )
    if report.get("final_state"):
        lines.append(f"final state: {report['final_state']}")
    lines += [f"warning: {text}" for text in report.get("warnings", ())]
    if report.get("flight_wall_s"):
        lines.append(
            f"flight: {report['flight_sim_s']:.1f} s simulated in "
            f"{report['flight_wall_s']:.2f} s "
            f"({report['flight_sim_s'] / report['flight_wall_s']:.1f}x real time)"
        )
    return "\n".join(lines)


def _mode_sequence(changes: list) -> list[str]:
    """Mode changes as text, up to the disarm: what a stack shows once disarmed (PX4 goes
    back to OFFBOARD) is not where the vehicle is."""
    names: list[str] = []
    was_armed = False
    for _, mode, armed in changes:
        if was_armed and not armed:
            names.append("disarmed")
            break
        was_armed = was_armed or armed
        if not names or names[-1] != mode:
            names.append(mode)
    return names


def _write_json(target: str | None, data: dict[str, Any]) -> None:
    if not target:
        return
    text = json.dumps(data, indent=2, default=_finite_or_none)
    if target == "-":
        print(text)
    else:
        Path(target).write_text(text + "\n", encoding="utf-8")


def _load_flight(
    args: argparse.Namespace, gains: str | None = None
) -> tuple[FlyConfig, Trajectory]:
    """The fly configuration and mission, with the command line's overrides (`gains`: a gains
    file replacing the configuration's)."""
    config, trajectory = load_fly_config(args.config, args.mission)
    if getattr(args, "controller", None):
        config = dataclasses.replace(config, controller_type=args.controller)
    if gains:
        if config.controller_type == AUTOPILOT:
            raise ConfigError(None, "--gains", "the autopilot's own controller takes no gains file")
        config = with_gains(config, config.controller_type, gains)
    if args.latency is not None:
        config = dataclasses.replace(
            config, link=dataclasses.replace(config.link, latency_s=args.latency)
        )
    return config, trajectory


def _signing(args: argparse.Namespace) -> Signing | None:
    """The client's MAVLink 2 signing, from --signing-key-file or the environment."""
    key = load_key(args.signing_key_file)
    if key is None:
        if args.require_signed:
            raise SigningError(f"--require-signed needs a key (--signing-key-file or ${KEY_ENV})")
        return None
    return Signing(key, require_signed=args.require_signed)


def _recorder(args: argparse.Namespace, config: FlyConfig):
    """The flight's Rerun recorder, if --rerun asks for one."""
    if not args.rerun:
        return None
    from smc_offboard.viz.flight_log import FlightRecorder
    from smc_offboard.viz.recording import open_recording

    rec, where = open_recording(args.rerun, link=True)
    print(f"rerun: {where}", file=sys.stderr)
    return FlightRecorder(rec, config.vehicle)


def _cmd_fly(args: argparse.Namespace) -> int:
    config, trajectory = _load_flight(args, args.gains)
    signing = _signing(args)
    recorder = _recorder(args, config)
    flag = _interrupt_flag()
    session = open_session(args.connect, config, signing)
    try:
        flight = Flight(
            session,
            config,
            trajectory,
            autopilot=args.autopilot,
            set_guid_options=args.set_guid_options,
            interrupted=flag.is_set,
            progress=_progress,
            recorder=recorder,
        )
        report = flight.run().as_dict()
    finally:
        session.close()
        if recorder is not None:
            recorder.rec.flush()
    print(format_flight(report), file=sys.stderr if args.json == "-" else sys.stdout)
    _write_json(args.json, report)
    return report["exit_code"]


def _cmd_watch(args: argparse.Namespace) -> int:
    from smc_offboard.offboard.watch import Watcher, open_watch_link
    from smc_offboard.offboard.watch_report import format_watch

    signing = _signing(args)
    recorder = None
    if args.rerun:
        from smc_offboard.viz.recording import open_recording
        from smc_offboard.viz.watch_log import WatchRecorder

        rec, where = open_recording(args.rerun, watch=True)
        print(f"rerun: {where}", file=sys.stderr)
        recorder = WatchRecorder(rec)
    flag = _interrupt_flag()  # Ctrl-C or SIGTERM ends the watch (exit 0)
    link = open_watch_link(args.connect, signing)
    try:
        watcher = Watcher(
            link,
            recorder,
            system=args.system,
            request_rates_hz=args.request_rates,
            progress=lambda line: print(f"watch: {line}", file=sys.stderr, flush=True),
        )
        report = watcher.run(flag.is_set, args.duration).as_dict()
    finally:
        link.close()
    print(format_watch(report), file=sys.stderr if args.json == "-" else sys.stdout)
    _write_json(args.json, report)
    return report["exit_code"]


def _cmd_demo(args: argparse.Namespace) -> int:
    config, trajectory = _load_flight(args, args.gains)
    signing = _signing(args)
    mock_args = ["--faults", str(Path(args.faults).resolve())] if args.faults else []
    own = config.controller_type if config.controller_type in ("pid", "se3") else "sta"
    onboard = args.onboard
    world = scenario_path(args.scenario) if args.scenario else sitl_scenario_path(args.autopilot)
    paper_world = world.resolve() == default_scenario_path().resolve()
    if onboard == "auto":
        stack = load(Scenario, world).onboard
        onboard = own if stack == "own" else stack
    if args.gains and onboard == own:
        mock_args += ["--gains", str(gains_path(args.gains).resolve())]
    if args.signing_key_file:
        # (A key from the environment reaches the mock by inheritance.)
        mock_args += ["--signing-key-file", str(Path(args.signing_key_file).resolve())]
    recorder = _recorder(args, config)
    flag = _interrupt_flag()
    result = run_demo(
        config,
        trajectory,
        autopilot=args.autopilot,
        scenario=scenario_path(args.scenario) if args.scenario else None,
        seed=args.seed,
        mock_args=mock_args,
        onboard=onboard,
        signing=signing,
        recorder=recorder,
        progress=_progress if args.verbose else (lambda line: None),
        interrupted=flag.is_set,
    )
    data = result.as_dict()
    out = sys.stderr if args.json == "-" else sys.stdout
    print(format_flight(data["client"]), file=out)
    truth = data["ground_truth"]

    def fmt(key: str, spec: str) -> str:
        return "n/a" if truth[key] is None else format(truth[key], spec)

    print(
        f"ground truth (mock): mean {fmt('mean_position_error_m', '.3f')} m, "
        f"RMS {fmt('rms_position_error_m', '.3f')} m, max {fmt('max_position_error_m', '.3f')}"
        f" m, chattering {fmt('chattering_p2p_n', '.2f')} N"
        + ("  (paper: mean ≈ 0.20 m, chattering ≈ 2 N)" if paper_world else ""),
        file=out,
    )
    if data["client"]["exit_code"] != 0 and result.mock_log:
        print("mock log:\n" + result.mock_log[-2000:], file=sys.stderr)
    _write_json(args.json, data)
    return data["client"]["exit_code"]


def _cmd_fuzz(args: argparse.Namespace) -> int:
    from sitl_mock.autopilot import Autopilot
    from sitl_mock.flavours import FLAVOURS
    from smc_offboard.mavlink.fuzz import FuzzError, fuzz
    from smc_offboard.mavlink.session import Session

    targets = ["mock", "client"] if args.target == "both" else [args.target]
    results = []
    try:
        for target in targets:
            if target == "mock":
                # A flight-controller build: ArduPilot SITL would die of the first NaN command.
                ap = Autopilot(
                    FLAVOURS[args.autopilot], Scenario(), estimator_ready_s=0.0, fpe_trap=False
                )

                def tick(ap: Autopilot = ap) -> None:
                    ap.step()
                    ap.due()

                results.append(fuzz("mock", ap.handle, args.seed, args.frames, tick))
            else:
                session = Session("udpin:127.0.0.1:0")
                try:
                    results.append(fuzz("client", session.dispatch, args.seed, args.frames))
                finally:
                    session.close()
    except FuzzError as exc:
        print(f"smc-offboard fuzz: FAILED: {exc}", file=sys.stderr)
        traceback.print_exception(exc.__cause__)
        return 1
    data = []
    for r in results:
        c = r.counters
        print(
            f"{r.target:6s}: {r.datagrams} datagrams in {r.seconds:.1f} s ({r.rate:,.0f}/s); "
            f"{r.messages} messages handled, {c['bad_frames']} bad frames dropped; "
            "no exception escaped"
        )
        data.append({**r.__dict__, "counters": dict(c), "rate_per_s": r.rate})
    _write_json(args.json, {"seed": args.seed, "results": data})
    return 0


def _cmd_soak(args: argparse.Namespace) -> int:
    from sitl_mock.faults import FaultPlan
    from smc_offboard.offboard.soak import default_faults_path, format_soak, run_soak

    config, _ = _load_flight(args)
    faults = Path(args.faults).resolve() if args.faults else default_faults_path()
    plan = load(FaultPlan, faults)  # a bad mix is an error now, not in the mock's log later
    if args.latency is None:
        # Predict across the mix's own round trip.
        round_trip_s = (plan.uplink.latency_ms + plan.downlink.latency_ms) / 1000.0
        config = dataclasses.replace(
            config, link=dataclasses.replace(config.link, latency_s=round_trip_s)
        )
    flag = _interrupt_flag()
    print(
        f"soak: about {args.duration:g} s in real time against the {args.autopilot} mock, "
        f"faults {faults}",
        file=sys.stderr,
    )
    result, figures = run_soak(
        config,
        args.duration,
        faults,
        args.autopilot,
        progress=_progress if args.verbose else (lambda line: None),
        interrupted=flag.is_set,
    )
    print(format_soak(figures), file=sys.stderr if args.json == "-" else sys.stdout)
    _write_json(args.json, {**figures, "demo": result.as_dict()})
    if result.report.exit_code:
        if result.mock_log:
            print("mock log:\n" + result.mock_log[-2000:], file=sys.stderr)
        return result.report.exit_code
    return 1 if figures["failsafes"] else 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from smc_offboard.viz.plot import PlotError, read_series, write_figures

    try:
        paths = write_figures(read_series(Path(args.recording)), Path(args.out))
    except PlotError as exc:
        print(f"smc-offboard plot: {exc}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    return 0


def _cmd_fit_estimate(args: argparse.Namespace) -> int:
    from smc_offboard.dataflash import DataflashError, estimate_record
    from smc_offboard.sim.estimate_fit import explained, fit_settling, model_vector

    try:
        records = [estimate_record(Path(path)) for path in args.logs]
    except (OSError, DataflashError) as exc:
        print(f"smc-offboard fit-estimate: {exc}", file=sys.stderr)
        return 2

    def pair(values: tuple[float, float]) -> str:
        return f"[{values[0]:.4f}, {values[1]:.4f}]"

    if args.against:
        try:
            noise = load_scenario(scenario_path(args.against)).disturbances.noise
            x = model_vector(noise)
        except (ConfigError, ValueError) as exc:
            print(f"smc-offboard fit-estimate: {exc}", file=sys.stderr)
            return 2
        for path, record in zip(args.logs, records):
            share, left = explained(record, x)
            print(
                f"{path}: {args.against}'s settling error explains {share:.0%} of the "
                f"velocity error; what is left: σ {pair(left)} m/s"
            )
        return 0
    fit = fit_settling(records)
    print(
        f"# {len(records)} flight(s): the model explains {fit.explained:.0%} of the "
        "velocity error's variance"
    )
    print("noise:")
    print(f"  heading_offset_rad: {fit.heading_offset_rad:.4f}")
    print(f"  heading_bias_rad: {fit.heading_bias_rad:.4f}")
    print(f"  velocity_offset_frd_mps: {pair(fit.velocity_offset_frd_mps)}")
    print(f"  offset_tau_s: {fit.offset_tau_s:.2f}")
    print(f"  offset_from_acceleration_s: {pair(fit.offset_from_acceleration_s)}")
    print(f"  offset_from_velocity_per_s: {pair(fit.offset_from_velocity_per_s)}")
    print(f"  position_lag_s: {fit.position_lag_s:.4f}")
    print(f"  drift_tau_s: {fit.drift_tau_s:.2f}")
    print(f"# the drift's horizontal part (drift_mps N, E; bias_tau_s): σ {pair(fit.residual_mps)}")
    print(f"# m/s over {fit.residual_tau_s:.1f} s; the vertical keys are not fitted")
    return 0


def _cmd_golden(args: argparse.Namespace) -> int:
    from smc_offboard.golden import write_golden

    write_golden(Path(args.out), duration_s=args.duration, progress=print)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `smc-offboard`."""
    parser = argparse.ArgumentParser(
        prog="smc-offboard",
        description="Cascade sliding-mode controller for quadrotors (Paiva et al.): fly PX4 and "
        "ArduPilot over MAVLink, try it on the bundled SITL mock, simulate it in-process, "
        "benchmark it.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sim = sub.add_parser(
        "simulate",
        help="fly a scenario in-process (no MAVLink) and print its metrics",
        description="Run a scenario with the paper's split (X, Y at 100 Hz; Z and attitude at "
        "250 Hz) around the rigid-body plant, and print the SPEC §7 metrics. Exit code 0 when "
        "the run completed, 1 when it diverged or was refused, 2 on bad input.",
    )
    sim.add_argument(
        "--config",
        metavar="FILE",
        help=f"scenario YAML, or a campaign YAML with --seed (default: the paper square, "
        f"{default_scenario_path()})",
    )
    sim.add_argument(
        "--json",
        metavar="PATH|-",
        help="also write the metrics as JSON to PATH, or to stdout with '-' "
        "(the table then goes to stderr)",
    )
    sim.add_argument(
        "--seed",
        type=non_negative_int,
        help="override the scenario's noise seed; with a campaign file, the member to replay",
    )
    sim.add_argument(
        "--controller",
        choices=CONTROLLER_TYPES,
        help="override the scenario's controller_type: smc, the PX4-style pid or the geometric se3",
    )
    sim.add_argument(
        "--duration", type=non_negative_float, metavar="S", help="override the run length, seconds"
    )
    sim.add_argument(
        "--gains",
        metavar="FILE",
        help="gains YAML of the controller that flies, instead of the scenario's (e.g. "
        "configs/gains/tuned.yaml for smc, configs/gains/pid_tuned.yaml with --controller pid)",
    )
    sim.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override one scenario key after loading, repeatable: e.g. --set "
        "controller.gains.x.ki=0 --set disturbances.wind_n=4 (VALUE in YAML syntax, checked "
        "against the key's range)",
    )
    sim.add_argument("--rerun", metavar="SPEC", help=RERUN_HELP)
    sim.set_defaults(func=_cmd_simulate)

    camp = sub.add_parser(
        "campaign",
        help="fly N drawn members of a campaign in batches and summarize the distribution",
        description="Draw N members from a campaign file (a base scenario and distributions "
        "over its keys: mass, inertia, rotors, wind, gusts, noise, delay, start offset, "
        "trajectory), fly each with the SMC and/or the PID in-process, many vehicles per "
        "batch, over local processes or a Dask cluster. Writes DIR/members.csv (one row per "
        "member and controller: drawn values, exit status, failure, metrics), DIR/summary.json "
        "(mean/p50/p95/p99/max, failure rates, the worst members with their replay command) "
        "and DIR/errors.png. Members are seeds seed..seed+N-1 of the file; any one replays "
        "alone with `simulate --config FILE --seed S --controller C`. Exit 0 when the campaign "
        "ran (whatever its members did), 2 on bad input.",
    )
    camp.add_argument("--config", required=True, metavar="FILE", help="campaign YAML")
    camp.add_argument("--n", type=positive_int, default=100, help="members (default 100)")
    camp.add_argument(
        "--controller",
        choices=tuple(CAMPAIGN_CONTROLLERS),
        default="both",
        help="which controller flies each member: smc, pid, se3, both (smc and pid, the "
        "default) or all three, on the same members; --gains goes to the first of them",
    )
    camp.add_argument(
        "--out",
        default="campaign_out",
        metavar="DIR",
        help="output directory (default %(default)s)",
    )
    _engine_options(camp)
    camp.add_argument(
        "--duration", type=positive_float, metavar="S", help="override each member's run length"
    )
    camp.add_argument(
        "--max-saturated-s",
        type=non_negative_float,
        default=1.0,
        metavar="S",
        help="a completed member with a rotor command at 0 or f_max for longer than this (after "
        "the metrics' start) counts as a 'saturated' failure (default %(default)s)",
    )
    camp.add_argument(
        "--gains",
        metavar="FILE",
        help="fly the SMC with this gains YAML (e.g. configs/gains/tuned.yaml) instead of the "
        "base scenario's",
    )
    camp.set_defaults(func=_cmd_campaign)

    tune_cmd = sub.add_parser(
        "tune",
        help="optimize the SMC gains over a campaign's training members",
        description="Differential evolution (scipy) over the controller keys a tuning file "
        "names, within their ranges, starting from the file's `start` gains (else the "
        "campaign's base gains). Every "
        "generation's population flies the training members in batches, over local processes "
        "or Dask; a candidate costs the mean over members of mean error + w × max error + a "
        "chattering penalty above a budget (a diverged, refused or saturated member costs "
        "failure_cost). Prints a line per generation and writes the best candidate as a gains "
        "YAML whose header records the objective, the training set and the seed. The search is "
        "repeatable: the same file and seed give the same gains on any number of workers.",
    )
    tune_cmd.add_argument(
        "--config", required=True, metavar="FILE", help="tuning YAML (configs/tuning/)"
    )
    tune_cmd.add_argument(
        "--out",
        default="tuned_gains.yaml",
        metavar="PATH",
        help="where the gains YAML goes (default %(default)s)",
    )
    _engine_options(tune_cmd)
    tune_cmd.set_defaults(func=_cmd_tune)

    figs = sub.add_parser(
        "figures",
        help="fly every run behind the README's measurement tables and write them",
        description="The deterministic figures the README quotes (the quick start's demo "
        "flights, the paper's experiment, the five-controller tracking table, the tuned gains' "
        "ablation, the held-out validation, the robustness campaign, the mock against real "
        "SITL, the per-autopilot gains on held-out members), all seeded and "
        "bit-for-bit repeatable, into docs/figures.json (calibration also reads the real "
        "SITLs' figures from docs/sitl.json, written by the opt-in tests/sitl); --readme "
        "rewrites the README's tables from it between their <!-- figures:NAME begin/end --> "
        "markers. About 25 minutes on 2 cores (calibration's 24 lockstep flights about 12). "
        "Speed figures are `bench`'s. --check compares a README with the file and flies nothing.",
    )
    figs.add_argument(
        "--only",
        action="append",
        choices=(
            "quickstart",
            "paper",
            "tracking",
            "ablation",
            "validation",
            "robustness",
            "calibration",
            "sitl",
            "pairing",
        ),
        help="only this section (repeatable); the file keeps the others",
    )
    figs.add_argument("--out", metavar="PATH", help="the figures file (default docs/figures.json)")
    figs.add_argument("--readme", metavar="PATH", help="rewrite PATH's tables from the file")
    figs.add_argument(
        "--render-only",
        action="store_true",
        help="fly nothing: with --readme, rewrite the tables from the file as it is",
    )
    figs.add_argument(
        "--check",
        metavar="README",
        help="exit 1 when README's tables differ from the file's (nothing flies)",
    )
    figs.add_argument(
        "--workers", type=positive_int, help="processes for the campaigns (default: one per core)"
    )
    figs.set_defaults(func=_cmd_figures)

    bench = sub.add_parser(
        "bench",
        help="the benchmark: speed, SMC against PID, flights over UDP",
        description="On this machine, medians over repeats: µs per law update (SMC and the "
        "PX4-style PID) and per plant step; real-time factor of the paper scenario in-process; "
        "the SMC-vs-PID tracking table (nominal, paper disturbances, mass and inertia mismatch, "
        "a 4 N side force, 20 % packet loss over the mock); the lockstep paper-square flight "
        "over UDP (real-time factor, the mock's µs per frame); a real-time 100 Hz flight "
        "(latency p50/p99, missed periods). --quick takes under a minute.",
    )
    bench.add_argument("--quick", action="store_true", help="fewer iterations (seconds)")
    bench.add_argument(
        "--repeats",
        type=non_negative_int,
        default=5,
        help="repeats of each measurement; the median is reported (default 5)",
    )
    bench.add_argument("--json", metavar="PATH|-", help="also write the figures as JSON")
    bench.add_argument(
        "--readme",
        metavar="PATH",
        help="write the SMC-vs-PID table into PATH between its bench markers",
    )
    bench.set_defaults(func=_cmd_bench)

    plot = sub.add_parser(
        "plot",
        help="the paper's Figs. 5-8 as PNG from a --rerun recording",
        description="Read a Rerun recording of simulate, fly or demo (--rerun save:PATH.rrd) "
        "and write fig5_position.png, fig6_attitude.png, fig7_rotor_thrusts.png and "
        "fig8_path_3d.png in the style of the paper's figures. Needs matplotlib "
        "(pip install 'smc-offboard[plot]').",
    )
    plot.add_argument("recording", metavar="RECORDING.rrd")
    plot.add_argument("--out", default=".", metavar="DIR", help="where the PNGs go (default .)")
    plot.set_defaults(func=_cmd_plot)

    fit_est = sub.add_parser(
        "fit-estimate",
        help="fit the mock's estimate-error model to ArduPilot SITL dataflash logs",
        description="Read ArduCopter SITL dataflash logs (.BIN) of `fly` flights, "
        "take EKF3's position and velocity (XKF1, core 0) against the simulator's truth (SIM2, "
        "SIM) from 5 s after the switch to GUIDED_NOGPS to the switch out of it, and fit the "
        "settling error of a scenario's disturbances.noise (velocity_offset_frd_mps and the "
        "keys after it) by least squares, all logs at once. Prints the keys as YAML with how "
        "much of the error they explain; what is left is the drift's. SITL writes its logs "
        "under logs/ in its working directory.",
    )
    fit_est.add_argument("logs", nargs="+", metavar="LOG", help="dataflash logs, one per flight")
    fit_est.add_argument(
        "--against",
        metavar="SCENARIO",
        help="fit nothing: print how much of each log's velocity error this scenario's "
        "settling error explains (a file, or a bundled scenario's name: arducopter_sitl)",
    )
    fit_est.set_defaults(func=_cmd_fit_estimate)

    fuzz = sub.add_parser(
        "fuzz",
        help="feed seeded garbage and mutated MAVLink to the mock and the client",
        description="Mutated, truncated, spliced and random MAVLink datagrams (seeded) into the "
        "mock's flight stack and the client's session, in-process. Prints throughput and what "
        "was dropped; exit 1, with the datagram, if an exception escapes.",
    )
    fuzz.add_argument(
        "--frames", type=non_negative_int, default=1_000_000, help="datagrams per target (1e6)"
    )
    fuzz.add_argument("--seed", type=non_negative_int, default=0, help="generator seed (0)")
    fuzz.add_argument("--target", choices=("mock", "client", "both"), default="both")
    fuzz.add_argument("--autopilot", choices=("px4", "ardupilot"), default="px4")
    fuzz.add_argument("--json", metavar="PATH|-", help="also write the figures as JSON")
    fuzz.set_defaults(func=_cmd_fuzz)

    soak = sub.add_parser(
        "soak",
        help="fly in real time for a long while under a fault mix and report",
        description="Fly the bundled mock in real time (not lockstep) for about --duration "
        "seconds — laps of the paper square, or a hover when there is no room for one — under "
        "a fault mix (default: the bundled soak mix: lossy, jittery link with duplicates and "
        "reordering, a spike, short NaN and frozen bursts, a gust, a weak rotor, repeating). "
        "Prints setpoints sent, the longest gap between them, failsafes, what was dropped and "
        "refused on each side, and the ground-truth tracking error. Exit 0 when the flight "
        "completed without a failsafe, 1 otherwise.",
    )
    soak.add_argument(
        "--duration", type=positive_float, default=600.0, metavar="S", help="seconds (600)"
    )
    soak.add_argument("--faults", metavar="FILE", help="fault mix YAML (configs/faults/soak.yaml)")
    soak.add_argument("--autopilot", choices=("px4", "ardupilot"), default="px4")
    soak.add_argument("--config", metavar="FILE", help="fly configuration YAML")
    soak.add_argument(
        "--latency",
        type=non_negative_float,
        metavar="S",
        help="as for fly (default: the mix's round-trip latency)",
    )
    soak.add_argument("--verbose", action="store_true", help="print the flight's progress")
    soak.add_argument("--json", metavar="PATH|-", help="also write the figures as JSON")
    soak.set_defaults(func=_cmd_soak, mission=None)

    fly = sub.add_parser(
        "fly",
        help="fly a mission on a PX4 or ArduPilot autopilot over MAVLink",
        description="Connect, check telemetry rates and the position estimate, arm, stream "
        "setpoints, switch to OFFBOARD (PX4) or GUIDED_NOGPS (ArduCopter), fly the mission with "
        "the outer sliding-mode loop (SET_ATTITUDE_TARGET at the telemetry rate), land and "
        "disarm. Stale or invalid telemetry, a geofence breach, Ctrl-C or SIGTERM stop the "
        "controller and leave the vehicle in hold (or land); a pilot's mode change is "
        "respected. Exit codes: 0 completed, 1 safety stop or takeover, 2 bad input, 3 link or "
        "preflight failure (nothing left armed), 130 interrupted.",
    )
    fly.add_argument(
        "--connect",
        required=True,
        metavar="URL",
        help="udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT, /dev/ttyACM0,921600 "
        "or MAVSDK's udp://:14540 (an empty host listens on 127.0.0.1 only)",
    )
    _flight_options(fly)
    fly.add_argument(
        "--set-guid-options",
        action="store_true",
        help="ArduPilot: set GUID_OPTIONS bit 3 (thrust as thrust) if it is clear, "
        "instead of refusing to fly",
    )
    fly.set_defaults(func=_cmd_fly)

    watch = sub.add_parser(
        "watch",
        help="inspect any PX4 or ArduPilot vehicle live, passively (Rerun dashboard)",
        description="Read a vehicle's telemetry and show it on fly's Rerun dashboard: pose and "
        "path in 3-D, position, velocity and attitude, the setpoints the autopilot reports it "
        "tracks (ATTITUDE_TARGET, POSITION_TARGET_LOCAL_NED), battery, estimator status, link "
        "health (rates, frames lost by sequence number, bad frames, signing rejects) and mode, "
        "arming and STATUSTEXT events. Passive: it never arms, changes modes, sends setpoints or "
        "writes parameters, and sends nothing at all except a once-a-second MAV_TYPE_GENERIC "
        "heartbeat on udpout: (to be heard; no GCS failsafe tracks it) and, with "
        "--request-rates, message-interval requests (both announced). Runs beside fly, MAVSDK "
        "or a ground station on a second link or through a router. Until Ctrl-C, SIGTERM or "
        "--duration; exit 0 when it saw the vehicle, 3 when no autopilot heartbeat came.",
    )
    watch.add_argument(
        "--connect",
        required=True,
        metavar="URL",
        help="as for fly: udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT (e.g. ArduPilot "
        "SITL's 5760), /dev/ttyUSB0,57600, udp://:14550",
    )
    watch.add_argument("--rerun", metavar="SPEC", help=RERUN_HELP)
    watch.add_argument(
        "--duration", type=positive_float, metavar="S", help="stop after S seconds (wall clock)"
    )
    watch.add_argument(
        "--system",
        type=positive_int,
        metavar="N",
        help="watch system N (default: the first autopilot heartbeat's)",
    )
    watch.add_argument(
        "--request-rates",
        type=positive_float,
        nargs="?",
        const=50.0,
        metavar="HZ",
        help="ask the autopilot for message intervals (SET_MESSAGE_INTERVAL): ATTITUDE, "
        "LOCAL_POSITION_NED, ATTITUDE_TARGET and POSITION_TARGET_LOCAL_NED at HZ (default 50), "
        "SYS_STATUS, BATTERY_STATUS, GPS_RAW_INT, EXTENDED_SYS_STATE and ESTIMATOR_STATUS "
        "(ArduPilot: EKF_STATUS_REPORT) at 2 Hz. Off by default: it changes the link's streams "
        "for everyone on it",
    )
    watch.add_argument(
        "--signing-key-file",
        metavar="PATH",
        help=f"MAVLink 2 signing key (default: ${KEY_ENV} if set): drop frames with bad "
        "signatures or replayed timestamps (without a key, signed frames are shown unverified)",
    )
    watch.add_argument(
        "--require-signed", action="store_true", help="with a key, drop unsigned frames too"
    )
    watch.add_argument(
        "--json", metavar="PATH|-", help="also write the report as JSON to PATH or stdout ('-')"
    )
    watch.set_defaults(func=_cmd_watch)

    demo = sub.add_parser(
        "demo",
        help="fly the paper square against the bundled mock (lockstep, real UDP)",
        description="Start the bundled SITL mock in lockstep, fly the paper square over UDP on "
        "127.0.0.1 exactly as `fly` would, land, and print the metrics from the mock's ground "
        "truth and from the client's telemetry.",
    )
    _flight_options(demo, autopilot_choices=("px4", "ardupilot"), autopilot_default="px4")
    demo.add_argument(
        "--scenario",
        metavar="FILE|NAME",
        help="the mock's scenario YAML (plant, disturbances, onboard loop) or a bundled one's "
        "name; default: the flavour's SITL, px4_sih (PX4 SIH's airframe, EKF2's estimate, "
        "PX4's attitude and rate loops) or arducopter_sitl (ArduCopter SITL's quad, EKF3, "
        "AC_AttitudeControl). `--scenario paper --gains paper` is the paper's own world: its "
        "4 kg model and the super-twisting inner loop",
    )
    demo.add_argument(
        "--onboard",
        choices=("auto", "sta", "pid", "atc", "se3"),
        default="auto",
        help="the mock's onboard attitude loop: auto (default) is the scenario's `onboard` if "
        "it names a stack's (pid: PX4's, atc: ArduCopter's), else the outer loop's own (sta, "
        "the super-twisting law, under smc; pid under pid; se3 under se3). --gains reaches "
        "the mock only when it flies the outer loop's own",
    )
    demo.add_argument("--seed", type=non_negative_int, help="the mock's noise seed")
    demo.add_argument(
        "--faults",
        metavar="FILE",
        help="a fault mix for the mock (configs/faults/*.yaml: link impairments, glitches, "
        "gusts, rotor loss)",
    )
    demo.add_argument("--verbose", action="store_true", help="print the flight's progress")
    demo.set_defaults(func=_cmd_demo)

    golden_cmd = sub.add_parser(
        "golden",
        help="write the inner law's golden vectors for the onboard C core",
        description="Fly the paper square in closed loop with the Python inner law (Z, attitude, "
        "mixer) under Table II's, the tuned and an integral-surface gain set, and run scripted "
        "edge cases (clips, refusals, resets, yaw wrap); write every call's inputs and outputs "
        "as DIR/NAME.smcv with DIR/index.txt, the vectors onboard/tests/test_golden.c and "
        "tests/test_onboard_core.py check the C core against (format: smc_offboard/golden.py).",
    )
    golden_cmd.add_argument("--out", required=True, metavar="DIR", help="output directory")
    golden_cmd.add_argument(
        "--duration",
        type=positive_float,
        metavar="S",
        help="cut the closed-loop runs to S seconds (default: the whole 50 s square; the "
        "committed onboard/tests/vectors/ use 8)",
    )
    golden_cmd.set_defaults(func=_cmd_golden)
    return parser


def _engine_options(parser: argparse.ArgumentParser) -> None:
    """Where a campaign's batches run (campaign, tune)."""
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        help="run on Dask: 'local' starts a LocalCluster on 127.0.0.1 with --workers processes; "
        "an address (tcp://HOST:8786) uses that scheduler, whose workers need smc_offboard "
        "installed. Needs pip install 'smc_offboard[campaign]'",
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        help="local processes (default: one per core; 1 runs in this process)",
    )
    parser.add_argument(
        "--batch-size",
        type=positive_int,
        default=250,
        help="vehicles stepped together per task (default %(default)s; more is faster per "
        "member and uses about 1 MB per member)",
    )


def _flight_options(
    parser: argparse.ArgumentParser,
    autopilot_choices=("auto", "px4", "ardupilot"),
    autopilot_default: str = "auto",
) -> None:
    parser.add_argument(
        "--autopilot",
        choices=autopilot_choices,
        default=autopilot_default,
        help=f"autopilot flavour (default {autopilot_default}"
        + (": from the heartbeat)" if autopilot_default == "auto" else ")"),
    )
    parser.add_argument(
        "--config",
        metavar="FILE",
        help=f"fly configuration YAML (default {default_fly_config_path()})",
    )
    parser.add_argument(
        "--gains",
        metavar="FILE|NAME",
        help="controller gains YAML, or a bundled set's name (paper: Table II; tuned: the "
        "paper-model tune; px4, ardupilot: tuned over that autopilot's own loop), flown on "
        "any autopilot instead of the configuration's. Without it the SMC flies the "
        "configuration's autopilot_gains: configs/gains/px4.yaml on PX4, ardupilot.yaml on "
        "ArduPilot. demo gives it to the mock's onboard loop too when that is the outer "
        "loop's own",
    )
    parser.add_argument(
        "--mission",
        metavar="NAME|FILE",
        help="paper_square, hover, or a YAML trajectory (kind: waypoints …)",
    )
    parser.add_argument(
        "--controller",
        choices=(*CONTROLLER_TYPES, AUTOPILOT),
        help="outer loop (overrides controller_type): smc, the PX4-style pid, the geometric "
        "se3 (Lee et al. 2010), or autopilot: "
        "no outer loop here, the reference (position, velocity, acceleration, yaw) goes to "
        "the autopilot's own position controller as SET_POSITION_TARGET_LOCAL_NED (PX4 "
        "OFFBOARD; ArduCopter GUIDED after a NAV_TAKEOFF), the baseline to compare against",
    )
    parser.add_argument("--rerun", metavar="SPEC", help=RERUN_HELP)
    parser.add_argument(
        "--latency",
        type=non_negative_float,
        metavar="S",
        help="round-trip link latency to predict across, seconds (overrides link.latency_s; "
        "e.g. 0.04 for 20 ms each way)",
    )
    parser.add_argument(
        "--signing-key-file",
        metavar="PATH",
        help="MAVLink 2 signing key (32 raw bytes or 64 hex digits; default: "
        f"${KEY_ENV} if set): sign everything sent, drop telemetry with bad signatures or "
        "replayed timestamps",
    )
    parser.add_argument(
        "--require-signed",
        action="store_true",
        help="with a signing key, also drop unsigned telemetry",
    )
    parser.add_argument(
        "--json", metavar="PATH|-", help="also write the report as JSON to PATH or stdout ('-')"
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of `smc-offboard`."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"smc-offboard: configuration error: {exc}", file=sys.stderr)
        return 2
    except (LinkError, SigningError, RerunSpecError) as exc:
        print(f"smc-offboard: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("smc-offboard: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
