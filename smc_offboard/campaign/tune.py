"""Gain tuning: differential evolution over a campaign's training members.

A tuning file names a campaign and the members it trains on, the controller keys to tune with
their ranges (keys in one entry share a value: X with Y, roll with pitch), the objective and
the optimizer's settings, and optionally the gains file to start from (`start`; else the
campaign's base scenario's). Each generation's population flies as batches through the campaign
engine (this process, local processes or Dask); a candidate's cost is the mean over its
members of `mean error + max_weight × max error + chattering_weight × chattering over budget`,
or `failure_cost` for a member that diverges, is refused or saturates.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.optimize import differential_evolution

from smc_offboard.campaign.engine import Runner, Task
from smc_offboard.campaign.spec import Campaign, load_campaign, replace_key
from smc_offboard.config import (
    ConfigError,
    convert,
    field_at,
    from_mapping,
    read_yaml,
    split_index,
)
from smc_offboard.controllers import controller, controller_names, with_gains
from smc_offboard.params import param


@dataclass(frozen=True)
class Objective:
    """The cost of one candidate on one member; a candidate's cost is the mean over members."""

    max_weight: float = param(0.25, "1", "weight of the max position error beside the mean", lo=0.0)
    chattering_budget_n: float = param(1.0, "N", "chattering that costs nothing", lo=0.0)
    chattering_weight: float = param(
        0.05, "m/N", "cost per newton of chattering above the budget", lo=0.0
    )
    failure_cost: float = param(
        10.0, "m", "cost of a member that diverges, is refused or saturates", lo=0.0
    )

    def cost(self, row: dict[str, Any]) -> float:
        """One member's cost from its campaign row."""
        if row["failure"]:
            return self.failure_cost
        over = max(0.0, row["chattering_p2p_n"] - self.chattering_budget_n)
        value = (
            row["mean_position_error_m"]
            + self.max_weight * row["max_position_error_m"]
            + self.chattering_weight * over
        )
        return value if math.isfinite(value) else self.failure_cost


@dataclass(frozen=True)
class Optimizer:
    """scipy's differential_evolution settings (strategy best1bin, deferred updating)."""

    popsize: int = param(5, "", "population = popsize × number of parameters", lo=1)
    maxiter: int = param(30, "", "generations after the initial one, at most", lo=0)
    seed: int = param(0, "", "the optimizer's random seed", lo=0)
    mutation_lo: float = param(0.5, "", "dithered mutation factor, lower end", lo=0.0, hi=2.0)
    mutation_hi: float = param(1.0, "", "dithered mutation factor, upper end", lo=0.0, hi=2.0)
    recombination: float = param(0.7, "", "crossover probability", lo=0.0, hi=1.0)
    tol: float = param(0.0, "", "stop when the population's cost spread ≤ tol × |mean|", lo=0.0)


@dataclass(frozen=True)
class Parameter:
    """One tuned value: the controller keys that share it and its range (log: search log x)."""

    keys: tuple[str, ...]
    lo: float
    hi: float
    log: bool

    @property
    def name(self) -> str:
        """The entry's label: its first key, with ` (+k)` for the keys that share it."""
        extra = len(self.keys) - 1
        return self.keys[0] + (f" (+{extra})" if extra else "")

    def to_search(self, value: float) -> float:
        """The optimizer's coordinate of `value`."""
        return math.log(value) if self.log else value

    def from_search(self, x: float) -> float:
        """The value at the optimizer's coordinate `x`."""
        return math.exp(x) if self.log else x


@dataclass(frozen=True)
class TuneSpec:
    """A validated tuning file."""

    file: Path | None
    campaign: Campaign
    controller_type: str
    members: tuple[int, ...]
    parameters: tuple[Parameter, ...]
    objective: Objective
    optimizer: Optimizer
    duration_s: float | None
    max_saturated_s: float

    def start(self) -> np.ndarray:
        """The base scenario's values, clipped into range: the first member of generation 0."""
        params = self.gains()
        x = []
        for p in self.parameters:
            value = _get(params, p.keys[0])
            x.append(p.to_search(min(max(value, p.lo), p.hi)))
        return np.array(x)

    def overrides(self, x: Sequence[float]) -> tuple[tuple[str, Any], ...]:
        """The scenario keys a candidate at `x` sets."""
        out = []
        for p, xi in zip(self.parameters, x):
            value = p.from_search(float(xi))
            out.extend((f"{self.field}.{key}", value) for key in p.keys)
        return tuple(out)

    @property
    def field(self) -> str:
        """The scenario key that holds the tuned controller's gains (`controller`, `pid`,
        `gains.NAME`): every tuned key is one of its keys."""
        return controller(self.controller_type).key

    def gains(self) -> Any:
        """The base scenario's gains of the tuned controller."""
        return controller(self.controller_type).gains_of(self.campaign.base)

    def controller(self, x: Sequence[float]) -> Any:
        """The base gains with the candidate at `x` applied."""
        params = self.gains()
        for key, value in self.overrides(x):
            params = replace_key(params, key.removeprefix(f"{self.field}."), value)
        return params


