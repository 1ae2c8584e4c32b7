"""The paper's published results (its Tables 1 and 2), typed from the paper's text as data.

The paper labels its RMSE columns "(m²)", but the values are root mean squared elevation errors,
i.e. metres; they are stored here as ``rmse_m``. Times are MATLAB times on a 2.2 GHz Core i7 and
are not comparable with ours except in their ratios.

Scenes are keyed by the simulator's scene names: ``none``, ``far``, ``close-side``,
``close-front`` (the person at (-0.14, 7.26) m, (3.49, 1.83) m and (0.05, 2.94) m).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "PAPER_OBSTACLE_DISTANCE_M",
    "PAPER_P_VALUES",
    "PAPER_SCENES",
    "PAPER_TABLE1",
    "PAPER_TABLE2",
    "PaperTable1Row",
    "PaperTable2Row",
    "paper_table1_row",
    "paper_table2_row",
]

PAPER_SCENES: tuple[str, ...] = ("none", "far", "close-side", "close-front")
"""The paper's four scans, in the order of its Table 2."""

PAPER_OBSTACLE_DISTANCE_M: dict[str, float | None] = {
    "none": None,
    "far": 7.26,
    "close-side": 3.94,
    "close-front": 2.94,
}
"""Distance from the sensor to the person in each scene (section 3.1; ``None``: no obstacle)."""

PAPER_P_VALUES: tuple[float | None, ...] = (None, 1.0, 0.75, 0.5, 0.1)
"""Sub-sampling factors of Table 1 (``None``: no sub-sampling, the "-" rows)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class PaperTable1Row:
    """One line of the paper's Table 1 ("Effect of spherical sub-sampling on ANFIS performance").

    Attributes
    ----------
    scene : str
    p : float or None
        ``None`` for the rows without sub-sampling ("-").
    rule_grid : str
        ``"15x8"`` or ``"7x4"``.
    training_points : int
    rmse_m : float
    time_s : float
    """

    scene: str
    p: float | None
    rule_grid: str
    training_points: int
    rmse_m: float
    time_s: float


@dataclass(frozen=True, slots=True, kw_only=True)
class PaperTable2Row:
    """One line of the paper's Table 2 ("Comparison between ANFIS and QSlim-based approaches").

    Attributes
    ----------
    scene : str
    method : str
        ``"fuzzy"`` (the proposed model), ``"anfis23"`` (the earlier method [23]) or ``"qslim"``.
    key : str
        ``"15x8 p=0.5"``, ``"7x4 p=0.1"``, ``"15x8 [23]"``, ``"qslim 1000"`` or ``"qslim 100"``.
    rmse_m : float
    time_s : float
    parameters : int
    """

    scene: str
    method: str
    key: str
    rmse_m: float
    time_s: float
    parameters: int


# Table 1, per scene: (p, training points, (15x8 RMSE, time), (7x4 RMSE, time)).
_T1: dict[str, tuple[tuple[float | None, int, tuple[float, float], tuple[float, float]], ...]] = {
    "none": (
        (None, 186767, (0.0237, 176.00), (0.0413, 116.00)),
        (1.0, 115423, (0.0237, 83.63), (0.0420, 50.63)),
        (0.75, 65019, (0.0238, 43.33), (0.0421, 21.33)),
        (0.5, 28916, (0.0238, 22.07), (0.0421, 9.07)),
        (0.1, 1180, (0.2568, 11.90), (0.0451, 5.90)),
    ),
    "far": (
        (None, 185673, (0.0369, 174.00), (0.0558, 117.00)),
        (1.0, 114768, (0.0369, 80.84), (0.0563, 47.84)),
        (0.75, 64666, (0.0369, 41.32), (0.0564, 20.32)),
        (0.5, 28770, (0.0370, 21.12), (0.0564, 9.12)),
        (0.1, 1168, (0.4484, 10.96), (0.0642, 5.96)),
    ),
    "close-side": (
        (None, 187600, (0.0951, 177.00), (0.1283, 115.00)),
        (1.0, 115525, (0.0955, 80.87), (0.1295, 48.87)),
        (0.75, 65122, (0.0955, 40.33), (0.1295, 20.33)),
        (0.5, 28939, (0.0956, 21.07), (0.1295, 9.07)),
        (0.1, 1174, (0.1580, 10.89), (0.1305, 4.89)),
    ),
    "close-front": (
        (None, 189688, (0.0871, 174.00), (0.1259, 119.00)),
        (1.0, 117941, (0.0879, 87.65), (0.1262, 50.65)),
        (0.75, 66465, (0.0872, 44.26), (0.1262, 21.26)),
        (0.5, 29554, (0.0872, 23.05), (0.1262, 10.05)),
        (0.1, 1206, (0.1568, 11.19), (0.1495, 5.19)),
    ),
}

PAPER_TABLE1: tuple[PaperTable1Row, ...] = tuple(
    PaperTable1Row(scene=scene, p=p, rule_grid=grid, training_points=n, rmse_m=rmse, time_s=time_s)
    for scene, lines in _T1.items()
    for p, n, big, small in lines
    for grid, (rmse, time_s) in (("15x8", big), ("7x4", small))
)
"""The paper's Table 1: 4 scenes × 5 values of p × 2 rule structures = 40 rows."""

