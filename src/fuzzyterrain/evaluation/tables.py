"""Tables 1 and 2 with the paper's numbers beside ours, as Markdown and CSV (and CSV parsing).

A row is one model of one scene over every seed: the RMSEs and the times are the means over the
seeds with their sample standard deviations (the ``*_sd`` columns, empty for one seed), the
counts are the rounded means, the other columns those of the first seed.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from typing import Any

from fuzzyterrain.evaluation._models import p_text
from fuzzyterrain.evaluation.extra_checks import DEFAULT_KEY
from fuzzyterrain.evaluation.paper import paper_table1_row, paper_table2_row
from fuzzyterrain.evaluation.results import ExperimentResults, ModelResult, SceneResult, spread

__all__ = [
    "TABLE_COLUMNS",
    "parse_csv",
    "table1_rows",
    "table2_rows",
    "table_csv",
    "table_markdown",
]

TABLE_COLUMNS: tuple[tuple[str, type], ...] = (
    ("scene", str),
    ("paper_scene", str),
    ("method", str),
    ("key", str),
    ("seeds", int),
    ("rule_grid", str),
    ("p", float),
    ("training_points", int),
    ("paper_training_points", int),
    ("rules", int),
    ("parameters", int),
    ("paper_parameters", int),
    ("wild_consequents", int),
    ("quadric_z_scale", float),
    ("rmse_m", float),
    ("rmse_m_sd", float),
    ("paper_rmse_m", float),
    ("rmse_points", int),
    ("outside_points", int),
    ("reference_rmse_m", float),
    ("ground_rmse_m", float),
    ("ground_rmse_m_sd", float),
    ("ground_points", int),
    ("truth_rmse_m", float),
    ("truth_rmse_m_sd", float),
    ("truth_nodes", int),
    ("within_1sd", float),
    ("within_2sd", float),
    ("calibration_nodes", int),
    ("time_s", float),
    ("time_s_sd", float),
    ("paper_time_s", float),
    ("status", str),
    ("note", str),
)
"""Columns of ``table1.csv`` and ``table2.csv`` with their types (empty cell = missing)."""

_TABLE2_KEYS = ("15x8 p=0.5", DEFAULT_KEY, "7x4 p=0.1", "27x14 p=0.5", "15x8 [23]")
_METHOD = {
    "fuzzy": "proposed",
    "default": "proposed, default",
    "matched": "proposed, [23]'s parameters",
    "anfis23": "ANFIS [23]",
    "qslim": "QSlim",
}
_SPREAD = ("rmse_m", "ground_rmse_m", "truth_rmse_m", "time_s")
_FIRST = ("p", "quadric_z_scale")


def _aggregate(models: Sequence[ModelResult]) -> dict[str, Any]:
    """The columns of one model over its seeds (see the module docstring)."""
    first = models[0]
    row: dict[str, Any] = {"seeds": len(models)}
    for name, kind in TABLE_COLUMNS:
        if not hasattr(first, name):
            continue
        if kind is str or name in _FIRST:
            row[name] = getattr(first, name)
            continue
        st = spread([getattr(m, name) for m in models])
        if kind is int:
            row[name] = None if st.mean is None else round(st.mean)
        else:
            row[name] = st.mean
        if name in _SPREAD:
            row[f"{name}_sd"] = st.sd
    return row


def _row(seeds: Sequence[SceneResult], key: str, paper: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {name: None for name, _ in TABLE_COLUMNS}
    row.update(_aggregate([m for s in seeds if (m := s.model(key)) is not None]))
    row["paper_scene"] = seeds[0].paper_scene
    row.update(paper)
    return {k: None if v == "" else v for k, v in row.items()}  # CSV cannot tell "" from None


def table1_rows(results: ExperimentResults) -> list[dict[str, Any]]:
    """Table 1: every proposed model of every scene, ordered as the paper (p, then structure),
    and the default map's row after them."""
    out = []
    for seeds in results.by_scene():
        s = seeds[0]
        for m in [m for m in s.models if m.method in ("fuzzy", "default")]:
            ref = (
                None
                if s.paper_scene is None or m.rule_grid is None or m.method != "fuzzy"
                else paper_table1_row(s.paper_scene, m.p, m.rule_grid)
            )
            paper = (
                {}
                if ref is None
                else {
                    "paper_training_points": ref.training_points,
                    "paper_rmse_m": ref.rmse_m,
                    "paper_time_s": ref.time_s,
                }
            )
            out.append(_row(seeds, m.key, paper))
    order = {k: i for i, k in enumerate(dict.fromkeys(r["p"] for r in out))}
    scene_order = {g[0].name: i for i, g in enumerate(results.by_scene())}
    out.sort(
        key=lambda r: (
            scene_order[r["scene"]],
            r["method"] != "fuzzy",
            order[r["p"]],
            r["rule_grid"] != "15x8",
        )
    )
    return out


def table2_rows(results: ExperimentResults) -> list[dict[str, Any]]:
    """Table 2: 15 × 8 p = 0.5, the default map, 7 × 4 p = 0.1, 27 × 14 p = 0.5, [23] 15 × 8 and
    the QSlim meshes of every scene."""
    out = []
    for seeds in results.by_scene():
        s = seeds[0]
        keys = [*_TABLE2_KEYS, *(m.key for m in s.models if m.method == "qslim")]
        for key in keys:
            m = s.model(key)
            if m is None:
                continue
            ref = None if s.paper_scene is None else paper_table2_row(s.paper_scene, key)
            paper = (
                {}
                if ref is None
                else {
                    "paper_rmse_m": ref.rmse_m,
                    "paper_time_s": ref.time_s,
                    "paper_parameters": ref.parameters,
                }
            )
            out.append(_row(seeds, key, paper))
    return out


