"""The figures command: which sections there are, flying them into docs/figures.json, and
the pages' tables and prose pins against that file (`smc-offboard figures`)."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from smc_offboard.figures.campaigns import (
    ROBUSTNESS,
    ROBUSTNESS_MEMBERS,
    VALIDATION_MEMBERS,
    VALIDATION_SETS,
    campaign_figures,
    pairing_figures,
)
from smc_offboard.figures.runs import (
    ablation_figures,
    calibration_figures,
    paper_figures,
    quickstart_figures,
    sitl_figures,
    tracking_figures,
)
from smc_offboard.figures.store import figures_path, read, write
from smc_offboard.figures.tables import (
    prose,
    render_ablation,
    render_calibration,
    render_pairing,
    render_paper,
    render_quickstart,
    render_robustness,
    render_sitl,
    render_tracking,
    render_validation,
)
from smc_offboard.offboard.demo import DemoFlightError, failure_text
from smc_offboard.site.pages import read_pages, source_root, stale_blocks, write_blocks

SECTIONS: dict[str, tuple[Callable[..., dict[str, Any]], Callable[[dict[str, Any]], str]]] = {
    "quickstart": (quickstart_figures, render_quickstart),
    "paper": (paper_figures, render_paper),
    "tracking": (tracking_figures, render_tracking),
    "ablation": (ablation_figures, render_ablation),
    "validation": (
        lambda workers=None: campaign_figures(
            {k: p for k, (p, _) in VALIDATION_SETS.items()}, VALIDATION_MEMBERS, workers
        ),
        render_validation,
    ),
    "robustness": (
        lambda workers=None: campaign_figures(
            {"robustness": ROBUSTNESS}, ROBUSTNESS_MEMBERS, workers
        ),
        render_robustness,
    ),
    "calibration": (calibration_figures, render_calibration),
    "sitl": (sitl_figures, render_sitl),
    "pairing": (pairing_figures, render_pairing),
}

CAMPAIGN_SECTIONS = ("validation", "robustness", "pairing")


def compute(sections: Sequence[str], workers: int | None = None) -> dict[str, Any]:
    """The figures of `sections`."""
    out = {}
    for name in sections:
        fn = SECTIONS[name][0]
        out[name] = fn(workers) if name in CAMPAIGN_SECTIONS else fn()
    return out


def render(figures: dict[str, Any]) -> dict[str, str]:
    """Every section's table, from the figures."""
    return {name: SECTIONS[name][1](figures[name]) for name in SECTIONS if name in figures}


def blocks(figures: dict[str, Any]) -> dict[tuple[str, str], str]:
    """The pages' figure blocks, by (kind, section)."""
    return {("figures", name): table for name, table in render(figures).items()}


def write_pages(root: Path, figures: dict[str, Any]) -> list[Path]:
    """Rewrite every section's table in the page that holds its markers; the pages changed."""
    return write_blocks(root, blocks(figures))


def stale(root: Path, figures: dict[str, Any]) -> list[str]:
    """What the pages under `root` say that the figures do not: stale or missing tables, and
    the prose pins (sentences quoting the figures) that no page holds."""
    out = stale_blocks(root, blocks(figures))
    texts = [" ".join(text.split()) for text in read_pages(root).values()]
    out += [f"no page says: {s}" for s in prose(figures) if not any(s in t for t in texts)]
    return out


def main(
    only: Sequence[str] | None = None,
    out: str | None = None,
    docs: bool = False,
    render_only: bool = False,
    check: bool = False,
    workers: int | None = None,
) -> int:
    """Fly `only` (every section by default; none with `render_only`) into the figures file,
    then with `docs` rewrite the pages' tables from it; `check` flies nothing and exits 1 when
    the pages disagree with the file."""
    path = Path(out) if out else figures_path()
    root = source_root()
    if check:
        problems = stale(root, read(path))
        for problem in problems:
            print(f"figures: {problem} (against {path})", file=sys.stderr)
        return 1 if problems else 0
    for name in [] if render_only else only or list(SECTIONS):
        start = time.perf_counter()
        try:
            figures = compute([name], workers)
        except DemoFlightError as exc:
            print(f"figures: {name}: {failure_text(exc.result, exc.what)}", file=sys.stderr)
            return exc.exit_code
        write(path, figures)
        print(f"figures: {name} in {time.perf_counter() - start:.0f} s → {path}", file=sys.stderr)
    if docs:
        changed = write_pages(root, read(path))
        names = ", ".join(str(p.relative_to(root)) for p in changed)
        print(f"figures: rewrote {names or 'nothing: every page was current'}", file=sys.stderr)
    return 0
