from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import fuzzyterrain.evaluation.experiments as experiments
from fuzzyterrain.errors import FitWarning, MissingDependencyError, ScanFormatError
from fuzzyterrain.evaluation.experiments import ExperimentConfig, run_experiments
from fuzzyterrain.evaluation.results import ExperimentResults
from fuzzyterrain.evaluation.scenes import SceneInput, SimulatedScene, load_scan_scene
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.scan.cloud import PointCloud
from fuzzyterrain.scan.range_scan import RangeScan
from fuzzyterrain.simulate import ScannerConfig, SimulationConfig, simulate_scan, write_simulation


def _without_times(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_times(v) for k, v in value.items() if not k.endswith("time_s")}
    if isinstance(value, list):
        return [_without_times(v) for v in value]
    return value


def test_run_experiments__every_model_of_tables_1_and_2(coarse_results: ExperimentResults) -> None:
    assert [s.name for s in coarse_results.scenes] == ["close-front", "none"]
    for s in coarse_results.scenes:
        keys = [m.key for m in s.models]  # Tables 1-2, the default, 27 x 14, 8 REML-smoothed cells
        assert len(keys) == 23 and len(set(keys)) == 23
        assert {m.method for m in s.models} == {
            "fuzzy",
            "default",
            "matched",
            "auto_smoothing",
            "anfis23",
            "qslim",
        }
        assert sum(m.method == "auto_smoothing" for m in s.models) == 8
        for m in s.models:
            assert m.ok, m.status
            if m.method in ("qslim", "default"):  # inside + outside the footprint = all raw
                assert m.rmse_points + m.outside_points == s.raw_points_in_universe
                assert m.parameters is not None
                assert (m.reference_rmse_m is not None) == (m.outside_points > 0)
            else:
                assert m.rmse_points == s.raw_points_in_universe and m.outside_points == 0
            assert m.rmse_m is not None and m.rmse_m > 0  # values: the test below
            assert m.truth_rmse_m is not None and 0 < m.truth_nodes <= s.truth_nodes
        assert s.model("15x8 p=0.5").parameters == 143  # type: ignore[union-attr]
        assert s.model("7x4 p=0.1").parameters == 39  # type: ignore[union-attr]
        assert s.model("15x8 [23]").parameters == 406  # type: ignore[union-attr]
        points = [
            s.model(f"15x8 p={p}").training_points  # type: ignore[union-attr]
            for p in ("all", "1", "0.75", "0.5", "0.1")
        ]
        assert points == sorted(points, reverse=True)  # type: ignore[type-var]


def _raw_rmse(z_m: np.ndarray, raw_m: np.ndarray) -> float:
    return float(np.sqrt(np.mean((z_m - raw_m[:, 2]) ** 2)))


def test_run_experiments__rmse_recomputed_from_the_public_api(
    coarse_results: ExperimentResults,
) -> None:
    """Three rows of close-front against the documented protocol rebuilt here: the maps of
    :func:`build_map` and the first-order model [23] fitted on the grid-max points (δ = 0.1 m,
    trained to convergence with the configured rule, every 10th point held out), each scored on every raw return in the universe, to 1e-9.

    Fails if a row is scored on its training points, if the ANFIS epochs are not the configured
    ones, or if the score is not a root mean square (also caught by the point-cloud test).
    """
    from fuzzyterrain.baselines.anfis_first_order import fit_first_order_anfis
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.mapping.pipeline import build_map
    from fuzzyterrain.subsample.gridmax import grid_max_subsample

    s = coarse_results.scenes[0]
    scan = SimulatedScene(scene="close-front", dpsi_deg=2.0).load().scan  # as coarse_results
    pts = scan.points()
    raw = pts[(np.abs(pts[:, 0]) <= 10.0) & (pts[:, 1] >= 0.0) & (pts[:, 1] <= 10.0)]
    assert s.raw_points_in_universe == raw.shape[0]
    for key, k, p in (("15x8 p=0.5", 7, 0.5), ("7x4 p=0.1", 3, 0.1)):
        with warnings.catch_warnings():  # the experiments count wild consequents instead
            warnings.simplefilter("ignore", FitWarning)
            fmap = build_map(scan, MapConfig.paper(k=k, p=p)).map
        row = s.model(key)
        assert row is not None and row.rmse_m is not None
        assert row.rmse_m == pytest.approx(_raw_rmse(fmap.elevation(raw[:, 0], raw[:, 1]), raw))
        assert row.training_points == fmap.training_points
    grid = grid_max_subsample(pts, cell_m=0.1, bounds_m=(-10.0, 10.0, 0.0, 10.0))
    cfg = ExperimentConfig()
    held_out = np.arange(grid.n_points) % 10 == 9  # every 10th grid-max point validates
    anfis = fit_first_order_anfis(
        grid.points_m[~held_out],
        epochs=cfg.anfis_epochs,
        initial_step=cfg.anfis_initial_step,
        tol=cfg.anfis_tol,
        window=cfg.anfis_window,
        validation_m=grid.points_m[held_out],
    )
    row = s.model("15x8 [23]")
    assert row is not None and row.rmse_m is not None
    assert row.rmse_m == pytest.approx(_raw_rmse(anfis(raw[:, 0], raw[:, 1]), raw), rel=1e-9)


