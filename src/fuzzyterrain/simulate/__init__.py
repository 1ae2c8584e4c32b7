"""Simulated scans: terrain, obstacles and a pitching 2D rangefinder."""
