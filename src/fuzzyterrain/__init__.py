"""fuzzyterrain: fuzzy elevation maps from one ground-based 3D laser scan."""

import logging

__version__ = "0.1.0"

logging.getLogger(__name__).addHandler(logging.NullHandler())