KNOWN = (
    "campaign",
    "controller",
    "members",
    "parameters",
    "objective",
    "optimizer",
    "duration_s",
    "max_saturated_s",
    "start",
)


def load_tune(path: str | Path) -> TuneSpec:
    """Read and validate a tuning file (errors name the file and the key)."""
    path = Path(path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(path, "", "a tuning file is a mapping (campaign, members, parameters)")
    unknown = sorted(str(k) for k in data if k not in KNOWN)
    if unknown:
        raise ConfigError(path, unknown[0], f"unknown key (known: {', '.join(KNOWN)})")
    if not isinstance(data.get("campaign"), str):
        raise ConfigError(path, "campaign", "expected the path of a campaign file")
    campaign = load_campaign(path.parent / data["campaign"])
    controller_type = data.get("controller", "smc")
    if controller_type not in controller_names():
        raise ConfigError(
            path,
            "controller",
            f"{controller_type!r} is not one of {', '.join(controller_names())}",
        )
    start = data.get("start")
    if start is not None:
        # The gains generation 0 starts from and the untuned keys keep, instead of the scenario's
        # (whose gains may be the very file this tune writes).
        if not isinstance(start, str):
            raise ConfigError(path, "start", "expected the path of a gains file")
        base = with_gains(campaign.base, controller_type, path.parent / start)
        campaign = dataclasses.replace(campaign, base=base)
    tuned = controller(controller_type)
    # Its gains set in the base scenario (a registered controller's may be its defaults,
    # unset), so each candidate's keys replace values that are there.
    base = tuned.set_gains(campaign.base, tuned.gains_of(campaign.base))
    campaign = dataclasses.replace(campaign, base=base)
    members = data.get("members")
    if isinstance(members, int) and not isinstance(members, bool) and members > 0:
        members = list(range(members))
    if not (
        isinstance(members, list)
        and members
        and all(isinstance(m, int) and not isinstance(m, bool) and m >= 0 for m in members)
    ):
        raise ConfigError(
            path, "members", "expected a count N > 0 (members 0..N-1) or a list of member indices"
        )
    raw = data.get("parameters")
    if not isinstance(raw, list) or not raw:
        raise ConfigError(path, "parameters", "expected a non-empty list of {keys, range}")
    gains_type = tuned.gains_type
    parameters = tuple(
        _parameter(entry, gains_type, path, f"parameters[{i}]") for i, entry in enumerate(raw)
    )
    seen: set[str] = set()
    for i, p in enumerate(parameters):
        for key in p.keys:
            if key in seen:
                raise ConfigError(path, f"parameters[{i}].keys", f"{key!r} is tuned twice")
            seen.add(key)
    duration = convert(float, data.get("duration_s", 0.0), {"lo": 0.0}, path, "duration_s")
    max_saturated = convert(
        float, data.get("max_saturated_s", 1.0), {"lo": 0.0}, path, "max_saturated_s"
    )
    return TuneSpec(
        path,
        campaign,
        controller_type,
        tuple(members),
        parameters,
        from_mapping(Objective, data.get("objective", {}), path, "objective"),
        from_mapping(Optimizer, data.get("optimizer", {}), path, "optimizer"),
        duration or None,
        max_saturated,
    )


def _parameter(entry: Any, gains_type: type, path: Path, where: str) -> Parameter:
    if not isinstance(entry, dict) or set(entry) - {"keys", "range", "log"}:
        raise ConfigError(path, where, "expected {keys: [controller keys], range: [lo, hi], log}")
    keys = entry.get("keys")
    if isinstance(keys, str):
        keys = [keys]
    if not isinstance(keys, list) or not keys or not all(isinstance(k, str) for k in keys):
        raise ConfigError(path, f"{where}.keys", "expected controller keys, e.g. gains.x.kp")
    bounds = entry.get("range")
    if not (
        isinstance(bounds, list)
        and len(bounds) == 2
        and all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bounds)
    ):
        raise ConfigError(path, f"{where}.range", f"expected [lo, hi], got {bounds!r}")
    lo, hi = float(bounds[0]), float(bounds[1])
    if not lo < hi:
        raise ConfigError(path, f"{where}.range", f"lower bound {lo:g} is not below {hi:g}")
    log = entry.get("log", False)
    if not isinstance(log, bool):
        raise ConfigError(path, f"{where}.log", f"expected true or false, got {log!r}")
    if log and lo <= 0.0:
        raise ConfigError(path, f"{where}.range", "a log range needs lo > 0")
    for key in keys:
        tp, meta = field_at(gains_type, key, path, f"{where}.keys")
        if tp is not float:
            raise ConfigError(path, f"{where}.keys", f"{key!r} is not a real-valued gain")
        convert(float, lo, meta, path, f"{where}.range ({key}, lower bound)")
        convert(float, hi, meta, path, f"{where}.range ({key}, upper bound)")
    return Parameter(tuple(keys), lo, hi, log)


