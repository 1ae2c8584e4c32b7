"""Exception hierarchy of fuzzyterrain.

Every error the library raises on purpose derives from :class:`FuzzyTerrainError`, so a caller
(the CLI among them) can catch the library's errors without catching programming errors.
"""

from __future__ import annotations

__all__ = ["FuzzyTerrainError", "OutputWriteError", "ScanFormatError", "TrainingError"]


class FuzzyTerrainError(Exception):
    """Root of all errors raised deliberately by fuzzyterrain."""


class ScanFormatError(FuzzyTerrainError, ValueError):
    """A scan file or scan value is malformed (names the file and the problem)."""


class TrainingError(FuzzyTerrainError, ValueError):
    """A model cannot be identified from the given data (e.g. no point in the universe)."""


class OutputWriteError(FuzzyTerrainError, OSError):
    """An output could not be written (disk full, file too large, no permission); names the file
    under its final name."""
