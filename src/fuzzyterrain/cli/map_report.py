"""The text ``fuzzyterrain map`` prints after a map is written (from its ``summary.json``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fuzzyterrain._text import counted

__all__ = ["map_report"]


_ORIGINS = {
    "scanner": "origin at the scanner",
    "transform": "origin at the robot's (--transform)",
    "input": "the input's coordinates",
}


def _origin_words(frame: dict[str, Any]) -> str:
    from fuzzyterrain.mapping.frame import moved_origin_m  # the map is built: imported already

    at = moved_origin_m(frame["map_from_input"])
    if frame["origin"] == "input" and at is not None:  # moved by --origin or the file's origin
        xyz = ", ".join(f"{v:g}" for v in at.tolist())
        return f"the input's coordinates about their point X, Y, Z = {xyz} m"
    return _ORIGINS.get(frame["origin"], frame["origin"])


def _frame_id_words(frame: dict[str, Any]) -> str:
    """The map frame's ROS name when it is not the default one (a bag message's frame)."""
    return "" if frame["frame_id"] == "map" else f", ROS frame_id {frame['frame_id']!r}"


def _convention_words(frame: dict[str, Any]) -> str:
    """The input's convention, and what it means for the map's axes (always the paper's)."""
    if frame["convention"] == "rep103":
        return "frame rep103 (input x forward, y left; the map's X right = -y, Y forward = x)"
    return f"frame {frame['convention']}"


def map_report(summary: dict[str, Any], out: Path, written: list[str]) -> str:
    """The lines ``fuzzyterrain map`` prints: the map's size, universe and frame, the robust
    ground's labels, the reliable share, the RMSE, the stage times and the files written
    (``summary``: ``summary.json``'s content)."""
    s = summary
    (x0, x1), (y0, y1) = s["universe_m"]["x"], s["universe_m"]["y"]
    frame = s["frame"]
    ground = ""
    if s.get("obstacle_points") is not None:
        share = s["obstacle_points"] / max(s["training_points"], 1)
        ground = (
            f"robust ground: {s['obstacle_points']} of {s['training_points']} training points "
            f"({share:.1%}) above it labelled obstacle; ground scale "
            f"{s['ground_scale_m'] * 100:.2f} cm\n"
        )
        if s.get("steep_ground_points"):
            ground += (
                f"{counted(s['steep_ground_points'], 'training point')} left out of the ground "
                "fit as lying "
                f"on H steeper than {s['config']['max_ground_slope_deg']:g} deg (a wall's face)\n"
            )
    rmse = ""
    if s["rmse_m"] is not None:
        reliable = s["reliable_rmse_m"]
        rmse = (
            f"RMSE over all {s['raw_points_in_universe']} raw points in the universe (obstacles "
            f"included, the paper's metric) {s['rmse_m'] * 100:.2f} cm; where reliable "
            f"{'n/a' if reliable is None else f'{reliable * 100:.2f} cm'}\n"
        )
    return (
        f"fuzzy elevation map {s['rule_grid']} rules ({s['parameters']} parameters) "
        f"from {s['training_points']} training points\n"
        f"universe x in [{x0:.6g}, {x1:.6g}] m, y in [{y0:.6g}, {y1:.6g}] m "
        f"({s['universe'].split(':')[0]}); {_convention_words(frame)}, "
        f"{_origin_words(frame)}{_frame_id_words(frame)}\n{ground}"
        f"reliable: {s['reliable_area_fraction']:.0%} of the universe (V >= "
        f"{s['config']['v_min']:g})\n{rmse}"
        f"times: sub-sampling {s['subsample_time_s'] * 1e3:.1f} ms, training "
        f"{s['train_time_s'] * 1e3:.1f} ms, mask {s['mask_time_s'] * 1e3:.1f} ms\n"
        f"wrote {out}/: {', '.join(sorted(written))}"
    )
