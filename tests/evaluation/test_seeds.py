"""Several seeds: aggregation, per-seed findings, the ground-points RMSE and the default's checks."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import pytest

from fuzzyterrain.errors import FitWarning
from fuzzyterrain.evaluation.experiments import ExperimentConfig, run_experiments
from fuzzyterrain.evaluation.extra_checks import (
    CALIBRATION_MARGIN_M,
    DEFAULT_KEY,
    extra_lines,
    mixed_rankings,
    smoothing_ratios,
)
from fuzzyterrain.evaluation.findings import evaluate_findings
from fuzzyterrain.evaluation.report import findings_markdown, tables_markdown
from fuzzyterrain.evaluation.results import (
    ExperimentResults,
    ModelResult,
    SceneResult,
    spread,
)
from fuzzyterrain.evaluation.scenes import SimulatedScene
from fuzzyterrain.evaluation.tables import parse_csv, table1_rows, table_csv
from fuzzyterrain.mapping.config import MapConfig
from fuzzyterrain.mapping.pipeline import build_map


def _model(key: str, method: str = "fuzzy", **fields: Any) -> ModelResult:
    grid, _, p = key.partition(" p=")
    return ModelResult(
        scene="s",
        method=method,
        key=key,
        rule_grid=grid if method == "fuzzy" else None,
        p=float(p.split()[0]) if method == "fuzzy" and p != "all" else None,
        **fields,
    )


def _scene(seed: int | None, *models: ModelResult, name: str = "s") -> SceneResult:
    return SceneResult(
        name=name,
        source="<test>",
        seed=seed,
        paper_scene=None,
        n_returns=100,
        raw_points_in_universe=100,
        nearest_obstacle_m=None,
        has_truth=False,
        truth_nodes=0,
        obstacle_share=None,
        models=models,
    )


def _results(*scenes: SceneResult) -> ExperimentResults:
    return ExperimentResults(config=ExperimentConfig(), scenes=scenes, figure=None, run_time_s=0.0)


def test_spread__hand_computed_mean_and_sample_sd() -> None:
    """mean(0.1, 0.2, 0.4) = 0.7/3, sample sd sqrt(0.07/3) by hand; None and NaN are skipped.

    Catches the population sd (ddof=0, 0.1247), and missing values counted as zeros."""
    st = spread([0.1, None, 0.2, float("nan"), 0.4])
    assert st.n == 3 and st.mean == pytest.approx(0.7 / 3, rel=1e-14)
    assert st.sd == pytest.approx(math.sqrt(0.07 / 3), rel=1e-14)
    assert spread([0.5]) == type(st)(mean=0.5, sd=None, n=1)
    assert spread([None]) == type(st)(mean=None, sd=None, n=0)


def test_table1_rows__mean_and_sd_over_seeds() -> None:
    """One cell over three seeds: RMSE 0.1, 0.2, 0.4 → 0.2333 ± 0.1528; true-ground RMSE known on
    two seeds only (0.03, 0.05 → 0.04 ± 0.0141); training points 10, 11, 13 → 11.

    Catches a row taken from the first seed only, the population sd, a missing value counted as
    zero, and a CSV that drops the sd columns."""
    rows = [
        _model("15x8 p=0.5", rmse_m=0.1, truth_rmse_m=0.03, training_points=10, time_s=1.0),
        _model("15x8 p=0.5", rmse_m=0.2, truth_rmse_m=None, training_points=11, time_s=2.0),
        _model("15x8 p=0.5", rmse_m=0.4, truth_rmse_m=0.05, training_points=13, time_s=3.0),
    ]
    results = _results(*(_scene(seed, m) for seed, m in enumerate(rows)))
    assert results.seeds == (0, 1, 2)
    (row,) = table1_rows(results)
    assert row["seeds"] == 3 and row["training_points"] == 11
    assert row["rmse_m"] == pytest.approx(0.7 / 3, rel=1e-14)
    assert row["rmse_m_sd"] == pytest.approx(math.sqrt(0.07 / 3), rel=1e-14)
    assert row["truth_rmse_m"] == pytest.approx(0.04, rel=1e-14)
    assert row["truth_rmse_m_sd"] == pytest.approx(math.sqrt(2e-4), rel=1e-12)
    assert row["time_s"] == 2.0 and row["time_s_sd"] == 1.0
    assert parse_csv(table_csv([row])) == [row]
    t1, _ = tables_markdown(results)
    assert "| 0.2333 ± 0.1528 | – | – | 0.0400 ± 0.0141 | – | 2.000 ± 1.000 |" in t1
    assert "3 seeds (0, 1, 2)" in t1


def test_table1_rows__one_seed_has_no_sd() -> None:
    """With one seed the row is that seed's model, the sd columns empty and the Markdown plain
    (the ``--seeds 1`` output). Catches an sd of 0 printed as ``± 0.0000``."""
    results = _results(_scene(0, _model("15x8 p=0.5", rmse_m=0.1, time_s=1.0)))
    (row,) = table1_rows(results)
    assert row["rmse_m"] == 0.1 and row["rmse_m_sd"] is None and row["seeds"] == 1
    t1, _ = tables_markdown(results)
    assert "| 0.1000 | – |" in t1 and "±" not in t1 and "Seed 0." in t1


def test_evaluate_findings__counts_the_seeds_that_agree() -> None:
    """(c) holds on seed 0 (0.1 < 0.2) and not on seed 1 (0.3 > 0.2): it disagrees, with "1 of 2
    seeds agree", seed 1 named, and the mean ± sd of the deciding RMSEs (0.2 ± 0.14 and 0.2 ± 0).

    Catches a verdict taken from the first seed, a count over scenes instead of seeds, and the
    mean of the two seeds' RMSEs deciding instead (0.2 = 0.2, which would not hold either way)."""
    results = _results(
        _scene(0, _model("15x8 p=0.5", rmse_m=0.1), _model("15x8 [23]", "anfis23", rmse_m=0.2)),
        _scene(1, _model("15x8 p=0.5", rmse_m=0.3), _model("15x8 [23]", "anfis23", rmse_m=0.2)),
    )
    f = {f.key: f for f in evaluate_findings(results)}
    c = f["c"]
    assert [x.holds for x in c.per_seed] == [True, False] and c.seeds == (0, 1)
    assert c.seeds_agree == (1, 2) and c.verdict == "disagrees"
    assert c.ours.detail.startswith("1 of 2 seeds agree (not seed 1); mean ± sd over the seeds: ")
    assert "s 15x8 p=0.5 0.2 ± 0.14, s 15x8 [23] 0.2 ± 0" in c.ours.detail
    assert c.ours.numbers == pytest.approx({"s 15x8 p=0.5": 0.2, "s 15x8 [23]": 0.2})
    assert f["e"].seeds_agree == (0, 0) and f["e"].verdict == "not testable"
    text = findings_markdown(tuple(f.values()))
    assert "— **disagrees (1 of 2 seeds agree)**" in text
    assert "  - seed 1: does not hold — s: 0.3000 vs [23] 0.2000 m." in text


