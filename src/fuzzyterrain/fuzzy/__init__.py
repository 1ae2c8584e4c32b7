"""Fuzzy partitions, zero-order Sugeno models and their training."""
