"""Where everything goes in a recording, and the dashboard that lays it out (the paper's
Figs. 5–8: position, attitude, rotor thrusts, the 3-D path), one name per series."""

from __future__ import annotations

import rerun.blueprint as rrb

TIMELINE = "time_boot"  # the simulated / autopilot clock, seconds since boot
WORLD = "world"  # NED, metres
VEHICLE = "world/vehicle"
AXES = ("x", "y", "z")
EULER = ("roll", "pitch", "yaw")
ROTORS = ("rotor_1", "rotor_2", "rotor_3", "rotor_4")
SURFACES = ("S1", "S2", "S3", "S4", "S5", "S6")


def position(axis: str, which: str) -> str:
    """`which` is measured or reference."""
    return f"position/{axis}/{which}"


def attitude(angle: str, which: str) -> str:
    """`which` is measured or reference."""
    return f"attitude/{angle}/{which}"


def dashboard(link: bool = False, watch: bool = False) -> rrb.Blueprint:
    """The 3-D view beside the figure groups; with `link`, the link's health and events too;
    with `watch` (`smc-offboard watch`), what a vehicle reports instead of what our controller
    computes: velocity, battery and estimator in place of the sliding variables."""
    series = [
        rrb.TimeSeriesView(origin="/position", name="position (Fig. 5)"),
        rrb.TimeSeriesView(origin="/attitude", name="attitude (Fig. 6)"),
        rrb.TimeSeriesView(origin="/thrust", name="rotor thrusts (Fig. 7)"),
    ]
    if watch:
        series[2] = rrb.TimeSeriesView(origin="/thrust", name="thrust setpoint (normalized)")
        series += [
            rrb.TimeSeriesView(origin="/velocity", name="velocity"),
            rrb.TimeSeriesView(origin="/battery", name="battery"),
            rrb.TimeSeriesView(origin="/estimator", name="estimator"),
        ]
    else:
        series += [
            rrb.TimeSeriesView(origin="/surfaces", name="sliding variables"),
            rrb.TimeSeriesView(origin="/error", name="tracking error"),
        ]
    if link or watch:
        series += [
            rrb.TimeSeriesView(origin="/link", name="link health"),
            rrb.TextLogView(origin="/events", name="modes and events"),
        ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin=f"/{WORLD}", name="3-D path (Fig. 8)"),
            rrb.Grid(*series),
            column_shares=[2, 3],
        ),
        collapse_panels=True,
    )
