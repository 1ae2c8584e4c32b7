"""Rows of the baselines beside the proposed model: [23] trained to convergence, 27 × 14 matched."""

from __future__ import annotations

import numpy as np
import pytest

from fuzzyterrain.evaluation.config import MATCHED_P, MATCHED_STRUCTURE, ExperimentConfig
from fuzzyterrain.evaluation.results import ExperimentResults
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.step_rule import has_converged
from fuzzyterrain.fuzzy.sugeno import SugenoSurface
from fuzzyterrain.fuzzy.training import fit_elevation


def test_anfis_row__records_the_learning_curve_of_a_converged_fit(
    coarse_results: ExperimentResults,
) -> None:
    """Catches a [23] row without its learning curves, one trained for a fixed 10 epochs, one
    that stops or keeps its epoch by the training RMSE instead of the held-out RMSE, or whose
    curves are not those of the fit (the kept epoch's validation RMSE is quoted in the note)."""
    cfg = ExperimentConfig()
    for s in coarse_results.scenes:
        row = s.model("15x8 [23]")
        assert row is not None
        train, step = np.array(row.learning_curve_rmse_m), np.array(row.learning_curve_step)
        val = np.array(row.learning_curve_validation_rmse_m)
        assert train.size == step.size == val.size and 10 < val.size < cfg.anfis_epochs
        assert has_converged(val, tol=cfg.anfis_tol, window=cfg.anfis_window)
        assert not has_converged(val[:-1], tol=cfg.anfis_tol, window=cfg.anfis_window)
        assert step[0] == cfg.anfis_initial_step
        assert "trained to convergence" in row.note and f"RMSE {val.min():.5f} m" in row.note


def test_matched_row__has_419_parameters_and_sits_in_table2(
    coarse_results: ExperimentResults,
) -> None:
    """Catches a matched row with another structure or parameter count than the one stated."""
    for s in coarse_results.scenes:
        row = s.model("27x14 p=0.5")
        assert row is not None and row.method == "matched" and row.ok
        assert (row.rules, row.parameters, row.p) == (378, 419, MATCHED_P)
        anfis = s.model("15x8 [23]")
        assert anfis is not None and anfis.parameters == 406


def test_matched_structure__recovers_a_27x14_model_sampled_from_itself() -> None:
    """Catches a matched structure that is not 27 × 14 with 419 parameters, or whose least
    squares cannot identify all 378 consequents from points of a model of that structure."""
    k, label = MATCHED_STRUCTURE
    part = UnevenPartition.geometric(k=k)
    assert (label, part.shape, part.n_parameters) == ("27x14", (27, 14), 27 * 14 + 27 + 14)
    rng = np.random.default_rng(7)
    truth = SugenoSurface(part, rng.normal(0.0, 0.3, part.shape))
    x, y = rng.uniform(-10.0, 10.0, 60_000), rng.uniform(0.0, 10.0, 60_000)
    pts = np.column_stack([x, y, truth(x, y)])
    fit = fit_elevation(pts, part, ridge=0.0)
    np.testing.assert_allclose(fit.consequents, truth.consequents, atol=1e-9)


@pytest.mark.parametrize("name", ["anfis_tol", "anfis_initial_step"])
def test_experiment_config__rejects_a_zero_convergence_setting(name: str) -> None:
    with pytest.raises(ValueError, match=f"{name} must be a finite number"):
        ExperimentConfig(**{name: 0.0})  # type: ignore[arg-type]
