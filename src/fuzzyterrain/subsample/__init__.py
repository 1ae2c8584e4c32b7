"""Sub-sampling of raw scans (spherical, grid-max)."""
