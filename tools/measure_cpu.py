"""The CPU budget of `fly` on this machine: a real-time paper-square flight (not lockstep)
against `sitl-mock` in its own process, over one link kind; prints the CPU share of one core
that `fly` and the mock used while the mission flew (psutil, between fly's `flying` and
`LAND requested` progress lines), fly's CPU seconds from start to landed, and its latency.

    python tools/measure_cpu.py udp|tcp|serial

About 75 s per run. Ports are picked free on 127.0.0.1; the serial link is a pty.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil


def _free_port(kind: int) -> int:
    with socket.socket(socket.AF_INET, kind) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _cpu(times) -> float:
    return times.user + times.system


def main(kind: str) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="smc-cpu-"))
    udp, tcp, tty = _free_port(socket.SOCK_DGRAM), _free_port(socket.SOCK_STREAM), tmp / "tty"
    mock_out, url = {
        "udp": (f"udpout:127.0.0.1:{udp}", f"udpin:127.0.0.1:{udp}"),
        "tcp": (f"tcpin:127.0.0.1:{tcp}", f"tcp:127.0.0.1:{tcp}"),
        "serial": (f"pty:{tty}", f"{tty},921600"),
    }[kind]
    python = sys.executable
    mock = subprocess.Popen(
        [python, "-m", "sitl_mock", "--out", mock_out], stderr=subprocess.PIPE, text=True
    )
    mock.stderr.readline()  # its links are up
    started = time.monotonic()
    report = tmp / "fly.json"
    fly = subprocess.Popen(
        [python, "-m", "smc_offboard.cli", "fly", "--connect", url, "--json", str(report)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    fly_proc, mock_proc = psutil.Process(fly.pid), psutil.Process(mock.pid)
    marks = {}
    try:
        for line in fly.stderr:
            if "flying:" in line:
                marks["start"] = time.monotonic(), fly_proc.cpu_times(), mock_proc.cpu_times()
            elif "LAND requested" in line:
                marks["end"] = time.monotonic(), fly_proc.cpu_times(), mock_proc.cpu_times()
            elif "landed and disarmed" in line:
                marks["landed"] = time.monotonic() - started, _cpu(fly_proc.cpu_times())
        fly.wait(60)
    finally:
        mock.send_signal(signal.SIGTERM)
        mock.wait(30)
    (t0, fly0, mock0), (t1, fly1, mock1) = marks["start"], marks["end"]
    flown = json.loads(report.read_text())
    return {
        "link": kind,
        "mission_wall_s": round(t1 - t0, 1),
        "fly_share_of_one_core": round((_cpu(fly1) - _cpu(fly0)) / (t1 - t0), 3),
        "mock_share_of_one_core": round((_cpu(mock1) - _cpu(mock0)) / (t1 - t0), 3),
        "start_to_landed_s": round(marks["landed"][0], 1),
        "fly_cpu_start_to_landed_s": round(marks["landed"][1], 2),
        "status": flown["status"],
        "latency_p50_us": round(flown["latency_p50_us"]),
        "latency_p99_us": round(flown["latency_p99_us"]),
        "load_average": [round(v, 2) for v in os.getloadavg()],
    }


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] not in ("udp", "tcp", "serial"):
        sys.exit(__doc__)
    print(json.dumps(main(sys.argv[1])))
