"""Helpers shared by the file exporters (GeoTIFF, GridMap bag, mesh): argument checks, atomic
writes and the error raised when an optional library is missing."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from fuzzyterrain._files import atomic_file, checked_path, publish_mode, write_error
from fuzzyterrain.errors import FuzzyTerrainError, OutputExistsError, OutputWriteError

__all__ = [
    "EXPORT_EXTRA_HINT",
    "atomic_dir",
    "atomic_file",
    "check_path",
    "missing_library",
]

EXPORT_EXTRA_HINT = "pip install 'fuzzyterrain[export]'"

"""Relative tolerance on the spacing of ``x_m``/``y_m`` against ``step_m``."""


def missing_library(library: str, what: str, exc: ImportError) -> FuzzyTerrainError:
    """The error to raise (``from exc``) when an optional ``library`` needed for ``what`` is
    missing."""
    msg = f"{what} needs {library}, which is not installed ({exc}): {EXPORT_EXTRA_HINT}."
    return FuzzyTerrainError(msg)


def check_path(path: object, suffixes: tuple[str, ...], what: str) -> Path:
    """``path`` as a :class:`~pathlib.Path`, checked to end in one of ``suffixes`` (``()`` = no
    suffix check) and to lie in an existing folder.

    Raises
    ------
    TypeError
        If ``path`` is not a ``str`` or ``os.PathLike``.
    ValueError
        If the suffix is not one of ``suffixes`` (case-insensitive).
    FileNotFoundError
        If the parent folder does not exist.
    """
    p = checked_path("path", path)
    if p.name in {"", ".", ".."}:
        msg = f"{what} path must name a file, got {str(p)!r}."
        raise ValueError(msg)
    if suffixes and p.suffix.lower() not in suffixes:
        msg = f"{what} path must end in one of {list(suffixes)}, got {str(p)!r}."
        raise ValueError(msg)
    if not p.absolute().parent.is_dir():
        msg = f"folder {str(p.absolute().parent)!r} of {what} output {str(p)!r} does not exist."
        raise FileNotFoundError(msg)
    return p


@contextmanager
def atomic_dir(path: Path) -> Iterator[Path]:
    """Yield a not-yet-existing folder path with the name of ``path`` inside a hidden staging folder
    beside it; when the block succeeds the folder is renamed to ``path``, when it raises the
    staging folder is removed.

    Raises
    ------
    OutputExistsError
        If ``path`` exists (before or after the block); a folder output is never overwritten.
    OutputWriteError
        For another ``OSError`` while creating, writing or renaming (disk full, ...).
    """
    if path.exists() or path.is_symlink():
        msg = f"{str(path)!r} already exists; choose a new name or remove it first."
        raise OutputExistsError(msg)
    try:
        stage = Path(
            tempfile.mkdtemp(prefix=f".{path.name}.", suffix=".partial", dir=path.absolute().parent)
        )
    except OSError as exc:
        raise write_error(path, exc) from exc
    try:
        inner = stage / path.name
        yield inner
        if path.exists() or path.is_symlink():
            msg = f"{str(path)!r} appeared while it was being written; not replacing it."
            raise OutputExistsError(msg)
        publish_mode(inner, 0o777)
        os.rename(inner, path)
    except OSError as exc:
        if isinstance(exc, FileExistsError | OutputWriteError):
            raise
        raise write_error(path, exc) from exc
    finally:
        shutil.rmtree(stage, ignore_errors=True)
