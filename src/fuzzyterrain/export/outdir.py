"""Output safety: all-or-nothing output folders, and the checks before any work.

A command's outputs are written to a hidden staging folder beside the target, which replaces the
target only when everything succeeded (:func:`staged_output_dir`). ``force`` replaces only an
*earlier output of the same command*: a folder holding nothing but the files that command writes
and a marker file carrying the command's format tag
(:class:`~fuzzyterrain.export.layout.OutputLayout`). Inputs and the output folder may not hold
each other (:mod:`fuzzyterrain.export.overlap`). Before any work, the folder that will receive
the output (the nearest existing ancestor) must be a folder the process may write in.
"""

from __future__ import annotations

import glob
import logging
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

from fuzzyterrain._files import publish_mode, shown_as, write_error
from fuzzyterrain._text import counted
from fuzzyterrain.errors import (
    FuzzyTerrainError,
    OutputExistsError,
    OutputOverlapError,
    OutputWriteError,
)
from fuzzyterrain.export.layout import OutputLayout, not_replaceable

__all__ = [
    "check_can_create",
    "check_output_dir",
    "check_output_files",
    "staged_output_dir",
]

PathArg = str | os.PathLike[str]
logger = logging.getLogger(__name__)


def check_can_create(path: PathArg) -> None:
    """Check that ``path`` (a file or folder to be written) can be created: the nearest existing
    folder above it must be a folder this process may write in and enter (``os.access``, which
    a root process always passes).

    Raises
    ------
    OutputWriteError
        If that nearest existing ancestor is not a folder, or is not writable.
    """
    ancestor = Path(path).parent  # as given, so that messages name it as the user did
    while not os.path.lexists(ancestor) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        msg = f"could not write {str(path)!r}: {str(ancestor)!r} is not a folder."
        raise OutputWriteError(msg)
    if not os.access(ancestor, os.W_OK | os.X_OK):
        msg = (
            f"could not write {str(path)!r}: no permission to write in the folder "
            f"{str(ancestor)!r}."
        )
        raise OutputWriteError(msg)


def check_output_files(
    outputs: Iterable[PathArg], inputs: Iterable[PathArg], *, force: bool = False
) -> None:
    """Validate output *files* (not a folder) before any work.

    Raises
    ------
    OutputOverlapError
        If an output is one of the ``inputs`` (as given or with symlinks resolved).
    OutputExistsError
        If an output exists and ``force`` is false, or it exists and is not a file.
    OutputWriteError
        If an output cannot be created (:func:`check_can_create`).
    """
    outs, given_inputs = list(outputs), list(inputs)
    for out in outs:
        for given in given_inputs:
            if os.path.realpath(out) == os.path.realpath(given):
                msg = f"the output {str(out)!r} is the input {str(given)!r}; choose another name."
                raise OutputOverlapError(msg)
    for out in outs:
        if os.path.lexists(out):
            if not force:
                msg = f"{str(out)!r} already exists; pass force=True to overwrite it."
                raise OutputExistsError(msg)
            if not os.path.isfile(out):
                msg = (
                    f"{str(out)!r} exists and is not a file; not replacing it even with force=True."
                )
                raise OutputExistsError(msg)
        check_can_create(out)


def check_output_dir(out_dir: PathArg, *, layout: OutputLayout, force: bool = False) -> Path:
    """Validate an output folder before any work; returns its absolute path.

    Raises
    ------
    OutputExistsError
        If it exists and is not empty while ``force`` is false, if it is not a folder, a symbolic
        link, ``/`` or the current folder (or one above it), or if ``force`` would replace a
        folder that is not an earlier output of ``layout`` (the message says why).
    OutputWriteError
        If the folder cannot be created, or its staging folder beside it
        (:func:`check_can_create`).
    """
    target = Path(os.path.abspath(out_dir))
    if target == target.parent or target == Path.cwd() or target in Path.cwd().parents:
        what = "the root folder" if target == target.parent else "the current folder"
        if target != target.parent and target != Path.cwd():
            what = "a folder above the current one"
        msg = (
            f"refusing to write into {str(target)!r} ({what}): choose a new folder for the output."
        )
        raise OutputExistsError(msg)
    if target.is_symlink():
        if target.is_dir():
            what = "the folder it points to"
        elif target.is_file():
            what = "a folder (it points to a file)"
        elif target.exists():
            what = "a folder (it points to no folder)"
        else:
            what = "a folder (it points nowhere)"
        msg = f"output {str(out_dir)!r} is a symbolic link; give {what}."
        raise OutputExistsError(msg)
    if target.exists():
        if not target.is_dir():
            msg = f"output {str(out_dir)!r} exists and is not a folder."
            raise OutputExistsError(msg)
        if any(target.iterdir()):
            reason = not_replaceable(target, layout)
            if reason is not None:  # said first: force=True would not help
                msg = (
                    f"output {str(out_dir)!r} already exists and is not an earlier output of "
                    f"this command: {reason}; choose a new folder (it is not replaced even with "
                    "force=True; delete it yourself if it may go)."
                )
                raise OutputExistsError(msg)
            if not force:
                msg = f"output {str(out_dir)!r} already exists; pass force=True to replace it."
                raise OutputExistsError(msg)
    check_can_create(out_dir)  # the staging folder goes beside it
    return target


