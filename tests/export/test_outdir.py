from __future__ import annotations

import errno
import json
import logging
import os
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.errors import (
    FuzzyTerrainError,
    OutputExistsError,
    OutputOverlapError,
    OutputWriteError,
)
from fuzzyterrain.export.grid import MapGrid
from fuzzyterrain.export.layout import OutputLayout
from fuzzyterrain.export.mesh import write_mesh
from fuzzyterrain.export.outdir import (
    check_can_create,
    check_output_dir,
    check_output_files,
    staged_output_dir,
)
from fuzzyterrain.export.overlap import check_inputs_outside

TAG = "fuzzyterrain-test/1"
LAYOUT = OutputLayout(
    marker="summary.json", tag=TAG, files=frozenset({"summary.json", "a.txt", "bag/b.db3"})
)


def write_marker(folder: Path, content: object = None) -> None:
    text = json.dumps({"format": TAG} if content is None else content)
    (folder / "summary.json").write_text(text)


def earlier_output(folder: Path) -> Path:
    (folder / "bag").mkdir(parents=True)
    (folder / "bag" / "b.db3").write_text("old bag")
    (folder / "a.txt").write_text("old")
    write_marker(folder)
    return folder


def test_staged_output_dir__appears_only_on_success(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "out"
    with pytest.raises(RuntimeError, match="boom"), staged_output_dir(out, layout=LAYOUT) as stage:
        (stage / "a.txt").write_text("half")
        raise RuntimeError("boom")
    assert not out.exists()
    assert not (tmp_path / "a").exists()  # parents created for the output are removed again
    with staged_output_dir(out, layout=LAYOUT) as stage:
        write_marker(stage)
    assert (out / "summary.json").is_file()
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]  # no staging leftovers


def test_staged_output_dir__force_replaces_an_earlier_output(tmp_path: Path) -> None:
    out = earlier_output(tmp_path / "run")
    with staged_output_dir(out, layout=LAYOUT, force=True) as stage:
        write_marker(stage, {"format": TAG, "new": 1})
    assert json.loads((out / "summary.json").read_text())["new"] == 1
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        (lambda d: (d / "thesis.tex").write_text("years of work"), "it holds 'thesis.tex'"),
        (lambda d: (d / "raw").mkdir(), "it holds 'raw'"),
        (lambda d: (d / "bag" / "notes.txt").write_text("mine"), "it holds 'bag/notes.txt'"),
        (lambda d: (d / "a.txt").unlink() or (d / "a.txt").mkdir(), "it holds 'a.txt'"),
        (
            lambda d: (d / "a.txt").unlink() or (d / "a.txt").symlink_to(d.parent / "elsewhere"),
            "it holds 'a.txt'",
        ),
        (lambda d: (d / "summary.json").unlink(), "it has no summary.json"),
        (lambda d: write_marker(d, {}), 'its summary.json has no "format": "fuzzyterrain-test/1"'),
        (
            lambda d: write_marker(d, {"format": "x/1"}),
            'has "format": "x/1", not "fuzzyterrain-test/1"',
        ),
        (lambda d: write_marker(d, [TAG]), 'has no "format"'),
        (
            lambda d: (d / "summary.json").write_bytes(b"\xff{"),
            r"its summary.json is not readable JSON \(UnicodeDecodeError\)",
        ),
        (
            lambda d: (d / "summary.json").write_text("{not json"),
            r"its summary.json is not readable JSON \(JSONDecodeError\)",
        ),
    ],
)
def test_staged_output_dir__force_refuses_anything_but_an_earlier_output(
    tmp_path: Path, change: object, reason: str
) -> None:
    out = earlier_output(tmp_path / "run")
    (tmp_path / "elsewhere").write_text("precious")
    change(out)  # type: ignore[operator]
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and not p.is_symlink()}
    with (
        pytest.raises(OutputExistsError, match=f"{reason}.*not replaced even with force=True"),
        staged_output_dir(out, layout=LAYOUT, force=True),
    ):
        pass
    assert {p: p.read_bytes() for p in before} == before
    assert (tmp_path / "elsewhere").read_text() == "precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["elsewhere", "run"]


def test_staged_output_dir__without_force_refuses_any_content(tmp_path: Path) -> None:
    out = earlier_output(tmp_path / "run")
    with (
        pytest.raises(OutputExistsError, match=r"pass force=True to replace it"),
        staged_output_dir(out, layout=LAYOUT),
    ):
        pass


