"""The README's measurement tables are rendered from docs/figures.json, and fresh runs give
that file's figures to the last bit (samples of every section; the rest by the same code)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from pinned import REL, assert_pinned, generated, pinned

from smc_offboard import bench, figures
from smc_offboard.cli import main

README = Path(__file__).resolve().parent.parent / "README.md"


def test_every_readme_table_is_rendered_from_the_generated_file() -> None:
    tables = figures.readme_tables(README.read_text(encoding="utf-8"))
    rendered = figures.render(generated())
    assert set(rendered) == set(figures.SECTIONS) == set(tables)
    for name, table in rendered.items():
        assert tables[name] == table, (
            f"README's {name} table is not the generated one: `smc-offboard figures --render-only "
            f"--readme README.md` rewrites it (`--only {name} --readme README.md` re-flies it)"
        )


def test_the_readme_speed_table_is_the_benchs_last_full_run() -> None:
    # Speed is measured, not pinned: the table is `bench --readme`'s, from docs/bench.json.
    measured = json.loads(bench.bench_path().read_text(encoding="utf-8"))
    assert not measured["quick"]
    table = bench.readme_speed_table(README.read_text(encoding="utf-8"))
    assert table == bench.render_speed(measured)


def test_the_readme_text_quotes_the_generated_figures() -> None:
    text = " ".join(README.read_text(encoding="utf-8").split())
    for sentence in figures.prose(generated()):
        assert sentence in text, f"README should say: {sentence}"


def test_check_exits_1_on_a_stale_readme_table(tmp_path: Path) -> None:
    assert main(["figures", "--check", str(README)]) == 0
    text = README.read_text(encoding="utf-8")
    begin, end = figures.markers("paper")
    start, stop = text.index(begin), text.index(end)
    stale = tmp_path / "README.md"
    stale.write_text(text[:start] + text[start:stop].replace("0.1", "0.2", 1) + text[stop:])
    assert main(["figures", "--check", str(stale)]) == 1


def test_every_campaign_section_holds_every_member() -> None:
    for key in figures.VALIDATION_SETS:
        for name in figures.ENTRANTS:
            columns = pinned("validation", f"{key}/{name}")
            assert columns["member"] == list(range(figures.VALIDATION_MEMBERS))
    for name in figures.ENTRANTS:
        columns = pinned("robustness", f"robustness/{name}")
        assert columns["member"] == list(range(figures.ROBUSTNESS_MEMBERS))


@pytest.mark.parametrize("name", list(figures.ENTRANTS))
def test_the_tracking_tables_paper_row_is_pinned(name: str) -> None:
    assert_pinned(figures.tracking_run("paper", name), pinned("tracking", f"paper/{name}"))


def test_a_lossy_lockstep_flight_of_the_tracking_table_is_pinned() -> None:
    flown = figures.tracking_run("packet_loss", "pid_tuned")
    assert_pinned(flown, pinned("tracking", "packet_loss/pid_tuned"))


@pytest.mark.parametrize(("variant", "case"), [("leak", "heavy"), ("no_integral_surface", "wind")])
def test_ablation_cells_are_pinned(variant: str, case: str) -> None:
    assert_pinned(figures.ablation_run(variant, case), pinned("ablation", f"{variant}/{case}"))


@pytest.mark.parametrize(
    ("section", "key", "name", "member"),
    [
        ("validation", "square", "smc_tuned", 3),
        ("validation", "curves", "se3_tuned", 5),
        ("validation", "wide", "pid_tuned", 7),
        ("validation", "wide", "smc_tuned", 11),
        ("robustness", "robustness", "pid_px4", 13),
    ],
)
def test_campaign_members_are_pinned(section: str, key: str, name: str, member: int) -> None:
    path = figures.VALIDATION_SETS[key][0] if section == "validation" else figures.ROBUSTNESS
    flown = figures.campaign_members(path, name, 0, members=[member])
    columns = pinned(section, f"{key}/{name}")
    stored = {k: columns[k][member] for k in ("seed", "failure", *figures.MEMBER_METRICS)}
    assert (flown["seed"][0], flown["failure"][0]) == (stored["seed"], stored["failure"])
    assert_pinned({k: flown[k][0] for k in figures.MEMBER_METRICS}, stored)


@pytest.mark.parametrize(
    ("autopilot", "key", "entrant", "member"),
    [
        ("px4", "square", "default", 3),
        ("px4", "curves", "pid", 8),
        ("ardupilot", "curves", "default", 2),
    ],
)
def test_pairing_members_are_pinned(autopilot: str, key: str, entrant: str, member: int) -> None:
    flown = figures.pairing_members(autopilot, key, entrant, members=[member])
    columns = pinned("pairing", f"{autopilot}/{key}/{entrant}")
    stored = {k: columns[k][member] for k in ("seed", "failure", *figures.MEMBER_METRICS)}
    assert (flown["seed"][0], flown["failure"][0]) == (stored["seed"], stored["failure"])
    assert_pinned({k: flown[k][0] for k in figures.MEMBER_METRICS}, stored)


def test_the_quick_start_flights_are_pinned() -> None:
    """The README's first table: `smc-offboard demo` with every default, on both flavours."""
    flown = figures.quickstart_figures()
    for flavour, row in flown.items():
        expected = pinned("quickstart", flavour)
        assert row["gains"] == expected["gains"] == f"{flavour}.yaml"
        for key in (
            "mean_position_error_m",
            "max_position_error_m",
            "switching_share",
            "switching_outside_layer",
        ):
            assert math.isclose(row[key], expected[key], rel_tol=REL), (flavour, key)
        assert_pinned(row["truth"], expected["truth"])


def test_a_calibration_flight_of_the_mock_is_pinned() -> None:
    """The mock's side of the calibration table: ArduCopter SITL's scenario, AC_AttitudeControl
    onboard, the tuned gains, seed 1, in lockstep."""
    flown = figures.calibration_run("ardupilot", "tuned", 1)
    assert_pinned(flown, pinned("calibration", "ardupilot/tuned")["mock"]["runs"]["1"])


def test_the_calibration_and_sitl_tables_read_the_sitl_tests_records() -> None:
    """Their SITL columns are the medians of docs/sitl.json's completed flights."""
    records = json.loads(figures.sitl_path().read_text())
    for key, row in generated()["calibration"].items():
        flavour, case = key.split("/")
        prefix, sitl_case = (
            figures.CALIBRATION_FLAVOURS[flavour][3],
            figures.CALIBRATION_CASES[case][2],
        )
        means = sorted(
            r["mean_position_error_m"]
            for r in records
            if r["case"] == f"{prefix}, {sitl_case}" and r["status"] == "completed"
        )
        assert row["sitl"]["flights"] == len(means) > 0
        assert row["sitl"]["mean_range_m"] == [means[0], means[-1]]
