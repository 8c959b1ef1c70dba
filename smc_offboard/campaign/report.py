"""A campaign's results: the member table (CSV, and Parquet with pyarrow), its summary, and the
error figure."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

SUMMARY_METRICS = (
    ("mean_position_error_m", "mean position error", "m"),
    ("max_position_error_m", "max position error", "m"),
    ("chattering_p2p_n", "chattering (p2p)", "N"),
)
FAILURES = ("diverged", "non_finite", "controller_refused", "saturated")
WORST = 5


def write_table(rows: Sequence[dict[str, Any]], path: Path) -> None:
    """The rows as CSV, columns in first-seen order; floats written exactly (repr)."""
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    with path.open("w", newline="", encoding="utf-8") as out:
        writer = csv.DictWriter(out, fieldnames=list(columns))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: repr(v) if isinstance(v, float) else v for k, v in row.items()})


def column_type(values: Sequence[Any]) -> str:
    """The Parquet type of a column: bool, int64, float64 or string (None is null; a column
    mixing numbers and text is text, written as the CSV writes it)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        return "bool"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return "int64"
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return "float64"
    return "string"


def write_parquet(
    rows: Sequence[dict[str, Any]], path: Path, metadata: dict[str, Any] | None = None
) -> bool:
    """The rows as a typed Parquet table beside the CSV: the same columns in the same order,
    integers as int64, values and metrics as float64 (NaN kept, a missing value null), text as
    strings; `metadata` goes into the file's schema as JSON (key `smc_offboard`). False when
    pyarrow is not installed (the `parquet` extra)."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    columns: dict[str, None] = {}
    for row in rows:
        columns.update(dict.fromkeys(row))
    types = {
        "bool": pa.bool_(),
        "int64": pa.int64(),
        "float64": pa.float64(),
        "string": pa.string(),
    }
    arrays, fields = [], []
    for name in columns:
        values = [row.get(name) for row in rows]
        kind = column_type(values)
        if kind == "string":
            values = [None if v is None else v if isinstance(v, str) else repr(v) for v in values]
        elif kind == "float64":
            values = [None if v is None else float(v) for v in values]
        arrays.append(pa.array(values, type=types[kind]))
        fields.append(pa.field(name, arrays[-1].type))
    schema = pa.schema(fields, metadata={"smc_offboard": json.dumps(metadata or {})})
    pq.write_table(pa.Table.from_arrays(arrays, schema=schema), path)
    return True


def summarize(rows: Sequence[dict[str, Any]], replay: str) -> dict[str, Any]:
    """Per controller: member count, failure rate by kind, mean/p50/p95/p99/max of the summary
    metrics over the members that did not fail, and the worst members with a replay command
    (`replay` is formatted with seed and controller)."""
    out: dict[str, Any] = {}
    for controller in dict.fromkeys(row["controller"] for row in rows):
        mine = [row for row in rows if row["controller"] == controller]
        failed = [row for row in mine if row["failure"]]
        flown = [row for row in mine if not row["failure"]]
        stats = {}
        for key, _, _ in SUMMARY_METRICS:
            values = np.array([row[key] for row in flown], dtype=float)
            stats[key] = distribution(values[np.isfinite(values)])
        ranked = sorted(
            mine, key=lambda row: (not row["failure"], -_finite(row["max_position_error_m"]))
        )
        out[controller] = {
            "members": len(mine),
            "failures": {kind: sum(row["failure"] == kind for row in mine) for kind in FAILURES},
            "failure_rate": len(failed) / len(mine) if mine else math.nan,
            "metrics": stats,
            "worst": [
                {
                    "member": row["member"],
                    "seed": row["seed"],
                    "failure": row["failure"],
                    "reason": row["reason"],
                    "max_position_error_m": row["max_position_error_m"],
                    "replay": replay.format(seed=row["seed"], controller=controller),
                }
                for row in ranked[:WORST]
            ],
        }
    return out


def _finite(value: float) -> float:
    return value if math.isfinite(value) else math.inf


def distribution(values: np.ndarray) -> dict[str, float | None]:
    """mean, p50, p95, p99 and max of `values` (None each when there are none)."""
    if values.size == 0:
        return {name: None for name in ("mean", "p50", "p95", "p99", "max")}
    p50, p95, p99 = np.percentile(values, [50, 95, 99])
    return {
        "mean": float(values.mean()),
        "p50": float(p50),
        "p95": float(p95),
        "p99": float(p99),
        "max": float(values.max()),
    }


def format_summary(summary: dict[str, Any]) -> str:
    """The summary as a readable table, then the worst members."""
    lines = []
    header = f"{'controller':<11}{'metric':<22}{'mean':>9}{'p50':>9}{'p95':>9}{'p99':>9}{'max':>9}"
    lines += [header, "-" * len(header)]
    for controller, part in summary.items():
        for key, label, unit in SUMMARY_METRICS:
            s = part["metrics"][key]
            cells = "".join(
                f"{'n/a' if s[q] is None else format(s[q], '.3f'):>9}"
                for q in ("mean", "p50", "p95", "p99", "max")
            )
            lines.append(f"{controller:<11}{label + ' (' + unit + ')':<22}{cells}")
    lines.append("")
    for controller, part in summary.items():
        kinds = ", ".join(f"{k} {v}" for k, v in part["failures"].items() if v) or "none"
        lines.append(
            f"{controller}: {part['members']} members, failure rate "
            f"{100.0 * part['failure_rate']:.1f} % ({kinds})"
        )
        for worst in part["worst"]:
            what = worst["failure"] or f"max error {worst['max_position_error_m']:.3f} m"
            lines.append(f"  seed {worst['seed']}: {what}  →  {worst['replay']}")
    return "\n".join(lines)


def write_figure(rows: Sequence[dict[str, Any]], path: Path) -> bool:
    """Box plots of the summary metrics, controllers side by side (PNG); False without
    matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    controllers = list(dict.fromkeys(row["controller"] for row in rows))
    fig, axes = plt.subplots(1, len(SUMMARY_METRICS), figsize=(4.2 * len(SUMMARY_METRICS), 4.2))
    for ax, (key, label, unit) in zip(axes, SUMMARY_METRICS):
        data = []
        for controller in controllers:
            values = np.array(
                [r[key] for r in rows if r["controller"] == controller and not r["failure"]],
                dtype=float,
            )
            data.append(values[np.isfinite(values)])
        ax.boxplot(data, whis=(1, 99), showfliers=True, flierprops={"markersize": 2})
        ax.set_xticks(range(1, len(controllers) + 1), [c.upper() for c in controllers])
        ax.set_title(label)
        ax.set_ylabel(unit)
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    counts = ", ".join(
        f"{c.upper()} {sum(1 for r in rows if r['controller'] == c)}" for c in controllers
    )
    fig.suptitle(f"Campaign members ({counts}); whiskers p1–p99, failures left out")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True
