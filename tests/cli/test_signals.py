"""SIGTERM, SIGHUP and SIGINT stop a run cleanly: no staging folder left, the earlier output kept,
one line on stderr, exit code 128 + the signal number (real subprocesses)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from fuzzyterrain.cli.main import _stop, _stop_signals_raise

Hashes = Callable[[Path], dict[str, str]]
CLI = [sys.executable, "-m", "fuzzyterrain.cli.main"]
ARGS = ["reproduce", "--scenes", "none", "--dpsi-deg", "4.24", "--no-qslim", "--no-figures"]


def _as_in_a_terminal() -> None:
    """The child's stop signals at their defaults, as in a terminal: a test runner started under
    ``nohup`` or as a background job of a script ignores SIGHUP / SIGINT, and a signal ignored
    at start stays ignored (tested below)."""
    for signum in (signal.SIGHUP, signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, signal.SIG_DFL)


def _wait_for_staging(folder: Path, proc: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + 120
    while not list(folder.glob(".out.*.partial")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no staging folder appeared"
        time.sleep(0.005)
    time.sleep(0.1)  # past the creation of the folder: the experiments run for seconds in it


@pytest.mark.parametrize(
    ("signum", "message"),
    [
        (signal.SIGTERM, "fuzzyterrain: stopped by SIGTERM"),
        (signal.SIGHUP, "fuzzyterrain: stopped by SIGHUP"),
        (signal.SIGINT, "fuzzyterrain: interrupted"),
    ],
)
def test_signal__removes_the_staging_folder_and_keeps_the_earlier_output(
    tmp_path: Path, hashes: Hashes, signum: int, message: str
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text('{"format": "fuzzyterrain-results/1", "run": "earlier"}')
    (out / "table1.md").write_text("earlier table")
    before = hashes(tmp_path)
    proc = subprocess.Popen(
        [*CLI, *ARGS, "--out", "out", "--force"],
        cwd=tmp_path,
        env=os.environ.copy(),
        preexec_fn=_as_in_a_terminal,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        _wait_for_staging(tmp_path, proc)
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signum
    assert (stdout, stderr) == ("", message + "\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert hashes(tmp_path) == before


def test_stop_signals_raise__respects_ignored_signals_and_restores_handlers() -> None:
    previous = signal.signal(signal.SIGHUP, signal.SIG_IGN)  # as under nohup
    term = signal.getsignal(signal.SIGTERM)
    try:
        with _stop_signals_raise():
            assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
            assert signal.getsignal(signal.SIGTERM) is _stop
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
        assert signal.getsignal(signal.SIGTERM) is term
    finally:
        signal.signal(signal.SIGHUP, previous)