def test_run_experiments__obstacle_shares(coarse_results: ExperimentResults) -> None:
    front, none = coarse_results.scenes
    assert (
        front.nearest_obstacle_m == pytest.approx(2.94, abs=0.01)
        and none.nearest_obstacle_m is None
    )
    assert front.obstacle_share is not None and none.obstacle_share is not None
    assert front.obstacle_share.share("raw") > 0.005
    assert front.obstacle_share.counts["raw"][1] == front.raw_points_in_universe
    assert all(none.obstacle_share.counts[k][0] == 0 for k in ("raw", "spherical", "grid_max"))


def test_run_experiments__figure_data(coarse_results: ExperimentResults) -> None:
    fig = coarse_results.figure
    assert fig is not None and fig.scene == "close-front"
    assert set(fig.maps) == {"7x4 p=0.1", "15x8 p=0.5"}
    assert (
        fig.raw_points_m.shape[1] == 3
        and 0 < fig.training_points_m.shape[0] < fig.raw_points_m.shape[0]
    )
    assert np.all(np.abs(fig.training_points_m[:, 0]) <= 10)


def test_run_experiments__deterministic_apart_from_times() -> None:
    scenes = [SimulatedScene(scene="close-side", dpsi_deg=4.24)]
    a = run_experiments(scenes, ExperimentConfig(), figure_scene=None).to_dict()
    b = run_experiments(scenes, ExperimentConfig(), figure_scene=None).to_dict()
    assert _without_times(a) == _without_times(b)


def test_run_experiments__progress_and_scan_without_truth() -> None:
    scan, _ = simulate_scan(SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.24)))
    scene = SceneInput(name="mine", scan=scan, truth=None, source="<array>", paper_scene=None)
    calls: list[tuple[int, int, str]] = []
    results = run_experiments(
        [scene], ExperimentConfig(qslim=False), progress=lambda *a: calls.append(a)
    )
    assert [c[0] for c in calls] == list(range(1, 18)) and {c[1] for c in calls} == {17}
    s = results.scenes[0]
    assert s.obstacle_share is None and not s.has_truth and s.truth_nodes == 0
    assert all(m.truth_rmse_m is None for m in s.models)
    assert results.figure is not None and results.figure.scene == "mine"  # first scene


