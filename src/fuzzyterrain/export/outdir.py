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

__all__ = ["OutputExistsError", "staged_output_dir"]


class OutputExistsError(FuzzyTerrainError, FileExistsError):
    """The output exists and overwriting was not allowed."""


@contextmanager
def staged_output_dir(out_dir: str | os.PathLike[str], *, force: bool = False) -> Iterator[Path]:
    """Yield a fresh staging folder; on success it becomes ``out_dir``, on error it vanishes.

    Parameters
    ----------
    out_dir : path-like
        The folder to produce.
    force : bool
        Replace an existing ``out_dir`` (only after the new content is complete).

    Raises
    ------
    OutputExistsError
        If ``out_dir`` exists (and is not an empty folder) and ``force`` is false.
    """
    target = Path(out_dir)
    if target.exists() and not force and not (target.is_dir() and not any(target.iterdir())):
        msg = f"output {str(target)!r} already exists; use --force to replace it."
        raise OutputExistsError(msg)
    if target.exists() and not target.is_dir():
        msg = f"output {str(target)!r} exists and is not a folder."
        raise OutputExistsError(msg)
    parent = target.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=parent))
    publish_mode(stage, 0o777)
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=parent))
        os.replace(target, old / "content")
    os.replace(stage, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
