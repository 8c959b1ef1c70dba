"""YAML configuration: load, validate against the parameter dataclasses, name the key on error.

A field whose type is a parameter dataclass is given inline (a mapping) or as the path of another
YAML file, relative to the file that names it. Unknown keys are errors; ranges and choices come
from each field's `param(...)` metadata.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import typing
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")


class ConfigError(ValueError):
    """A configuration problem, with the file and the dotted key it concerns."""

    def __init__(self, file: str | os.PathLike[str] | None, key: str, message: str) -> None:
        self.file = str(file) if file is not None else "<inline>"
        self.key = key
        where = f"{self.file}: {key}" if key else self.file
        super().__init__(f"{where}: {message}")


def bundled_configs_dir() -> Path:
    """The `configs/` shipped with the package (or the source tree's, when run from it)."""
    packaged = Path(str(resources.files("smc_offboard"))) / "_configs"
    if packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parent.parent / "configs"


def default_scenario_path() -> Path:
    """The paper scenario of SPEC §7."""
    return bundled_configs_dir() / "scenarios" / "paper.yaml"


# The world each of the mock's flavours hosts by default: its SITL's airframe, onboard loop and
# estimate (docs/results/mock-vs-sitl.md).
SITL_SCENARIOS = {"px4": "px4_sih.yaml", "ardupilot": "arducopter_sitl.yaml"}


def sitl_scenario_path(autopilot: str) -> Path:
    """The bundled scenario of `autopilot`'s SITL (px4: PX4 SIH, ardupilot: ArduCopter SITL)."""
    return bundled_configs_dir() / "scenarios" / SITL_SCENARIOS[autopilot]


def bundled_file(name: str | os.PathLike[str], folder: str, kind: str, noun: str) -> Path:
    """`name` itself, or for a bare name with no such file (`paper`, `px4`, …) the bundled
    configs/FOLDER/NAME.yaml; an error lists the bundled names."""
    path = Path(name)
    if path.exists() or path.suffix or len(path.parts) != 1:
        return path
    bundled = bundled_configs_dir() / folder / f"{path}.yaml"
    if not bundled.exists():
        names = ", ".join(sorted(p.stem for p in bundled.parent.glob("*.yaml")))
        raise ConfigError(
            path, "", f"no such {kind} file, nor a bundled {noun} of that name ({names})"
        )
    return bundled


def scenario_path(name: str | os.PathLike[str]) -> Path:
    """A scenario file, or the bundled one a bare name names (`paper`, `px4_sih`, …)."""
    return bundled_file(name, "scenarios", "scenario", "one")


def load(cls: type[T], path: str | os.PathLike[str]) -> T:
    """Read `path` as YAML and build a `cls` from it, validated."""
    path = Path(path)
    return from_mapping(cls, _read_yaml(path, None, ""), path, "")


def _read_yaml(path: Path, parent: Path | None, key: str) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(
            parent if parent else path, key, f"cannot read {path}: {exc.strerror or exc}"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(path, "", f"not valid YAML{at}: {getattr(exc, 'problem', exc)}") from None
    return {} if data is None else data


def from_mapping(cls: type[T], data: Any, file: Path | None, key: str) -> T:
    """Build the dataclass `cls` from `data`; `file` and `key` locate errors."""
    if not isinstance(data, Mapping):
        raise ConfigError(file, key, f"expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(str(k) for k in data if k not in fields)
    secret = [k for k in unknown if "sign" in k.lower() or "secret" in k.lower()]
    if secret:
        raise ConfigError(
            file,
            _join(key, secret[0]),
            "signing keys are never read from configuration files (they get committed): use "
            "--signing-key-file PATH or $SMC_OFFBOARD_SIGNING_KEY",
        )
    if unknown:
        raise ConfigError(
            file, _join(key, unknown[0]), f"unknown key (known: {', '.join(sorted(fields))})"
        )
    values = {}
    for name, value in data.items():
        values[name] = _convert(hints[name], value, fields[name].metadata, file, _join(key, name))
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:  # a dataclass's own checks (__post_init__)
        raise ConfigError(file, key, str(exc)) from None


def _join(key: str, name: str) -> str:
    return f"{key}.{name}" if key else name


def _convert(tp: Any, value: Any, meta: Mapping[str, Any], file: Path | None, key: str) -> Any:
    origin = typing.get_origin(tp)
    if hasattr(tp, "from_config"):
        # A type that reads itself (smc_offboard.controllers.ControllerGains).
        return tp.from_config(value, file, key)
    if dataclasses.is_dataclass(tp):
        if isinstance(value, str):
            sub = (file.parent if file else Path.cwd()) / value
            return from_mapping(tp, _read_yaml(sub, file, key), sub, "")
        return from_mapping(tp, value, file, key)
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(file, key, f"expected a list, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            items = [(args[0], v) for v in value]
        else:
            if len(value) != len(args):
                raise ConfigError(file, key, f"expected {len(args)} values, got {len(value)}")
            items = list(zip(args, value))
        return tuple(_convert(t, v, meta, file, f"{key}[{i}]") for i, (t, v) in enumerate(items))
    return _scalar(tp, value, meta, file, key)


def _scalar(tp: Any, value: Any, meta: Mapping[str, Any], file: Path | None, key: str) -> Any:
    unit = meta.get("unit", "")
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(file, key, f"expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(file, key, f"expected a string, got {value!r}")
        choices = meta.get("choices")
        if choices and value not in choices:
            raise ConfigError(file, key, f"{value!r} is not one of {', '.join(choices)}")
        return value
    if tp in (int, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(file, key, f"expected a number ({unit or 'no unit'}), got {value!r}")
        if tp is int and not float(value).is_integer():
            raise ConfigError(file, key, f"expected a whole number, got {value!r}")
        number = tp(value)
        if not math.isfinite(number):
            raise ConfigError(file, key, f"must be finite, got {value!r}")
        lo, hi = meta.get("lo", -math.inf), meta.get("hi", math.inf)
        if not lo <= number <= hi:
            raise ConfigError(
                file,
                key,
                f"{number} {unit} is outside the valid range [{lo}, {hi}]".replace("  ", " "),
            )
        return number
    raise TypeError(f"{key}: unsupported parameter type {tp!r}")


def field_at(cls: type, path: str, file: Path | None, key: str) -> tuple[Any, Mapping[str, Any]]:
    """The type and `param` metadata of the dotted key `path` inside the dataclass `cls`."""
    tp: Any = cls
    meta: Mapping[str, Any] = {}
    for part in path.split("."):
        name, index = split_index(part)
        if not dataclasses.is_dataclass(tp):
            raise ConfigError(file, key, f"{path!r}: {name!r} is not inside a parameter group")
        fields = {f.name: f for f in dataclasses.fields(tp)}
        if name not in fields:
            raise ConfigError(
                file, key, f"{path!r}: no key {name!r} (known: {', '.join(sorted(fields))})"
            )
        meta = fields[name].metadata
        tp = typing.get_type_hints(tp)[name]
        if index is not None:
            args = typing.get_args(tp)
            if typing.get_origin(tp) is not tuple or not args or Ellipsis in args:
                raise ConfigError(file, key, f"{path!r}: {name!r} is not a fixed-length tuple")
            if index >= len(args):
                raise ConfigError(file, key, f"{path!r}: {name!r} has {len(args)} elements")
            tp = args[index]
    return tp, meta


def split_index(part: str) -> tuple[str, int | None]:
    """`name[i]` → ("name", i); a plain name → (name, None)."""
    match = re.fullmatch(r"(\w+)\[(\d+)\]", part)
    return (match[1], int(match[2])) if match else (part, None)


def read_yaml(path: Path) -> Any:
    """The parsed YAML at `path` ({} when empty); unreadable or malformed files are
    `ConfigError`s naming the file."""
    return _read_yaml(path, None, "")


def convert(tp: Any, value: Any, meta: Mapping[str, Any], file: Path | None, key: str) -> Any:
    """`value` as the type `tp`, validated against `meta` (a `param`'s range or choices)."""
    return _convert(tp, value, meta, file, key)