def test_run_experiments__qslim_requested_but_missing(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(experiments, "qslim_available", lambda: False)
    scene = SimulatedScene(scene="none", dpsi_deg=4.24)
    with pytest.raises(MissingDependencyError, match=r"pip install 'fuzzyterrain\[mesh\]'"):
        run_experiments([scene], ExperimentConfig(qslim=True))
    results = run_experiments([scene], ExperimentConfig(), figure_scene=None)
    statuses = {m.status for m in results.scenes[0].models if m.method == "qslim"}
    assert statuses == {"pymeshlab missing: pip install 'fuzzyterrain[mesh]'"}


def test_run_experiments__rejects_no_or_repeated_scenes() -> None:
    with pytest.raises(ValueError, match="at least one scene"):
        run_experiments([])
    scene = SimulatedScene(scene="none", dpsi_deg=4.24)
    with pytest.raises(ValueError, match="distinct"):
        run_experiments([scene, scene])


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"map": {"r": 1.3}}, TypeError, r"ExperimentConfig\.map must be a MapConfig, got"),
        ({"share_p": 0.3}, ValueError, "share_p must be one of"),
        ({"truth_margin_m": -1.0}, ValueError, "truth_margin_m must be a finite number >= 0"),
        ({"anfis_epochs": 0}, ValueError, "anfis_epochs must be an integer >= 1"),
        ({"qslim_faces": (1000, 1)}, ValueError, r"qslim_faces\[1\] must be an integer >= 2"),
        ({"blas_threads": 0}, ValueError, "blas_threads must be an integer >= 1, or None"),
        ({"qslim": "yes"}, TypeError, "qslim must be a bool, or None"),
    ],
)
def test_experiment_config__rejects_bad_values(
    kwargs: dict[str, Any], exc: type[Exception], match: str
) -> None:
    with pytest.raises(exc, match=match):
        ExperimentConfig(**kwargs)


def test_experiment_config__map_settings_are_a_map_config() -> None:
    # the maps' settings are MapConfig's, with its bounds (a copy of r once accepted r <= 1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'r'"):
        ExperimentConfig(r=0.5)  # type: ignore[call-arg]
    assert ExperimentConfig().map == MapConfig.paper()
    assert ExperimentConfig(map=MapConfig.paper(v_min=0.3)).map.v_min == 0.3


def test_simulated_scene__validates() -> None:
    with pytest.raises(ValueError, match="Must be one of"):
        SimulatedScene(scene="moon")
    with pytest.raises(ValueError, match="seed must be an integer >= 0"):
        SimulatedScene(scene="none", seed=-1)


def test_load_scan_scene__uses_the_truth_beside(tmp_path: Path) -> None:
    cfg = SimulationConfig(scene="far", scanner=ScannerConfig(dpsi_deg=4.24), seed=3)
    scan, truth = simulate_scan(cfg)
    path, _ = write_simulation(tmp_path / "my scan.npz", scan, truth)
    scene = load_scan_scene(path)
    assert scene.name == "my scan" and scene.paper_scene == "far"
    assert scene.truth is not None and scene.nearest_obstacle_m == pytest.approx(7.26, abs=0.01)
    (tmp_path / "my scan.truth.npz").unlink()
    bare = load_scan_scene(path)
    assert bare.truth is None and bare.paper_scene is None and bare.nearest_obstacle_m is None


def test_load_scan_scene__errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_scan_scene(tmp_path / "missing.npz")
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_scan_scene(tmp_path / "missing.pcd")
    (tmp_path / "scan.ply").write_text("ply\n")
    with pytest.raises(ScanFormatError, match="not a readable PLY file"):
        load_scan_scene(tmp_path / "scan.ply")
    (tmp_path / "scan.foo").write_text("1 2 3\n")
    with pytest.raises(
        ScanFormatError, match=r"unknown point-cloud suffix '\.foo'; must be one of"
    ):
        load_scan_scene(tmp_path / "scan.foo")
    (tmp_path / "bad.npz").write_bytes(b"not a zip")
    with pytest.raises(ScanFormatError, match="not a readable NPZ"):
        load_scan_scene(tmp_path / "bad.npz")


def test_load_scan_scene__reads_point_clouds_with_transform_and_filters(tmp_path: Path) -> None:
    scan, _ = simulate_scan(SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.24)))
    xyz = scan.points()
    rep103 = np.column_stack([xyz[:, 1], -xyz[:, 0], xyz[:, 2]])  # x forward, y left
    np.savetxt(tmp_path / "cloud.xyz", rep103, fmt="%.6f")
    plain = load_scan_scene(tmp_path / "cloud.xyz")
    assert isinstance(plain.scan, PointCloud) and plain.name == "cloud"
    assert plain.truth is None and plain.paper_scene is None
    assert plain.source == str(tmp_path / "cloud.xyz")
    scene = load_scan_scene(tmp_path / "cloud.xyz", frame="rep103", max_height_m=-0.5)
    pts = scene.scan.points()
    np.testing.assert_allclose(pts, xyz[xyz[:, 2] <= -0.5], atol=1e-6)
    near = load_scan_scene(tmp_path / "cloud.xyz", frame="rep103", min_range_m=5.0)
    assert np.linalg.norm(near.scan.points(), axis=1).min() >= 5.0