# Table 2, per scene: (key, method, RMSE, time, parameters).
_T2: dict[str, tuple[tuple[str, str, float, float, int], ...]] = {
    "none": (
        ("15x8 p=0.5", "fuzzy", 0.0238, 22.07, 143),
        ("7x4 p=0.1", "fuzzy", 0.0451, 5.90, 39),
        ("15x8 [23]", "anfis23", 0.0468, 31.01, 406),
        ("qslim 1000", "qslim", 0.0250, 29.17, 4590),
        ("qslim 100", "qslim", 0.0357, 29.17, 483),
    ),
    "far": (
        ("15x8 p=0.5", "fuzzy", 0.0370, 21.12, 143),
        ("7x4 p=0.1", "fuzzy", 0.0642, 5.96, 39),
        ("15x8 [23]", "anfis23", 0.0660, 31.20, 406),
        ("qslim 1000", "qslim", 0.0383, 32.21, 4572),
        ("qslim 100", "qslim", 0.0783, 32.03, 471),
    ),
    "close-side": (
        ("15x8 p=0.5", "fuzzy", 0.0956, 21.07, 143),
        ("7x4 p=0.1", "fuzzy", 0.1305, 4.89, 39),
        ("15x8 [23]", "anfis23", 0.1256, 32.14, 406),
        ("qslim 1000", "qslim", 0.1349, 29.14, 4578),
        ("qslim 100", "qslim", 0.1959, 29.14, 477),
    ),
    "close-front": (
        ("15x8 p=0.5", "fuzzy", 0.0872, 23.05, 143),
        ("7x4 p=0.1", "fuzzy", 0.1495, 5.19, 39),
        ("15x8 [23]", "anfis23", 0.1303, 33.07, 406),
        ("qslim 1000", "qslim", 0.1212, 33.18, 4569),
        ("qslim 100", "qslim", 0.2038, 33.16, 477),
    ),
}

PAPER_TABLE2: tuple[PaperTable2Row, ...] = tuple(
    PaperTable2Row(scene=scene, method=method, key=key, rmse_m=rmse, time_s=t, parameters=n)
    for scene, lines in _T2.items()
    for key, method, rmse, t, n in lines
)
"""The paper's Table 2: 4 scenes × 5 models = 20 rows."""


def paper_table1_row(scene: str, p: float | None, rule_grid: str) -> PaperTable1Row | None:
    """The Table 1 row of a scene, ``p`` and rule structure, or ``None`` if the paper has none."""
    for row in PAPER_TABLE1:
        if row.scene == scene and row.p == p and row.rule_grid == rule_grid:
            return row
    return None


def paper_table2_row(scene: str, key: str) -> PaperTable2Row | None:
    """The Table 2 row of a scene and model key, or ``None`` if the paper has none."""
    for row in PAPER_TABLE2:
        if row.scene == scene and row.key == key:
            return row
    return None
