"""Limits of options that both the library and the command line check, in one numpy-free module
(the CLI's parsers use them while the arguments are parsed, before numpy is imported)."""

from __future__ import annotations

__all__ = ["DEFAULT_DPSI_DEG", "DPSI_MAX_DEG", "DPSI_MIN_DEG", "SEED_MAX"]

SEED_MAX = 2**63 - 1
"""Largest integer seed (seeds are integers in ``[0, SEED_MAX]``)."""
DPSI_MIN_DEG = 0.067
"""Finest pitch step of the scanner (degrees, paper section 3.1)."""
DPSI_MAX_DEG = 4.24
"""Coarsest pitch step of the scanner (degrees)."""
DEFAULT_DPSI_DEG = 0.278
"""Pitch step of the paper's scans (degrees): 486 scan lines."""
