"""Flights against the mock for tests: the configurations, and the `flying` fixture (mock in a
thread, lockstep by default, so a test can read the autopilot's state afterwards)."""

from __future__ import annotations

import dataclasses

import pytest

from sitl_mock.server import MockOptions, start_in_thread
from smc_offboard.config import default_scenario_path
from smc_offboard.controllers import with_gains
from smc_offboard.offboard.config import load_fly_config
from smc_offboard.offboard.flight import Flight, open_session
from smc_offboard.trajectory import TrajectoryParams

# The paper's world, which these tests are written against: Table II on every autopilot (not
# the per-autopilot defaults) and the mock hosting the paper scenario (not the flavour's SITL).
CONFIG, SQUARE = load_fly_config(None, None)
CONFIG = with_gains(CONFIG, "smc", "paper")
PAPER = default_scenario_path()
SHORT = dataclasses.replace(
    CONFIG, mission=TrajectoryParams(kind="hover", hover_s=3.0), takeoff_s=2.0, descend_s=1.5
)
HOVER = SHORT.mission.build()


def modes_of(report) -> list[str]:
    """Mode names in order, repeats folded."""
    names: list[str] = []
    for _, mode, _ in report.modes:
        if not names or names[-1] != mode:
            names.append(mode)
    return names


@pytest.fixture
def flying():
    """fly(config, autopilot, faults=..., interrupted=..., gcs=..., mock={MockOptions field: value})
    → (report, autopilot)."""
    stop = []

    def fly(
        config=SHORT,
        autopilot="px4",
        faults=(),
        lockstep=True,
        interrupted=None,
        gcs=None,
        mock=None,
        on_progress=None,
        set_guid_options=True,
        trajectory=HOVER,
    ):
        session = open_session("udpin:127.0.0.1:0", config)
        port = session.link.local_address[1]
        server, thread = start_in_thread(
            MockOptions(
                autopilot=autopilot,
                out=f"udpout:127.0.0.1:{port}",
                lockstep=lockstep,
                faults=tuple(faults),
                gcs=gcs,
                **{"estimator_ready_s": 0.5, "config": PAPER, **(mock or {})},
            )
        )
        stop.append((server, thread, session))
        flight = Flight(
            session,
            config,
            trajectory,
            autopilot=autopilot,
            set_guid_options=set_guid_options,
            interrupted=(lambda: interrupted(flight)) if interrupted else (lambda: False),
            progress=(lambda line: on_progress(line, server))
            if on_progress
            else (lambda line: None),
        )
        fly.server = server
        report = flight.run()
        # (The frame after the last answer waits in vain: that miss is not the flight's.)
        fly.misses_in_flight = server.counters["lockstep_misses"]
        # Let the mock run on a little so the final mode is the settled one.
        session.pump_until(lambda: False, 0.3)
        return report, server.autopilot

    yield fly
    for server, thread, session in stop:
        server.stop()
        thread.join(10)
        session.close()
        assert not thread.is_alive()
