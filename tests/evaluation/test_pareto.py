"""RMSE against parameters of the automatic rule structures (issue 10)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace

import pytest

from fuzzyterrain.evaluation.config import ExperimentConfig
from fuzzyterrain.evaluation.pareto import pareto_markdown, pareto_scene, write_pareto
from fuzzyterrain.evaluation.results import ModelResult, SceneResult
from fuzzyterrain.evaluation.scenes import SceneInput
from fuzzyterrain.scan import RangeScan


def _result(rmse_15x8: float, rmse_7x4: float, seed: int | None = None) -> SceneResult:
    rows = (
        ModelResult(
            scene="s",
            method="fuzzy",
            key="15x8 p=0.5",
            rule_grid="15x8",
            parameters=143,
            rmse_m=rmse_15x8,
        ),
        ModelResult(
            scene="s",
            method="fuzzy",
            key="7x4 p=0.5",
            rule_grid="7x4",
            parameters=39,
            rmse_m=rmse_7x4,
        ),
        ModelResult(scene="s", method="qslim", key="qslim 100", status="pymeshlab missing"),
    )
    return SceneResult(
        name="s",
        seed=seed,
        source="test",
        paper_scene=None,
        n_returns=1,
        raw_points_in_universe=1,
        nearest_obstacle_m=None,
        has_truth=False,
        truth_nodes=0,
        obstacle_share=None,
        models=rows,
    )


def test_pareto_scene__budgets_dominance_and_missing_models(
    make_ground_scan: Callable[..., RangeScan], tmp_path: Path
) -> None:
    """Each budget's structure stays within it; the paper's structures count as dominated only
    when an automatic one has at most their parameters and a lower RMSE; missing baselines are
    listed with their reason. Catches: a dominance test that ignores the parameter count, or
    a front that silently drops a baseline."""
    scan = make_ground_scan(dpsi_deg=1.0, noise_m=0.01)
    inp = SceneInput(name="s", scan=scan, truth=None, source="test", paper_scene=None)
    config = ExperimentConfig()
    good = pareto_scene(inp, config, _result(1.0, 1.0), budgets=(20, 39))
    assert good.auto and good.auto[0].model == "auto ≤ 20"  # 39 gives the same structure here
    for p in good.auto:
        assert p.parameters is not None and p.parameters <= int(p.model.split("≤ ")[1])
    assert good.dominated == {"15x8 p=0.5": True, "7x4 p=0.5": True}
    bad = pareto_scene(inp, config, _result(1e-6, 1e-6), budgets=(20, 39))
    assert bad.dominated == {"15x8 p=0.5": False, "7x4 p=0.5": False}
    text = pareto_markdown((good,))
    assert "| qslim 100 | – | – | pymeshlab missing |" in text
    assert "| 15x8 [23] | – | – | not in the results |" in text
    written = write_pareto(tmp_path, (good,))
    assert written[:2] == ["pareto.md", "pareto.json"]
    data = json.loads((tmp_path / "pareto.json").read_text())
    assert data["scenes"][0]["scene"] == "s"


def test_pareto_scene__refuses_wrong_inputs() -> None:
    """Catches: a comparison built from the wrong kind of result."""
    with pytest.raises(TypeError, match="SceneInput and a SceneResult"):
        pareto_scene("scan", ExperimentConfig(), _result(1.0, 1.0))  # type: ignore[arg-type]


def test_pareto_report__pairs_each_scene_with_its_own_seed(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """With several seeds, the comparison runs on the first seed only, against that seed's
    rows. Catches: results keyed by scene name alone (the last seed's 15 x 8 RMSE compared with
    the first seed's terrain) or one comparison per seed written over each other."""
    from fuzzyterrain.evaluation import pareto
    from fuzzyterrain.evaluation.results import ExperimentResults
    from fuzzyterrain.evaluation.scenes import SimulatedScene

    seen: list[tuple[int, float | None]] = []

    def fake_scene(inp: object, config: object, result: SceneResult) -> SceneResult:
        key = result.model("15x8 p=0.5")
        assert key is not None and result.seed is not None
        seen.append((result.seed, key.rmse_m))
        return result

    monkeypatch.setattr(pareto, "pareto_scene", fake_scene)
    monkeypatch.setattr(pareto, "write_pareto", lambda out, scenes: ["pareto.md"])
    monkeypatch.setattr(SimulatedScene, "load", lambda self: SimpleNamespace(name="s"))
    results = ExperimentResults(
        config=ExperimentConfig(),
        scenes=(_result(1.0, 2.0, seed=3), _result(5.0, 6.0, seed=4)),
        figure=None,
        run_time_s=0.0,
    )
    inputs = [SimulatedScene(scene="none", seed=3), SimulatedScene(scene="none", seed=4)]
    assert pareto.pareto_report(tmp_path, inputs, ExperimentConfig(), results) == ["pareto.md"]
    assert seen == [(3, 1.0)]