def _get(obj: Any, path: str) -> Any:
    for part in path.split("."):
        name, index = split_index(part)
        obj = getattr(obj, name)
        if index is not None:
            obj = obj[index]
    return obj


@dataclass(frozen=True)
class Generation:
    """One generation's report: the best candidate so far and what the generation cost."""

    index: int
    best_cost: float
    best_breakdown: dict[str, float]
    population_median: float
    runs: int
    wall_s: float


@dataclass(frozen=True)
class TuneResult:
    """The best candidate, its controller and how the search went."""

    x: np.ndarray
    cost: float
    breakdown: dict[str, float]
    controller: Any
    generations: int
    runs: int
    wall_s: float


def optimize(
    evaluate: Callable[[np.ndarray], np.ndarray],
    parameters: Sequence[Parameter],
    optimizer: Optimizer,
    x0: np.ndarray | None = None,
    on_generation: Callable[[int, np.ndarray, float], None] | None = None,
) -> tuple[np.ndarray, float]:
    """Minimize `evaluate` (a population (S, D) → costs (S,)) over the parameters' ranges by
    differential evolution; `on_generation(k, best_x, best_cost)` after each generation."""
    bounds = [(p.to_search(p.lo), p.to_search(p.hi)) for p in parameters]
    generation = [0]

    def vectorized(x: np.ndarray) -> np.ndarray:
        return np.asarray(evaluate(np.atleast_2d(x.T)), dtype=float)

    def callback(intermediate_result: Any) -> None:
        generation[0] += 1
        if on_generation is not None:
            on_generation(generation[0], intermediate_result.x, float(intermediate_result.fun))

    result = differential_evolution(
        vectorized,
        bounds,
        maxiter=optimizer.maxiter,
        popsize=optimizer.popsize,
        mutation=(optimizer.mutation_lo, optimizer.mutation_hi),
        recombination=optimizer.recombination,
        tol=optimizer.tol,
        rng=optimizer.seed,
        x0=x0,
        callback=callback,
        polish=False,
        updating="deferred",
        vectorized=True,
    )
    return np.asarray(result.x), float(result.fun)


def tune(
    spec: TuneSpec,
    workers: int,
    dask: str | None = None,
    batch_size: int = 250,
    progress: Callable[[Generation], None] | None = None,
) -> TuneResult:
    """Run the search; each generation's candidates × members fly as batches on the runner."""
    start = time.perf_counter()
    seen: dict[tuple[float, ...], tuple[float, dict[str, float]]] = {}
    counters = {"runs": 0, "since": start, "median": math.nan, "generations": 0}
    with Runner(spec.campaign, workers, dask, spec.duration_s, spec.max_saturated_s) as runner:

        def evaluate(population: np.ndarray) -> np.ndarray:
            scored = _evaluate(spec, runner, population, workers, batch_size)
            counters["runs"] += len(population) * len(spec.members)
            for x, item in zip(population, scored):
                seen[tuple(x)] = item
            costs = np.array([item[0] for item in scored])
            counters["median"] = float(np.median(costs))
            return costs

        # scipy reports its best as the same scaled row it evaluated, so it is a key of `seen`.
        def on_generation(k: int, best: np.ndarray, cost: float) -> None:
            now = time.perf_counter()
            counters["generations"] = k
            if progress is not None:
                progress(
                    Generation(
                        k,
                        cost,
                        seen[tuple(best)][1],
                        counters["median"],
                        counters["runs"],
                        now - counters["since"],
                    )
                )
            counters["since"] = now

        x, cost = optimize(evaluate, spec.parameters, spec.optimizer, spec.start(), on_generation)
    return TuneResult(
        x,
        cost,
        seen[tuple(x)][1],
        spec.controller(x),
        int(counters["generations"]),
        int(counters["runs"]),
        time.perf_counter() - start,
    )