def test_load_scan_scene__range_image_options(tmp_path: Path) -> None:
    cfg = SimulationConfig(scene="far", scanner=ScannerConfig(dpsi_deg=4.24))
    path, _ = write_simulation(tmp_path / "far.npz", *simulate_scan(cfg))
    for frame in ("rep103", "paper"):  # "paper" too: a range image has no robot frame
        with pytest.raises(ValueError, match="transform and frame apply to point clouds and bags"):
            load_scan_scene(path, frame=frame)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="transform and frame apply to point clouds and bags"):
        load_scan_scene(path, transform=tmp_path / "tf.txt")
    full = load_scan_scene(path)
    low = load_scan_scene(path, max_height_m=-0.5, min_range_m=2.0)
    assert isinstance(low.scan, RangeScan) and low.truth is not None
    pts = low.scan.points()
    assert 0 < pts.shape[0] < full.scan.points().shape[0]
    assert pts[:, 2].max() <= -0.5 and np.linalg.norm(pts, axis=1).min() >= 2.0 - 1e-6


def test_run_experiments__on_a_point_cloud() -> None:
    scan, _ = simulate_scan(SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.24)))
    cloud = PointCloud(scan.points(), rotation_axis=np.array([1.0, 0.0, 0.0]), source="<cloud>")
    scene = SceneInput(name="cloud", scan=cloud, truth=None, source="<cloud>", paper_scene=None)
    results = run_experiments([scene], ExperimentConfig())
    s = results.scenes[0]
    assert s.n_returns == cloud.n_valid and s.raw_points_in_universe > 0
    assert len(s.models) == 23 and all(m.ok for m in s.models), [m.status for m in s.models]
    for m in s.models:  # every model is scored on the same raw points
        expected = s.raw_points_in_universe - m.outside_points
        assert m.rmse_m is not None and m.rmse_points == expected
    # all points, no sub-sampling: the cloud's map is the one build_map gives for it
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.mapping.pipeline import build_map

    direct = build_map(cloud, MapConfig.paper(k=7, p=None)).evaluation.rmse_m
    assert s.model("15x8 p=all").rmse_m == pytest.approx(direct, rel=1e-9)  # type: ignore[union-attr]
    anfis = s.model("15x8 [23]")
    assert anfis is not None and anfis.training_points is not None
    assert anfis.training_points > 1000
    assert results.figure is not None and results.figure.raw_points_m.shape[0] == (
        s.raw_points_in_universe
    )


