"""A campaign file: a base scenario, distributions over its keys, and a seed.

```yaml
scenario: ../scenarios/paper.yaml        # or an inline mapping
seed: 1000                               # members are seeds 1000, 1001, …
draws:                                   # scenario key → distribution, drawn in this order
  plant.mass_scale: {uniform: [0.8, 1.2]}
  plant.vehicle.rotor_time_constant_s: {normal: [0.02, 0.004], clip: [0.01, 0.03]}
  trajectory.kind: {choice: [paper_square, circle, figure_eight, random_waypoints]}
  initial_offset_ned: {uniform: [-0.3, 0.3]}   # a vector key: each component drawn alone
```

Member `seed` draws its values from its own generator, so any member can be rebuilt alone
(`simulate --config CAMPAIGN --seed S`); its noise seed is `seed` too. Everything is validated
before any member flies: unknown keys and distributions, bounds outside a key's range. Pure
data and numpy; the file is read by `load_campaign`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from smc_offboard.config import (
    ConfigError,
    convert,
    field_at,
    from_mapping,
    load,
    read_yaml,
    split_index,
)
from smc_offboard.params import param
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import check_scenario
from smc_offboard.trajectory import WaypointParams

RANDOM_WAYPOINTS = "random_waypoints"
KINDS = ("uniform", "normal", "choice")


@dataclass(frozen=True)
class RandomWaypoints:
    """`trajectory.kind: random_waypoints`: waypoints drawn in a box around the start point."""

    count: int = param(4, "", "waypoints after the initial hover", lo=1, hi=100)
    box_m: tuple[float, float, float] = param(
        (3.0, 3.0, 1.0), "m", "half-extent of the box around the start, NED", lo=0.0
    )
    segment_s: float = param(8.0, "s", "time from one waypoint to the next", lo=0.5)
    hover_s: float = param(5.0, "s", "initial hover at the start", lo=0.01)


@dataclass(frozen=True)
class Distribution:
    """One scenario key's distribution; vectors draw each component alone."""

    key: str
    kind: str
    args: tuple[Any, ...]
    clip: tuple[float, float] | None
    components: int  # 0 for a scalar key

    def draw(self, rng: np.random.Generator) -> Any:
        """One value (a tuple for a vector key)."""
        if self.components:
            return tuple(self._one(rng) for _ in range(self.components))
        return self._one(rng)

    def _one(self, rng: np.random.Generator) -> Any:
        if self.kind == "uniform":
            return float(rng.uniform(self.args[0], self.args[1]))
        if self.kind == "normal":
            value = float(rng.normal(self.args[0], self.args[1]))
            if self.clip is not None:
                value = min(max(value, self.clip[0]), self.clip[1])
            return value
        return self.args[int(rng.integers(len(self.args)))]


@dataclass(frozen=True)
class Campaign:
    """A validated campaign: base scenario, distributions, first seed."""

    file: Path | None
    base: Scenario
    seed: int
    draws: tuple[Distribution, ...]
    random_waypoints: RandomWaypoints

    def member_seed(self, index: int) -> int:
        """The seed of member `index` (0-based)."""
        return self.seed + index

    def member(self, seed: int) -> tuple[Scenario, dict[str, Any]]:
        """Member `seed`'s scenario and the values drawn for it, by key."""
        rng = np.random.default_rng([seed, 0x5EED])
        drawn: dict[str, Any] = {}
        scenario = dataclasses.replace(self.base, seed=seed)
        for dist in self.draws:
            value = dist.draw(rng)
            drawn[dist.key] = value
            if dist.key == "trajectory.kind" and value == RANDOM_WAYPOINTS:
                scenario = replace_key(scenario, "trajectory", self._waypoints(scenario, rng))
            else:
                scenario = replace_key(scenario, dist.key, value)
        return scenario, drawn

    def _waypoints(self, scenario: Scenario, rng: np.random.Generator) -> Any:
        spec = self.random_waypoints
        start = scenario.trajectory.start_ned
        points = [WaypointParams(start, spec.hover_s)]
        for _ in range(spec.count):
            offset = rng.uniform(-1.0, 1.0, 3) * np.asarray(spec.box_m)
            pos = tuple(float(a + b) for a, b in zip(start, offset))
            points.append(WaypointParams(pos, spec.segment_s))
        return dataclasses.replace(scenario.trajectory, kind="waypoints", waypoints=tuple(points))


def replace_key(obj: Any, path: str, value: Any) -> Any:
    """`obj` with the field at dotted `path` (a scenario key, `name[i]` for a tuple's element)
    set to `value`."""
    head, _, rest = path.partition(".")
    name, index = split_index(head)
    if isinstance(obj, Mapping):
        # Registered controllers' gains, by name (smc_offboard.controllers.ControllerGains).
        value = replace_key(obj[name], rest, value) if rest else value
        return type(obj)({**obj, name: value})
    if rest:
        value = replace_key(getattr(obj, head), rest, value)
    elif index is not None:
        items = list(getattr(obj, name))
        items[index] = value
        value = tuple(items)
    return dataclasses.replace(obj, **{name: value})