def test_evaluate_findings__one_seed_is_reported_as_before() -> None:
    """One seed: ``ours`` is that seed's check, without a seed count. Catches "1 of 1 seeds" in the
    ``--seeds 1`` output."""
    results = _results(
        _scene(0, _model("15x8 p=0.5", rmse_m=0.1), _model("15x8 [23]", "anfis23", rmse_m=0.2))
    )
    c = evaluate_findings(results)[2]
    assert c.ours == c.per_seed[0] and c.ours.detail == "s: 0.1000 vs [23] 0.2000 m"
    assert "seeds agree" not in findings_markdown((c,))


def test_mixed_rankings__states_a_win_on_one_rmse_and_a_loss_on_another() -> None:
    """[23] beats the reference on the true ground but loses on the raw and ground points; QSlim
    (72 points outside its mesh) loses on raw against the reference *over its points* (0.09 vs
    0.08) although it is below the reference's RMSE over all points (0.1); the default wins on
    everything and is not listed.

    Catches QSlim compared with the reference over all raw points, and a list of every model."""
    ref = _model("15x8 p=0.5", rmse_m=0.1, ground_rmse_m=0.05, truth_rmse_m=0.04)
    anfis = _model("15x8 [23]", "anfis23", rmse_m=0.12, ground_rmse_m=0.06, truth_rmse_m=0.03)
    qslim = _model(
        "qslim 1000",
        "qslim",
        rmse_m=0.09,
        reference_rmse_m=0.08,
        outside_points=72,
        ground_rmse_m=0.01,
        truth_rmse_m=0.02,
    )
    default = _model(DEFAULT_KEY, "default", rmse_m=0.09, ground_rmse_m=0.04, truth_rmse_m=0.03)
    lines = mixed_rankings(_results(_scene(0, ref, anfis, qslim, default)))
    assert lines == [
        "s: 15x8 [23] beats 15x8 p=0.5 on true ground 0.0300 vs 0.0400 m but loses on raw 0.1200 "
        "vs 0.1000, ground points 0.0600 vs 0.0500 m",
        "s: qslim 1000 beats 15x8 p=0.5 on true ground 0.0200 vs 0.0400 m but loses on raw 0.0900 "
        "vs 0.0800 m",
    ]


