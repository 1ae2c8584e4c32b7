from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fuzzyterrain.cli.main import main
from fuzzyterrain.evaluation.tables import parse_csv
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan, write_simulation

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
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
    assert len(t1) == 11 and {r["scene"] for r in t1} == {"close-front"}
    assert len(parse_csv((out / "table2.csv").read_text())) == 7  # the default, 27 × 14 beside [23]
    assert "anfis_learning_curve.png" in figures
    assert "trained to convergence" in (out / "table2.md").read_text()
    results = json.loads((out / "results.json").read_text())
    assert [f["key"] for f in results["findings"]] == ["a", "b", "c", "d", "e"]
    assert results["run"]["dpsi_deg"] == 2.0 and results["run"]["seed"] == 0
    assert len(results["paper"]["table1"]) == 40
    findings = (out / "findings.md").read_text()
    assert findings.count("\n## (") == 5 and "Paper: holds" in findings
    assert "| close-front | paper | 0.5 | 15 × 8 |" in (out / "table1.md").read_text()
    captured = capsys.readouterr()
    text = captured.out
    assert "reproduced Tables 1 and 2 on close-front" in text and "(c) " in text
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    # the coarse scan leaves rules with few points: counted per row, not logged once per map
    assert "Table 1 maps have wild consequents" in text
    assert "lie far outside the training elevations" not in captured.err
    assert any(r["wild_consequents"] for r in t1)
    assert "| Wild consequents |" in (out / "table1.md").read_text()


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
    assert [r["scene"] for r in rows] == ["side"] * 7
    assert rows[0]["paper_scene"] == "close-side" and rows[0]["paper_rmse_m"] == 0.0956
    assert rows[0]["truth_rmse_m"] is not None and rows[0]["ground_rmse_m"] is not None
    assert [r["status"] for r in rows[5:]] == ["not run (QSlim disabled)"] * 2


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


