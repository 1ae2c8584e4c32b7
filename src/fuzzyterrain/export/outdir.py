"""All-or-nothing output folders: files are written to a hidden staging folder beside the target,
which replaces the target only when everything succeeded."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from fuzzyterrain._files import publish_mode
from fuzzyterrain.errors import FuzzyTerrainError

__all__ = ["OUTPUT_MARKERS", "OutputExistsError", "check_output_dir", "staged_output_dir"]

OUTPUT_MARKERS = ("summary.json", "results.json")
"""Files that mark a folder as an earlier fuzzyterrain output (``--force`` replaces only those)."""


class OutputExistsError(FuzzyTerrainError, FileExistsError):
    """The output exists and overwriting was not allowed."""


def check_output_dir(out_dir: str | os.PathLike[str], *, force: bool = False) -> Path:
    """Validate an output folder before any work; returns its absolute path.

    Raises
    ------
    OutputExistsError
        If it exists and is not empty while ``force`` is false, if it is not a folder, if it is
        ``/`` or the current folder, or if ``force`` would replace a folder that is not an earlier
        fuzzyterrain output (no :data:`OUTPUT_MARKERS` file in it).
    """
    target = Path(os.path.abspath(out_dir))
    if target == target.parent or target == Path.cwd() or target in Path.cwd().parents:
        msg = f"refusing to write into {str(target)!r}: choose a new folder for the output."
        raise OutputExistsError(msg)
    if target.is_symlink():
        msg = f"output {str(out_dir)!r} is a symbolic link; give the folder it points to."
        raise OutputExistsError(msg)
    if target.exists():
        if not target.is_dir():
            msg = f"output {str(out_dir)!r} exists and is not a folder."
            raise OutputExistsError(msg)
        if any(target.iterdir()):
            if not force:
                msg = f"output {str(out_dir)!r} already exists; use --force to replace it."
                raise OutputExistsError(msg)
            if not any((target / name).is_file() for name in OUTPUT_MARKERS):
                msg = (
                    f"output {str(out_dir)!r} is not an earlier fuzzyterrain output (no "
                    f"{' or '.join(OUTPUT_MARKERS)}); refusing to replace it even with --force."
                )
                raise OutputExistsError(msg)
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


@contextmanager
def staged_output_dir(out_dir: str | os.PathLike[str], *, force: bool = False) -> Iterator[Path]:
    """Yield a fresh staging folder; on success it becomes ``out_dir``, on error it vanishes.

    Parameters
    ----------
    out_dir : path-like
        The folder to produce.
    force : bool
        Replace an existing earlier output (only after the new content is complete).

    Raises
    ------
    OutputExistsError
        See :func:`check_output_dir`.
    """
    target = check_output_dir(out_dir, force=force)
    created = _missing_parents(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent))
    publish_mode(stage, 0o777)
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        _remove_empty(created)
        raise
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
        shutil.rmtree(stage, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        _remove_empty(created)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