def test_extra_lines__a_scan_file_has_no_seed() -> None:
    """Was: "worst cell of seed None" for ``reproduce J.NPZ``."""
    scene = _scene(
        None,
        _model("7x4 p=1", rmse_m=0.19),
        _model("7x4 p=1 auto", "auto_smoothing", rmse_m=0.2),
    )
    smooth = extra_lines(_results(scene))[0]
    assert "(worst cell: 7x4 p=1); does not hold (≤ 1.01) on 0 of 1 seeds" in smooth


def test_extra_lines__smoothing_check_and_sigma_calibration() -> None:
    """Worst REML/unsmoothed ratio 0.2/0.19 = 1.0526 > 1.01 fails on both seeds (seed 1's worst is
    1.02); the σ shares (0.6, 0.9) and (0.5, 0.9) are in both targets on 1 of 2 seeds.

    Catches a check that reads only the first seed, the ratio inverted, and 1σ share compared
    with the 2σ target."""
    seeds = []
    for seed, (auto7, in1) in enumerate(((0.2, 0.6), (0.1938, 0.5))):
        seeds.append(
            _scene(
                seed,
                _model("15x8 p=0.5", rmse_m=0.1),
                _model("15x8 p=0.5 auto", "auto_smoothing", rmse_m=0.1005),
                _model("7x4 p=1", rmse_m=0.19),
                _model("7x4 p=1 auto", "auto_smoothing", rmse_m=auto7),
                _model(DEFAULT_KEY, "default", within_1sd=in1, within_2sd=0.9, calibration_nodes=7),
            )
        )
    assert smoothing_ratios(seeds[0]) == pytest.approx({"15x8 p=0.5": 1.005, "7x4 p=1": 0.2 / 0.19})
    smooth, sigma = extra_lines(_results(*seeds))
    assert smooth.startswith("s: REML smoothing vs none on the p ≥ 0.5 cells: worst raw RMSE ")
    assert (
        "ratio 1.0363 ± 0.0231 (worst cell of seed 0: 7x4 p=1); does not hold (≤ 1.01) on 0 of 2 seeds"
        in smooth
    )
    assert (
        "55.0% ± 7.1% of true-ground nodes within ±1σ (target 55%–80%), 90.0% ± 0.0% within ±2σ"
        in (sigma)
    )
    assert sigma.endswith("in both targets on 1 of 2 seeds (7 ± 0 nodes)")


@pytest.fixture(scope="module")
def front() -> tuple[Any, ExperimentResults]:
    """close-front at Δψ = 4.24° (the simulated scene and its experiments, no QSlim)."""
    scene = SimulatedScene(scene="close-front", dpsi_deg=4.24)
    return scene.load(), run_experiments([scene], ExperimentConfig(qslim=False))


