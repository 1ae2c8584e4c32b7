"""Inputs and the output folder may not hold each other: an input inside the output folder
(``force`` would delete it with the folder), or the output folder inside an input folder (a ROS 2
bag, which writing there would change)."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from fuzzyterrain.errors import OutputOverlapError

__all__ = ["check_inputs_outside"]

PathArg = str | os.PathLike[str]


def _inside(path: PathArg, folder: PathArg) -> bool:
    """Whether ``path`` is ``folder`` or lies inside it, as given or with symlinks resolved."""
    paths = {Path(os.path.abspath(path)), Path(os.path.realpath(path))}
    folders = {Path(os.path.abspath(folder)), Path(os.path.realpath(folder))}
    return any(f == p or f in p.parents for f in folders for p in paths)


def _input_folder(given: PathArg) -> Path | None:
    """The folder an input is: itself (a ROS 2 bag), or the bag a storage file lies in (a file
    beside a ``metadata.yaml``), else ``None``."""
    path = Path(given)
    if path.is_dir():
        return path
    if path.is_file() and (path.parent / "metadata.yaml").is_file():
        return path.parent
    return None


def check_inputs_outside(out_dir: PathArg, inputs: Iterable[PathArg]) -> None:
    """Refuse inputs inside the output folder (``force`` would delete them with it), and an
    output folder inside an input folder (a ROS 2 bag: writing there changes the user's bag).

    Raises
    ------
    OutputOverlapError
        If an input is ``out_dir`` or lies inside it, or ``out_dir`` lies inside an input that is
        a folder or inside the bag folder of an input storage file, as given or with symlinks
        resolved.
    """
    for given in inputs:
        folder = _input_folder(given)
        if folder is not None and _inside(out_dir, folder) and not _inside(folder, out_dir):
            msg = (
                f"the output folder {str(out_dir)!r} lies inside the input folder "
                f"{str(folder)!r}; write the output to another folder."
            )
            raise OutputOverlapError(msg)
        if _inside(given, out_dir):
            same = os.path.realpath(given) == os.path.realpath(out_dir)
            link = same and (os.path.islink(given) or os.path.islink(out_dir))
            msg = (
                f"the input {str(given)!r} "
                + ("is the output folder" if same else "lies inside the output folder")
                + f" {str(out_dir)!r}"
                + (" (a symbolic link leads from one to the other)" if link else "")
                + "; write the output to another folder."
            )
            raise OutputOverlapError(msg)
