"""The rules of the paper's findings (a)–(e), computed from the numbers of one set of scenes.

(a) 15 × 8 beats 7 × 4: lower RMSE in every scene at every ``p`` but 0.1.
(b) ``p`` barely changes RMSE, except that 15 × 8 over-fits at p = 0.1: over p ∈ {all, 1, 0.75,
    0.5} the RMSE of each structure spreads by at most ``stable_spread`` (relative); 7 × 4 at
    p = 0.1 stays within ``coarse_p01_ratio`` × its p = 0.5 RMSE; 15 × 8 at p = 0.1 is at least
    ``overfit_ratio`` × its p = 0.5 RMSE and worse than 7 × 4 at p = 0.1.
(c) The proposed 15 × 8 (p = 0.5) beats [23] 15 × 8 in every scene; where the zero-order 27 × 14
    (p = 0.5) with [23]'s parameter count is run, it beats [23] too, so the finding is about model
    order, not about the parameter count.
(d) With an obstacle closer than ``close_obstacle_m``, the proposed 15 × 8 (p = 0.5) beats
    QSlim-1000 (over the same raw points, those inside the mesh) with at least
    ``min_parameter_ratio`` × fewer parameters.
(e) Spherical sub-sampling (p = 0.5) keeps the obstacle's share of points: at least
    ``min_share_kept`` × the raw share, and more than grid-max keeps.

Each check also returns the numbers that decide it (:attr:`Check.numbers`), which
:mod:`~fuzzyterrain.evaluation.findings` averages over seeds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

__all__ = [
    "Check",
    "FindingRules",
    "SceneNumbers",
    "check_a",
    "check_b",
    "check_c",
    "check_d",
    "check_e",
]

_STABLE_P = ("all", "1", "0.75", "0.5")


@dataclass(frozen=True, slots=True, kw_only=True)
class FindingRules:
    """Tolerances of the rules (see the module docstring)."""

    stable_spread: float = 0.05
    coarse_p01_ratio: float = 1.25
    overfit_ratio: float = 1.25
    close_obstacle_m: float = 5.0
    min_parameter_ratio: float = 20.0
    min_share_kept: float = 0.5


@dataclass(frozen=True, slots=True, kw_only=True)
class SceneNumbers:
    """What the rules read of one scene.

    Attributes
    ----------
    scene : str
    rmse_m : mapping of str to float
        By model key: ``"15x8 p=0.5"``, ``"7x4 p=all"``, ``"15x8 [23]"``, ``"qslim 1000"``…
    parameters : mapping of str to int
    qslim_reference_rmse_m : float or None
        RMSE of 15 × 8, p = 0.5 over QSlim-1000's points (``None``: use ``rmse_m``).
    qslim_z_scale : float or None
        Quadric z scale of QSlim-1000 (``None``: unknown, as for the paper's numbers).
    obstacle_m : float or None
        Distance to the nearest obstacle (``None``: no obstacle).
    obstacle_share : mapping of str to float or None
        ``"raw"``, ``"spherical"``, ``"grid_max"`` shares (``None``: unknown).
    """

    scene: str
    rmse_m: Mapping[str, float]
    parameters: Mapping[str, int]
    qslim_reference_rmse_m: float | None = None
    qslim_z_scale: float | None = None
    obstacle_m: float | None = None
    obstacle_share: Mapping[str, float] | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class Check:
    """Outcome of one rule on one set of numbers: ``holds`` is ``None`` when not testable;
    ``numbers`` are the values that decide it, by name."""

    holds: bool | None
    detail: str
    numbers: dict[str, float] = field(default_factory=dict)


def _has(s: SceneNumbers, *keys: str) -> bool:
    return all(k in s.rmse_m for k in keys)


_Part = tuple[bool, str, dict[str, float]]


def _combine(parts: list[_Part], missing: str) -> Check:
    if not parts:
        return Check(holds=None, detail=missing)
    return Check(
        holds=all(ok for ok, _, _ in parts),
        detail="; ".join(text for _, text, _ in parts),
        numbers={k: v for _, _, n in parts for k, v in n.items()},
    )


def check_a(numbers: Sequence[SceneNumbers], rules: FindingRules) -> Check:
    """(a) 15 × 8 has a lower RMSE than 7 × 4 at every p but 0.1."""
    parts: list[_Part] = []
    for s in numbers:
        ps = [p for p in _STABLE_P if _has(s, f"15x8 p={p}", f"7x4 p={p}")]
        if not ps:
            continue
        worse = [p for p in ps if s.rmse_m[f"15x8 p={p}"] >= s.rmse_m[f"7x4 p={p}"]]
        ref = "0.5" if "0.5" in ps else ps[0]
        text = (
            f"{s.scene}: 15×8 lower at {len(ps) - len(worse)}/{len(ps)} p (p={ref}: "
            f"{s.rmse_m[f'15x8 p={ref}']:.4f} vs {s.rmse_m[f'7x4 p={ref}']:.4f} m)"
        )
        values = {f"{s.scene} {g} p={ref}": s.rmse_m[f"{g} p={ref}"] for g in ("15x8", "7x4")}
        parts.append(
            (not worse, text + (f", not at p={', '.join(worse)}" if worse else ""), values)
        )
    return _combine(parts, "no scene with both structures")


def _spread(values: list[float]) -> float:
    return (max(values) - min(values)) / min(values)


def check_b(numbers: Sequence[SceneNumbers], rules: FindingRules) -> Check:
    """(b) RMSE stable in p, except the 15 × 8 over-fit at p = 0.1."""
    parts: list[_Part] = []
    for s in numbers:
        keys = [f"{g} p={p}" for g in ("15x8", "7x4") for p in (*_STABLE_P, "0.1")]
        if not _has(s, *keys):
            continue
        r = s.rmse_m
        sp15 = _spread([r[f"15x8 p={p}"] for p in _STABLE_P])
        sp7 = _spread([r[f"7x4 p={p}"] for p in _STABLE_P])
        coarse = r["7x4 p=0.1"] / r["7x4 p=0.5"]
        over = r["15x8 p=0.1"] / r["15x8 p=0.5"]
        ok = (
            max(sp15, sp7) <= rules.stable_spread
            and coarse <= rules.coarse_p01_ratio
            and over >= rules.overfit_ratio
            and r["15x8 p=0.1"] > r["7x4 p=0.1"]
        )
        parts.append(
            (
                ok,
                f"{s.scene}: spread over p≥0.5 {sp15:.1%} (15×8), {sp7:.1%} (7×4); 7×4 p=0.1 "
                f"{coarse:.2f}× p=0.5; 15×8 p=0.1 {over:.2f}× p=0.5 "
                f"({r['15x8 p=0.1']:.4f} vs 7×4 {r['7x4 p=0.1']:.4f} m)",
                {
                    f"{s.scene} spread 15×8": sp15,
                    f"{s.scene} spread 7×4": sp7,
                    f"{s.scene} 7×4 p=0.1/p=0.5": coarse,
                    f"{s.scene} 15×8 p=0.1/p=0.5": over,
                },
            )
        )
    return _combine(parts, "no scene with all of Table 1")


def check_c(numbers: Sequence[SceneNumbers], rules: FindingRules) -> Check:
    """(c) Proposed 15 × 8 p = 0.5 beats [23] 15 × 8, and so does 27 × 14 at [23]'s count."""
    parts: list[_Part] = []
    for s in (s for s in numbers if _has(s, "15x8 p=0.5", "15x8 [23]")):
        r, ref = s.rmse_m, s.rmse_m["15x8 [23]"]
        keys = ["15x8 p=0.5", "15x8 [23]"]
        ok, text = r["15x8 p=0.5"] < ref, f"{s.scene}: {r['15x8 p=0.5']:.4f}"
        if _has(s, "27x14 p=0.5"):
            ok = ok and r["27x14 p=0.5"] < ref
            n = s.parameters
            text += (
                f", 27×14 {r['27x14 p=0.5']:.4f} ({n['27x14 p=0.5']} parameters) vs [23] {ref:.4f}"
                f" m ({n['15x8 [23]']} parameters)"
            )
            keys.append("27x14 p=0.5")
        else:
            text += f" vs [23] {ref:.4f} m"
        parts.append((ok, text, {f"{s.scene} {k}": r[k] for k in keys}))
    return _combine(parts, "no scene with both models")


def check_d(numbers: Sequence[SceneNumbers], rules: FindingRules) -> Check:
    """(d) With close obstacles, 15 × 8 p = 0.5 beats QSlim-1000 at far fewer parameters."""
    parts: list[_Part] = []
    for s in numbers:
        close = s.obstacle_m is not None and s.obstacle_m < rules.close_obstacle_m
        if not close or not _has(s, "15x8 p=0.5", "qslim 1000"):
            continue
        ours = (
            s.rmse_m["15x8 p=0.5"] if s.qslim_reference_rmse_m is None else s.qslim_reference_rmse_m
        )
        ratio = s.parameters["qslim 1000"] / s.parameters["15x8 p=0.5"]
        scale = "" if s.qslim_z_scale is None else f" (quadric z scale {s.qslim_z_scale:g})"
        parts.append(
            (
                ours < s.rmse_m["qslim 1000"] and ratio >= rules.min_parameter_ratio,
                f"{s.scene} (obstacle at {s.obstacle_m:.2f} m): {ours:.4f} vs QSlim-1000"
                f"{scale} {s.rmse_m['qslim 1000']:.4f} m, {ratio:.1f}× fewer parameters "
                f"({s.parameters['15x8 p=0.5']} vs {s.parameters['qslim 1000']})",
                {
                    f"{s.scene} 15x8 p=0.5": ours,
                    f"{s.scene} qslim 1000": s.rmse_m["qslim 1000"],
                    f"{s.scene} parameter ratio": ratio,
                },
            )
        )
    return _combine(
        parts, f"no scene with an obstacle closer than {rules.close_obstacle_m:g} m and QSlim"
    )


def check_e(numbers: Sequence[SceneNumbers], rules: FindingRules) -> Check:
    """(e) Spherical sub-sampling keeps the obstacle's share of points (grid-max does not)."""
    parts: list[_Part] = []
    for s in numbers:
        sh = s.obstacle_share
        if sh is None or not sh["raw"] > 0:
            continue
        kept = sh["spherical"] / sh["raw"]
        parts.append(
            (
                kept >= rules.min_share_kept and sh["spherical"] > sh["grid_max"],
                f"{s.scene}: raw {sh['raw']:.2%}, spherical {sh['spherical']:.2%} "
                f"({kept:.2f}× raw), grid-max {sh['grid_max']:.2%} "
                f"({sh['grid_max'] / sh['raw']:.2f}× raw)",
                {f"{s.scene} share {k}": sh[k] for k in ("raw", "spherical", "grid_max")},
            )
        )
    return _combine(parts, "no scene with a ground truth and obstacle points")
