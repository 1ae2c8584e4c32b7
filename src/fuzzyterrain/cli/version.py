"""``fuzzyterrain --version``: the installed version, looked up only when asked for.

``importlib.metadata`` (and the package metadata it reads) is imported by the option's action, not
when the parser is built, so ``fuzzyterrain --help`` stays fast; numpy is never imported.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

__all__ = ["VersionAction", "version"]


def version() -> str:
    """The installed distribution's version (``importlib.metadata``); ``fuzzyterrain.__version__``
    when the package runs from a source tree that is not installed."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("fuzzyterrain")
    except PackageNotFoundError:
        from fuzzyterrain import __version__

        return __version__


class VersionAction(argparse.Action):
    """An option that prints ``fuzzyterrain X.Y.Z`` to stdout and exits with 0."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        kwargs.setdefault("help", "print the version and exit")
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: str | Sequence[Any] | None,
        option_string: str | None = None,
    ) -> None:
        print(f"{parser.prog} {version()}", file=sys.stdout)
        parser.exit(0)
