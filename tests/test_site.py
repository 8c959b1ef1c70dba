"""The documentation site: its generated blocks are fresh, the CLI reference lists every
argument of every parser, the configuration reference every key, and the README fits on a
screen with its two commands first."""

from __future__ import annotations

import dataclasses
import re

from smc_offboard.site import cli_reference, config_reference, generate
from smc_offboard.site.pages import block, read_pages, source_root

ROOT = source_root()


def _sections(text: str, heading: str) -> dict[str, str]:
    """A page's sections by heading title (`heading`: the level's marks, e.g. '##')."""
    parts = re.split(rf"^{heading} (.+)$", text, flags=re.M)
    return {title.strip("`"): body for title, body in zip(parts[1::2], parts[2::2])}


def test_every_generated_block_is_fresh() -> None:
    assert generate.stale(ROOT) == [], "python -m smc_offboard.site rewrites them"


def test_the_cli_reference_lists_every_argument_of_every_parser() -> None:
    text = (ROOT / "docs" / "reference" / "cli.md").read_text(encoding="utf-8")
    sections = _sections(block(text, "reference", "cli") or "", "##")
    parsers = cli_reference.parsers()
    assert set(sections) == set(parsers)
    assert "sitl-mock" in parsers and "smc-offboard fly" in parsers
    for name, parser in parsers.items():
        for action in cli_reference.options(parser):
            names = action.option_strings or [action.metavar or action.dest]
            for option in names:
                assert f"`{option}`" in sections[name], f"{name}: {option} is not listed"


def test_the_configuration_reference_lists_every_key() -> None:
    text = (ROOT / "docs" / "reference" / "configuration.md").read_text(encoding="utf-8")
    sections = _sections(block(text, "reference", "configuration") or "", "###")
    for cls in config_reference.groups():
        for field in dataclasses.fields(cls):
            assert f"| `{field.name}` |" in sections[cls.__name__], (cls.__name__, field.name)


def test_the_readme_fits_on_a_screen_with_its_two_commands_first() -> None:
    text = read_pages(ROOT)[ROOT / "README.md"]
    assert len(text.splitlines()) <= 250
    first = text.split("```bash\n", 1)[1].split("```", 1)[0]
    assert "pip install -e . && smc-offboard demo" in first
    assert "pip install -e '.[dev]' && python -m pytest -q" in first


def test_the_readme_commands_table_names_every_command() -> None:
    text = read_pages(ROOT)[ROOT / "README.md"]
    table = text.split("## Commands", 1)[1].split("\n\n", 2)[1]
    for name in cli_reference.parsers():
        assert f"| `{name}" in table, f"README's commands table lacks {name}"