def test_reproduce__scans_of_one_name_are_a_usage_error_before_reading(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Was: both files read, then "scene names must be distinct for each seed, got
    [('s', None), ('s', None)]" (exit 1)."""
    (tmp_path / "dup").mkdir()
    first, second = tmp_path / "s.ply", tmp_path / "dup" / "s.xyz"
    first.write_bytes(b"not a ply")  # never read: the names are checked first
    second.write_text("not points")
    out = tmp_path / "out"
    assert main(["reproduce", str(first), str(second), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"the SCAN files {first}, {second} would be scenes of one name, 's'" in err
    assert "rename one" in err and not out.exists()


def test_reproduce__refuses_to_overwrite_without_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    base = ["-q", "reproduce", "--out", str(out), "--dpsi-deg", "4.24", "--scenes", "none"]
    assert main([*base, "--no-figures", "--no-qslim"]) == 1
    err = capsys.readouterr().err  # a foreign folder: --force would not help, so not suggested
    assert "already exists and is not an earlier output of this command" in err
    assert "pass --force" not in err
    assert (out / "keep.txt").read_text() == "mine"
    assert main([*base, "--no-figures", "--no-qslim", "--force"]) == 1  # not an earlier output
    assert "not an earlier output of this command" in capsys.readouterr().err
    (out / "results.json").write_text("{}")  # a results.json does not make it an earlier output
    assert main([*base, "--no-figures", "--no-qslim", "--force"]) == 1
    assert "it holds 'keep.txt'" in capsys.readouterr().err
    (out / "keep.txt").unlink()  # nor does an untagged one alone
    assert main([*base, "--no-figures", "--no-qslim", "--force"]) == 1
    assert 'results.json has no "format": "fuzzyterrain-results/1"' in capsys.readouterr().err
    (out / "results.json").unlink()
    assert main([*base, "--no-figures", "--no-qslim", "--force"]) == 0  # empty folder
    assert main([*base, "--no-figures", "--no-qslim", "--force", "--seed", "1"]) == 0  # earlier
    assert json.loads((out / "results.json").read_text())["run"]["seed"] == 1


@pytest.mark.parametrize(
    "bad",
    [
        ["--scenes", "moon"],
        ["--scenes", "none,none"],
        ["--dpsi-deg", "9"],
        ["--seed", "-1"],
        ["--seeds", "0"],
        ["--seeds", "1001"],
        ["--seeds", "two"],
    ],
)
def test_reproduce__usage_errors_exit_2(
    tmp_path: Path, bad: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--out", str(tmp_path / "o"), *bad])
    assert exc.value.code == 2 and "fuzzyterrain: error:" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_reproduce__seeds_with_scan_files_or_past_the_last_seed_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A scan file has no seed, so ``--seeds`` with a SCAN is a usage error, before the file is
    read (it does not exist here); so is a seed range past 2**63 - 1. Catches ``--seeds`` ignored
    for SCANs, and an overflowing seed reaching the simulator."""
    out = tmp_path / "out"
    assert main(["reproduce", str(tmp_path / "a.npz"), "--seeds", "2", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert (
        err == "fuzzyterrain: error: --seeds applies to the simulated scenes, not to SCAN files\n"
    )
    last = str(2**63 - 1)
    assert main(["reproduce", "--seed", last, "--seeds", "2", "-o", str(out)]) == 2
    assert "goes past the largest seed" in capsys.readouterr().err
    assert not out.exists()


def _without_times(value: object) -> object:
    if isinstance(value, dict):
        return {k: _without_times(v) for k, v in value.items() if not k.endswith("time_s")}
    if isinstance(value, list):
        return [_without_times(v) for v in value]
    return value


@pytest.mark.slow
def test_reproduce__seeds_give_mean_sd_and_per_seed_values(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--seed 3 --seeds 2``: ``results.json`` lists seeds [3, 4] and every scene per seed, the
    seed-4 scenes are those of a ``--seed 4`` run, and table1.csv's RMSE and sd are the mean and
    sample sd of the two per-seed values; each finding counts the seeds that agree.

    Catches seeds that do not reach the simulator (identical seeds), an offset seed range, tables
    of one seed only, and findings without a seed count."""
    import statistics

    common = ["--dpsi-deg", "4.24", "--scenes", "none,close-front", "--no-qslim", "--no-figures"]
    out, one = tmp_path / "out", tmp_path / "one"
    assert main(["reproduce", "-o", str(out), "--seed", "3", "--seeds", "2", *common]) == 0
    text = capsys.readouterr().out
    assert "on none, close-front × 2 seeds (3, 4) in " in text and "of 2 seeds agree)" in text
    assert "REML smoothing vs none" in text and "σ of the default" in text
    results = json.loads((out / "results.json").read_text())
    assert results["seeds"] == [3, 4] and results["run"]["seeds"] == [3, 4]
    pairs = [(s["name"], s["seed"]) for s in results["scenes"]]
    assert pairs == [("none", 3), ("close-front", 3), ("none", 4), ("close-front", 4)]
    assert main(["-q", "reproduce", "-o", str(one), "--seed", "4", *common]) == 0
    single = json.loads((one / "results.json").read_text())
    assert single["seeds"] == [4]
    assert _without_times(results["scenes"][2:]) == _without_times(single["scenes"])
    per_seed = [
        next(m for m in s["models"] if m["key"] == "15x8 p=0.5")
        for s in results["scenes"]
        if s["name"] == "close-front"
    ]
    values = [m["rmse_m"] for m in per_seed]
    assert values[0] != values[1]  # two terrains
    rows = {(r["scene"], r["key"]): r for r in parse_csv((out / "table1.csv").read_text())}
    row = rows["close-front", "15x8 p=0.5"]
    assert row["seeds"] == 2
    assert row["rmse_m"] == pytest.approx(statistics.mean(values), rel=1e-12)
    assert row["rmse_m_sd"] == pytest.approx(statistics.stdev(values), rel=1e-9)
    grounds = [m["ground_rmse_m"] for m in per_seed]
    assert row["ground_rmse_m"] == pytest.approx(statistics.mean(grounds), rel=1e-12)
    assert ("close-front", "default p=0.5") in rows
    for f in results["findings"]:
        assert len(f["per_seed"]) == 2 and f["seeds"] == [3, 4]
    assert "seeds agree" in (out / "findings.md").read_text()
    assert " ± " in (out / "table2.md").read_text()


def test_reproduce__scan_files_and_scenes_exclude_each_other(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["reproduce", str(tmp_path / "a.npz"), "--scenes", "none", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err == "fuzzyterrain: error: give SCAN files or --scenes, not both\n"
    assert not out.exists()


@pytest.mark.parametrize(
    ("flags", "named"),
    [
        (["--transform", "tf.txt"], "--transform"),
        (["--frame", "rep103", "--min-range", "0.5"], "--frame, --min-range"),
        (["--max-height", "1"], "--max-height"),
    ],
)
def test_reproduce__reader_options_need_scan_files(
    tmp_path: Path, flags: list[str], named: str, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), *flags]) == 2
    err = capsys.readouterr().err
    assert err == f"fuzzyterrain: error: {named} apply to SCAN files, not to the simulated scenes\n"
    assert not out.exists()


def test_reproduce__point_cloud_with_transform_frame_and_filters(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A synthetic terrain written as an .xyz cloud in a REP-103 sensor frame."""
    from fuzzyterrain.scan.pose import map_from_input, read_transform

    sim = SimulationConfig(scene="close-side", scanner=ScannerConfig(dpsi_deg=4.24))
    xyz = simulate_scan(sim)[0].points()  # paper frame: X right, Y forward, Z up
    t = np.array([0.3, 0.0, 0.2])  # the sensor in base_link (x forward, y left, z up)
    sensor = np.column_stack([xyz[:, 1], -xyz[:, 0], xyz[:, 2]]) - t
    np.savetxt(tmp_path / "mine.xyz", sensor, fmt="%.6f", header="x y z", comments="")
    tf = np.eye(4)
    tf[:3, 3] = t
    np.savetxt(tmp_path / "tf.txt", tf)
    out = tmp_path / "out"
    args = [
        *("-q", "reproduce", str(tmp_path / "mine.xyz"), "--out", str(out)),
        *("--transform", str(tmp_path / "tf.txt"), "--frame", "rep103"),
        *("--min-range", "1.0", "--max-height", "0.5", "--no-qslim", "--no-figures"),
    ]
    assert main(args) == 0
    assert capsys.readouterr().out == ""
    # the same points, moved and filtered as the reader does
    rows = np.loadtxt(tmp_path / "mine.xyz", skiprows=1)
    m = map_from_input(read_transform(tmp_path / "tf.txt"), frame="rep103")
    pts = rows @ m[:3, :3].T + m[:3, 3]
    keep = (np.linalg.norm(rows, axis=1) >= 1.0) & (pts[:, 2] <= 0.5)
    x, y = pts[keep, 0], pts[keep, 1]
    in_universe = int(np.count_nonzero((np.abs(x) <= 10) & (y >= 0) & (y <= 10)))
    results = json.loads((out / "results.json").read_text())
    (scene,) = results["scenes"]
    assert scene["name"] == "mine" and scene["has_truth"] is False
    assert scene["n_returns"] == int(keep.sum()) < rows.shape[0]
    assert scene["raw_points_in_universe"] == in_universe
    assert results["run"]["readers"] == {
        "transform": str(tmp_path / "tf.txt"),
        "frame": "rep103",
        "min_range_m": 1.0,
        "max_height_m": 0.5,
    }
    assert results["run"]["conventions"] == {str(tmp_path / "mine.xyz"): "rep103"}
    t1 = parse_csv((out / "table1.csv").read_text())
    assert len(t1) == 11 and all(r["status"] == "ok" and r["paper_scene"] is None for r in t1)
    assert all(r["rmse_points"] + r["outside_points"] == in_universe for r in t1)
    assert all(r["outside_points"] == 0 and r["rmse_m"] > 0 for r in t1 if r["method"] == "fuzzy")
    assert all(r["ground_rmse_m"] is None for r in t1)  # no surface id without a ground truth
    assert {r["key"]: r for r in t1}["15x8 p=0.5"]["rmse_m"] < 0.15
    t2 = parse_csv((out / "table2.csv").read_text())
    assert [r["status"] for r in t2] == ["ok"] * 5 + ["not run (QSlim disabled)"] * 2
    assert t2[4]["key"] == "15x8 [23]" and t2[4]["parameters"] == 406 and 0 < t2[4]["rmse_m"] < 1
    assert main([*args[:-4], "--force", "--no-qslim", "--no-figures"]) == 0  # no filters
    unfiltered = json.loads((out / "results.json").read_text())["scenes"][0]
    assert unfiltered["n_returns"] == rows.shape[0]


def test_reproduce__point_cloud_options_refused_for_range_images(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.24))
    scan_path, _ = write_simulation(tmp_path / "s.npz", *simulate_scan(cfg))
    out = tmp_path / "out"
    assert main(["reproduce", str(scan_path), "--frame", "rep103", "--out", str(out)]) == 2
    assert "--frame apply to point clouds and bags, not range images" in capsys.readouterr().err
    assert not out.exists()


def test_reproduce__real_ouster_scan(tmp_path: Path) -> None:
    data = DATA / "ouster-offroad"
    if not (data / "husky.pcd").is_file():
        pytest.skip(f"real data not present at {data}")
    out = tmp_path / "out"
    args = [
        *("-q", "reproduce", str(data / "husky.pcd"), "--out", str(out)),
        *("--transform", str(data / "husky.base_link_from_sensor.txt"), "--frame", "rep103"),
        *("--min-range", "0.5", "--no-qslim", "--no-figures"),
    ]
    assert main(args) == 0
    results = json.loads((out / "results.json").read_text())
    (scene,) = results["scenes"]
    assert scene["name"] == "husky" and scene["raw_points_in_universe"] > 20_000
    t1 = parse_csv((out / "table1.csv").read_text())
    assert len(t1) == 11 and all(r["status"] == "ok" for r in t1)
    by = {r["key"]: r for r in t1}
    assert by["15x8 p=all"]["rmse_m"] < 0.15  # rough grass with mounds and bushes
    t2 = {r["key"]: r for r in parse_csv((out / "table2.csv").read_text())}
    assert t2["15x8 [23]"]["status"] == "ok" and t2["15x8 [23]"]["rmse_m"] < 0.15
    verdicts = {f["key"]: f["verdict"] for f in results["findings"]}
    assert verdicts["d"] == verdicts["e"] == "not testable"  # no QSlim, no ground truth


def test_reproduce__qslim_required_but_missing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import fuzzyterrain.evaluation.experiments as experiments

    monkeypatch.setattr(experiments, "qslim_available", lambda: False)
    out = tmp_path / "out"
    args = ["reproduce", "--out", str(out), "--dpsi-deg", "4.24", "--scenes", "none", "--qslim"]
    assert main(args) == 1
    assert "pip install 'fuzzyterrain[mesh]'" in capsys.readouterr().err and not out.exists()


# Figures of the documented default run (seed 0, Δψ = 0.278°), measured; a regression moves them.
DEFAULT_RMSE_15X8_P05_M = {
    "none": 0.0205,
    "far": 0.0364,
    "close-side": 0.0952,
    "close-front": 0.0847,
}
# [23] trained to convergence (issue 10; 10 epochs gave 0.0225, 0.0391, 0.0929, 0.0774)
DEFAULT_RMSE_23_M = {"none": 0.0217, "far": 0.0389, "close-side": 0.0935, "close-front": 0.1030}
DEFAULT_RMSE_27X14_M = {"none": 0.0162, "far": 0.0326, "close-side": 0.0748, "close-front": 0.0757}
DEFAULT_RMSE_QSLIM1000_M = {
    "none": 0.0206,
    "far": 0.0411,
    "close-side": 0.1063,
    "close-front": 0.1044,
}
DEFAULT_VERDICTS = {"a": "agrees", "b": "agrees", "c": "disagrees", "d": "agrees", "e": "agrees"}


@pytest.mark.slow
def test_reproduce__default_full_resolution_run(tmp_path: Path) -> None:
    """The documented default run: four scenes at Δψ = 0.278° (its time is reported by the run
    itself and in docs/generated/reproduce.md, not asserted here: the machine is shared)."""
    from fuzzyterrain.evaluation.config import qslim_available

    assert main(["-q", "reproduce", "--out", str(tmp_path / "out")]) == 0
    rows = parse_csv((tmp_path / "out" / "table1.csv").read_text())
    assert len(rows) == 44
    by = {(r["scene"], r["key"]): r for r in rows}
    assert by["close-front", "15x8 p=0.5"]["training_points"] == pytest.approx(29554, rel=0.15)
    assert by["none", "15x8 p=all"]["training_points"] == pytest.approx(186767, rel=0.1)
    for scene, rmse in DEFAULT_RMSE_15X8_P05_M.items():
        assert by[scene, "15x8 p=0.5"]["rmse_m"] == pytest.approx(rmse, rel=0.05), scene
    # wild consequents: only the over-fitted 15 x 8, p = 0.1 maps, in every scene
    wild = {key for (_, key), r in by.items() if r["wild_consequents"] and r["method"] == "fuzzy"}
    assert wild == {"15x8 p=0.1"}
    t2 = {
        (r["scene"], r["key"]): r for r in parse_csv((tmp_path / "out" / "table2.csv").read_text())
    }
    for scene, rmse in DEFAULT_RMSE_23_M.items():
        assert t2[scene, "15x8 [23]"]["rmse_m"] == pytest.approx(rmse, rel=0.10), scene
        assert t2[scene, "27x14 p=0.5"]["rmse_m"] == pytest.approx(
            DEFAULT_RMSE_27X14_M[scene], rel=0.05
        )
        assert t2[scene, "27x14 p=0.5"]["parameters"] == 419
        assert [t2[scene, k]["parameters"] for k in ("15x8 p=0.5", "7x4 p=0.1", "15x8 [23]")] == [
            143,
            39,
            406,
        ]
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    verdicts = {f["key"]: f["verdict"] for f in results["findings"]}
    if not qslim_available():
        assert verdicts == {**DEFAULT_VERDICTS, "d": "not testable"}
        return
    assert verdicts == DEFAULT_VERDICTS
    for scene, rmse in DEFAULT_RMSE_QSLIM1000_M.items():
        assert t2[scene, "qslim 1000"]["rmse_m"] == pytest.approx(rmse, rel=0.10), scene
    # one quadric for every mesh: z scale 0.1, no fold-over retry in the default run
    assert {r["quadric_z_scale"] for r in t2.values() if r["method"] == "qslim"} == {0.1}
