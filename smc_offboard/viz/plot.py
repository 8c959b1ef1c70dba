"""`smc-offboard plot RECORDING`: the paper's Figs. 5–8 (position, attitude, rotor thrusts, the
3-D path) as PNG from a Rerun recording of `simulate`, `fly` or `demo`. Needs matplotlib (the
`plot` extra)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
import rerun.chunk as rrc

from smc_offboard.viz import layout

FIGURES = ("fig5_position.png", "fig6_attitude.png", "fig7_rotor_thrusts.png", "fig8_path_3d.png")


class PlotError(ValueError):
    """A recording that cannot be plotted."""


def read_series(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every scalar series in a recording: entity path (no leading /) → (t_s, values), in time
    order."""
    if not path.is_file():
        raise PlotError(f"{path}: no such recording")
    pieces: dict[str, list[tuple[np.ndarray, np.ndarray]]] = defaultdict(list)
    try:
        chunks = list(rrc.RrdReader(path).stream())
    except Exception as exc:  # the reader raises its own types for a file that is not an RRD
        raise PlotError(f"{path}: not a Rerun recording ({exc})") from None
    for chunk in chunks:
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if layout.TIMELINE not in names or "Scalars:scalars" not in names:
            continue
        t = np.asarray(batch.column(layout.TIMELINE).cast("int64"), dtype=float) / 1e9
        values = np.array(
            [v[0] if v else np.nan for v in batch.column("Scalars:scalars").to_pylist()]
        )
        pieces[chunk.entity_path.lstrip("/")].append((t, values))
    series = {}
    for name, parts in pieces.items():
        t = np.concatenate([p[0] for p in parts])
        v = np.concatenate([p[1] for p in parts])
        order = np.argsort(t, kind="stable")
        series[name] = (t[order], v[order])
    return series


def write_figures(series: dict[str, tuple[np.ndarray, np.ndarray]], out_dir: Path) -> list[Path]:
    """The four figures into `out_dir`; their paths."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise PlotError("plotting needs matplotlib: pip install 'smc-offboard[plot]'") from None
    needed = [layout.position(a, w) for a in layout.AXES for w in ("measured", "reference")]
    missing = [n for n in needed if n not in series]
    if missing:
        raise PlotError(f"the recording has no {missing[0]} (is it one of ours?)")
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = [out_dir / name for name in FIGURES]

    def pair_figure(kind: str, names, unit: str, scale: float, title: str, path: Path) -> None:
        fig, axes = plt.subplots(len(names), 1, sharex=True, figsize=(8, 6))
        for ax, name in zip(axes, names):
            for which, style in (("reference", "--"), ("measured", "-")):
                key = f"{kind}/{name}/{which}"
                if key in series:
                    t, v = series[key]
                    ax.plot(t - t[0], v * scale, style, label=which, linewidth=1)
            ax.set_ylabel(f"{name} ({unit})")
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper right")
        axes[0].set_title(title)
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)

    pair_figure("position", layout.AXES, "m", 1.0, "Position tracking (cf. Fig. 5)", paths[0])
    pair_figure(
        "attitude", layout.EULER, "deg", 180.0 / np.pi, "Attitude tracking (cf. Fig. 6)", paths[1]
    )
    fig, ax = plt.subplots(figsize=(8, 4))
    for name in (*layout.ROTORS, "collective"):
        key = f"thrust/{name}"
        if key in series:
            t, v = series[key]
            ax.plot(t - series[needed[0]][0][0], v, label=name, linewidth=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_title("Rotor thrusts (cf. Fig. 7)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", ncol=5, fontsize=8)
    fig.tight_layout()
    fig.savefig(paths[2], dpi=110)
    plt.close(fig)
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    heights = []
    for which, style in (("reference", "--"), ("measured", "-")):
        x, y, z = (series[layout.position(a, which)][1] for a in layout.AXES)
        ax.plot(x, y, -z, style, label=which, linewidth=1)  # height up
        heights.append(-z)
    # At least a metre of height: millimetre wobbles are not drawn as mountains.
    lo, hi = np.nanmin(np.concatenate(heights)), np.nanmax(np.concatenate(heights))
    middle, half = 0.5 * (lo + hi), max(0.5 * (hi - lo), 0.5)
    ax.set_zlim(middle - half, middle + half)
    ax.set_xlabel("north (m)")
    ax.set_ylabel("east (m)")
    ax.set_zlabel("height (m)")
    ax.set_title("3-D path (cf. Fig. 8)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(paths[3], dpi=110)
    plt.close(fig)
    return paths
