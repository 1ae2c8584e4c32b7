"""Exception hierarchy of fuzzyterrain.

Every error the library raises on purpose derives from :class:`FuzzyTerrainError`, so a caller
(the CLI among them) can catch the library's errors without catching programming errors.
Problems that do not stop a fit (an ill-posed rule, suspiciously few training points) are issued as
:class:`FitWarning` through :func:`warnings.warn`; filter them with the :mod:`warnings` machinery.
"""

from __future__ import annotations

__all__ = ["FitWarning", "FuzzyTerrainError", "ScanFormatError", "TrainingError"]


class FuzzyTerrainError(Exception):
    """Root of all errors raised deliberately by fuzzyterrain."""


class ScanFormatError(FuzzyTerrainError, ValueError):
    """A scan file or scan value is malformed (names the file and the problem)."""


class TrainingError(FuzzyTerrainError, ValueError):
    """A model cannot be identified from the given data (e.g. no point in the universe)."""


class FitWarning(UserWarning):
    """A map was fitted but may be unreliable (the message gives the numbers and a remedy)."""