def test_ground_rmse__brute_force_over_the_beams(front: tuple[Any, ExperimentResults]) -> None:
    """The ground-points RMSE of 15 × 8 p = 0.5 rebuilt beam by beam: each valid return's point
    from its range and angles, kept when inside the universe and its surface id is 0 (terrain).

    Catches obstacle points left in (it would equal the raw RMSE), beams matched to the wrong
    surface ids, and no-returns (id -1) counted as ground."""
    inp, results = front
    scan, truth = inp.scan, inp.truth
    xs, ys, zs, n_raw = [], [], [], 0
    for i, psi in enumerate(scan.psi_rad):
        for j, phi in enumerate(scan.phi_rad):
            r = float(scan.range_m[i, j])
            if math.isnan(r):
                continue
            x = r * math.sin(phi)
            y = r * math.cos(phi) * math.cos(psi)
            if not (-10 <= x <= 10 and 0 <= y <= 10):
                continue
            n_raw += 1
            if truth.surface_id[i, j] == 0:
                xs.append(x)
                ys.append(y)
                zs.append(r * math.cos(phi) * math.sin(psi))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        h = build_map(scan, MapConfig.paper(k=7, p=0.5)).map
    err = h.elevation(np.array(xs), np.array(ys)) - np.array(zs)
    s = results.scenes[0]
    m = s.model("15x8 p=0.5")
    assert m is not None and s.raw_points_in_universe == n_raw
    assert m.ground_points == len(xs) < n_raw
    assert m.ground_rmse_m == pytest.approx(float(np.sqrt(np.mean(err**2))), rel=1e-9)
    assert m.rmse_m is not None and m.ground_rmse_m < m.rmse_m  # the person is off the ground


def test_default_row__sigma_shares_by_the_documented_protocol(
    front: tuple[Any, ExperimentResults],
) -> None:
    """The default row is ``MapConfig()`` scored over the raw points inside its own universe (the
    rest counted outside), and its ±1σ/±2σ shares are over the 0.1 m nodes of its universe where
    it is trusted, the true ground finite and no obstacle within 0.3 m.

    Catches the points outside its universe scored as NaN or dropped silently, the paper map's
    like-for-like RMSE over other points than the default's, obstacles not
    excluded, unreliable nodes kept, and 2σ and 1σ swapped."""
    inp, results = front
    m = results.scenes[0].model(DEFAULT_KEY)
    assert m is not None and m.method == "default" and m.smoothing is not None
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):  # as the experiments: the REML search
        res = build_map(inp.scan, MapConfig())  # rounds differently with other thread counts
    pts = inp.scan.points()
    raw = pts[(np.abs(pts[:, 0]) <= 10) & (pts[:, 1] >= 0) & (pts[:, 1] <= 10)]
    z = res.map.elevation(raw[:, 0], raw[:, 1])
    inside = np.isfinite(z)  # its universe, chosen from the coarse scan, is smaller
    assert m.outside_points == np.count_nonzero(~inside) > 0 and m.rmse_points == inside.sum()
    err_raw = z[inside] - raw[inside, 2]
    assert m.rmse_m == pytest.approx(float(np.sqrt(np.mean(err_raw**2))), rel=1e-12)
    ref = results.scenes[0].model("15x8 p=0.5")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FitWarning)
        paper = build_map(inp.scan, MapConfig.paper(k=7, p=0.5)).map
    err_ref = paper.elevation(raw[inside, 0], raw[inside, 1]) - raw[inside, 2]
    assert ref is not None and ref.outside_points == 0  # the paper's map covers every point
    assert m.reference_rmse_m == pytest.approx(float(np.sqrt(np.mean(err_ref**2))), rel=1e-12)
    x0, x1, y0, y1 = res.map.partition.bounds_m
    X, Y = (
        a.ravel()
        for a in np.meshgrid(
            np.arange(x0 + 0.05, x1, 0.1), np.arange(y0 + 0.05, y1, 0.1), indexing="ij"
        )
    )
    truth = inp.truth
    g = truth.ground_z_m(X, Y)
    layers = res.map.sample(X, Y)
    keep = np.isfinite(g) & ~truth.obstacle_mask(X, Y, margin_m=CALIBRATION_MARGIN_M)
    keep &= res.map.trusted(layers["elevation_m"], layers["reliability"])
    err = np.abs(layers["elevation_m"] - g)[keep]
    sd = layers["elevation_std_m"][keep]
    assert m.calibration_nodes == err.size > 0
    assert m.within_1sd == pytest.approx(np.mean(err <= sd), abs=1e-12)
    assert m.within_2sd == pytest.approx(np.mean(err <= 2 * sd), abs=1e-12)
    assert m.within_1sd < m.within_2sd
