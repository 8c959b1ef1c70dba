"""ArduPilot SITL's dataflash logs, read for the estimate's errors: EKF3's output (`XKF1`, core
0) against the simulator's truth (`SIM2` position and velocity, `SIM` attitude), over the flight
that `fly` flew in GUIDED_NOGPS. The I/O edge of `smc-offboard fit-estimate`."""

from __future__ import annotations

import contextlib
import os
import struct
import sys
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from pymavlink import DFReader

from smc_offboard.sim.estimate_fit import EstimateRecord

GUIDED_NOGPS = 20  # ArduCopter's mode number
# Samples kept before the mission starts: the ground, for the model's starting errors.
BEFORE_S = 3.0
TYPES = ("MODE", "XKF1", "SIM2", "SIM")
# The fit starts 5 s into the mission; this leaves it 10 s at least.
MIN_MISSION_S = 15.0


class DataflashError(ValueError):
    """The log lacks what the fit needs (names the log and what is missing)."""


def read_log(path: Path) -> dict[str, np.ndarray]:
    """The binary log's rows of the types the fit reads, as arrays (time in seconds first);
    "skipped" holds the count of bytes pymavlink could not read as messages. A file pymavlink
    cannot read at all is a `DataflashError`."""
    with _stderr_lines() as chatter:
        try:
            log = DFReader.DFReader_binary(str(path), zero_time_base=False)
        except (ValueError, IndexError, struct.error) as exc:  # an empty or truncated file
            raise DataflashError(f"{path}: not a readable dataflash log ({exc})") from exc
        try:
            rows = rows_of(iter(lambda: log.recv_match(type=list(TYPES)), None))
        except (AttributeError, IndexError, struct.error) as exc:
            raise DataflashError(f"{path}: a damaged message ({exc})") from exc
        finally:
            log.close()
    rows["skipped"] = np.array([sum("bad header" in line for line in chatter)])
    return rows


@contextlib.contextmanager
def _stderr_lines() -> Iterator[list[str]]:
    """Capture standard error, file descriptor 2 and `sys.stderr` both (pymavlink prints a line
    per unreadable byte, from C or from Python), into a list of lines filled when the block
    ends. Process-wide while it lasts: not for use beside other threads that write there."""
    lines: list[str] = []
    sys.stderr.flush()
    with tempfile.TemporaryFile(mode="w+") as sink:
        saved = os.dup(2)
        try:
            os.dup2(sink.fileno(), 2)
            with contextlib.redirect_stderr(sink):
                yield lines
        finally:
            sink.flush()
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            lines.extend(sink.read().splitlines())


def rows_of(messages: Iterable[Any]) -> dict[str, np.ndarray]:
    """Dataflash messages (pymavlink's) as arrays per type: MODE (t, mode), XKF1 of core 0
    (t, PN, PE, VN, VE, Yaw), SIM2 (t, PN, PE, VN, VE), SIM (t, Yaw); t in seconds."""
    rows: dict[str, list[tuple[float, ...]]] = {name: [] for name in TYPES}
    for m in messages:
        kind = m.get_type()
        t = m.TimeUS * 1e-6
        if kind == "MODE":
            rows[kind].append((t, int(m.Mode)))
        elif kind == "XKF1":
            if m.C == 0:
                rows[kind].append((t, m.PN, m.PE, m.VN, m.VE, m.Yaw))
        elif kind == "SIM2":
            rows[kind].append((t, m.PN, m.PE, m.VN, m.VE))
        else:
            rows[kind].append((t, m.Yaw))
    return {kind: np.array(values, dtype=float) for kind, values in rows.items()}


def estimate_record(path: Path) -> EstimateRecord:
    """The flight's estimate against the truth at XKF1's rate, timed from the switch to
    GUIDED_NOGPS to the switch out of it (the mission)."""
    return record_of(read_log(path), str(path))


def record_of(rows: dict[str, np.ndarray], path: str) -> EstimateRecord:
    """`estimate_record` of a log's `rows_of` (`path` names the log in errors)."""
    skipped = int(rows["skipped"][0]) if "skipped" in rows else 0
    for kind in TYPES:
        if len(rows[kind]) == 0:
            why = f"{skipped} unreadable bytes; " if skipped else ""
            raise DataflashError(
                f"{path}: no {kind} messages ({why}an ArduPilot SITL dataflash log of a flight "
                "has MODE, XKF1, SIM2 and SIM)"
            )
    modes = rows["MODE"]
    entries = np.flatnonzero(modes[:, 1] == GUIDED_NOGPS)
    if len(entries) == 0:
        raise DataflashError(f"{path}: the vehicle never entered GUIDED_NOGPS")
    start = modes[entries[0], 0]
    later = modes[entries[0] + 1 :, 0]
    end = later[0] if len(later) else rows["XKF1"][-1, 0]
    if end - start < MIN_MISSION_S:
        raise DataflashError(
            f"{path}: {end - start:.1f} s in GUIDED_NOGPS, too short to fit "
            f"(needs {MIN_MISSION_S:.0f} s)"
        )
    ekf, sim2, sim = rows["XKF1"], rows["SIM2"], rows["SIM"]
    keep = (ekf[:, 0] >= start - BEFORE_S) & (ekf[:, 0] <= end)
    ekf = ekf[keep]
    t = ekf[:, 0]
    truth = np.column_stack([np.interp(t, sim2[:, 0], sim2[:, k]) for k in range(1, 5)])
    true_yaw = np.unwrap(np.radians(sim[:, 1]))
    yaw = np.interp(t, sim[:, 0], true_yaw)
    heading = np.radians(ekf[:, 5]) - yaw
    return EstimateRecord(
        t_s=t - start,
        yaw_rad=yaw,
        vel_ned=truth[:, 2:4],
        pos_error_m=ekf[:, 1:3] - truth[:, 0:2],
        vel_error_mps=ekf[:, 3:5] - truth[:, 2:4],
        heading_error_rad=np.angle(np.exp(1j * heading)),
        mission_s=float(end - start),
    )
