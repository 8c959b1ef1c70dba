"""What `watch` saw: the report it returns and its readable summary."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class WatchReport:
    """What was seen, for the summary and `--json`."""

    url: str
    status: str = "no_heartbeat"
    exit_code: int = 3
    autopilot: str | None = None
    system: int | None = None
    wall_s: float = 0.0
    messages: dict[str, int] = field(default_factory=dict)
    sent: dict[str, int] = field(default_factory=dict)
    lost_frames: int = 0
    modes: list[tuple[int, str, bool]] = field(default_factory=list)
    statustexts: list[tuple[int, int, str]] = field(default_factory=list)
    rate_requests: dict[str, str] = field(default_factory=dict)
    counters: dict[str, int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return dict(self.__dict__)


def format_watch(report: dict[str, Any]) -> str:
    """A readable summary of a watch report."""
    if report["system"] is None:
        return f"status: {report['status']} (no autopilot heartbeat on {report['url']})"
    top = sorted(
        ((k, v) for k, v in report["messages"].items() if k.isupper()), key=lambda kv: -kv[1]
    )[:8]
    total = sum(v for k, v in report["messages"].items() if k.isupper())
    modes = " → ".join(dict.fromkeys(mode for _, mode, _ in report["modes"])) or "n/a"
    sent = ", ".join(f"{k} {v}" for k, v in report["sent"].items()) or "nothing"
    lines = [
        f"status: {report['status']}",
        f"autopilot: {report['autopilot']} system {report['system']} on {report['url']}",
        f"watched {report['wall_s']:.1f} s: {total} messages "
        f"({', '.join(f'{k} {v}' for k, v in top)}), {report['lost_frames']} lost on the way",
        f"modes: {modes}; {len(report['statustexts'])} status texts",
        f"sent: {sent}",
    ]
    if report["rate_requests"]:
        lines.append(
            "message intervals: "
            + ", ".join(f"{k} {v}" for k, v in report["rate_requests"].items())
        )
    return "\n".join(lines)
