"""Every generated block of the pages, made from the code and the files alone (nothing flies,
nothing is measured): the figure tables from docs/figures.json, the speed table from
docs/bench.json, the CLI and configuration references. `python -m smc_offboard.site` writes
them; `--check` exits 1 naming each stale block."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from smc_offboard.bench import bench_path, render_speed
from smc_offboard.figures.command import blocks as figure_blocks
from smc_offboard.figures.store import read
from smc_offboard.site import cli_reference, config_reference
from smc_offboard.site.pages import source_root, stale_blocks, write_blocks


def blocks() -> dict[tuple[str, str], str]:
    """Every generated block by (kind, name)."""
    speed = json.loads(bench_path().read_text(encoding="utf-8"))
    return {
        **figure_blocks(read()),
        ("bench", "speed"): render_speed(speed),
        ("reference", "cli"): cli_reference.render(),
        ("reference", "configuration"): config_reference.render(),
    }


def stale(root: Path) -> list[str]:
    """The blocks under `root` that differ from what the code and the files make now."""
    return stale_blocks(root, blocks())


def main(argv: Sequence[str] | None = None) -> int:
    """Rewrite the generated blocks (or with --check compare them); exit 1 on a stale block."""
    parser = argparse.ArgumentParser(
        prog="python -m smc_offboard.site",
        description="Rewrite every generated block of README.md and docs/ (figure and speed "
        "tables, the CLI and configuration references) from the code and the files.",
    )
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 if stale")
    args = parser.parse_args(argv)
    root = source_root()
    if args.check:
        problems = stale(root)
        for problem in problems:
            print(f"site: {problem}: python -m smc_offboard.site rewrites it", file=sys.stderr)
        return 1 if problems else 0
    changed = write_blocks(root, blocks())
    names = ", ".join(str(p.relative_to(root)) for p in changed)
    print(f"site: rewrote {names or 'nothing: every page was current'}", file=sys.stderr)
    return 0