def test_staged_output_dir__output_outside_the_layout_is_not_published(tmp_path: Path) -> None:
    out = earlier_output(tmp_path / "run")
    for extra, problem in (("c.txt", "holds 'c.txt'"), (None, "has no summary.json")):
        with (
            pytest.raises(
                FuzzyTerrainError,
                match=f"internal error: the new output does not fit its layout: it {problem}",
            ),
            staged_output_dir(out, layout=LAYOUT, force=True) as stage,
        ):
            if extra is not None:
                write_marker(stage)
                (stage / extra).write_text("?")
        assert (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_staged_output_dir__refuses_cwd_root_and_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    for bad, what in (
        (".", "the current folder"),
        ("/", "the root folder"),
        ("..", "a folder above the current"),
    ):
        with (
            pytest.raises(OutputExistsError, match=rf"refusing to write into .* \({what}"),
            staged_output_dir(bad, layout=LAYOUT, force=True),
        ):
            pass
    (tmp_path / "file").write_text("x")
    with (
        pytest.raises(OutputExistsError, match="not a folder"),
        staged_output_dir("file", layout=LAYOUT, force=True),
    ):
        pass


def test_staged_output_dir__failed_commit_rolls_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = earlier_output(tmp_path / "run")
    real_replace = os.replace
    calls = []

    def flaky(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> None:
        calls.append(dst)
        if len(calls) == 2:  # moving the new output into place fails
            raise OSError(errno.ENOSPC, "No space left on device")
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", flaky)
    with (
        pytest.raises(OutputWriteError, match=r"could not write '.*run': No space left on device"),
        staged_output_dir(out, layout=LAYOUT, force=True) as stage,
    ):
        write_marker(stage, {"format": TAG, "new": 1})
    monkeypatch.setattr(os, "replace", real_replace)
    assert (out / "a.txt").read_text() == "old" and "new" not in (out / "summary.json").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_staged_output_dir__messages_name_the_final_path(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    layout = OutputLayout(
        marker="summary.json", tag=TAG, files=frozenset({"summary.json", "m.ply"})
    )
    nan = np.full((2, 2), np.nan)
    grid = MapGrid(np.array([0.0, 1.0]), np.array([0.0, 1.0]), nan, nan, nan, 1.0)
    out = tmp_path / "o1"
    with caplog.at_level(logging.WARNING), staged_output_dir(out, layout=layout) as stage:
        write_mesh(stage / "m.ply", grid)
        write_marker(stage)
    assert caplog.messages == [f"{out / 'm.ply'}: no grid cell is reliable; writing an empty mesh."]


def test_check_inputs_outside__refuses_inputs_in_the_folder_also_through_symlinks(
    tmp_path: Path,
) -> None:
    out = tmp_path / "prev"
    (out / "sub").mkdir(parents=True)
    (tmp_path / "link").symlink_to(out)
    inside = [out / "scan.npz", out / "sub" / "scan.npz", tmp_path / "link" / "T.txt"]
    for path in inside:
        with pytest.raises(OutputOverlapError, match="lies inside the output folder"):
            check_inputs_outside(out, [tmp_path / "other.npz", path])
    for path in (out, tmp_path / "link"):  # the folder itself, as given or through a link
        with pytest.raises(OutputOverlapError, match="is the output folder"):
            check_inputs_outside(out, [tmp_path / "other.npz", path])
    with pytest.raises(OutputOverlapError, match="lies inside"):  # the output given via a link
        check_inputs_outside(tmp_path / "link", [out / "scan.npz"])
    (tmp_path / "scan.npz").symlink_to(out / "sub" / "scan.npz")  # a link to a file inside
    with pytest.raises(OutputOverlapError, match="lies inside"):
        check_inputs_outside(out, [tmp_path / "scan.npz"])
    check_inputs_outside(out, [tmp_path / "prev2" / "scan.npz", tmp_path / "scan.txt"])


def test_check_inputs_outside__no_output_inside_an_input_folder(tmp_path: Path) -> None:
    """A ROS 2 bag is a folder: ``--out bag/out`` wrote into the user's bag (was accepted)."""
    bag = tmp_path / "bag"
    bag.mkdir()
    (tmp_path / "bag_link").symlink_to(bag)
    for out in (bag / "out", bag / "a" / "b", tmp_path / "bag_link" / "out"):
        with pytest.raises(OutputOverlapError, match=r"lies inside the input folder .*bag"):
            check_inputs_outside(out, [bag])
    check_inputs_outside(tmp_path / "out", [bag])  # beside it: fine
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}")
    (bag / "b_0.mcap").write_bytes(b"")
    with pytest.raises(OutputOverlapError, match=r"lies inside the input folder .*bag'"):
        check_inputs_outside(bag / "out", [bag / "b_0.mcap"])  # a bag's storage file
    (tmp_path / "scan.pcd").write_text("")
    check_inputs_outside(tmp_path / "out", [tmp_path / "scan.pcd"])  # a file in the parent


def test_check_output_files__never_an_input_and_force_replaces_files_only(tmp_path: Path) -> None:
    scan = tmp_path / "s.npz"
    scan.write_text("input")
    (tmp_path / "alias.npz").symlink_to(scan)
    for out in (scan, tmp_path / "alias.npz"):
        with pytest.raises(OutputOverlapError, match="is the input"):
            check_output_files([tmp_path / "new.npz", out], [scan], force=True)
    with pytest.raises(OutputExistsError, match="already exists; pass force=True"):
        check_output_files([tmp_path / "new.npz", scan], [])
    (tmp_path / "d.npz").mkdir()
    with pytest.raises(
        OutputExistsError, match="is not a file; not replacing it even with force=True"
    ):
        check_output_files([tmp_path / "d.npz"], [], force=True)
    check_output_files([scan, tmp_path / "new.npz"], [tmp_path / "other.npz"], force=True)


def _read_only(monkeypatch: pytest.MonkeyPatch, folder: Path) -> list[tuple[Path, int]]:
    """Make ``os.access`` say that ``folder`` may not be written (tests may run as root, for whom
    a mode-555 folder is writable); returns the calls it saw."""
    real = os.access
    seen: list[tuple[Path, int]] = []

    def access(path: os.PathLike[str] | str, mode: int, **kwargs: object) -> bool:
        seen.append((Path(path), mode))
        if os.path.abspath(path) == str(folder):
            return False
        return real(path, mode, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(os, "access", access)
    return seen


def test_check_can_create__asks_the_nearest_existing_ancestor(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Catches a read-only location found only after the work (at the first write), and the
    check of a folder that does not exist yet instead of the one that will receive it."""
    ro = tmp_path / "ro"
    ro.mkdir()
    seen = _read_only(monkeypatch, ro)
    with pytest.raises(OutputWriteError, match=r"^could not write '.*out': no permission to "):
        check_can_create(ro / "a" / "b" / "out")
    assert seen == [(ro, os.W_OK | os.X_OK)]
    with pytest.raises(OutputWriteError, match=r"no permission to write in the folder '.*ro'\.$"):
        check_output_dir(ro / "out", layout=LAYOUT)
    with pytest.raises(OutputWriteError, match="no permission to write in the folder"):
        check_output_files([ro / "scan.npz"], [])
    check_can_create(tmp_path / "ok" / "out")  # a writable ancestor
    assert not (tmp_path / "ok").exists() and list(ro.iterdir()) == []


def test_check_can_create__an_ancestor_that_is_a_file(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputWriteError, match=r"^could not write '.*out': '.*f' is not a folder"):
        check_can_create(tmp_path / "f" / "sub" / "out")
    with pytest.raises(OutputWriteError, match="is not a folder"):
        check_output_files([tmp_path / "f" / "s.npz"], [])


def test_check_can_create__names_the_folder_as_given(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ro").mkdir()
    _read_only(monkeypatch, tmp_path / "ro")
    with pytest.raises(OutputWriteError) as info:
        check_can_create("ro/new/out")
    assert (
        str(info.value)
        == "could not write 'ro/new/out': no permission to write in the folder 'ro'."
    )


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write in a mode-555 folder")
def test_check_can_create__a_real_read_only_folder(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(OutputWriteError, match="no permission to write in the folder"):
            check_output_dir(ro / "out", layout=LAYOUT)
    finally:
        ro.chmod(0o755)


def test_check_output_dir__another_commands_output_is_named(tmp_path: Path) -> None:
    """Was: "is not an earlier fuzzyterrain output: it holds 'a.txt'" for ``reproduce --out`` a
    ``map`` output, which is one."""
    other = OutputLayout(
        marker="results.json", tag="fuzzyterrain-other/1", files=frozenset({"results.json"})
    )
    earlier_output(tmp_path / "run")
    with pytest.raises(
        OutputExistsError,
        match=r"is not an earlier output of this command: it is the output of another "
        r"fuzzyterrain command \(summary\.json: 'fuzzyterrain-test/1'\); choose a new folder",
    ):
        check_output_dir(tmp_path / "run", layout=other, force=True)


def test_check_output_dir__a_symbolic_link_says_where_it_points(tmp_path: Path) -> None:
    """Was: "give the folder it points to" also for a link to a file or to nothing."""
    (tmp_path / "real").mkdir()
    (tmp_path / "f.txt").write_text("mine")
    for name, target, what in [
        ("to_dir", "real", "give the folder it points to."),
        ("to_file", "f.txt", r"give a folder \(it points to a file\)."),
        ("dangling", "nowhere", r"give a folder \(it points nowhere\)."),
    ]:
        (tmp_path / name).symlink_to(tmp_path / target)
        with pytest.raises(
            OutputExistsError, match=rf"^output '.*{name}' is a symbolic link; {what}$"
        ):
            check_output_dir(tmp_path / name, layout=LAYOUT)
    assert (tmp_path / "f.txt").read_text() == "mine"


def test_check_inputs_outside__an_output_linked_to_the_input_is_named(tmp_path: Path) -> None:
    """Was: "the input 's.npz' is the output folder 'hl.npz'" with no word of the link."""
    scan = tmp_path / "s.npz"
    scan.write_bytes(b"scan")
    (tmp_path / "hl.npz").symlink_to(scan)
    with pytest.raises(
        OutputOverlapError,
        match=r"is the output folder '.*hl\.npz' \(a symbolic link leads from one to the other\); ",
    ):
        check_inputs_outside(tmp_path / "hl.npz", [scan])


def test_staged_output_dir__staging_folders_of_a_killed_run_are_named(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A SIGKILL leaves ``.run.XXXXXXXX.partial`` beside the output (was: never mentioned); it is
    named and kept (another run may be writing it), and so is an earlier output moved aside
    (``.old``); a sibling output's folders (``run.v2``, another name) are not counted."""
    left = tmp_path / ".run.k3x9ab_1.partial"
    moved = tmp_path / ".run.zz99yy88.old"
    for folder in (left, moved, tmp_path / ".other.k3x9ab_1.partial"):
        folder.mkdir()
    (tmp_path / ".run.v2.k3x9ab_1.partial").mkdir()  # run.v2's, 8 characters after "run.v2."
    with caplog.at_level(logging.WARNING), staged_output_dir(tmp_path / "run", layout=LAYOUT) as st:
        write_marker(st)
    assert f"1 staging folder beside '{tmp_path / 'run'}': '.run.k3x9ab_1.partial', probably " in (
        caplog.text
    )
    assert "delete it when no other run writes there." in caplog.text
    assert (
        "'.run.zz99yy88.old' beside " in caplog.text and "check it before you delete" in caplog.text
    )
    assert ".other" not in caplog.text and "v2" not in caplog.text
    assert left.is_dir() and moved.is_dir() and (tmp_path / "run").is_dir()
    caplog.clear()
    with caplog.at_level(logging.WARNING), staged_output_dir(tmp_path / "new", layout=LAYOUT) as st:
        write_marker(st)
    assert caplog.text == ""


def test_not_replaceable__a_deeply_nested_json_is_no_traceback(tmp_path: Path) -> None:
    """From a review: ``json.loads`` of ``[[[…]]]`` 100,000 deep raised RecursionError, which
    the replaceability check did not catch (a traceback in the CLI)."""
    earlier_output(tmp_path / "run")
    (tmp_path / "run" / "stray.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(OutputExistsError, match=r"it holds 'stray\.json'"):
        check_output_dir(tmp_path / "run", layout=LAYOUT, force=True)
    (tmp_path / "run" / "stray.json").unlink()
    (tmp_path / "run" / "summary.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(
        OutputExistsError, match=r"its summary\.json is not readable JSON \(Recursi"
    ):
        check_output_dir(tmp_path / "run", layout=LAYOUT, force=True)
    (tmp_path / "run" / "summary.json").rename(tmp_path / "run" / "other.json")  # no marker
    with pytest.raises(OutputExistsError, match=r"it holds 'other\.json'"):
        check_output_dir(tmp_path / "run", layout=LAYOUT, force=True)
