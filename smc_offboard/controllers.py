"""The controllers a run can fly, in one registry: what each provides and where its gains live.

A `ControllerSpec` names a controller's gains type, its outer (position) loop and its own inner
(attitude) loop (`smc_offboard.control.loops`), and where its gains live in a scenario
(`simulate`, `campaign`, `tune`) and a fly configuration (`fly`, `demo`, the mock): the
built-ins under their own keys (`controller:` for the SMC, `pid:`, `se3:`), a controller
registered later under `gains: {NAME: …}`. `controller_type` says which one flies; every
factory, choices list and gains lookup of the package reads this registry (docs:
guides/adding-a-controller.md). A gains file is the gains of one controller, so
`--gains FILE` goes to the one that flies; a bare name (`--gains paper`) is a bundled set of
configs/gains/.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from smc_offboard.config import ConfigError, bundled_file, convert, load
from smc_offboard.control.atc_attitude import AtcAttitudeController
from smc_offboard.control.cascade import (
    OffboardCascade,
    OffboardController,
    OnboardController,
    PaperCascade,
)
from smc_offboard.control.gains import CascadeGains, ControllerParams
from smc_offboard.control.loops import Cascade, InnerLoop, OuterLoop
from smc_offboard.control.pid_attitude import PidAttitudeController
from smc_offboard.control.pid_position import PidParams, PidPositionController
from smc_offboard.control.position import PositionLaw
from smc_offboard.control.se3 import Se3AttitudeController, Se3Params, Se3PositionController
from smc_offboard.vehicle import VehicleParams

T = TypeVar("T")
# Names no controller may take: fly's "no outer loop here" (offboard.config.AUTOPILOT), the
# mock's aliases and stack loops (`onboard_loops`).
RESERVED = ("autopilot", "auto", "own", "sta", "atc")


@dataclass(frozen=True)
class ControllerSpec:
    """What a controller provides. `outer(gains, vehicle)` and `inner(gains, vehicle)` build its
    loops (called once per run, never per step); `field` is the Scenario / FlyConfig key holding
    its gains (built-ins only; "" keeps them under `gains: {name: …}`)."""

    name: str
    # A frozen parameter dataclass (fields by `param(...)`, every one with a default), so
    # `smc_offboard.config.load` reads it from YAML with errors naming file and key.
    gains_type: type
    outer: Callable[[Any, VehicleParams], OuterLoop]
    inner: Callable[[Any, VehicleParams], InnerLoop]
    field: str = ""
    # The SMC flies rates.split "paper" as its own cascade (SPEC §6); others fly the offboard
    # split in either.
    paper_cascade: Callable[[Any, VehicleParams, float], Cascade] | None = None
    # For the flight's switching share (offboard.metrics.SwitchingShare): the sliding-mode
    # position law of an outer loop and its gains.
    switching: Callable[[Any, Any], tuple[PositionLaw, CascadeGains]] | None = None

    @property
    def key(self) -> str:
        """The dotted scenario key of its gains: tuning and campaign keys start with it."""
        return self.field or f"gains.{self.name}"

    def gains_of(self, obj: Any) -> Any:
        """Its gains in `obj` (a Scenario or FlyConfig); the gains type's defaults if unset."""
        if self.field:
            return getattr(obj, self.field)
        gains = obj.gains.get(self.name)
        return self.gains_type() if gains is None else gains

    def set_gains(self, obj: T, gains: Any) -> T:
        """`obj` with its gains replaced by `gains`."""
        if self.field:
            return dataclasses.replace(obj, **{self.field: gains})
        return dataclasses.replace(obj, gains=ControllerGains({**obj.gains, self.name: gains}))

    def cascade(self, gains: Any, vehicle: VehicleParams, split: str, outer_dt_s: float) -> Cascade:
        """Both loops in one process, in `split` (paper, offboard), the outer every
        `outer_dt_s`."""
        if split == "paper" and self.paper_cascade is not None:
            return self.paper_cascade(gains, vehicle, outer_dt_s)
        return OffboardCascade(self.outer(gains, vehicle), self.inner(gains, vehicle), outer_dt_s)


_REGISTRY: dict[str, ControllerSpec] = {}


def register(spec: ControllerSpec) -> ControllerSpec:
    """Make `spec` flyable by its name everywhere (`controller_type`, `--controller`, the
    mock's `--onboard`); ValueError when the name is taken or the gains type is not a
    parameter dataclass with defaults. Returns `spec`."""
    name = spec.name
    if not name.isidentifier() or name in RESERVED:
        raise ValueError(f"controller name {name!r}: an identifier, not one of {RESERVED}")
    if name in _REGISTRY:
        raise ValueError(f"a controller named {name!r} is already registered")
    if not (dataclasses.is_dataclass(spec.gains_type) and isinstance(spec.gains_type, type)):
        raise ValueError(f"controller {name!r}: gains_type must be a dataclass")
    try:
        spec.gains_type()
    except TypeError as exc:
        raise ValueError(f"controller {name!r}: every gains field needs a default: {exc}") from None
    _REGISTRY[name] = spec
    return spec


def unregister(name: str) -> None:
    """Forget the controller `name` (a plug-in's, at the end of a script or test)."""
    controller(name)
    del _REGISTRY[name]


def controller(name: str) -> ControllerSpec:
    """The registered controller `name`; ValueError naming the registered ones otherwise."""
    spec = _REGISTRY.get(name)
    if spec is None:
        raise ValueError(f"unknown controller {name!r} (one of {', '.join(_REGISTRY)})")
    return spec


def controller_names() -> tuple[str, ...]:
    """The registered controllers' names, the built-ins first."""
    return tuple(_REGISTRY)


