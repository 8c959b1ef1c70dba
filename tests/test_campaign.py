"""Batch simulation and campaigns: batch members equal single runs, campaigns replay, local and
Dask agree, failures are recorded, bad files are refused before any work."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from smc_offboard.campaign import engine, report
from smc_offboard.campaign.spec import load_campaign
from smc_offboard.cli import main
from smc_offboard.config import ConfigError, bundled_configs_dir, load
from smc_offboard.sim.metrics import Metrics
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import ExitStatus, MemberResult, simulate, simulate_batch

CONFIGS = bundled_configs_dir()
PAPER = CONFIGS / "scenarios" / "paper.yaml"
ROBUSTNESS = CONFIGS / "campaigns" / "robustness.yaml"
TRAJECTORIES = CONFIGS / "campaigns" / "trajectories.yaml"


def _same(a: Metrics, b: Metrics) -> bool:
    """Equal to the last bit, NaN equal to NaN."""
    return all(
        (math.isnan(x) and math.isnan(y)) or x == y
        for x, y in zip(dataclasses.astuple(a), dataclasses.astuple(b))
    )


def _varied(base: Scenario, i: int) -> Scenario:
    kinds = ("paper_square", "circle", "figure_eight", "paper_square", "hover")
    return dataclasses.replace(
        base,
        seed=100 + i,
        plant=dataclasses.replace(
            base.plant, mass_scale=0.85 + 0.07 * i, inertia_scale=1.2 - 0.1 * i, thrust_scale=1.02
        ),
        disturbances=dataclasses.replace(
            base.disturbances, wind_n=1.0 * i, wind_dir_deg=40.0 * i, gust_n=2.0, gust_start_s=2.0
        ),
        trajectory=dataclasses.replace(base.trajectory, kind=kinds[i % len(kinds)], hover_s=1.0),
        sensor_delay_s=0.002 * (i % 3),
        initial_offset_ned=(0.1 * i, -0.05 * i, 0.02),
    )


@pytest.mark.parametrize("controller", ["smc", "pid"])
def test_the_batch_of_one_equals_the_single_run(controller: str) -> None:
    scenario = dataclasses.replace(load(Scenario, PAPER), controller_type=controller)
    single = simulate(scenario, duration_s=8.0)
    (member,) = simulate_batch([scenario], duration_s=8.0)
    assert member.exit_status is single.exit_status is ExitStatus.COMPLETED
    assert member.sim_time_s == single.sim_time_s
    assert _same(member.metrics, single.metrics)
    assert math.isfinite(single.metrics.mean_position_error_m)


@pytest.mark.parametrize("controller", ["smc", "pid"])
def test_each_member_of_a_mixed_batch_equals_its_single_run(controller: str) -> None:
    base = dataclasses.replace(load(Scenario, PAPER), controller_type=controller)
    scenarios = [_varied(base, i) for i in range(5)]
    members = simulate_batch(scenarios, duration_s=8.0)
    errors = set()
    for scenario, member in zip(scenarios, members):
        single = simulate(scenario, duration_s=8.0)
        assert member.exit_status is single.exit_status
        assert member.seed == single.seed
        assert _same(member.metrics, single.metrics), (scenario.trajectory.kind, member, single)
        errors.add(member.metrics.mean_position_error_m)
    assert len(errors) == 5  # the members really differ


def test_a_diverging_member_is_retired_with_its_reason_and_the_rest_fly_on() -> None:
    base = load(Scenario, PAPER)
    heavy = dataclasses.replace(base, plant=dataclasses.replace(base.plant, mass_scale=3.0))
    members = simulate_batch([base, heavy, base], seeds=[1, 2, 3], duration_s=8.0)
    assert [m.exit_status for m in members] == [
        ExitStatus.COMPLETED,
        ExitStatus.DIVERGED,
        ExitStatus.COMPLETED,
    ]
    assert "exceeds 20.0 m" in members[1].reason
    assert members[1].sim_time_s < 8.0
    single = simulate(heavy, seed=2, duration_s=8.0)
    assert single.reason == members[1].reason and single.sim_time_s == members[1].sim_time_s


def test_batches_refuse_members_that_differ_in_rates() -> None:
    base = load(Scenario, PAPER)
    other = dataclasses.replace(base, rates=dataclasses.replace(base.rates, outer_hz=50.0))
    with pytest.raises(ValueError, match="rates"):
        simulate_batch([base, other])


def test_members_are_reproducible_from_their_seed_and_within_bounds() -> None:
    campaign = load_campaign(ROBUSTNESS)
    first, drawn = campaign.member(1234)
    again, drawn_again = campaign.member(1234)
    _, drawn_other = campaign.member(1235)
    assert first == again and drawn == drawn_again
    assert drawn != drawn_other
    assert first.seed == 1234
    assert 0.8 <= first.plant.mass_scale <= 1.2
    assert first.plant.mass_scale == drawn["plant.mass_scale"]
    assert 0.9 <= first.plant.thrust_scale <= 1.1
    assert first.sensor_delay_s in (0.0, 0.002, 0.004, 0.01)
    assert all(abs(v) <= 0.3 for v in first.initial_offset_ned)


def test_random_waypoints_become_concrete_waypoints() -> None:
    campaign = load_campaign(TRAJECTORIES)
    kinds = {}
    for seed in range(5000, 5030):
        scenario, drawn = campaign.member(seed)
        kinds[drawn["trajectory.kind"]] = scenario
    assert set(kinds) == {"paper_square", "circle", "figure_eight", "random_waypoints"}
    waypoints = kinds["random_waypoints"].trajectory
    assert waypoints.kind == "waypoints" and len(waypoints.waypoints) == 6
    assert waypoints.build().duration_s == pytest.approx(5.0 + 5 * 8.0)


def test_a_campaign_member_replayed_alone_gives_the_campaign_metrics(
    capsys: pytest.CaptureFixture[str],
) -> None:
    campaign = load_campaign(ROBUSTNESS)
    rows = engine.run_campaign(campaign, 3, ("smc", "pid"), workers=1, duration_s=8.0)
    assert [(r["controller"], r["member"]) for r in rows] == [
        ("smc", 0),
        ("smc", 1),
        ("smc", 2),
        ("pid", 0),
        ("pid", 1),
        ("pid", 2),
    ]
    for row in (rows[1], rows[5]):
        code = main(
            [
                "simulate",
                "--config",
                str(ROBUSTNESS),
                "--seed",
                str(row["seed"]),
                "--controller",
                row["controller"],
                "--duration",
                "8",
                "--json",
                "-",
            ]
        )
        assert code == 0
        replay = json.loads(capsys.readouterr().out)
        for key in ("mean_position_error_m", "max_position_error_m", "chattering_p2p_n"):
            assert replay[key] == pytest.approx(row[key], rel=0.0, abs=1e-9)


def _table(rows: list[dict], path: Path) -> bytes:
    report.write_table(rows, path)
    return path.read_bytes()


def test_local_processes_and_dask_give_identical_tables(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    campaign = load_campaign(TRAJECTORIES)
    args = {"n": 4, "controllers": ("smc", "pid"), "duration_s": 6.0, "batch_size": 2}
    here = _table(engine.run_campaign(campaign, workers=1, **args), tmp_path / "here.csv")
    pool = _table(engine.run_campaign(campaign, workers=2, **args), tmp_path / "pool.csv")
    dask = _table(
        engine.run_campaign(campaign, workers=1, dask="local", **args), tmp_path / "dask.csv"
    )
    assert here == pool == dask
    assert here.count(b"\n") == 1 + 8


def test_failures_are_classified(tmp_path: Path) -> None:
    path = tmp_path / "c.yaml"
    path.write_text(
        f"scenario: {PAPER}\nseed: 13\ndraws:\n  plant.mass_scale: {{choice: [1.0, 3.0]}}\n",
        encoding="utf-8",
    )
    campaign = load_campaign(path)
    rows = engine.run_campaign(campaign, 6, ("smc",), workers=1, duration_s=6.0)
    heavy = [r for r in rows if r["plant.mass_scale"] == 3.0]
    light = [r for r in rows if r["plant.mass_scale"] == 1.0]
    assert heavy and light
    assert all(r["failure"] == "diverged" and "exceeds" in r["reason"] for r in heavy)
    assert all(r["failure"] == "" and r["status"] == "completed" for r in light)
    summary = report.summarize(rows, "replay {seed} {controller}")["smc"]
    assert summary["failures"]["diverged"] == len(heavy)
    assert summary["failure_rate"] == pytest.approx(len(heavy) / 6)
    assert summary["worst"][0]["failure"] == "diverged"
    nominal = Metrics(0.1, 0.1, 0.2, 0.0, 1.0, saturated_s=2.5)
    done = MemberResult(ExitStatus.COMPLETED, "", 50.0, 1, nominal)
    assert engine.member_row(0, "smc", {}, done, max_saturated_s=1.0)["failure"] == "saturated"
    assert engine.member_row(0, "smc", {}, done, max_saturated_s=3.0)["failure"] == ""


BAD = [
    ("draws:\n  plant.mass_scale: {beta: [1, 2]}\n", "draws.plant.mass_scale", "beta"),
    ("draws:\n  plant.mass_scale: {uniform: [-0.5, 1.2]}\n", "lower bound", "outside"),
    ("draws:\n  plant.vehicle.mass_kg: {uniform: [-1.0, 5.0]}\n", "mass_kg", "outside"),
    ("draws:\n  plant.mass_scale: {uniform: [1.2, 0.8]}\n", "mass_scale", "above"),
    ("draws:\n  plant.mass: {uniform: [1, 2]}\n", "draws.plant.mass", "no key 'mass'"),
    ("draws:\n  plant.mass_scale: {normal: [1.0, 0.1]}\n", "mass_scale", "needs clip"),
    ("draws:\n  plant.mass_scale: {normal: [1.0, -0.1], clip: [0.5, 1.5]}\n", "normal", "negative"),
    ("draws:\n  trajectory.kind: {choice: [square]}\n", "trajectory.kind", "not one of"),
    ("draws:\n  trajectory.kind: {uniform: [0, 1]}\n", "trajectory.kind", "choice"),
    ("draws:\n  plant: {uniform: [0, 1]}\n", "draws.plant", "group"),
    ("draw:\n  plant.mass_scale: 1.0\n", "draw", "unknown key"),
    ("seed: -3\ndraws: {}\n", "seed", "≥ 0"),
]


@pytest.mark.parametrize(("text", "where", "what"), BAD)
def test_bad_campaign_files_are_refused_naming_the_key(
    tmp_path: Path, text: str, where: str, what: str
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(f"scenario: {PAPER}\n" + text, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_campaign(path)
    message = str(err.value)
    assert str(path) in message and where in message and what in message


def test_the_command_refuses_a_bad_file_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("draws:\n  plant.mass_scale: {uniform: [-1, 1]}\n", encoding="utf-8")
    out = tmp_path / "out"
    assert main(["campaign", "--config", str(path), "--n", "10", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "configuration error" in err and "plant.mass_scale" in err
    assert not out.exists()


def test_the_command_writes_table_summary_and_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "out"
    argv = ["campaign", "--config", str(ROBUSTNESS), "--n", "3", "--duration", "6"]
    assert main([*argv, "--workers", "1", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "runs/s" in captured.err and "ETA" in captured.err
    assert "failure rate" in captured.out
    lines = (out / "members.csv").read_text(encoding="utf-8").splitlines()
    assert len(lines) == 1 + 6 and "plant.mass_scale" in lines[0]
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    smc = summary["summary"]["smc"]
    assert smc["members"] == 3 and set(smc["metrics"]["mean_position_error_m"]) == {
        "mean",
        "p50",
        "p95",
        "p99",
        "max",
    }
    assert "--seed 1000" in " ".join(w["replay"] for w in smc["worst"])
    png = (out / "errors.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_plan_splits_members_evenly_and_feeds_every_worker() -> None:
    tasks = engine.plan(1000, ("smc", "pid"), 250, 2)
    assert [len(t.members) for t in tasks] == [250] * 8
    tasks = engine.plan(10, ("smc",), 250, 2)
    assert [len(t.members) for t in tasks] == [5, 5]
    members = sorted(m for t in engine.plan(7, ("smc",), 3, 1) for m in t.members)
    assert members == list(range(7))


def test_steady_wind_and_gust_forces() -> None:
    from smc_offboard.sim.disturbances import steady_force
    from smc_offboard.sim.scenario import DisturbanceParams

    params = DisturbanceParams(
        wind_n=3.0, wind_dir_deg=90.0, gust_n=2.0, gust_start_s=1.0, gust_length_s=2.0
    )
    t = np.array([0.5, 1.0, 2.0, 3.0, 3.5])
    force = steady_force(params, t)
    assert force[:, 0] == pytest.approx([0.0, 0.0, 0.0, 0.0, 0.0], abs=1e-12)
    assert force[:, 1] == pytest.approx([3.0, 3.0, 5.0, 3.0, 3.0])  # the gust points east too
    assert force[:, 2] == pytest.approx(0.0)
