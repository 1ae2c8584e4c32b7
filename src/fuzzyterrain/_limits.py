"""Limits of options that both the library and the command line check, in one numpy-free module
(the CLI's parsers use them while the arguments are parsed, before numpy is imported)."""

from __future__ import annotations

__all__ = [
    "DEFAULT_CELL_M",
    "DEFAULT_DPSI_DEG",
    "DEFAULT_MAX_GROUND_SLOPE_DEG",
    "DEFAULT_RIDGE",
    "DEFAULT_V_MIN",
    "DPSI_MAX_DEG",
    "DPSI_MIN_DEG",
    "MAX_COORDINATE_M",
    "MAX_STRUCTURE_PARAMETERS",
    "MAX_U_MAX_M",
    "MIN_STRUCTURE_PARAMETERS",
    "MIN_U_MAX_M",
    "SEED_MAX",
]

SEED_MAX = 2**63 - 1
"""Largest integer seed (seeds are integers in ``[0, SEED_MAX]``)."""
DPSI_MIN_DEG = 0.067
"""Finest pitch step of the scanner (degrees, paper section 3.1)."""
DPSI_MAX_DEG = 4.24
"""Coarsest pitch step of the scanner (degrees)."""
DEFAULT_DPSI_DEG = 0.278
"""Pitch step of the paper's scans (degrees): 486 scan lines."""
DEFAULT_MAX_GROUND_SLOPE_DEG = 40.0
"""Steepest ground, degrees (about the angle of repose of gravel, the steepest loose ground): the
robust fit leaves out ground points on a steeper ``H`` (:mod:`fuzzyterrain.fuzzy.faces`) and the
seen ``V`` does not count such cells (:mod:`fuzzyterrain.mapping.reliability`)."""
DEFAULT_RIDGE = 1e-6
"""Ridge of MATLAB ``anfis``'s recursive least squares (initial covariance 1e6 · I)."""
DEFAULT_V_MIN = 0.1
"""Reliability threshold of the paper's Fig. 7."""
DEFAULT_CELL_M = 0.1
"""Occupancy cell size of the paper, metres."""
MAX_COORDINATE_M = 1e9
"""Largest ``|coordinate|`` of a point, an origin or a map's peak, metres (far beyond UTM northings,
< 1e7 m, and Earth-centred coordinates, ~6.4e6 m; squared distances stay far from float64
overflow)."""
MAX_U_MAX_M = 1e6
"""Largest universe half-width, metres."""
MIN_U_MAX_M = 1e-3
"""Smallest universe half-width, metres (see :data:`fuzzyterrain.fuzzy.partition.MAX_SPACING_RATIO`
for why the peaks of eq. 3 then stay at least 1e-15 m apart)."""
MIN_STRUCTURE_PARAMETERS = 8
"""Smallest parameter budget of a structure search: the 2 × 2 structure (4 rules and 4 MFs)."""
MAX_STRUCTURE_PARAMETERS = 2000
"""Largest parameter budget of a structure search (about 42 × 42 MFs; tens of seconds)."""
