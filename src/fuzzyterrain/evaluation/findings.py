"""The paper's findings as rules computed from the numbers, applied to its tables and to ours.

Each rule (:mod:`~fuzzyterrain.evaluation.finding_rules`) is applied to the paper's own Tables 1
and 2 (which it should confirm: a check that the rule says what the paper says) and to our
results. A finding *agrees* when the rule holds on our numbers, *disagrees* when it does not, and
is *not testable* when the numbers it needs are missing (no QSlim, no ground truth, no scene with
a close obstacle …).

With several seeds each rule is applied to the scenes of each seed: a finding agrees when it
holds on every seed, and its outcome says how many seeds agree, with the mean ± sd over the
seeds of the numbers that decide it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from fuzzyterrain.evaluation.finding_rules import (
    Check,
    FindingRules,
    SceneNumbers,
    check_a,
    check_b,
    check_c,
    check_d,
    check_e,
)
from fuzzyterrain.evaluation.paper import PAPER_OBSTACLE_DISTANCE_M, PAPER_TABLE1, PAPER_TABLE2
from fuzzyterrain.evaluation.results import ExperimentResults, SceneResult, spread

__all__ = [
    "Check",
    "Finding",
    "FindingRules",
    "SceneNumbers",
    "check_a",
    "check_b",
    "check_c",
    "check_d",
    "check_e",
    "evaluate_findings",
    "numbers_from_paper",
    "numbers_from_results",
    "over_seeds",
]


@dataclass(frozen=True, slots=True, kw_only=True)
class Finding:
    """One finding of the paper, checked on its numbers and on ours (over all seeds, and on
    each seed of ``seeds`` in ``per_seed``)."""

    key: str
    claim: str
    rule: str
    paper: Check
    ours: Check
    seeds: tuple[int | None, ...] = ()
    per_seed: tuple[Check, ...] = ()

    @property
    def verdict(self) -> str:
        """``"agrees"``, ``"disagrees"`` or ``"not testable"`` (from our numbers)."""
        return {True: "agrees", False: "disagrees", None: "not testable"}[self.ours.holds]

    @property
    def seeds_agree(self) -> tuple[int, int]:
        """``(seeds on which the rule holds, seeds on which it is testable)``."""
        testable = [c.holds for c in self.per_seed if c.holds is not None]
        return sum(testable), len(testable)


def numbers_from_paper() -> tuple[SceneNumbers, ...]:
    """The paper's Tables 1 and 2 as :class:`SceneNumbers`."""
    out = []
    for scene, dist in PAPER_OBSTACLE_DISTANCE_M.items():
        rmse: dict[str, float] = {}
        params: dict[str, int] = {}
        for r in PAPER_TABLE1:
            if r.scene == scene:
                rmse[f"{r.rule_grid} p={'all' if r.p is None else f'{r.p:g}'}"] = r.rmse_m
        for t in PAPER_TABLE2:
            if t.scene == scene:
                rmse[t.key] = t.rmse_m
                params[t.key] = t.parameters
        out.append(SceneNumbers(scene=scene, rmse_m=rmse, parameters=params, obstacle_m=dist))
    return tuple(out)


def numbers_from_results(scenes: Sequence[SceneResult]) -> tuple[SceneNumbers, ...]:
    """Our scenes (of one seed) as :class:`SceneNumbers` (models that failed or were skipped are
    left out)."""
    out = []
    for s in scenes:
        ok = [m for m in s.models if m.ok and m.rmse_m is not None]
        q = s.model("qslim 1000")
        share = s.obstacle_share
        out.append(
            SceneNumbers(
                scene=s.name,
                rmse_m={m.key: m.rmse_m for m in ok if m.rmse_m is not None},
                parameters={m.key: m.parameters for m in ok if m.parameters is not None},
                qslim_reference_rmse_m=None if q is None else q.reference_rmse_m,
                qslim_z_scale=None if q is None else q.quadric_z_scale,
                obstacle_m=s.nearest_obstacle_m,
                obstacle_share=None
                if share is None
                else {k: share.share(k) for k in ("raw", "spherical", "grid_max")},
            )
        )
    return tuple(out)


