"""The CLI reference page's block: every option of every command, read from the live parsers
(`smc_offboard.cli.build_parser()`, `sitl_mock.cli.build_parser()`), never from a copy."""

from __future__ import annotations

import argparse
from collections.abc import Iterator

from sitl_mock.cli import build_parser as sitl_mock_parser
from smc_offboard.cli import build_parser as smc_offboard_parser
from smc_offboard.site.pages import source_root


def parsers() -> dict[str, argparse.ArgumentParser]:
    """Every command's parser by its full name: each `smc-offboard` subcommand, `sitl-mock`."""
    out = {}
    for name, sub in subcommands(smc_offboard_parser()):
        out[f"smc-offboard {name}"] = sub
    out["sitl-mock"] = sitl_mock_parser()
    return out


def subcommands(parser: argparse.ArgumentParser) -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """A parser's subcommands and their parsers, in the order they were added."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.items()


def options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """A parser's arguments, positionals and options, without `--help`."""
    return [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]


def _cell(text: str) -> str:
    """Text safe in a Markdown table cell (and never an HTML tag or comment)."""
    return " ".join(text.split()).replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;")


def _names(action: argparse.Action) -> str:
    if not action.option_strings:
        return f"`{action.metavar or action.dest}`"
    return ", ".join(f"`{s}`" for s in action.option_strings)


def _value(action: argparse.Action) -> str:
    if action.nargs == 0:
        return "—"
    if action.choices is not None:
        value = "|".join(str(c) for c in action.choices)
    else:
        # A pipe inside a code span does not split the site's table cells.
        value = action.metavar if isinstance(action.metavar, str) else action.dest.upper()
    if action.nargs in ("*", "+") or isinstance(action, argparse._AppendAction):
        value += " …"
    return f"`{value}`" if action.nargs != "?" else f"`[{value}]`"


def _help(action: argparse.Action, prog: str) -> str:
    if not action.help or action.help == argparse.SUPPRESS:
        return ""
    params = {k: v for k, v in vars(action).items() if v is not argparse.SUPPRESS}
    params["prog"] = prog
    if params.get("choices") is not None:
        params["choices"] = ", ".join(str(c) for c in params["choices"])
    return action.help % params


def _default(action: argparse.Action) -> str:
    default = action.default
    if default is None or default is False or default == argparse.SUPPRESS or default == []:
        return ""
    return f"`{default}`"


def section(name: str, parser: argparse.ArgumentParser) -> str:
    """One command's section: its description and a table of its arguments."""
    lines = [f"## `{name}`", ""]
    if parser.description:
        lines += [_cell(parser.description), ""]
    lines += ["| argument | value | default | what it does |", "|---|---|---|---|"]
    for action in options(parser):
        lines.append(
            f"| {_names(action)} | {_value(action)} | {_default(action)} "
            f"| {_cell(_help(action, parser.prog))} |"
        )
    return "\n".join(lines)


def render() -> str:
    """The block: a section per command. Paths into this checkout (defaults that help texts
    quote) are written relative to it, as a user's checkout has them."""
    text = "\n\n".join(section(name, parser) for name, parser in parsers().items())
    return text.replace(f"{source_root()}/", "")
