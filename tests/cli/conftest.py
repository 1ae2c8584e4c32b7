"""Fixtures of the CLI tests that run ``fuzzyterrain`` as a real subprocess."""

from __future__ import annotations

import hashlib
import os
import resource
import signal
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

from fuzzyterrain.scan import RangeScan, write_scan

CLI = [sys.executable, "-m", "fuzzyterrain.cli.main"]
RunCli = Callable[..., subprocess.CompletedProcess[str]]


def _limit_file_size(max_bytes: int) -> Callable[[], None]:
    def preexec() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_bytes, max_bytes))

    return preexec


@pytest.fixture
def run_cli(tmp_path: Path) -> RunCli:
    """``run_cli(args, max_file_bytes=None)``: run the CLI in ``tmp_path`` (PYTHONPATH inherited)."""

    def run(
        args: Sequence[str], *, max_file_bytes: int | None = None
    ) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [*CLI, *args],
            cwd=tmp_path,
            env=os.environ.copy(),
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
            preexec_fn=None if max_file_bytes is None else _limit_file_size(max_file_bytes),
        )

    return run


def file_hashes(root: Path) -> dict[str, str]:
    """SHA-256 of every file under ``root`` (symlinks not followed), by relative path."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


@pytest.fixture
def hashes() -> Callable[[Path], dict[str, str]]:
    """:func:`file_hashes`."""
    return file_hashes


@pytest.fixture
def small_scan(tmp_path: Path, make_ground_scan: Callable[..., RangeScan]) -> Path:
    """A coarse range image of flat ground, ``tmp_path / "scan.npz"`` (maps in about a second)."""
    return write_scan(tmp_path / "scan.npz", make_ground_scan(dpsi_deg=1.0, noise_m=0.01))


def one_error_line(stderr: str) -> str:
    """The single ``fuzzyterrain: error: …`` line of ``stderr`` (fails on anything else)."""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("fuzzyterrain: error: "), stderr
    return lines[0]


@pytest.fixture
def error_line() -> Callable[[str], str]:
    """:func:`one_error_line`."""
    return one_error_line