def _missing_parents(path: Path) -> list[Path]:
    missing = []
    parent = path.parent
    while not parent.exists():
        missing.append(parent)
        parent = parent.parent
    return missing


def _remove_empty(folders: list[Path]) -> None:
    for folder in folders:  # deepest first
        try:
            folder.rmdir()
        except OSError:
            return


def _commit(stage: Path, target: Path) -> None:
    """Move ``stage`` to ``target``, the earlier ``target`` (if any) out of the way and away."""
    old = None
    try:
        if target.exists():
            old = Path(
                tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent)
            )
            os.replace(target, old / "content")
        os.replace(stage, target)
    except BaseException:
        if old is not None and not target.exists() and (old / "content").exists():
            os.replace(old / "content", target)  # roll back to the earlier output
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


def _warn_of_leftovers(target: Path, shown: str) -> None:
    """Log the folders that a killed run may have left beside ``target`` (named ``shown``; a
    ``SIGKILL`` runs no clean-up): staging folders, and an earlier output moved aside while the
    new one replaced it. Nothing is deleted: another run may be writing there right now."""
    if not target.parent.is_dir():
        return

    def left(suffix: str) -> list[str]:  # mkdtemp's names: 8 random characters (not "run.v2.…")
        pattern = f".{glob.escape(target.name)}.{'?' * 8}{suffix}"
        return sorted(p.name for p in target.parent.glob(pattern) if p.is_dir())

    partial = left(".partial")
    if partial:
        logger.warning(
            "%s beside %r: %s, probably left by an interrupted run; delete %s when no other run "
            "writes there.",
            counted(len(partial), "staging folder"),
            shown,
            ", ".join(map(repr, partial)),
            "it" if len(partial) == 1 else "them",
        )
    for name in left(".old"):
        logger.warning(
            "%r beside %r may hold an earlier output (in %s/content) that an interrupted run "
            "moved aside; check it before you delete it.",
            name,
            shown,
            name,
        )


@contextmanager
def staged_output_dir(
    out_dir: PathArg, *, layout: OutputLayout, force: bool = False
) -> Iterator[Path]:
    """Yield a fresh staging folder; on success it becomes ``out_dir``, on error it vanishes.

    While the block runs, messages name files in the staging folder under ``out_dir``
    (:func:`fuzzyterrain._files.shown_path`).

    Parameters
    ----------
    out_dir : path-like
        The folder to produce.
    layout : OutputLayout
        What the block may write; anything else is an internal error and nothing is published.
    force : bool
        Replace an existing earlier output (only after the new content is complete).

    Raises
    ------
    OutputExistsError
        See :func:`check_output_dir`.
    OutputWriteError
        If the staging folder cannot be created or moved into place (the earlier output stays).
    """
    target = check_output_dir(out_dir, layout=layout, force=force)
    _warn_of_leftovers(target, str(out_dir))
    created = _missing_parents(target)
    stage: Path | None = None
    try:
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            stage = Path(
                tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent)
            )
            publish_mode(stage, 0o777)
        except OSError as exc:
            raise write_error(out_dir, exc) from exc
        with shown_as(stage, Path(out_dir)):
            yield stage
        problem = not_replaceable(stage, layout)
        if problem is not None:
            msg = f"internal error: the new output does not fit its layout: {problem}."
            raise FuzzyTerrainError(msg)
        try:
            _commit(stage, target)
        except OSError as exc:
            raise write_error(out_dir, exc) from exc
    except BaseException:  # also KeyboardInterrupt and the CLI's SIGTERM/SIGHUP exception
        if stage is not None:
            shutil.rmtree(stage, ignore_errors=True)
        _remove_empty(created)
        raise
