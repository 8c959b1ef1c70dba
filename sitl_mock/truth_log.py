"""Ground truth of a mock flight, as CSV: what the vehicle really did, not what it reported."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sitl_mock.autopilot import Autopilot

COLUMNS = (
    "t_s",
    "time_boot_ms",
    "x_m",
    "y_m",
    "z_m",
    "vx_mps",
    "vy_mps",
    "vz_mps",
    "qw",
    "qx",
    "qy",
    "qz",
    "p_radps",
    "q_radps",
    "r_radps",
    "f1_cmd_n",
    "f2_cmd_n",
    "f3_cmd_n",
    "f4_cmd_n",
    "armed",
    "mode",
)


class TruthLog:
    """Rows at the onboard rate, buffered and written in batches; `close()` flushes."""

    def __init__(self, path: Path, batch: int = 2500) -> None:
        self.path = Path(path)
        self._file = self.path.open("w", encoding="utf-8")
        self._file.write(",".join(COLUMNS) + "\n")
        self._rows: list[str] = []
        self._batch = batch

    def record(self, ap: Autopilot) -> None:
        """One row of the vehicle's true state and commands."""
        vehicle = ap.vehicle
        s = vehicle.state
        values = (*s.pos_ned, *s.vel_ned, *s.q_wxyz, *s.rates_frd, *vehicle.forces_cmd)
        self._rows.append(
            f"{vehicle.t_s:.4f},{ap.time_boot_ms},"
            + ",".join(f"{v:.17g}" for v in values)
            + f",{int(ap.armed)},{ap.mode.name}\n"
        )
        if len(self._rows) >= self._batch:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows."""
        if self._rows and not self._file.closed:
            self._file.writelines(self._rows)
            self._file.flush()
        self._rows.clear()

    def close(self) -> None:
        """Flush and close (idempotent)."""
        if not self._file.closed:
            self.flush()
            self._file.close()
