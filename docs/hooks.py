"""MkDocs hook: pages generated from the code at build time, so they can never go stale.

A page asks for generated content with a marker line:

- ``<!-- generated: cli -->``: the CLI reference, rendered from
  :func:`fuzzyterrain.cli.main.build_parser` (every subcommand, every option group).
- ``<!-- generated: exports -->``: the names ``import fuzzyterrain as ft`` offers, with links to
  their API pages.
"""

from __future__ import annotations

import argparse
import html
import importlib
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

SRC = Path(__file__).resolve().parents[1] / "src"
if str(SRC) not in sys.path:  # build from a checkout without installing
    sys.path.insert(0, str(SRC))

WIDTH = 80
_MARKDOWN_SPECIAL = re.compile(r"([\\`*_\[\]|])")


def _text(value: str) -> str:
    """Help text as literal Markdown (no emphasis, links, HTML or table cells)."""
    return _MARKDOWN_SPECIAL.sub(r"\\\1", html.escape(" ".join(value.split()), quote=False))


def _subcommands(parser: argparse.ArgumentParser) -> list[tuple[str, argparse.ArgumentParser, str]]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {choice.dest: choice.help or "" for choice in action._choices_actions}
            return [(name, sub, helps.get(name, "")) for name, sub in action.choices.items()]
    return []


def _options_table(parser: argparse.ArgumentParser, group: argparse._ArgumentGroup) -> list[str]:
    formatter = argparse.HelpFormatter(parser.prog, width=WIDTH)
    rows = []
    for action in group._group_actions:
        if action.help == argparse.SUPPRESS or isinstance(action, argparse._SubParsersAction):
            continue
        invocation = formatter._format_action_invocation(action)
        meaning = _text(formatter._expand_help(action)) if action.help else ""
        rows.append(f"| `{invocation}` | {meaning} |")
    if not rows:
        return []
    return [f"**{group.title}**", "", "| option | meaning |", "| --- | --- |", *rows, ""]


def _parser_section(parser: argparse.ArgumentParser, heading: str, summary: str) -> list[str]:
    formatter = argparse.HelpFormatter(parser.prog, width=WIDTH)
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups)
    lines = [f"{heading} `{parser.prog}`", ""]
    if summary:
        lines += [_text(summary), ""]
    lines += ["```text", formatter.format_help().strip(), "```", ""]
    if parser.description:
        lines += [_text(parser.description), ""]
    for group in parser._action_groups:
        lines += _options_table(parser, group)
    if parser.epilog:
        lines += [_text(parser.epilog), ""]
    return lines


def cli_reference() -> str:
    """Markdown for every command of ``fuzzyterrain``, from the argparse parser itself."""
    from fuzzyterrain.cli.main import build_parser

    parser = build_parser()
    lines = _parser_section(parser, "##", "")
    for _, sub, summary in _subcommands(parser):
        lines += _parser_section(sub, "##", summary)
    return "\n".join(lines)


def exports_table() -> str:
    """Markdown table of the top-level names, each linked to its API entry."""
    package = importlib.import_module("fuzzyterrain")
    rows = ["| name | defined in |", "| --- | --- |"]
    for name, module in sorted(package._EXPORTS.items()):
        rows.append(f"| [`ft.{name}`][{module}.{name}] | `{module}` |")
    return "\n".join(rows)


GENERATORS: dict[str, Callable[[], str]] = {"cli": cli_reference, "exports": exports_table}
_MARKER = re.compile(r"^<!-- generated: (\w+) -->$", flags=re.MULTILINE)


def render(markdown: str) -> str:
    """Replace every marker line of ``markdown`` with its generated content."""

    def replace(match: re.Match[str]) -> str:
        name = match.group(1)
        if name not in GENERATORS:
            msg = f"unknown generated block {name!r}; known: {sorted(GENERATORS)}"
            raise ValueError(msg)
        return GENERATORS[name]()

    return _MARKER.sub(replace, markdown)


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    """MkDocs event: fill the generated blocks of a page."""
    return render(markdown)
