from __future__ import annotations

import os
from pathlib import Path

import pytest

from fuzzyterrain.export.outdir import OutputExistsError, staged_output_dir


def test_staged_output_dir__appears_only_on_success(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(RuntimeError, match="boom"), staged_output_dir(out) as stage:
        (stage / "x.txt").write_text("half")
        raise RuntimeError("boom")
    assert not out.exists()
    assert not (tmp_path / "a").exists()  # parents created for the output are removed again
    with staged_output_dir(out) as stage:
        (stage / "summary.json").write_text("{}")
    assert (out / "summary.json").is_file()
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]  # no staging leftovers


def test_staged_output_dir__force_replaces_only_earlier_outputs(tmp_path: Path) -> None:
    mine = tmp_path / "thesis"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    with pytest.raises(OutputExistsError, match="use --force"), staged_output_dir(mine):
        pass
    with (
        pytest.raises(OutputExistsError, match="not an earlier fuzzyterrain output"),
        staged_output_dir(mine, force=True),
    ):
        pass
    assert (mine / "thesis.tex").read_text() == "years of work"
    earlier = tmp_path / "run"
    earlier.mkdir()
    (earlier / "summary.json").write_text("{}")
    with staged_output_dir(earlier, force=True) as stage:
        (stage / "summary.json").write_text('{"new": 1}')
    assert (earlier / "summary.json").read_text() == '{"new": 1}'


def test_staged_output_dir__refuses_cwd_root_and_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    for bad in (".", "/", ".."):
        with (
            pytest.raises(OutputExistsError, match="refusing to write into"),
            staged_output_dir(bad, force=True),
        ):
            pass
    (tmp_path / "file").write_text("x")
    with (
        pytest.raises(OutputExistsError, match="not a folder"),
        staged_output_dir("file", force=True),
    ):
        pass


def test_staged_output_dir__failed_commit_rolls_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "summary.json").write_text("old")
    real_replace = os.replace
    calls = []

    def flaky(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> None:
        calls.append(dst)
        if len(calls) == 2:  # moving the new output into place fails
            raise OSError("disk full")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", flaky)
    with pytest.raises(OSError, match="disk full"), staged_output_dir(out, force=True) as stage:
        (stage / "summary.json").write_text("new")
    monkeypatch.setattr(os, "replace", real_replace)
    assert (out / "summary.json").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