def _fmt(value: Any, spec: str) -> str:
    return "–" if value is None else format(value, spec)


def _fmt_sd(r: dict[str, Any], name: str, spec: str) -> str:
    """``mean ± sd`` of a column (the mean alone for one seed)."""
    sd = r[f"{name}_sd"]
    return _fmt(r[name], spec) + ("" if sd is None else f" ± {format(sd, spec)}")


def _over(r: dict[str, Any]) -> str:
    if r["status"] != "ok":
        return "–"
    if r["method"] == "qslim":
        return f"{r['rmse_points']} inside mesh ({r['outside_points']} outside)"
    if r["outside_points"]:
        return f"{r['rmse_points']} inside universe ({r['outside_points']} outside)"
    return f"{r['rmse_points']} (all)"


def table_markdown(rows: Sequence[dict[str, Any]], table: int) -> str:
    """Render :func:`table1_rows` (``table=1``) or :func:`table2_rows` (``table=2``) as Markdown."""
    if table == 1:
        head = (
            "| Scene | Setting | p | Rules | Training points | paper | RMSE (m) | paper | "
            "RMSE ground points (m) | RMSE vs true ground (m) | Wild consequents | Time (s) | "
            "paper (MATLAB) |"
        )
        lines = [head, "|" + "---|" * 13]
        for r in rows:
            setting = "default" if r["method"] == "default" else "paper"
            lines.append(
                f"| {r['scene']} | {setting} | {p_text(r['p'])} | "
                f"{r['rule_grid'].replace('x', ' × ')} | "
                f"{_fmt(r['training_points'], 'd')} | {_fmt(r['paper_training_points'], 'd')} | "
                f"{_fmt_sd(r, 'rmse_m', '.4f')} | {_fmt(r['paper_rmse_m'], '.4f')} | "
                f"{_fmt_sd(r, 'ground_rmse_m', '.4f')} | {_fmt_sd(r, 'truth_rmse_m', '.4f')} | "
                f"{_fmt(r['wild_consequents'], 'd')} | {_fmt_sd(r, 'time_s', '.3f')} | "
                f"{_fmt(r['paper_time_s'], '.2f')} |"
            )
        return "\n".join(lines) + "\n"
    if table != 2:
        msg = f"table must be 1 or 2, got {table!r}."
        raise ValueError(msg)
    head = (
        "| Scene | Method | Model | Quadric z scale | RMSE (m) | paper | RMSE over raw points | "
        "RMSE ground points (m) | RMSE vs true ground (m) | Time (s) | paper (MATLAB) | "
        "Parameters | paper |"
    )
    lines = [head, "|" + "---|" * 13]
    for r in rows:
        model = r["key"].replace("qslim ", "").replace(" [23]", "").replace("default ", "")
        if r["method"] == "qslim":
            model += " faces"
        elif r["method"] == "default":
            model = f"{r['rule_grid']} {model}"
        model = model.replace("x", " × ").replace("p=", "p = ")
        rmse = _fmt_sd(r, "rmse_m", ".4f") if r["status"] == "ok" else f"n/a ({r['status']})"
        lines.append(
            f"| {r['scene']} | {_METHOD[r['method']]} | {model} | "
            f"{_fmt(r['quadric_z_scale'], 'g')} | {rmse} | "
            f"{_fmt(r['paper_rmse_m'], '.4f')} | {_over(r)} | "
            f"{_fmt_sd(r, 'ground_rmse_m', '.4f')} | {_fmt_sd(r, 'truth_rmse_m', '.4f')} | "
            f"{_fmt_sd(r, 'time_s', '.3f')} | {_fmt(r['paper_time_s'], '.2f')} | "
            f"{_fmt(r['parameters'], 'd')} | {_fmt(r['paper_parameters'], 'd')} |"
        )
    return "\n".join(lines) + "\n"


def table_csv(rows: Sequence[dict[str, Any]]) -> str:
    """Rows as CSV with the :data:`TABLE_COLUMNS` header; missing values are empty cells."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow([name for name, _ in TABLE_COLUMNS])
    for r in rows:
        writer.writerow(
            [
                "" if r[name] is None else repr(r[name]) if kind is float else r[name]
                for name, kind in TABLE_COLUMNS
            ]
        )
    return buf.getvalue()


def parse_csv(text: str) -> list[dict[str, Any]]:
    """Parse :func:`table_csv` output back into typed rows (empty cells become ``None``).

    Raises
    ------
    ValueError
        If the header is not :data:`TABLE_COLUMNS` or a cell does not parse as its type.
    """
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    expected = [name for name, _ in TABLE_COLUMNS]
    if header != expected:
        msg = f"CSV header must be {expected}, got {header}."
        raise ValueError(msg)
    out = []
    for line_no, cells in enumerate(reader, start=2):
        if len(cells) != len(expected):
            msg = f"CSV line {line_no} has {len(cells)} cells, expected {len(expected)}."
            raise ValueError(msg)
        out.append(
            {
                name: None if cell == "" else kind(cell)
                for (name, kind), cell in zip(TABLE_COLUMNS, cells, strict=True)
            }
        )
    return out