def _spy_fit_qslim(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    from fuzzyterrain.baselines import qslim

    calls: list[dict[str, Any]] = []
    real = qslim.fit_qslim

    def spy(points: Any, **kwargs: Any) -> Any:
        calls.append(kwargs)
        return real(points, **kwargs)

    monkeypatch.setattr(qslim, "fit_qslim", spy)
    return calls


def test_run_experiments__one_quadric_z_scale_for_every_qslim_mesh(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    pytest.importorskip("pymeshlab")
    calls = _spy_fit_qslim(monkeypatch)
    scenes = [SimulatedScene(scene=n, dpsi_deg=4.24) for n in ("close-front", "far")]
    results = run_experiments(scenes, ExperimentConfig(qslim_z_scale=0.5), figure_scene=None)
    assert [c["quadric_z_scale"] for c in calls] == [0.5] * 4
    rows = [m for s in results.scenes for m in s.models if m.method == "qslim"]
    assert len(rows) == 4 and all(m.quadric_z_scale in (0.5, 0.05) for m in rows)
    for m in rows:  # 0.05: decimated again after a fold-over, and said so
        retry = "" if m.quadric_z_scale == 0.5 else ", after 1 fold-over retry from 0.5"
        assert f"quadric z scale {m.quadric_z_scale:g}{retry};" in m.note
    assert all(m.quadric_z_scale is None for s in results.scenes for m in s.models[:-2])
    assert ExperimentConfig().qslim_z_scale == 0.1  # the documented protocol


def test_run_experiments__a_fold_over_retry_is_disclosed(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("pymeshlab")
    from fuzzyterrain.baselines import qslim
    from fuzzyterrain.evaluation.report import summary_text, tables_markdown

    real = qslim._decimate

    def folding_100_at_a_tenth(
        v: np.ndarray, f: np.ndarray, n: int, z_scale: float
    ) -> tuple[np.ndarray, np.ndarray]:
        out_v, out_f = real(v, f, n, z_scale)
        return (out_v, out_f[:, ::-1].copy()) if n == 100 and z_scale == 0.1 else (out_v, out_f)

    monkeypatch.setattr(qslim, "_decimate", folding_100_at_a_tenth)
    results = run_experiments([SimulatedScene(scene="far", dpsi_deg=4.24)], figure_scene=None)
    q1000, q100 = (results.scenes[0].model(f"qslim {n}") for n in (1000, 100))
    assert q1000 is not None and q100 is not None
    assert q1000.quadric_z_scale == 0.1 and "retr" not in q1000.note
    assert q100.quadric_z_scale == 0.01
    assert "quadric z scale 0.01, after 1 fold-over retry from 0.1;" in q100.note
    _, t2 = tables_markdown(results)
    assert "| far | QSlim | 100 faces | 0.01 | " in t2
    assert "z scaled ×0.1 further (here: far 100 faces: 0.01)" in " ".join(t2.split())
    summary = summary_text(results, ())
    assert "QSlim: quadric z scale 0.1 for every mesh; smaller after fold-over: far qslim 100 " in (
        summary
    )


def test_run_experiments__counts_wild_consequents_instead_of_warning() -> None:
    from fuzzyterrain.errors import FitWarning
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.mapping.pipeline import build_map

    scene = SimulatedScene(scene="none", dpsi_deg=4.24)
    filters = list(warnings.filters)
    results = run_experiments([scene], ExperimentConfig(qslim=False), figure_scene=None)
    assert warnings.filters == filters  # restored; a FitWarning would have failed the run
    rows = {m.key: m for m in results.scenes[0].models if m.method == "fuzzy"}
    assert all(isinstance(m.wild_consequents, int) for m in rows.values())
    scan = scene.load().scan
    with pytest.warns(FitWarning, match="elevation consequents lie far outside"):
        direct = build_map(scan, MapConfig.paper(k=7, p=0.5))  # outside the experiments: warns
    assert direct.wild_consequents > 0
    assert rows["15x8 p=0.5"].wild_consequents == direct.wild_consequents
    others = [m for m in results.scenes[0].models if m.method in ("anfis23", "qslim")]
    assert others and all(m.wild_consequents is None for m in others)


def test_scene_input__rejects_a_truth_of_another_scan() -> None:
    scan, _ = simulate_scan(SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=4.24)))
    _, other = simulate_scan(SimulationConfig(scene="none", scanner=ScannerConfig(dpsi_deg=2.0)))
    with pytest.raises(ScanFormatError, match="belongs to another scan"):
        SceneInput(name="x", scan=scan, truth=other, source="x", paper_scene=None)
    with pytest.raises(ValueError, match="paper_scene must be in"):
        SceneInput(name="x", scan=scan, truth=None, source="x", paper_scene="moon")
    with pytest.raises(TypeError, match="scan must be a RangeScan or PointCloud, got NoneType"):
        SceneInput(name="x", scan=None, truth=None, source="x", paper_scene=None)  # type: ignore[arg-type]
    cloud = PointCloud(scan.points())
    with pytest.raises(ScanFormatError, match="a ground truth needs a range-image scan"):
        SceneInput(name="x", scan=cloud, truth=other, source="x", paper_scene=None)
