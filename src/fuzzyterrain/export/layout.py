"""What a command writes into its output folder (:class:`OutputLayout`), and whether an existing
folder is an earlier output of that command, the only kind ``force=True`` may replace."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

__all__ = ["OutputLayout", "not_replaceable"]


@dataclass(frozen=True, slots=True, kw_only=True)
class OutputLayout:
    """Everything one command may write into its output folder.

    Attributes
    ----------
    marker : str
        The JSON file every output of the command holds; its ``"format"`` key is ``tag``.
    tag : str
        Format tag of the marker, e.g. ``"fuzzyterrain-summary/1"``.
    files : frozenset of str
        Every file the command may write, as POSIX paths relative to the folder (``marker`` and,
        e.g., ``map_gridmap/metadata.yaml``); folders are the parents of these.
    """

    marker: str
    tag: str
    files: frozenset[str]

    def __post_init__(self) -> None:
        if self.marker not in self.files:
            msg = f"marker {self.marker!r} must be one of the files, got {sorted(self.files)}."
            raise ValueError(msg)

    def _folders(self) -> frozenset[str]:
        return frozenset(str(p) for f in self.files for p in PurePosixPath(f).parents) - {"."}


def _first_foreign(folder: Path, layout: OutputLayout, prefix: str = "") -> str | None:
    """The first entry (sorted, depth first) under ``folder`` that ``layout`` does not list."""
    folders = layout._folders()
    for entry in sorted(os.scandir(folder), key=lambda e: e.name):
        rel = prefix + entry.name
        if entry.is_dir(follow_symlinks=False) and rel in folders:
            inner = _first_foreign(Path(entry.path), layout, rel + "/")
            if inner is not None:
                return inner
        elif not (entry.is_file(follow_symlinks=False) and rel in layout.files):
            return rel
    return None


_UNREADABLE = (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError)
"""What reading a JSON file that the user may have put anywhere can raise (deep nesting too)."""


def _tag_problem(marker: Path, tag: str) -> str | None:
    """Why ``marker`` does not mark an output tagged ``tag``, or ``None`` if it does."""
    try:
        data = json.loads(marker.read_text(encoding="utf-8"))
    except _UNREADABLE as exc:
        return f"its {marker.name} is not readable JSON ({type(exc).__name__})"
    if isinstance(data, dict) and data.get("format") == tag:
        return None
    if isinstance(data, dict) and "format" in data:
        return f'its {marker.name} has "format": {json.dumps(data["format"])[:80]}, not "{tag}"'
    return f'its {marker.name} has no "format": "{tag}" (older versions of fuzzyterrain wrote none)'


def _other_command(folder: Path, layout: OutputLayout) -> str | None:
    """Which other fuzzyterrain command wrote ``folder``, from the ``"format"`` of a JSON file at
    its top (``summary.json`` of ``map``, ``results.json`` of ``reproduce``), or ``None``."""
    for entry in sorted(os.scandir(folder), key=lambda e: e.name):
        if not (entry.name.endswith(".json") and entry.is_file(follow_symlinks=False)):
            continue
        if entry.stat().st_size > 1_000_000 or entry.name == layout.marker:
            continue
        try:
            data = json.loads(Path(entry.path).read_text(encoding="utf-8"))
        except _UNREADABLE:
            continue
        tag = data.get("format") if isinstance(data, dict) else None
        if isinstance(tag, str) and tag.startswith("fuzzyterrain-") and tag != layout.tag:
            return f"it is the output of another fuzzyterrain command ({entry.name}: {tag!r})"
    return None


def not_replaceable(folder: Path, layout: OutputLayout) -> str | None:
    """Why ``folder`` is not an earlier output of ``layout``'s command, or ``None`` if it is."""
    foreign = _first_foreign(folder, layout)
    if foreign is not None:  # another command's output has no marker of this one
        other = None if (folder / layout.marker).is_file() else _other_command(folder, layout)
        return other or f"it holds {foreign!r}"
    if not (folder / layout.marker).is_file():
        return f"it has no {layout.marker}"
    return _tag_problem(folder / layout.marker, layout.tag)
