"""Library messages in the CLI's terms: a remedy naming a parameter names the option instead.

The library's errors and warnings name the settings that fix a problem as Python does:
``name=value`` (``universe='extent'``, ``u_max_m=20``, ``force=True``) or a bare name in
parentheses (``(origin_m)``, ``(k, r)``). On the command line the same setting is an option:
``--universe extent``, ``--u-max 20``, ``--force``, ``(--origin)``. :func:`option_table` finds
the option of each parameter in a subcommand's parser: the action whose destination is the
parameter's name, or that name without its unit suffix (library names carry units, ``_m``,
options need not: ``--origin`` sets ``origin_m``), or one of :data:`ALIASES`;
:func:`in_cli_terms` rewrites a message with it. Names that no option sets stay as they are, and
so does a quoted word without spaces (a path such as ``'force=True'``, as ``repr`` shows it).
"""

from __future__ import annotations

import argparse
import re

__all__ = ["ALIASES", "in_cli_terms", "option_table"]

_UNIT_SUFFIXES = ("_m", "_s", "_deg", "_rad")

ALIASES = {"overwrite": "force", "step_m": "grid_step"}
"""Library parameter -> the destination of the option that sets it, where the two names differ
by more than a unit suffix."""

_TOKEN = re.compile(
    r"(?<!\w)'[^'\s]*'|(?<!\w)\"[^\"\s]*\""  # a quoted word, e.g. a path: kept
    r"|\b([a-z][a-z0-9_]*)=('[^']*'|\"[^\"]*\"|[^\s,;)]+)"  # name=value
    r"|(?<=\()([a-z][a-z0-9_]*)(?=[,)])|(?<=, )([a-z][a-z0-9_]*)(?=\))"  # (name), (a, name)
)


def option_table(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    """Library parameter name -> the action of ``parser`` that sets it (long options only)."""
    by_dest = {
        action.dest: action
        for action in parser._actions
        if any(option.startswith("--") for option in action.option_strings)
    }
    table: dict[str, argparse.Action] = {}
    for dest, action in by_dest.items():
        table[dest] = action
        for suffix in _UNIT_SUFFIXES:
            table.setdefault(dest + suffix, action)
    for name, dest in ALIASES.items():
        if dest in by_dest:
            table[name] = by_dest[dest]
    return table


def _flag(action: argparse.Action) -> str:
    return next(option for option in action.option_strings if option.startswith("--"))


def in_cli_terms(text: str, table: dict[str, argparse.Action]) -> str:
    """``text`` with each ``name=value`` and each parenthesised ``name`` of a parameter in
    ``table`` written as its option (``--flag value``; a flag without value for a switch;
    ``None`` as ``none``)."""

    def rewrite(match: re.Match[str]) -> str:
        name = match.group(1) or match.group(3) or match.group(4)
        action = None if name is None else table.get(name)
        if action is None:
            return match.group(0)
        if match.group(1) is None or action.nargs == 0:  # a bare name, or a switch (--force)
            return _flag(action)
        value = match.group(2).strip("'\"")
        return f"{_flag(action)} {'none' if value == 'None' else value}"

    return _TOKEN.sub(rewrite, text)
