"""Output checks every subcommand runs before reading anything (the rules in
:mod:`fuzzyterrain.export.outdir`), applied to the parsed arguments."""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzyterrain.cli.usage import UsageError

if TYPE_CHECKING:
    from fuzzyterrain.export.outdir import OutputLayout

__all__ = ["check_output_args", "check_output_file_args", "input_paths"]


def input_paths(args: argparse.Namespace) -> list[Path]:
    """Every path among the arguments except ``--out``: SCAN(s), ``--transform`` and the like."""
    found: list[Path] = []
    for key, value in vars(args).items():
        values = value if isinstance(value, list | tuple) else [value]
        found += [v for v in values if isinstance(v, Path) and key != "out"]
    return found


def check_output_args(args: argparse.Namespace, layout: OutputLayout) -> None:
    """Check ``args.out`` (a folder) against the inputs and ``args.force``.

    Raises
    ------
    UsageError
        If an input lies inside ``args.out`` (exit code 2).
    OutputExistsError
        If ``args.out`` may not be written or replaced (exit code 1).
    """
    from fuzzyterrain.errors import OutputOverlapError
    from fuzzyterrain.export.outdir import check_inputs_outside, check_output_dir

    try:
        check_inputs_outside(args.out, input_paths(args))
    except OutputOverlapError as exc:
        raise UsageError(str(exc)) from exc
    check_output_dir(args.out, layout=layout, force=args.force)


def check_output_file_args(args: argparse.Namespace, outputs: Iterable[Path]) -> None:
    """Check output files (``simulate``) against the inputs and ``args.force``.

    Raises
    ------
    UsageError
        If an output is one of the inputs (exit code 2).
    OutputExistsError
        If an output exists and may not be replaced (exit code 1).
    """
    from fuzzyterrain.errors import OutputOverlapError
    from fuzzyterrain.export.outdir import check_output_files

    try:
        check_output_files(outputs, input_paths(args), force=args.force)
    except OutputOverlapError as exc:
        raise UsageError(str(exc)) from exc
