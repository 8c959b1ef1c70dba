"""`--rerun save:PATH.rrd | connect:URL | spawn`: where a run's telemetry goes."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import rerun as rr

APP_ID = "smc_offboard"
VIEWER_HOST = "127.0.0.1"
VIEWER_PORT = 9876
HELP = (
    "stream telemetry to Rerun: save:PATH.rrd records to a file, connect:URL streams to a "
    "running viewer (e.g. connect:rerun+http://127.0.0.1:9876/proxy), spawn starts a local "
    "viewer on 127.0.0.1:9876 (without a display, or if none comes up, it saves to "
    "smc_offboard-TIME.rrd instead); off by default"
)


class RerunSpecError(ValueError):
    """A --rerun value that cannot be used."""


def has_display(environ: dict[str, str] | os._Environ[str] = os.environ) -> bool:
    """Whether a local viewer could open a window."""
    return bool(environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY")) or sys.platform in (
        "darwin",
        "win32",
    )


def _listening(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.settimeout(0.2)
        return sock.connect_ex((VIEWER_HOST, port)) == 0


def spawn_viewer(warn: Callable[[str], None], wait_s: float = 10.0) -> str | None:
    """A local viewer on 127.0.0.1 (rerun's own spawn listens on every interface); the URL to
    stream to, or None if none came up within `wait_s`. A viewer already there is reused."""
    url = f"rerun+http://{VIEWER_HOST}:{VIEWER_PORT}/proxy"
    if _listening(VIEWER_PORT):
        return url
    command = [sys.executable, "-m", "rerun", "--bind", VIEWER_HOST, "--port", str(VIEWER_PORT)]
    try:
        subprocess.Popen(
            command,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,  # the viewer outlives the run
        )
    except OSError as exc:
        warn(f"--rerun spawn: cannot start the viewer: {exc}")
        return None
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        if _listening(VIEWER_PORT):
            return url
        time.sleep(0.1)
    return None


def open_recording(
    spec: str,
    link: bool = False,
    environ: dict[str, str] | os._Environ[str] = os.environ,
    warn: Callable[[str], None] = lambda text: print(text, file=sys.stderr),
    watch: bool = False,
) -> tuple[rr.RecordingStream, str]:
    """A recording stream for `spec`, with the dashboard (`layout.dashboard(link, watch)`); and
    where it goes, in words."""
    # Imported here: every command line imports this module for its help text, and the SDK
    # takes seconds to import on a busy machine.
    import rerun as rr

    from smc_offboard.viz.layout import dashboard

    kind, _, target = spec.partition(":")
    rec = rr.RecordingStream(APP_ID)
    blueprint = dashboard(link, watch)
    if kind == "save":
        if not target.endswith(".rrd"):
            raise RerunSpecError(f"--rerun {spec!r}: expected save:PATH.rrd")
        path = Path(target)
        if not path.parent.is_dir():
            raise RerunSpecError(f"--rerun {spec!r}: no directory {path.parent}")
        rec.save(path, default_blueprint=blueprint)
        return rec, f"recording to {path}"
    if kind == "connect":
        rec.connect_grpc(target or None, default_blueprint=blueprint)
        return rec, f"streaming to {target or 'the default viewer address'}"
    if kind == "spawn" and not target:
        if not has_display(environ):
            path = Path(f"smc_offboard-{time.strftime('%Y%m%d-%H%M%S')}.rrd")
            warn(f"--rerun spawn: no display here (DISPLAY is not set); saving to {path}")
            rec.save(path, default_blueprint=blueprint)
            return rec, f"recording to {path}"
        url = spawn_viewer(warn)
        if url is None:
            path = Path(f"smc_offboard-{time.strftime('%Y%m%d-%H%M%S')}.rrd")
            warn(f"--rerun spawn: no viewer came up; saving to {path}")
            rec.save(path, default_blueprint=blueprint)
            return rec, f"recording to {path}"
        rec.connect_grpc(url, default_blueprint=blueprint)
        return rec, f"streaming to a local viewer at {url}"
    raise RerunSpecError(f"--rerun {spec!r}: expected save:PATH.rrd, connect:URL or spawn")
