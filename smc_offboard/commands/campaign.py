"""`smc-offboard campaign`: fly N drawn members of a campaign and summarize them."""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path

from smc_offboard.argtypes import non_negative_float, positive_float, positive_int
from smc_offboard.commands.common import add_config
from smc_offboard.commands.options import add_engine
from smc_offboard.controllers import controller_names, with_gains


def _with_gains(campaign, controller_type: str, path: str | None):
    """The campaign with `controller_type`'s gains in its base scenario read from `path`."""
    if path is None:
        return campaign
    return dataclasses.replace(campaign, base=with_gains(campaign.base, controller_type, path))


def campaign_controllers() -> dict[str, tuple[str, ...]]:
    """`--controller`'s choices and the controllers each flies."""
    names = controller_names()
    return {"both": ("smc", "pid"), "all": names} | {name: (name,) for name in names}


def register(sub: argparse._SubParsersAction) -> None:
    """Add `campaign` to the subcommands."""
    camp = sub.add_parser(
        "campaign",
        help="fly N drawn members of a campaign in batches and summarize the distribution",
        description="Draw N members from a campaign file (a base scenario and distributions "
        "over its keys: mass, inertia, rotors, wind, gusts, noise, delay, start offset, "
        "trajectory), fly each with the SMC and/or the PID in-process, many vehicles per "
        "batch, over local processes or a Dask cluster. Writes DIR/members.csv (one row per "
        "member and controller: drawn values, exit status, failure, metrics), DIR/summary.json "
        "(mean/p50/p95/p99/max, failure rates, the worst members with their replay command) "
        "and DIR/errors.png. Members are seeds seed..seed+N-1 of the file; any one replays "
        "alone with `simulate --config FILE --seed S --controller C`. Exit 0 when the campaign "
        "ran (whatever its members did), 2 on bad input.",
    )
    add_config(
        camp,
        "campaign YAML: a base scenario and the distributions drawn over its keys "
        "(configs/campaigns/)",
        required=True,
    )
    camp.add_argument("--n", type=positive_int, default=100, help="members (default 100)")
    camp.add_argument(
        "--controller",
        choices=tuple(campaign_controllers()),
        default="both",
        help="which controller flies each member: smc, pid, se3, both (smc and pid, the "
        "default) or all registered, on the same members; --gains goes to the first of them",
    )
    camp.add_argument(
        "--out",
        default="campaign_out",
        metavar="DIR",
        help="output directory (default %(default)s)",
    )
    add_engine(camp)
    camp.add_argument(
        "--duration", type=positive_float, metavar="S", help="override each member's run length"
    )
    camp.add_argument(
        "--max-saturated-s",
        type=non_negative_float,
        default=1.0,
        metavar="S",
        help="a completed member with a rotor command at 0 or f_max for longer than this (after "
        "the metrics' start) counts as a 'saturated' failure (default %(default)s)",
    )
    camp.add_argument(
        "--gains",
        metavar="FILE",
        help="gains YAML of the first controller --controller names (smc for both and all; "
        "e.g. configs/gains/tuned.yaml) instead of the base scenario's",
    )
    camp.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Fly the members, write the table, summary and figure; 0 when the campaign ran."""
    from smc_offboard.campaign import engine, report
    from smc_offboard.campaign.spec import load_campaign

    controllers = campaign_controllers()[args.controller]
    campaign = _with_gains(load_campaign(args.config), controllers[0], args.gains)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    total = args.n * len(controllers)
    workers = args.workers or os.cpu_count() or 1
    where = f"Dask ({args.dask})" if args.dask else f"{workers} local process(es)"
    print(
        f"campaign: {args.n} members × {', '.join(controllers)} = {total} runs on {where}",
        file=sys.stderr,
    )
    start = time.perf_counter()
    try:
        rows = engine.run_campaign(
            campaign,
            args.n,
            controllers,
            workers=workers,
            dask=args.dask,
            batch_size=args.batch_size,
            duration_s=args.duration,
            max_saturated_s=args.max_saturated_s,
            progress=engine.Progress(total),
        )
    except RuntimeError as exc:
        print(f"smc-offboard: {exc}", file=sys.stderr)
        return 2
    wall = time.perf_counter() - start
    report.write_table(rows, out / "members.csv")
    parquet = report.write_parquet(
        rows,
        out / "members.parquet",
        {"config": str(args.config), "first_seed": campaign.seed, "gains": args.gains},
    )
    replay = (
        f"smc-offboard simulate --config {args.config} --seed {{seed}} --controller {{controller}}"
    )
    if args.duration is not None:
        replay += f" --duration {args.duration:g}"
    if args.gains:
        replay += f" --gains {args.gains}"
    summary = report.summarize(rows, replay)
    summary_doc = {
        "config": str(args.config),
        "members": args.n,
        "first_seed": campaign.seed,
        "controllers": list(controllers),
        "wall_s": wall,
        "runs_per_s": total / wall if wall > 0 else None,
        "workers": None if args.dask else workers,
        "dask": args.dask,
        "summary": summary,
    }
    (out / "summary.json").write_text(json.dumps(summary_doc, indent=2) + "\n", encoding="utf-8")
    figure = report.write_figure(rows, out / "errors.png")
    print(report.format_summary(summary))
    print(
        f"\n{total} runs in {wall:.1f} s ({total / wall:.1f} runs/s); wrote {out / 'members.csv'}, "
        + (f"{out / 'members.parquet'}, " if parquet else "")
        + f"{out / 'summary.json'}"
        + (
            f", {out / 'errors.png'}"
            if figure
            else " (no figure: pip install 'smc_offboard[plot]')"
        ),
        file=sys.stderr,
    )
    return 0
