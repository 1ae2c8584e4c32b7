"""Output checks every subcommand runs before reading anything (the rules in
:mod:`fuzzyterrain.export.outdir`), with an input inside the output as a usage error."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING

from fuzzyterrain.cli.usage import UsageError

if TYPE_CHECKING:
    from fuzzyterrain.export.layout import OutputLayout

__all__ = ["check_output_files", "check_output_folder"]


def check_output_folder(
    out: Path, inputs: Iterable[Path | None], *, force: bool, layout: OutputLayout
) -> None:
    """Check the output folder ``out`` against the inputs (``None`` entries skipped) and ``force``.

    Raises
    ------
    UsageError
        If an input lies inside ``out`` (exit code 2).
    OutputExistsError
        If ``out`` may not be written or replaced (exit code 1).
    """
    from fuzzyterrain.errors import OutputOverlapError
    from fuzzyterrain.export.outdir import check_output_dir
    from fuzzyterrain.export.overlap import check_inputs_outside

    try:
        check_inputs_outside(out, [p for p in inputs if p is not None])
    except OutputOverlapError as exc:
        raise UsageError(str(exc)) from exc
    check_output_dir(out, layout=layout, force=force)


def check_output_files(outputs: Iterable[Path], inputs: Iterable[Path], *, force: bool) -> None:
    """Check output files (``simulate``) against the inputs and ``force``.

    Raises
    ------
    UsageError
        If an output is one of the inputs (exit code 2).
    OutputExistsError
        If an output exists and may not be replaced (exit code 1).
    """
    from fuzzyterrain.errors import OutputOverlapError
    from fuzzyterrain.export import outdir

    try:
        outdir.check_output_files(outputs, inputs, force=force)
    except OutputOverlapError as exc:
        raise UsageError(str(exc)) from exc
