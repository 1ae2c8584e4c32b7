from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.evaluation.tables import parse_csv
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan, write_simulation

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
TEXT_FILES = ["findings.md", "results.json", "table1.csv", "table1.md", "table2.csv", "table2.md"]


def test_reproduce__writes_tables_findings_and_figures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "out"
    args = ["reproduce", "--out", str(out), "--dpsi-deg", "2", "--scenes", "close-front"]
    assert main(args) == 0
    names = sorted(p.name for p in out.iterdir())
    figures = [n for n in names if n.endswith(".png")]
    assert sorted(set(names) - set(figures)) == TEXT_FILES
    assert {"fig4_training_points.png", "fig5_fuzzy_surfaces.png", "fig7_reliability.png"} <= set(
        figures
    )
    for name in figures:
        assert (out / name).read_bytes()[:8] == PNG_MAGIC
    t1 = parse_csv((out / "table1.csv").read_text())
    assert len(t1) == 10 and {r["scene"] for r in t1} == {"close-front"}
    assert len(parse_csv((out / "table2.csv").read_text())) == 5
    results = json.loads((out / "results.json").read_text())
    assert [f["key"] for f in results["findings"]] == ["a", "b", "c", "d", "e"]
    assert results["run"]["dpsi_deg"] == 2.0 and results["run"]["seed"] == 0
    assert len(results["paper"]["table1"]) == 40
    findings = (out / "findings.md").read_text()
    assert findings.count("\n## (") == 5 and "Paper: holds" in findings
    assert "| close-front | 0.5 | 15 × 8 |" in (out / "table1.md").read_text()
    text = capsys.readouterr().out
    assert "reproduced Tables 1 and 2 on close-front" in text and "(c) " in text
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_reproduce__scan_files_with_truth_and_no_qslim(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = SimulationConfig(scene="close-side", scanner=ScannerConfig(dpsi_deg=4.24))
    scan_path, _ = write_simulation(tmp_path / "side.npz", *simulate_scan(cfg))
    out = tmp_path / "out"
    args = ["-q", "reproduce", str(scan_path), "--out", str(out), "--no-qslim", "--no-figures"]
    assert main(args) == 0
    assert capsys.readouterr().out == ""
    assert sorted(p.name for p in out.iterdir()) == TEXT_FILES
    rows = parse_csv((out / "table2.csv").read_text())
    assert [r["scene"] for r in rows] == ["side"] * 5
    assert rows[0]["paper_scene"] == "close-side" and rows[0]["paper_rmse_m"] == 0.0956
    assert rows[0]["truth_rmse_m"] is not None
    assert [r["status"] for r in rows[3:]] == ["not run (QSlim disabled)"] * 2


def test_reproduce__bad_scan_exits_1_without_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not an npz")
    out = tmp_path / "out"
    assert main(["reproduce", str(bad), "--out", str(out)]) == 1
    assert "fuzzyterrain: error:" in capsys.readouterr().err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.npz"]
    assert main(["reproduce", str(tmp_path / "missing.npz"), "--out", str(out)]) == 1
    assert "does not exist" in capsys.readouterr().err and not out.exists()


def test_reproduce__refuses_to_overwrite_without_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    base = ["-q", "reproduce", "--out", str(out), "--dpsi-deg", "4.24", "--scenes", "none"]
    assert main([*base, "--no-figures", "--no-qslim"]) == 1
    assert "already exists; use --force" in capsys.readouterr().err
    assert (out / "keep.txt").read_text() == "mine"
    assert main([*base, "--no-figures", "--no-qslim", "--force"]) == 1  # not an earlier output
    assert "not an earlier fuzzyterrain output" in capsys.readouterr().err
    (out / "results.json").write_text("{}")  # now it looks like an earlier reproduce output
    assert main([*base, "--no-figures", "--no-qslim", "--force"]) == 0
    assert not (out / "keep.txt").exists() and (out / "table1.md").is_file()


@pytest.mark.parametrize(
    "bad",
    [["--scenes", "moon"], ["--scenes", "none,none"], ["--dpsi-deg", "9"], ["--seed", "-1"]],
)
def test_reproduce__usage_errors_exit_2(
    tmp_path: Path, bad: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--out", str(tmp_path / "o"), *bad])
    assert exc.value.code == 2 and "fuzzyterrain: error:" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_reproduce__scan_files_and_scenes_exclude_each_other(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["reproduce", str(tmp_path / "a.npz"), "--scenes", "none", "--out", str(out)]) == 2
    assert "not both" in capsys.readouterr().err and not out.exists()


def test_reproduce__qslim_required_but_missing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import fuzzyterrain.evaluation.experiments as experiments

    monkeypatch.setattr(experiments, "qslim_available", lambda: False)
    out = tmp_path / "out"
    args = ["reproduce", "--out", str(out), "--dpsi-deg", "4.24", "--scenes", "none", "--qslim"]
    assert main(args) == 1
    assert "pip install 'fuzzyterrain[mesh]'" in capsys.readouterr().err and not out.exists()


@pytest.mark.slow
def test_reproduce__default_full_resolution_run(tmp_path: Path) -> None:
    """The documented default run: four scenes at Δψ = 0.278°, well inside 3 minutes."""
    t0 = time.perf_counter()
    assert main(["-q", "reproduce", "--out", str(tmp_path / "out")]) == 0
    assert time.perf_counter() - t0 < 120
    rows = parse_csv((tmp_path / "out" / "table1.csv").read_text())
    assert len(rows) == 40
    by = {(r["scene"], r["key"]): r for r in rows}
    assert by["close-front", "15x8 p=0.5"]["training_points"] == pytest.approx(29554, rel=0.15)
    assert by["none", "15x8 p=all"]["training_points"] == pytest.approx(186767, rel=0.1)
