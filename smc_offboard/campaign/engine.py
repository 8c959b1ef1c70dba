"""Fly a campaign's members in batches: in this process, over local processes, or on Dask.

Each task draws its members from the campaign (member i is rebuilt from its seed alone) and
flies them with `simulate_batch`; the rows come back sorted by controller and member, so the
table does not depend on where or in what order the tasks ran.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, TextIO

from smc_offboard.campaign.spec import Campaign, replace_key
from smc_offboard.sim.metrics import Metrics
from smc_offboard.sim.simulator import ExitStatus, MemberResult, simulate_batch

CONTROLLERS = ("smc", "pid")
METRICS = tuple(f.name for f in dataclasses.fields(Metrics))
SATURATED = "saturated"


@dataclass(frozen=True)
class Task:
    """One batch: these members of the campaign, flown by one controller. `overrides`, when
    given, holds per member the scenario keys set after its draw (the tuner's candidates)."""

    controller: str
    members: tuple[int, ...]
    overrides: tuple[tuple[tuple[str, Any], ...], ...] = ()


def plan(n: int, controllers: Sequence[str], batch_size: int, workers: int) -> list[Task]:
    """Batches of at most `batch_size` members, at least `workers` of them when there are
    enough members, each controller's members split evenly."""
    per_controller = max(1, math.ceil(workers / len(controllers)))
    count = max(math.ceil(n / batch_size), min(per_controller, n))
    size = math.ceil(n / count)
    tasks = []
    for controller in controllers:
        for start in range(0, n, size):
            tasks.append(Task(controller, tuple(range(start, min(start + size, n)))))
    return tasks


def member_row(
    index: int,
    controller: str,
    drawn: dict[str, Any],
    result: MemberResult,
    max_saturated_s: float,
) -> dict[str, Any]:
    """One table row: the member, its drawn values, how it ended and its metrics."""
    row: dict[str, Any] = {"member": index, "seed": result.seed, "controller": controller}
    for key, value in drawn.items():
        if isinstance(value, tuple):
            row.update({f"{key}[{i}]": v for i, v in enumerate(value)})
        else:
            row[key] = value
    failure = "" if result.exit_status is ExitStatus.COMPLETED else result.exit_status.value
    if not failure and result.metrics.saturated_s > max_saturated_s:
        failure = SATURATED
    row.update(
        {
            "status": result.exit_status.value,
            "failure": failure,
            "reason": result.reason,
            "sim_time_s": result.sim_time_s,
        }
    )
    row.update(result.metrics.as_dict())
    return row


def run_task(
    campaign: Campaign, task: Task, duration_s: float | None, max_saturated_s: float
) -> list[dict[str, Any]]:
    """Draw the task's members and fly them as one batch (this is what workers run)."""
    scenarios, drawn = [], []
    for k, index in enumerate(task.members):
        scenario, values = campaign.member(campaign.member_seed(index))
        for key, value in task.overrides[k] if task.overrides else ():
            scenario = replace_key(scenario, key, value)
        scenarios.append(dataclasses.replace(scenario, controller_type=task.controller))
        drawn.append(values)
    results = simulate_batch(scenarios, duration_s=duration_s)
    return [
        member_row(index, task.controller, values, result, max_saturated_s)
        for index, values, result in zip(task.members, drawn, results)
    ]


def run_campaign(
    campaign: Campaign,
    n: int,
    controllers: Sequence[str] = CONTROLLERS,
    workers: int | None = None,
    dask: str | None = None,
    batch_size: int = 250,
    duration_s: float | None = None,
    max_saturated_s: float = 1.0,
    progress: Callable[[int], None] | None = None,
) -> list[dict[str, Any]]:
    """Every member under every controller, one row each, sorted by controller and member.

    `workers` local processes (default: one per core; 1 runs here), or a Dask cluster when
    `dask` is "local" (a LocalCluster on 127.0.0.1 with `workers` processes) or a scheduler
    address. `progress` gets the number of member runs finished so far."""
    workers = workers or os.cpu_count() or 1
    tasks = plan(n, controllers, batch_size, workers)
    rows: list[dict[str, Any]] = []
    with Runner(campaign, workers, dask, duration_s, max_saturated_s) as runner:
        for _, batch in runner.run(tasks):
            rows.extend(batch)
            if progress is not None:
                progress(len(rows))
    order = {name: i for i, name in enumerate(controllers)}
    rows.sort(key=lambda row: (order[row["controller"]], row["member"]))
    return rows


class Runner:
    """Where tasks run: this process (`workers` 1), a pool of local processes, or a Dask
    cluster (`dask` "local" or a scheduler address). Open across many `run` calls (the tuner's
    generations), closed by the `with` block."""

    def __init__(
        self,
        campaign: Campaign,
        workers: int,
        dask: str | None = None,
        duration_s: float | None = None,
        max_saturated_s: float = 1.0,
    ) -> None:
        self.campaign = campaign
        self.workers = workers
        self.args = (duration_s, max_saturated_s)
        self._dask = dask
        self._pool: ProcessPoolExecutor | None = None
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> Runner:
        if self._dask is not None:
            self._open_dask(self._dask)
        elif self.workers > 1:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def run(self, tasks: Sequence[Task]) -> Iterator[tuple[int, list[dict[str, Any]]]]:
        """(task index, its rows) for each task, as they finish."""
        campaign, args = self.campaign, self.args
        if self._client is not None:
            from dask.distributed import as_completed as dask_completed

            futures = [
                self._client.submit(run_task, campaign, task, *args, pure=False) for task in tasks
            ]
            index = {future.key: i for i, future in enumerate(futures)}
            for future in dask_completed(futures):
                yield index[future.key], future.result()
        elif self._pool is not None:
            pending = {
                self._pool.submit(run_task, campaign, task, *args): i
                for i, task in enumerate(tasks)
            }
            try:
                for future in as_completed(pending):
                    yield pending[future], future.result()
            finally:
                for future in pending:
                    future.cancel()
        else:
            for i, task in enumerate(tasks):
                yield i, run_task(campaign, task, *args)

    def _open_dask(self, address: str) -> None:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise RuntimeError(
                "--dask needs dask.distributed: pip install 'smc_offboard[campaign]'"
            ) from None
        if address == "local":
            self._cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
            )
            self._client = Client(self._cluster)
        else:
            self._client = Client(address, timeout=10)


class Progress:
    """A progress bar with rate and ETA on a terminal; a line per update elsewhere."""

    def __init__(self, total: int, stream: TextIO | None = None, label: str = "campaign") -> None:
        self.total = total
        self.stream = sys.stderr if stream is None else stream
        self.label = label
        self.start = time.perf_counter()
        self.tty = self.stream.isatty()

    def __call__(self, done: int) -> None:
        elapsed = time.perf_counter() - self.start
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - done) / rate if rate > 0 else math.inf
        width = 24
        filled = round(width * done / self.total) if self.total else width
        bar = "#" * filled + "-" * (width - filled)
        eta_text = "--:--" if not math.isfinite(eta) else f"{int(eta) // 60}:{int(eta) % 60:02d}"
        line = (
            f"{self.label} [{bar}] {done}/{self.total} runs  {rate:.1f}/s  "
            f"elapsed {elapsed:.0f} s  ETA {eta_text}"
        )
        self.stream.write(("\r" + line) if self.tty else line + "\n")
        if self.tty and done >= self.total:
            self.stream.write("\n")
        self.stream.flush()
