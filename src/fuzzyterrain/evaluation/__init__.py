"""Evaluation: metrics, experiments and tables."""
