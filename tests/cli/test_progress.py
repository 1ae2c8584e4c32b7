from __future__ import annotations

import io

import pytest

from fuzzyterrain.cli.progress import progress_bar


def test_progress_bar__silent_without_a_tty_and_drawn_with_one(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    with progress_bar(True) as update:  # pytest's stderr is not a TTY
        assert update is None
    with progress_bar(False) as update:
        assert update is None
    pytest.importorskip("tqdm")

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    fake = Tty()
    monkeypatch.setattr("sys.stderr", fake)
    with progress_bar(True) as update:
        assert update is not None
        update(1, 4, "none: loaded")
        update(4, 4, "none: QSlim 100")
    assert "4/4" in fake.getvalue() and "none: QSlim 100" in fake.getvalue()
