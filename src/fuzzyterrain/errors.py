"""Exception and warning classes of fuzzyterrain.

Every error the library raises on purpose derives from :class:`FuzzyTerrainError`, so a caller
(the CLI among them) can catch the library's errors without catching programming errors. Each
also derives from the built-in exception a caller would expect (``ValueError``, ``OSError``, …),
so ``except ValueError`` keeps working.

Problems that do not stop a run are issued through :func:`warnings.warn` as a
:class:`FuzzyTerrainWarning`: a :class:`FitWarning` (an ill-posed rule, suspiciously few training
points) or an :class:`InputWarning` (an input that is probably not what was meant); filter them
with the :mod:`warnings` machinery.
"""

from __future__ import annotations

__all__ = [
    "FitWarning",
    "FuzzyTerrainError",
    "FuzzyTerrainWarning",
    "InputWarning",
    "MapFormatError",
    "MissingDependencyError",
    "OutputExistsError",
    "OutputOverlapError",
    "OutputWriteError",
    "ScanFormatError",
    "TrainingError",
    "TransformNotFoundError",
]


class FuzzyTerrainError(Exception):
    """Root of all errors raised deliberately by fuzzyterrain."""


class ScanFormatError(FuzzyTerrainError, ValueError):
    """A scan file or scan value is malformed (names the file and the problem)."""


class TransformNotFoundError(ScanFormatError, FileNotFoundError):
    """The transform file does not exist (both a ScanFormatError and a FileNotFoundError)."""


class MapFormatError(FuzzyTerrainError, ValueError):
    """A ``map.json`` file is malformed (names the file and the key)."""


class TrainingError(FuzzyTerrainError, ValueError):
    """A model cannot be identified from the given data (e.g. no point in the universe)."""


class OutputWriteError(FuzzyTerrainError, OSError):
    """An output could not be written (disk full, file too large, no permission); names the file
    under its final name."""


class OutputExistsError(FuzzyTerrainError, FileExistsError):
    """The output exists and replacing it was not allowed (or is never allowed)."""


class OutputOverlapError(FuzzyTerrainError, ValueError):
    """An input lies inside the output folder, or is one of the output files."""


class MissingDependencyError(FuzzyTerrainError, ImportError):
    """An optional dependency that was explicitly asked for is not installed."""


class FuzzyTerrainWarning(UserWarning):
    """Root of the warnings this package issues (the CLI shows each as one line)."""


class FitWarning(FuzzyTerrainWarning):
    """A map was fitted but may be unreliable (the message gives the numbers and a remedy)."""


class InputWarning(FuzzyTerrainWarning):
    """An input was read but looks inconsistent (e.g. a scanner origin far from its points)."""
