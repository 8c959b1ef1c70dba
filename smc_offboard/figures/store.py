"""The generated figures file, docs/figures.json, and the SITL tests' records, docs/sitl.json."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any


def figures_path() -> Path:
    """The generated file: docs/figures.json of the source tree (a wheel ships no docs/)."""
    return Path(__file__).resolve().parents[2] / "docs" / "figures.json"


def sitl_path() -> Path:
    """The real SITLs' figures: the opt-in SITL tests' SITL_RESULTS file, kept in docs/."""
    return figures_path().parent / "sitl.json"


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