def _evaluate(
    spec: TuneSpec, runner: Runner, population: np.ndarray, workers: int, batch_size: int
) -> list[tuple[float, dict[str, float]]]:
    """Each candidate's cost and its mean metrics over the training members."""
    pairs = [(c, m) for c in range(len(population)) for m in spec.members]
    overrides = [spec.overrides(x) for x in population]
    # A multiple of the workers, so the last round of tasks keeps them all busy.
    count = min(workers * math.ceil(len(pairs) / (batch_size * workers)), len(pairs))
    size = math.ceil(len(pairs) / count)
    chunks = [pairs[i : i + size] for i in range(0, len(pairs), size)]
    tasks = [
        Task(
            spec.controller_type, tuple(m for _, m in chunk), tuple(overrides[c] for c, _ in chunk)
        )
        for chunk in chunks
    ]
    rows: list[list[dict[str, Any]]] = [[] for _ in population]
    for index, batch in runner.run(tasks):
        for (c, _), row in zip(chunks[index], batch):
            rows[c].append(row)
    out = []
    for member_rows in rows:
        costs = [spec.objective.cost(row) for row in member_rows]
        ok = [row for row in member_rows if not row["failure"]]
        breakdown = {
            "cost": float(np.mean(costs)),
            "failures": float(len(member_rows) - len(ok)),
            "mean_position_error_m": _mean(ok, "mean_position_error_m"),
            "max_position_error_m": _max(ok, "max_position_error_m"),
            "chattering_p2p_n": _max(ok, "chattering_p2p_n"),
        }
        out.append((breakdown["cost"], breakdown))
    return out


def _mean(rows: list[dict[str, Any]], key: str) -> float:
    return float(np.mean([row[key] for row in rows])) if rows else math.nan


def _max(rows: list[dict[str, Any]], key: str) -> float:
    return float(np.max([row[key] for row in rows])) if rows else math.nan


def format_generation(gen: Generation, total: int) -> str:
    """The progress line of one generation."""
    b = gen.best_breakdown
    return (
        f"generation {gen.index}/{total}: best cost {gen.best_cost:.5f} (mean error "
        f"{b['mean_position_error_m'] * 1e3:.1f} mm, worst max "
        f"{b['max_position_error_m'] * 1e3:.0f} mm, worst chattering "
        f"{b['chattering_p2p_n']:.2f} N, {b['failures']:.0f} failed); "
        f"population median {gen.population_median:.4f}; {gen.runs} runs, {gen.wall_s:.1f} s"
    )


def write_gains(path: Path, spec: TuneSpec, result: TuneResult, command: str) -> None:
    """The tuned controller's gains YAML (`--gains` for that controller), with a header giving the
    objective, the training set, the seed and the result."""
    campaign = spec.campaign
    seeds = [campaign.member_seed(m) for m in spec.members]
    header = [
        "Tuned by `smc-offboard tune` (differential evolution); do not edit by hand, re-run:",
        f"  {command}",
        f"tuning file: {spec.file}; controller: {spec.controller_type}",
        f"training set: campaign {campaign.file}, members {list(spec.members)} (seeds {seeds})",
        f"objective: mean over members of mean error + {spec.objective.max_weight:g} × max error"
        f" + {spec.objective.chattering_weight:g} m/N × (chattering − "
        f"{spec.objective.chattering_budget_n:g} N)⁺; failure {spec.objective.failure_cost:g} m",
        f"optimizer: popsize {spec.optimizer.popsize}, maxiter {spec.optimizer.maxiter}, "
        f"seed {spec.optimizer.seed}; {result.runs} runs in {result.wall_s:.0f} s",
        f"result: cost {result.cost:.5f}; over the training members mean error "
        f"{result.breakdown['mean_position_error_m'] * 1e3:.1f} mm, worst max "
        f"{result.breakdown['max_position_error_m'] * 1e3:.0f} mm, worst chattering "
        f"{result.breakdown['chattering_p2p_n']:.2f} N, {result.breakdown['failures']:.0f} failed",
        "tuned: " + ", ".join(p.name for p in spec.parameters),
    ]
    body = yaml.safe_dump(_plain(dataclasses.asdict(result.controller)), sort_keys=False)
    text = "".join(f"# {line}\n" for line in header) + body
    path.write_text(text, encoding="utf-8")


def _plain(value: Any) -> Any:
    """Tuples as lists, for YAML; floats keep every digit, so the file is the tuned result."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value
