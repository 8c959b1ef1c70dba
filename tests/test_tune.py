"""`smc-offboard tune`: the optimizer on a toy objective, the objective, the tuning file's
validation, and a small search end to end whose gains YAML loads."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest

from smc_offboard.campaign.tune import (
    Objective,
    Optimizer,
    Parameter,
    load_tune,
    optimize,
)
from smc_offboard.cli import main
from smc_offboard.config import ConfigError, bundled_configs_dir, load
from smc_offboard.control.gains import ControllerParams
from smc_offboard.control.pid_position import PidParams
from smc_offboard.controllers import load_gains

CONFIGS = bundled_configs_dir()
TUNING = CONFIGS / "campaigns" / "tuning.yaml"


def test_differential_evolution_finds_a_known_optimum() -> None:
    # GIVEN a toy cost with its minimum at k = 0.3 (searched in log) and b = -1.2 (linear),
    # plus ripples with local minima WHEN optimized THEN the minimum is found.
    params = [Parameter(("k",), 0.01, 10.0, True), Parameter(("b",), -5.0, 5.0, False)]
    calls = []

    def cost(population: np.ndarray) -> np.ndarray:
        calls.append(len(population))
        k, b = np.exp(population[:, 0]), population[:, 1]
        return np.log(k / 0.3) ** 2 + (b + 1.2) ** 2 + 0.3 * np.sin(5.0 * (b + 1.2)) ** 2

    generations = []
    x, value = optimize(
        cost,
        params,
        Optimizer(popsize=10, maxiter=60, seed=3),
        on_generation=lambda k, best, c: generations.append((k, c)),
    )
    assert math.exp(x[0]) == pytest.approx(0.3, rel=1e-2)
    assert x[1] == pytest.approx(-1.2, abs=1e-2)
    assert value == pytest.approx(0.0, abs=1e-3)
    assert all(n == 20 for n in calls)  # the whole population per call: one batch
    assert [k for k, _ in generations] == list(range(1, len(generations) + 1))
    assert all(a[1] >= b[1] for a, b in itertools.pairwise(generations))


def test_the_objective_weighs_mean_max_and_chattering_over_budget() -> None:
    objective = Objective(max_weight=0.5, chattering_budget_n=1.0, chattering_weight=0.2)
    row = {
        "failure": "",
        "mean_position_error_m": 0.02,
        "max_position_error_m": 0.1,
        "chattering_p2p_n": 1.5,
    }
    assert objective.cost(row) == pytest.approx(0.02 + 0.05 + 0.1)
    assert objective.cost({**row, "chattering_p2p_n": 0.5}) == pytest.approx(0.07)
    assert objective.cost({**row, "failure": "diverged"}) == objective.failure_cost
    assert objective.cost({**row, "mean_position_error_m": math.nan}) == objective.failure_cost


def _tuning_file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "tune.yaml"
    path.write_text(f"campaign: {TUNING}\n" + body, encoding="utf-8")
    return path


SMALL = """members: [0, 3]
duration_s: 7
parameters:
  - {keys: [gains.x.kp, gains.y.kp], range: [0.5, 8.0], log: true}
  - {keys: [gains.z.k1], range: [0.01, 5.0]}
optimizer: {popsize: 2, maxiter: 2, seed: 4}
"""


def test_the_bundled_tuning_file_loads() -> None:
    spec = load_tune(CONFIGS / "tuning" / "smc.yaml")
    assert spec.members == tuple(range(8))
    assert len(spec.parameters) == 15
    assert all(p.lo <= p.from_search(x) <= p.hi for p, x in zip(spec.parameters, spec.start()))


def _budget(spec) -> int:
    runs = len(spec.parameters) * spec.optimizer.popsize
    return runs * (spec.optimizer.maxiter + 1) * len(spec.members)


@pytest.mark.parametrize(("name", "count"), [("pid", 12), ("se3", 8)])
def test_the_baselines_are_tuned_as_the_smc_is(name: str, count: int) -> None:
    # The same campaign, training members, objective, optimizer and budget: 18,432 runs to the
    # SMC's 18,600 (populations of 72 and 75: no whole number of generations matches exactly).
    smc = load_tune(CONFIGS / "tuning" / "smc.yaml")
    spec = load_tune(CONFIGS / "tuning" / f"{name}.yaml")
    assert spec.controller_type == name and len(spec.parameters) == count
    assert spec.campaign == smc.campaign and spec.members == smc.members
    assert spec.objective == smc.objective
    assert (spec.optimizer.seed, spec.optimizer.maxiter) == (smc.optimizer.seed, 31)
    assert _budget(smc) == 18_600 and _budget(spec) == 18_432
    assert all(p.lo <= p.from_search(x) <= p.hi for p, x in zip(spec.parameters, spec.start()))


def test_a_pid_search_tunes_tuple_elements_and_writes_a_pid_gains_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    body = """controller: pid
members: [0]
duration_s: 5
parameters:
  - {keys: [position.xy_p], range: [0.5, 2.0]}
  - {keys: ["attitude.rate_p[0]", "attitude.rate_p[1]"], range: [0.05, 0.3], log: true}
