"""Rerun telemetry: recordings of simulate and demo read back with every entity, the right number
of samples and the run's own values; spawn without a display saves instead; the figures."""

from __future__ import annotations

import inspect
import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk as rrc

from smc_offboard.cli import main as cli_main
from smc_offboard.config import default_scenario_path, load
from smc_offboard.offboard.recorders import FlightLog, WatchLog
from smc_offboard.sim.scenario import Scenario
from smc_offboard.sim.simulator import simulate
from smc_offboard.viz import layout
from smc_offboard.viz.flight_log import FlightRecorder
from smc_offboard.viz.plot import FIGURES, read_series
from smc_offboard.viz.recording import open_recording
from smc_offboard.viz.watch_log import WatchRecorder

SERIES = [
    *(layout.position(a, w) for a in layout.AXES for w in ("measured", "reference")),
    *(layout.attitude(a, w) for a in layout.EULER for w in ("measured", "reference")),
    *(f"thrust/{r}" for r in (*layout.ROTORS, "collective")),
    "error/position_norm",
]


def _rows(path: Path) -> Counter[str]:
    rows: Counter[str] = Counter()
    for chunk in rrc.RrdReader(path).stream():
        rows[chunk.entity_path.lstrip("/")] += chunk.num_rows
    return rows


def test_simulate_recording_holds_every_entity_with_the_runs_values(tmp_path: Path) -> None:
    path = tmp_path / "sim.rrd"
    assert cli_main(["simulate", "--duration", "4", "--rerun", f"save:{path}"]) == 0
    result = simulate(load(Scenario, default_scenario_path()), duration_s=4.0)
    records = result.records
    n = len(records.t_s)
    rows = _rows(path)
    for name in [*SERIES, *(f"surfaces/{s}" for s in layout.SURFACES)]:
        assert rows[name] == n, name
    for name in ("world/vehicle", "world/vehicle/thrust", "world/target"):
        assert rows[name] == n, name
    for name in ("world", "world/vehicle/airframe", "world/reference_path", "world/flown_path"):
        assert rows[name] == 1, name  # static
    series = read_series(path)
    t, x = series[layout.position("x", "measured")]
    np.testing.assert_allclose(t, records.t_s, atol=1e-9)
    np.testing.assert_array_equal(x, records.pos_ned[:, 0])
    np.testing.assert_array_equal(series["thrust/rotor_3"][1], records.forces_cmd[:, 2])
    np.testing.assert_array_equal(series["surfaces/S4"][1], records.surfaces[:, 3])
    _, err = series["error/position_norm"]
    np.testing.assert_allclose(err, np.linalg.norm(records.pos_ned - records.pos_ref_ned, axis=1))


def test_demo_recording_has_the_flight_and_the_link(tmp_path: Path) -> None:
    path, report = tmp_path / "demo.rrd", tmp_path / "demo.json"
    args = ["demo", "--mission", "hover", "--rerun", f"save:{path}", "--json", str(report)]
    assert cli_main(args) == 0
    client = json.loads(report.read_text())["client"]
    rows = _rows(path)
    # One row per answered mission frame (all valid here), batched by the second.
    assert rows[layout.position("x", "measured")] == client["mission_setpoints"]
    for name in [*SERIES, "surfaces/S1", "surfaces/S3", "world/vehicle", "world/target"]:
        assert rows[name] > 0, name
    assert rows["thrust/rotor_1"] > rows[layout.position("x", "measured")]  # the mock's 250 Hz
    for name in ("link/position_hz", "link/setpoint_hz", "link/invalid_frames_per_s"):
        assert rows[name] >= 5, name
    assert rows["events"] >= 3  # disarmed → armed → OFFBOARD → LAND …
    _, rate = read_series(path)["link/position_hz"]
    assert 90.0 < np.median(rate) < 110.0  # 100 Hz requested
    _, err = read_series(path)["error/position_norm"]
    assert np.nanmax(err) < 1.0


def test_spawn_without_a_display_saves_instead(tmp_path: Path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert cli_main(["simulate", "--duration", "1", "--rerun", "spawn"]) == 0
    assert "no display" in capsys.readouterr().err
    (saved,) = tmp_path.glob("smc_offboard-*.rrd")
    assert _rows(saved)[layout.position("z", "measured")] == 250


def test_bad_rerun_specs_are_refused_before_any_work(tmp_path: Path, capsys) -> None:
    for spec in ("bogus", "save:out.txt", f"save:{tmp_path}/missing/x.rrd"):
        assert cli_main(["simulate", "--rerun", spec]) == 2
        assert "--rerun" in capsys.readouterr().err
    with pytest.raises(ValueError, match="expected save"):
        open_recording("spawn:now")


def test_plot_writes_the_four_figures(tmp_path: Path) -> None:
    path = tmp_path / "sim.rrd"
    assert cli_main(["simulate", "--duration", "3", "--rerun", f"save:{path}"]) == 0
    out = tmp_path / "figures"
    assert cli_main(["plot", str(path), "--out", str(out)]) == 0
    for name in FIGURES:
        png = out / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert cli_main(["plot", str(tmp_path / "none.rrd")]) == 2
    (tmp_path / "junk.rrd").write_text("not a recording")
    assert cli_main(["plot", str(tmp_path / "junk.rrd")]) == 2


@pytest.mark.parametrize(
    "protocol, recorder", [(FlightLog, FlightRecorder), (WatchLog, WatchRecorder)]
)
def test_the_rerun_recorders_provide_what_fly_and_watch_call(protocol, recorder) -> None:
    methods = [m for m in vars(protocol) if not m.startswith("_")]
    assert len(methods) >= 4
    for method in methods:
        wanted = inspect.signature(getattr(protocol, method)).parameters
        assert list(inspect.signature(getattr(recorder, method)).parameters) == list(wanted)
