"""The CLI's usage error: a contradiction among the arguments (exit code 2, like argparse's)."""

from __future__ import annotations

__all__ = ["UsageError"]


class UsageError(Exception):
    """Arguments that cannot be combined; ``main`` prints it and exits with 2."""
