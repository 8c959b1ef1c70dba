"""The measurement tables of README.md and docs/ are rendered from docs/figures.json, and fresh
runs give that file's figures to the last bit (samples of every section; the rest by the same
code)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
from pinned import REL, assert_pinned, generated, pinned

from smc_offboard import bench
from smc_offboard.cli import main
from smc_offboard.figures import campaigns, command, runs, store
from smc_offboard.figures.tables import prose
from smc_offboard.site.pages import block, markers, page_of, page_paths, read_pages, source_root

ROOT = source_root()


def test_every_table_is_rendered_from_the_generated_file() -> None:
    texts = read_pages(ROOT)
    rendered = command.render(generated())
    assert set(rendered) == set(command.SECTIONS)
    for name, table in rendered.items():
        page = page_of(texts, "figures", name)
        assert block(texts[page], "figures", name) == table, (
            f"{page}'s {name} table is not the generated one: `smc-offboard figures "
            f"--render-only --docs` rewrites it (`--only {name} --docs` re-flies it)"
        )


def test_the_quick_start_table_stays_in_the_readme() -> None:
    assert page_of(read_pages(ROOT), "figures", "quickstart") == ROOT / "README.md"


def test_the_speed_table_is_the_benchs_last_full_run() -> None:
    # Speed is measured, not pinned: the table is `bench --docs`'s, from docs/bench.json.
    measured = json.loads(bench.bench_path().read_text(encoding="utf-8"))
    assert not measured["quick"]
    texts = read_pages(ROOT)
    page = page_of(texts, "bench", "speed")
    assert block(texts[page], "bench", "speed") == bench.render_speed(measured)


def test_the_pages_quote_the_generated_figures() -> None:
    texts = [" ".join(text.split()) for text in read_pages(ROOT).values()]
    for sentence in prose(generated()):
        assert any(sentence in text for text in texts), f"some page should say: {sentence}"


def _copy_pages(tmp_path: Path) -> Path:
    for path in page_paths(ROOT):
        copy = tmp_path / path.relative_to(ROOT)
        copy.parent.mkdir(parents=True, exist_ok=True)
        copy.write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
    return tmp_path


def test_check_exits_1_on_a_stale_table_or_a_lost_sentence(tmp_path: Path) -> None:
    assert main(["figures", "--check"]) == 0
    root = _copy_pages(tmp_path)
    assert command.stale(root, generated()) == []
    page = page_of(read_pages(root), "figures", "paper")
    text = page.read_text(encoding="utf-8")
    begin, end = markers("figures", "paper")
    start, stop = text.index(begin), text.index(end)
    page.write_text(text[:start] + text[start:stop].replace("0.1", "0.2", 1) + text[stop:])
    sentence = prose(generated())[-1]
    quoted = re.compile(r"\s+".join(map(re.escape, sentence.split())))
    holder = next(p for p in page_paths(root) if quoted.search(p.read_text(encoding="utf-8")))
    holder.write_text(quoted.sub("…", holder.read_text(encoding="utf-8"), count=1))
    problems = command.stale(root, generated())
    assert len(problems) == 2
    assert "figures:paper" in problems[0] and sentence in problems[1]


def test_every_campaign_section_holds_every_member() -> None:
    for key in campaigns.VALIDATION_SETS:
        for name in runs.ENTRANTS:
            columns = pinned("validation", f"{key}/{name}")
            assert columns["member"] == list(range(campaigns.VALIDATION_MEMBERS))
    for name in runs.ENTRANTS:
        columns = pinned("robustness", f"robustness/{name}")
        assert columns["member"] == list(range(campaigns.ROBUSTNESS_MEMBERS))


@pytest.mark.parametrize("name", list(runs.ENTRANTS))
def test_the_tracking_tables_paper_row_is_pinned(name: str) -> None:
    assert_pinned(runs.tracking_run("paper", name), pinned("tracking", f"paper/{name}"))


def test_a_lossy_lockstep_flight_of_the_tracking_table_is_pinned() -> None:
    flown = runs.tracking_run("packet_loss", "pid_tuned")
    assert_pinned(flown, pinned("tracking", "packet_loss/pid_tuned"))


@pytest.mark.parametrize(("variant", "case"), [("leak", "heavy"), ("no_integral_surface", "wind")])
def test_ablation_cells_are_pinned(variant: str, case: str) -> None:
    assert_pinned(runs.ablation_run(variant, case), pinned("ablation", f"{variant}/{case}"))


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
    path = campaigns.VALIDATION_SETS[key][0] if section == "validation" else campaigns.ROBUSTNESS
    flown = campaigns.campaign_members(path, name, 0, members=[member])
    columns = pinned(section, f"{key}/{name}")
    stored = {k: columns[k][member] for k in ("seed", "failure", *campaigns.MEMBER_METRICS)}
    assert (flown["seed"][0], flown["failure"][0]) == (stored["seed"], stored["failure"])
    assert_pinned({k: flown[k][0] for k in campaigns.MEMBER_METRICS}, stored)


@pytest.mark.parametrize(
    ("autopilot", "key", "entrant", "member"),
    [
        ("px4", "square", "default", 3),
        ("px4", "curves", "pid", 8),
        ("ardupilot", "curves", "default", 2),
    ],
)
def test_pairing_members_are_pinned(autopilot: str, key: str, entrant: str, member: int) -> None:
    flown = campaigns.pairing_members(autopilot, key, entrant, members=[member])
    columns = pinned("pairing", f"{autopilot}/{key}/{entrant}")
    stored = {k: columns[k][member] for k in ("seed", "failure", *campaigns.MEMBER_METRICS)}
    assert (flown["seed"][0], flown["failure"][0]) == (stored["seed"], stored["failure"])
    assert_pinned({k: flown[k][0] for k in campaigns.MEMBER_METRICS}, stored)


def test_the_quick_start_flights_are_pinned() -> None:
    """The quick start's table (README.md): `smc-offboard demo` with every default, on both
    flavours."""
    flown = runs.quickstart_figures()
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
    flown = runs.calibration_run("ardupilot", "tuned", 1)
    assert_pinned(flown, pinned("calibration", "ardupilot/tuned")["mock"]["runs"]["1"])


def test_the_calibration_and_sitl_tables_read_the_sitl_tests_records() -> None:
    """Their SITL columns are the medians of docs/sitl.json's completed flights."""
    records = json.loads(store.sitl_path().read_text())
    for key, row in generated()["calibration"].items():
        flavour, case = key.split("/")
        prefix, sitl_case = (
            runs.CALIBRATION_FLAVOURS[flavour][3],
            runs.CALIBRATION_CASES[case][2],
        )
        means = sorted(
            r["mean_position_error_m"]
            for r in records
            if r["case"] == f"{prefix}, {sitl_case}" and r["status"] == "completed"
        )
        assert row["sitl"]["flights"] == len(means) > 0
        assert row["sitl"]["mean_range_m"] == [means[0], means[-1]]