optimizer: {popsize: 2, maxiter: 1, seed: 4}
"""
    out = tmp_path / "pid.yaml"
    args = ["tune", "--config", str(_tuning_file(tmp_path, body)), "--out", str(out)]
    assert main([*args, "--workers", "1"]) == 0
    assert "controller: pid" in out.read_text(encoding="utf-8")
    pid = load_gains("pid", out)
    assert 0.05 <= pid.attitude.rate_p[0] == pid.attitude.rate_p[1] <= 0.3
    assert pid.attitude.rate_p[2] == PidParams().attitude.rate_p[2]
    assert 0.5 <= pid.position.xy_p <= 2.0
    capsys.readouterr()


@pytest.mark.parametrize(
    ("body", "key"),
    [
        ("controller: lqr\n", "controller"),
        ("controller: pid\nparameters: [{keys: ['attitude.rate_p[3]'], range: [1, 2]}]\n", "has 3"),
        ("controller: pid\nparameters: [{keys: ['position.xy_p[0]'], range: [1, 2]}]\n", "tuple"),
        ("controller: se3\nparameters: [{keys: [gains.x.kp], range: [1, 2]}]\n", "no key"),
    ],
)
def test_bad_baseline_tuning_files_are_refused(tmp_path: Path, body: str, key: str) -> None:
    with pytest.raises(ConfigError, match=key):
        load_tune(_tuning_file(tmp_path, "members: 1\n" + body))


def test_a_small_search_writes_gains_that_load_and_is_repeatable(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = _tuning_file(tmp_path, SMALL)
    bodies = []
    for workers in (1, 2):
        out = tmp_path / f"gains{workers}.yaml"
        assert (
            main(["tune", "--config", str(config), "--out", str(out), "--workers", str(workers)])
            == 0
        )
        err = capsys.readouterr().err
        assert err.count("generation ") == 2  # one line per generation
        params = load(ControllerParams, out)
        assert 0.5 <= params.gains.x.kp == params.gains.y.kp <= 8.0
        assert 0.01 <= params.gains.z.k1 <= 5.0
        text = out.read_text(encoding="utf-8")
        header = [line for line in text.splitlines() if line.startswith("#")]
        assert any("training set" in line and "[7000, 7003]" in line for line in header)
        assert any("objective" in line and "0.25" in line for line in header)
        assert any("seed 4" in line for line in header)
        bodies.append([line for line in text.splitlines() if not line.startswith("#")])
    assert bodies[0] == bodies[1]  # the same gains on one worker or two


ONE = "members: 2\nparameters: [{keys: [gains.x.kp], range: [1, 2]}]\n"


@pytest.mark.parametrize(
    ("body", "key"),
    [
        ("members: 2\nparameters: []\n", "parameters"),
        ("members: 0\nparameters: [{keys: [gains.x.kp], range: [1, 2]}]\n", "members"),
        (
            "members: 2\nparameters: [{keys: [gains.x.kp], range: [2, 1]}]\n",
            r"parameters\[0\]\.range",
        ),
        (
            "members: 2\nparameters: [{keys: [gains.x.nope], range: [1, 2]}]\n",
            r"parameters\[0\]\.keys",
        ),
        (
            "members: 2\nparameters: [{keys: [gains.z.integral_form], range: [1, 2]}]\n",
            r"parameters\[0\]\.keys",
        ),
        (
            "members: 2\nparameters: [{keys: [gains.x.delta0], range: [0.5, 2]}]\n",
            r"parameters\[0\]\.range",
        ),
        (
            "members: 2\nparameters: [{keys: [gains.x.ki], range: [0, 2], log: true}]\n",
            r"parameters\[0\]\.range",
        ),
        (
            "members: 2\nparameters: [{keys: [gains.x.kp], range: [1, 2]}, "
            "{keys: [gains.x.kp], range: [1, 2]}]\n",
            r"parameters\[1\]\.keys",
        ),
        (
            f"{ONE}optimizer: {{popsize: 0}}\n",
            "optimizer.popsize",
        ),
        (
            f"{ONE}objective: {{bogus: 1}}\n",
            "objective",
        ),
        ("members: 2\nparameters: [{keys: [gains.x.kp], range: [1, 2]}]\nextra: 1\n", "extra"),
    ],
)
def test_bad_tuning_files_are_refused_naming_the_key(tmp_path: Path, body: str, key: str) -> None:
    path = _tuning_file(tmp_path, body)
    with pytest.raises(ConfigError, match=key) as info:
        load_tune(path)
    assert str(path) in str(info.value)


def test_the_command_refuses_a_bad_file_with_exit_2(tmp_path: Path) -> None:
    path = _tuning_file(tmp_path, "members: 2\nparameters: []\n")
    out = tmp_path / "gains.yaml"
    assert main(["tune", "--config", str(path), "--out", str(out)]) == 2
    assert not out.exists()


def test_campaign_and_simulate_fly_a_gains_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # GIVEN a campaign flown with --gains WHEN its member is replayed with the same --gains
    # THEN the metrics agree, and differ from the campaign's own gains.
    gains = CONFIGS / "gains" / "paper.yaml"
    campaign = CONFIGS / "campaigns" / "tuning.yaml"
    tables = {}
    for name, extra in (("own", []), ("paper", ["--gains", str(gains)])):
        out = tmp_path / name
        args = ["campaign", "--config", str(campaign), "--n", "1", "--controller", "smc"]
        args += ["--duration", "7", "--workers", "1", "--out", str(out), *extra]
        assert main(args) == 0
        summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        tables[name] = summary["summary"]["smc"]["worst"][0]
    capsys.readouterr()
    assert tables["own"]["max_position_error_m"] != tables["paper"]["max_position_error_m"]
    replay = tables["paper"]["replay"].split()[1:]
    assert "--gains" in replay
    assert main([*replay, "--json", "-"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["max_position_error_m"] == tables["paper"]["max_position_error_m"]


def test_the_autopilot_pairings_tune_from_a_start_file_over_the_stacks_loops() -> None:
    # GIVEN the bundled per-autopilot tuning files WHEN loaded THEN they fly the SITL
    # scenarios (PX4's loop, ArduCopter's) and start from the paper-model tune, not from the
    # scenario's own gains; only the outer loop's gains are searched.
    tuned = load_gains("smc", CONFIGS / "gains" / "tuned.yaml")
    for name, onboard in (("px4", "pid"), ("ardupilot", "atc")):
        spec = load_tune(CONFIGS / "tuning" / f"{name}.yaml")
        assert spec.campaign.base.onboard == onboard
        assert spec.gains() == tuned
        assert spec.controller(spec.start()) == tuned
        assert {k.split(".")[1] for p in spec.parameters for k in p.keys} == {"x", "y", "z"}


def test_the_shipped_autopilot_gains_are_the_tunes_output() -> None:
    # The headers name the tuning file that wrote them, and they keep the sliding-mode
    # structure: a switching gain and the paper's N(S).
    for name in ("px4", "ardupilot"):
        path = CONFIGS / "gains" / f"{name}.yaml"
        header = path.read_text().splitlines()[:3]
        assert f"--config configs/tuning/{name}.yaml --out configs/gains/{name}.yaml" in header[1]
        gains = load_gains("smc", path).gains
        assert gains.x == gains.y and gains.x.k1 > 0.0 and gains.z.k1 > 0.0 and gains.z.k3 > 0.0


def test_a_start_file_that_is_not_a_path_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(
        f"campaign: {TUNING}\nstart: 3\nmembers: 1\n"
        "parameters:\n  - {keys: [gains.x.kp], range: [0.5, 8.0]}\n"
    )
    with pytest.raises(ConfigError, match="start"):
        load_tune(path)