_FINDINGS: tuple[tuple[str, str, Callable[[Sequence[SceneNumbers], FindingRules], Check]], ...] = (
    ("a", "15 × 8 rules beat 7 × 4 rules", check_a),
    ("b", "p barely changes the RMSE, except that 15 × 8 over-fits at p = 0.1", check_b),
    ("c", "the proposed 15 × 8 beats [23] 15 × 8", check_c),
    ("d", "with close obstacles the fuzzy map beats QSlim-1000 at ~30× fewer parameters", check_d),
    ("e", "spherical sub-sampling keeps the obstacle's share of points", check_e),
)


def _rule_text(key: str, rules: FindingRules) -> str:
    return {
        "a": "RMSE(15×8) < RMSE(7×4) in every scene for p ∈ {all, 1, 0.75, 0.5}",
        "b": f"relative RMSE spread over p ∈ {{all, 1, 0.75, 0.5}} ≤ {rules.stable_spread:.0%} "
        f"per structure; 7×4 p=0.1 ≤ {rules.coarse_p01_ratio:g}× p=0.5; 15×8 p=0.1 ≥ "
        f"{rules.overfit_ratio:g}× p=0.5 and > 7×4 p=0.1",
        "c": "RMSE(15×8, p=0.5) < RMSE([23] 15×8) in every scene, and where the zero-order "
        "27×14 (p=0.5, [23]'s parameter count) is run, RMSE(27×14) < RMSE([23]) too: zero order "
        "beats first order at a matched parameter count, not only at fewer parameters",
        "d": f"in every scene with an obstacle closer than {rules.close_obstacle_m:g} m: "
        f"RMSE(15×8, p=0.5) < RMSE(QSlim-1000) over the same raw points and QSlim has ≥ "
        f"{rules.min_parameter_ratio:g}× the parameters",
        "e": f"in every scene with obstacle points: share(spherical p=0.5) ≥ "
        f"{rules.min_share_kept:g}× share(raw) and > share(grid-max)",
    }[key]


def evaluate_findings(
    results: ExperimentResults, rules: FindingRules | None = None
) -> tuple[Finding, ...]:
    """Check findings (a)–(e) on the paper's numbers and on ``results``."""
    rules = FindingRules() if rules is None else rules
    paper = numbers_from_paper()
    seeds = results.seeds
    ours = [numbers_from_results(results.by_seed(seed)) for seed in seeds]
    out = []
    for key, claim, check in _FINDINGS:
        paper_check = (
            Check(holds=None, detail="the paper states it without numbers (section 2.1)")
            if key == "e"
            else check(paper, rules)
        )
        per_seed = tuple(check(n, rules) for n in ours)
        out.append(
            Finding(
                key=key,
                claim=claim,
                rule=_rule_text(key, rules),
                paper=paper_check,
                ours=over_seeds(per_seed, seeds),
                seeds=seeds,
                per_seed=per_seed,
            )
        )
    return tuple(out)


def over_seeds(per_seed: Sequence[Check], seeds: Sequence[int | None]) -> Check:
    """One :class:`Check` of the per-seed checks: it holds when it holds on every testable seed;
    the detail counts the seeds that agree and gives the mean ± sd of each deciding number (a
    single seed's check is returned as it is)."""
    if len(per_seed) == 1:
        return per_seed[0]
    testable = [(seed, c) for seed, c in zip(seeds, per_seed, strict=True) if c.holds is not None]
    if not testable:
        return Check(holds=None, detail=per_seed[0].detail)
    fails = [str(seed) for seed, c in testable if not c.holds]
    names = dict.fromkeys(k for _, c in testable for k in c.numbers)
    stats, means = [], {}
    for name in names:
        st = spread([c.numbers.get(name) for _, c in testable])
        if st.mean is None:
            continue
        means[name] = st.mean
        sd = "" if st.sd is None else f" ± {st.sd:.2g}"
        stats.append(f"{name} {st.mean:.4g}{sd}")
    head = f"{len(testable) - len(fails)} of {len(testable)} seeds agree"
    return Check(
        holds=not fails,
        detail=head
        + (f" (not seed {', '.join(fails)})" if fails else "")
        + "; mean ± sd over the seeds: "
        + ", ".join(stats),
        numbers=means,
    )
