"""The configuration reference page's block: every key of every configuration file, read from
the dataclasses that define them and their `param(...)` metadata (unit, default, range or
choices, doc; `smc_offboard/params.py`)."""

from __future__ import annotations

import dataclasses
import math
import typing
from typing import Any

from smc_offboard.control.atc_attitude import AtcAttitudeGains
from smc_offboard.control.gains import ControllerParams
from smc_offboard.control.pid_position import PidParams
from smc_offboard.control.se3 import Se3Params
from smc_offboard.offboard.config import FlyConfig
from smc_offboard.sim.scenario import Scenario
from smc_offboard.vehicle import VehicleParams

# The files' top-level dataclasses and where a user meets each.
FILES: tuple[tuple[type, str], ...] = (
    (FlyConfig, "`smc-offboard fly --config FILE` (the defaults: `configs/fly/default.yaml`)"),
    (
        Scenario,
        "`smc-offboard simulate --config FILE`, `sitl-mock --config FILE`, a campaign's base "
        "scenario (`configs/scenarios/`)",
    ),
    (
        ControllerParams,
        "the SMC's gains file, `--gains FILE` (`configs/gains/paper.yaml`, `tuned.yaml`, "
        "`px4.yaml`, `ardupilot.yaml`)",
    ),
    (PidParams, "the PID's gains file (`configs/gains/pid.yaml`, `pid_tuned.yaml`)"),
    (Se3Params, "the SE(3) controller's gains file (`configs/gains/se3_tuned.yaml`)"),
    (AtcAttitudeGains, "`sitl-mock --onboard atc --gains FILE`: ArduCopter's attitude loop"),
    (VehicleParams, "a vehicle file (`configs/vehicle/`)"),
)


def groups() -> list[type]:
    """Every dataclass the files reach, each once, in the order first reached."""
    out: list[type] = []

    def visit(cls: type) -> None:
        if cls in out:
            return
        out.append(cls)
        for tp in typing.get_type_hints(cls).values():
            for inner in (tp, *typing.get_args(tp)):
                if dataclasses.is_dataclass(inner):
                    visit(inner)

    for cls, _ in FILES:
        visit(cls)
    return out


def _anchor(cls: type) -> str:
    return cls.__name__.lower()


def _type(tp: Any) -> str:
    if hasattr(tp, "config_type"):
        return tp.config_type
    if dataclasses.is_dataclass(tp):
        return f"[{tp.__name__}](#{_anchor(tp)})"
    args = typing.get_args(tp)
    if typing.get_origin(tp) is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {_type(args[0])}"
        if len(set(args)) == 1:
            return f"{len(args)} × {_type(args[0])}"
        return ", ".join(_type(a) for a in args)
    return {float: "number", int: "whole number", str: "text", bool: "true/false"}.get(
        tp, str(tp)
    )


def _number(value: float) -> str:
    return f"{value:g}"


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return _number(value)
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return str(value)


def _default(f: dataclasses.Field) -> str:
    if f.default is not dataclasses.MISSING:
        value = f.default
    elif f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        return "required"
    if dataclasses.is_dataclass(value):
        return "its group's defaults"
    return f"`{_value(value)}`"


def _valid(meta: typing.Mapping[str, Any]) -> str:
    if meta.get("choices"):
        return "one of " + ", ".join(f"`{c}`" for c in meta["choices"])
    lo, hi = meta.get("lo", -math.inf), meta.get("hi", math.inf)
    if lo > -math.inf and hi < math.inf:
        return f"{_number(lo)} … {_number(hi)}"
    if lo > -math.inf:
        return f"≥ {_number(lo)}"
    if hi < math.inf:
        return f"≤ {_number(hi)}"
    return ""


def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def table(cls: type) -> str:
    """One group's section: its docstring's first paragraph and a row per key."""
    hints = typing.get_type_hints(cls)
    doc = (cls.__doc__ or "").strip().split("\n\n")[0]
    lines = [
        f"### {cls.__name__}",
        "",
        f"{_cell(doc)} (`{cls.__module__}`)",
        "",
        "| key | type | unit | default | valid | what it is |",
        "|---|---|---|---|---|---|",
    ]
    for f in dataclasses.fields(cls):
        meta = f.metadata
        lines.append(
            f"| `{f.name}` | {_type(hints[f.name])} | {_cell(meta.get('unit', ''))} "
            f"| {_default(f)} | {_valid(meta)} | {_cell(meta.get('doc', ''))} |"
        )
    return "\n".join(lines)


def render() -> str:
    """The block: the files and their top-level group, then every group's keys."""
    lines = ["## Files", "", "| file | its keys |", "|---|---|"]
    lines += [f"| {where} | [{cls.__name__}](#{_anchor(cls)}) |" for cls, where in FILES]
    lines += ["", "## Groups", ""]
    return "\n".join(lines) + "\n" + "\n\n".join(table(cls) for cls in groups())