class ControllerNames(Sequence[str]):
    """The registered names (and `extra` ones) as a live sequence: a `param`'s choices that
    see controllers registered after the configuration classes were defined."""

    def __init__(self, extra: tuple[str, ...] = ()) -> None:
        self.extra = extra

    def __getitem__(self, index: Any) -> Any:
        return (*_REGISTRY, *self.extra)[index]

    def __len__(self) -> int:
        return len(_REGISTRY) + len(self.extra)

    def __iter__(self) -> Iterator[str]:
        return iter((*_REGISTRY, *self.extra))

    def __contains__(self, name: object) -> bool:
        return name in _REGISTRY or name in self.extra

    def __repr__(self) -> str:
        return repr(tuple(self))


class ControllerGains(Mapping[str, Any]):
    """The gains of registered controllers without a key of their own, by controller name; in
    YAML `gains: {NAME: {…} or FILE}`, each read as that controller's gains type."""

    # For the configuration reference's type column.
    config_type = "controller name → its gains (a mapping or a file)"
    __slots__ = ("_items",)

    def __init__(self, items: Mapping[str, Any] | None = None) -> None:
        self._items = dict(items or {})

    def __getitem__(self, name: str) -> Any:
        return self._items[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __hash__(self) -> int:
        return hash(tuple(self._items.items()))

    def __repr__(self) -> str:
        return f"ControllerGains({self._items!r})"

    def __str__(self) -> str:
        return str(self._items)

    @classmethod
    def from_config(cls, data: Any, file: Path | None, key: str) -> ControllerGains:
        """Read from a YAML mapping (smc_offboard.config's hook); errors name file and key."""
        if not isinstance(data, Mapping):
            raise ConfigError(file, key, f"expected a mapping of controller name → gains: {data!r}")
        items = {}
        for name, value in data.items():
            spec = _REGISTRY.get(name)
            if spec is None or spec.field:
                own = ", ".join(n for n, s in _REGISTRY.items() if not s.field) or "none"
                raise ConfigError(
                    file,
                    f"{key}.{name}",
                    f"not a registered controller without a key of its own (registered: {own})",
                )
            items[name] = convert(spec.gains_type, value, {}, file, f"{key}.{name}")
        return cls(items)


def gains_path(name: str | os.PathLike[str]) -> Path:
    """A gains file, or the bundled set a bare name names (`paper`, `tuned`, `px4`, …)."""
    return bundled_file(name, "gains", "gains", "set")


def load_gains(controller_type: str, path: str | os.PathLike[str]) -> Any:
    """The gains file at `path` (or the bundled set it names), read as `controller_type`'s
    gains (errors name file and key)."""
    return load(controller(controller_type).gains_type, gains_path(path))


def with_gains(obj: T, controller_type: str, path: str | os.PathLike[str]) -> T:
    """`obj` (a Scenario or FlyConfig) with `controller_type`'s gains read from `path`; a fly
    configuration then flies them on every autopilot (its per-autopilot SMC gains are dropped)."""
    out = controller(controller_type).set_gains(obj, load_gains(controller_type, path))
    if controller_type == "smc" and hasattr(obj, "autopilot_gains"):
        out = dataclasses.replace(
            out, autopilot_gains=dataclasses.replace(obj.autopilot_gains, px4="", ardupilot="")
        )
    return out


def switching_law(config: Any, outer: OuterLoop) -> tuple[PositionLaw, CascadeGains] | None:
    """The sliding-mode position law and gains of `outer` (flying `config.controller_type`)
    whose switching share a flight reports, or None for a controller without one."""
    spec = controller(config.controller_type)
    return None if spec.switching is None else spec.switching(outer, spec.gains_of(config))


# The mock's onboard loops (`--onboard`): each controller's own inner loop by its name, `sta`
# the SMC's (the super-twisting law), and `atc` ArduCopter's AC_AttitudeControl, a stack's loop
# and no controller (`Scenario.onboard: atc`; `pid` is PX4's, the PID controller's own).
ONBOARD_ALIASES = {"sta": "smc"}


def onboard_loops() -> tuple[str, ...]:
    """The names of the onboard (attitude) loops."""
    return ("sta", *_REGISTRY, "atc")


def onboard_loop(name: str, scenario: Any, vehicle: VehicleParams) -> InnerLoop:
    """The onboard loop `name` on `vehicle`, with `scenario`'s gains for it."""
    if name == "atc":
        return AtcAttitudeController(scenario.atc, vehicle)
    spec = controller(ONBOARD_ALIASES.get(name, name))
    return spec.inner(spec.gains_of(scenario), vehicle)


# The built-ins: the sliding-mode cascade (ERL X, Y; STA Z and attitude), the PX4-style PID
# (mc_pos_control; mc_att_control + mc_rate_control), the geometric SE(3) controller (Lee 2010).
register(
    ControllerSpec(
        "smc",
        ControllerParams,
        OffboardController,
        OnboardController,
        field="controller",
        paper_cascade=PaperCascade,
        switching=lambda outer, params: (outer.position, params.gains),
    )
)
register(
    ControllerSpec(
        "pid",
        PidParams,
        lambda gains, vehicle: PidPositionController(gains.position, vehicle),
        lambda gains, vehicle: PidAttitudeController(gains.attitude, vehicle),
        field="pid",
    )
)
register(
    ControllerSpec(
        "se3",
        Se3Params,
        lambda gains, vehicle: Se3PositionController(gains.position, vehicle),
        lambda gains, vehicle: Se3AttitudeController(gains.attitude, vehicle),
        field="se3",
    )
)
