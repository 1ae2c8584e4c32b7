"""Text point lists: XYZ, CSV, TXT, ASC — one point per line, optional header of column names.

Columns are separated by whitespace, commas, semicolons or tabs (detected from the first data
line). A first line of names only (each starting with a letter or ``_``, quotes allowed) is a
header: columns named ``x``, ``y``, ``z`` (any case) are used, otherwise the first three. Lines
starting with ``#`` or ``//`` are comments; a UTF-8 byte-order mark is ignored.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable

import numpy as np

from fuzzyterrain.errors import ScanFormatError
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.readers._common import check_file, make_cloud

__all__ = ["read_text"]


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _is_name(token: str) -> bool:
    """A column name: not a number, starting with a letter or ``_`` (``x``, ``"Y"``, ``_z``)."""
    name = token.strip().strip("\"'")
    return bool(name) and (name[0].isalpha() or name[0] == "_") and not _is_number(name)


def _bad_row(
    lines: list[tuple[int, str]], split: Callable[[str], list[str]], width: int, src: str
) -> ScanFormatError | None:
    """The error for the first line that is not ``width`` numbers (None if every line is)."""
    for number, line in lines:
        tokens = split(line)
        if len(tokens) != width or not all(_is_number(t) for t in tokens):
            msg = (
                f"{src}: line {number}: expected {width} numbers like the first data line, got "
                f"{line.strip()[:80]!r}."
            )
            return ScanFormatError(msg)
    return None


def read_text(path: str | os.PathLike[str]) -> PointCloud:
    """Read a text point list.

    Parameters
    ----------
    path : path-like
        UTF-8 text, one point per line, at least three numeric columns (metres); every data line
        must have the same number of columns.

    Returns
    -------
    PointCloud
        Unorganized, scanner at the origin, rotation axis z.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ScanFormatError
        If it is not text, has fewer than three columns, rows of different lengths or
        non-numeric values (the message names the file and the line), or a first line mixing
        names and numbers.
    """
    p = check_file(path)
    src = str(p)
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        msg = f"{src}: expected UTF-8 text, got undecodable bytes at offset {exc.start}."
        raise ScanFormatError(msg) from exc
    text = text.removeprefix("\ufeff")  # byte-order mark (Excel's "CSV UTF-8")
    lines = [
        (number, ln)
        for number, ln in enumerate(text.splitlines(), start=1)
        if ln.strip() and not ln.lstrip().startswith(("#", "//"))
    ]
    if not lines:
        msg = f"{src}: expected lines of x y z, got an empty file."
        raise ScanFormatError(msg)
    first_number, first = lines[0]
    delimiter = next((d for d in (",", ";", "\t") if d in first), None)

    def split(line: str) -> list[str]:
        return [t.strip() for t in line.split(delimiter)] if delimiter else line.split()

    head = split(first)
    names: list[str] | None = None
    if all(_is_name(t) for t in head):
        names = [t.strip().strip("\"'").lower() for t in head]
        lines = lines[1:]
        if not lines:
            msg = f"{src}: expected points after the header line, got none."
            raise ScanFormatError(msg)
    elif not all(_is_number(t) for t in head):
        msg = (
            f"{src}: line {first_number}: expected numbers or a header of column names, got "
            f"{first.strip()[:80]!r}."
        )
        raise ScanFormatError(msg)
    try:
        table = np.loadtxt(
            io.StringIO("\n".join(ln for _, ln in lines)),
            dtype=np.float64,
            delimiter=delimiter,
            ndmin=2,
            comments=None,
        )
    except ValueError as exc:
        width = len(split(lines[0][1]))
        error = _bad_row(lines, split, width, src)
        if error is None:
            msg = f"{src}: expected rows of the same number of numeric columns ({exc})."
            error = ScanFormatError(msg)
        raise error from exc
    if table.shape[1] < 3:
        msg = f"{src}: expected at least 3 columns (x y z), got {table.shape[1]}."
        raise ScanFormatError(msg)
    cols = [0, 1, 2]
    if names is not None:
        if len(names) != table.shape[1]:
            msg = f"{src}: header names {len(names)} columns, the rows hold {table.shape[1]}."
            raise ScanFormatError(msg)
        if {"x", "y", "z"} <= set(names):
            cols = [names.index(a) for a in ("x", "y", "z")]
    return make_cloud(table[:, cols], source=src)
