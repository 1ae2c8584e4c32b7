"""Library messages in the CLI's terms: a remedy naming a parameter names the option instead.

The library's errors and warnings name the settings that fix a problem as Python does:
``name=value`` (``universe='extent'``, ``u_max_m=20``, ``force=True``), a bare name in parentheses
(``(origin_m)``, ``(k, r)``), the name a check's message starts with (``cell_m (at most the
universe's shorter side) must be …``) or a dataclass field (``MapConfig.max_parameters needs
…``). On the command line the same setting is an option: ``--universe extent``, ``--u-max 20``,
``--force``, ``(--origin)``, ``--max-parameters needs …``. :func:`option_table` finds the
option of each parameter in a subcommand's parser: the action whose destination is the parameter's
name, or that name without its unit suffix (library names carry units, ``_m``, options need not:
``--origin`` sets ``origin_m``), or one of :data:`ALIASES`; :func:`in_cli_terms` rewrites a message
with it. Names that no option sets stay as they are, and so does quoted text (a path such as
``'runs/my p=0.1'``, as ``repr`` shows it).
"""

from __future__ import annotations

import argparse
import re

__all__ = ["ALIASES", "in_cli_terms", "option_flags", "option_table"]

_UNIT_SUFFIXES = ("_m", "_s", "_deg", "_rad")

ALIASES = {"overwrite": "force", "step_m": "grid_step", "resolution_rad": "resolution_deg"}
"""Library parameter -> the destination of the option that sets it, where the two names differ
by more than a unit suffix."""

_NAME = r"[a-z][a-z0-9_]*"
_TOKEN = re.compile(
    r"(?<!\w)'[^'\n]*'(?!\w)|(?<!\w)\"[^\"\n]*\"(?!\w)"  # a quoted text, e.g. a path: kept
    rf"|\b({_NAME})=('[^'\n]*'|\"[^\"\n]*\""  # name=value, the value a Python literal:
    r"|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?(?![\w/]|\.\w)|True\b|False\b|None\b)"  # not a path
    rf"|(?<=\()({_NAME}(?:, {_NAME})*)(?=[,)])"  # (name), (a, b, c), (name, Other words)
    rf"|^({_NAME})(?= must\b| \(| = )"  # a check's message: "cell_m (at most ...) must be ..."
    rf"|\b[A-Z]\w*\.({_NAME})\b"  # a dataclass field: "MapConfig.max_parameters needs ..."
)
_LIST_NAME = re.compile(_NAME)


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


def option_flags(parser: argparse.ArgumentParser) -> dict[str, str]:
    """Library parameter name -> the long flag of the option of ``parser`` that sets it."""
    return {name: _flag(action) for name, action in option_table(parser).items()}


def _flag(action: argparse.Action) -> str:
    return next(option for option in action.option_strings if option.startswith("--"))


def in_cli_terms(text: str, table: dict[str, argparse.Action]) -> str:
    """``text`` with each ``name=value`` and each parenthesised ``name`` of a parameter in
    ``table`` written as its option (``--flag value``; a switch's flag for ``=True``, nothing
    rewritten for ``=False``; ``None`` as ``none``). Only Python literals count as values
    (quoted text, numbers, ``True``, ``False``, ``None``): ``p=0.5/s.xyz`` is a path."""

    def rewrite(match: re.Match[str]) -> str:
        if match.group(3) is not None:  # parenthesised names
            return _LIST_NAME.sub(lambda m: option(m.group(0)) or m.group(0), match.group(3))
        if match.group(4) is not None:  # the name a message starts with
            return option(match.group(4)) or match.group(0)
        if match.group(5) is not None:  # Class.field
            return option(match.group(5)) or match.group(0)
        action = None if match.group(1) is None else table.get(match.group(1))
        value = (match.group(2) or "").strip("'\"")
        if action is None or (action.nargs == 0 and value != "True"):
            return match.group(0)  # a quoted text, an unknown name, a switch set to False
        if action.nargs == 0:  # a switch: --force
            return _flag(action)
        return f"{_flag(action)} {'none' if value == 'None' else value}"

    def option(name: str) -> str | None:
        action = table.get(name)
        return None if action is None else _flag(action)

    return _TOKEN.sub(rewrite, text)