def is_campaign(path: str | Path) -> bool:
    """True when the YAML file at `path` is a campaign (it has `draws`)."""
    data = read_yaml(Path(path))
    return isinstance(data, dict) and "draws" in data


def load_campaign(path: str | Path) -> Campaign:
    """Read and validate a campaign file (errors name the file and the key)."""
    path = Path(path)
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(path, "", "a campaign file is a mapping (scenario, seed, draws)")
    known = {"scenario", "seed", "draws", "random_waypoints"}
    unknown = sorted(str(k) for k in data if k not in known)
    if unknown:
        raise ConfigError(path, unknown[0], f"unknown key (known: {', '.join(sorted(known))})")
    return campaign_from_mapping(data, path)


def campaign_from_mapping(data: dict[str, Any], path: Path | None) -> Campaign:
    """A campaign from its parsed mapping; `path` locates errors and relative scenario files."""
    raw = data.get("scenario", {})
    if isinstance(raw, str):
        base = load(Scenario, (path.parent if path else Path.cwd()) / raw)
    else:
        base = from_mapping(Scenario, raw, path, "scenario")
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(path, "seed", f"expected a whole number ≥ 0, got {seed!r}")
    waypoints = from_mapping(
        RandomWaypoints, data.get("random_waypoints", {}), path, "random_waypoints"
    )
    draws = data.get("draws", {})
    if not isinstance(draws, dict):
        raise ConfigError(path, "draws", "expected a mapping of scenario key → distribution")
    campaign = Campaign(
        path, base, seed, tuple(_distribution(k, v, path) for k, v in draws.items()), waypoints
    )
    scenario, _ = campaign.member(seed)
    problems = check_scenario(scenario)
    if problems:
        key, message = problems[0]
        raise ConfigError(path, f"scenario.{key}", message)
    return campaign


def _distribution(key: str, spec: Any, path: Path | None) -> Distribution:
    where = f"draws.{key}"
    if not isinstance(key, str) or key in ("seed",):
        raise ConfigError(path, where, "the seed is the member's own; it cannot be drawn")
    tp, meta = field_at(Scenario, key, path, where)
    components = 0
    item_tp = tp
    if getattr(tp, "__origin__", None) is tuple:
        args = tp.__args__
        if Ellipsis in args or len({a for a in args}) != 1:
            raise ConfigError(path, where, "only scalar and fixed-length vector keys can be drawn")
        components, item_tp = len(args), args[0]
    elif dataclasses.is_dataclass(tp):
        raise ConfigError(path, where, f"{key!r} is a group of keys; draw its members")
    if not isinstance(spec, dict):
        # A plain value: every member gets it.
        spec = {"choice": [spec]}
    kinds = [k for k in spec if k in KINDS]
    extra = sorted(str(k) for k in spec if k not in (*KINDS, "clip"))
    if extra or len(kinds) != 1:
        name = extra[0] if extra else ", ".join(kinds) or "nothing"
        raise ConfigError(
            path,
            where,
            f"unknown distribution {name!r} (known: {', '.join(KINDS)}; with clip for normal)",
        )
    kind = kinds[0]
    args = spec[kind]
    if not isinstance(args, list) or not args:
        raise ConfigError(path, f"{where}.{kind}", "expected a non-empty list")

    def check(value: Any, what: str) -> Any:
        if key == "trajectory.kind" and value == RANDOM_WAYPOINTS:
            return value
        return convert(item_tp, value, meta, path, f"{where}.{kind} ({what})")

    clip = None
    if kind == "choice":
        values = tuple(check(v, "option") for v in args)
        return Distribution(key, kind, values, None, components)
    if item_tp not in (int, float) or item_tp is int:
        raise ConfigError(path, where, f"{kind} needs a real-valued key; use choice for {key!r}")
    if len(args) != 2 or not all(_number(a) for a in args):
        raise ConfigError(path, f"{where}.{kind}", f"expected two numbers, got {args!r}")
    a, b = float(args[0]), float(args[1])
    if kind == "uniform":
        if a > b:
            raise ConfigError(path, f"{where}.uniform", f"lower bound {a} is above upper bound {b}")
        check(a, "lower bound")
        check(b, "upper bound")
    else:
        if b < 0.0:
            raise ConfigError(path, f"{where}.normal", f"standard deviation {b} is negative")
        lo, hi = meta.get("lo", -math.inf), meta.get("hi", math.inf)
        raw_clip = spec.get("clip")
        if raw_clip is None:
            if math.isfinite(lo) or math.isfinite(hi):
                raise ConfigError(
                    path, where, f"a normal distribution needs clip: [lo, hi] within [{lo}, {hi}]"
                )
        else:
            if not (
                isinstance(raw_clip, list) and len(raw_clip) == 2 and all(map(_number, raw_clip))
            ):
                raise ConfigError(path, f"{where}.clip", f"expected [lo, hi], got {raw_clip!r}")
            clip = (float(raw_clip[0]), float(raw_clip[1]))
            if clip[0] > clip[1]:
                raise ConfigError(
                    path, f"{where}.clip", f"lower bound {clip[0]} is above {clip[1]}"
                )
            check(clip[0], "clip lower bound")
            check(clip[1], "clip upper bound")
    return Distribution(key, kind, (a, b), clip, components)


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
