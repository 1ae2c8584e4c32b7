"""The arguments of ``fuzzyterrain map``: the scan, the model options (from ``MapConfig``), the
reader options for point clouds and bags, the filters and the outputs."""

from __future__ import annotations

import argparse
import math

from fuzzyterrain._constraints import Integer, Real
from fuzzyterrain.cli.options import (
    MAX_RANGE_M,
    add_config_options,
    add_filter_arguments,
    add_pose_arguments,
    argument_type,
    folder_path,
    input_path,
)
from fuzzyterrain.mapping.config import MapConfig

__all__ = ["GRID_STEP", "add_map_arguments"]

GRID_STEP = Real(lo=0.0, lo_open=True)
"""What ``--grid-step`` may be before the universe is known (then also at most its shorter
side: :func:`fuzzyterrain.export.grid.check_grid_step`)."""

_FORMAT_HELP = (
    "comma-separated outputs: json (map.json), grid (grid.npz), png (map.png), geotiff (map.tif), "
    "gridmap (map_gridmap/, a ROS 2 bag), ply (map.ply), obj (map.obj); summary.json is always "
    "written (default: json,grid,png)"
)


LAS_UNITS = ("auto", "m", "ft", "us-ft")


def _triple(text: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        msg = f"expected three comma-separated finite numbers X,Y,Z, got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return values


def _formats(text: str) -> list[str]:
    names = [part.strip() for part in text.split(",") if part.strip()]
    if not names:
        msg = f"expected a comma-separated list of formats, got {text!r}"
        raise argparse.ArgumentTypeError(msg)
    return names


def add_map_arguments(p: argparse.ArgumentParser) -> None:
    """Add the arguments of ``fuzzyterrain map`` to its parser ``p``."""
    p.add_argument(
        "scan", nargs="?", type=input_path, metavar="SCAN", help="input scan (default: demo)"
    )
    p.add_argument(
        "--out", "-o", type=folder_path, required=True, metavar="DIR", help="output folder"
    )
    add_config_options(p.add_argument_group("model"), MapConfig)
    c = p.add_argument_group("point clouds and bags")
    add_pose_arguments(c)
    c.add_argument(
        "--rotation-axis",
        metavar="x|y|z|AX,AY,AZ",
        help="scanner's extra rotation axis in the input frame (default z)",
    )
    c.add_argument(
        "--resolution-deg",
        type=argument_type(Real(lo=0.0, lo_open=True, hi=180.0)),
        nargs=2,
        metavar=("A", "B"),
        help="raw angular resolutions (default: inferred)",
    )
    c.add_argument(
        "--topic",
        help="bag topic with sensor_msgs/PointCloud2 (default: the bag's only such topic)",
    )
    c.add_argument(
        "--units",
        choices=LAS_UNITS,  # = scan.readers._las_units.LAS_UNITS (tested), not imported: slow
        help="LAS/LAZ: unit of the stored coordinates, converted to metres (default auto: the "
        "header's, metres if it declares none)",
    )
    c.add_argument(
        "--index", type=argument_type(Integer(lo=0)), help="message index in the topic (default 0)"
    )
    c.add_argument(
        "--origin",
        type=_triple,
        metavar="X,Y,Z",
        help="scanner origin in the input frame, metres (default: from the file, or 0)",
    )
    c.add_argument(
        "--time",
        type=argument_type(Real(lo=0.0)),
        metavar="S",
        help="first message at or after S seconds from the bag start (default: by --index)",
    )
    f = p.add_argument_group("filters")
    f.add_argument(
        "--max-range",
        type=argument_type(Real(lo=0.0, lo_open=True, hi=MAX_RANGE_M)),
        metavar="M",
        help="range images: drop returns farther than this (default: the file's limit, else 30)",
    )
    add_filter_arguments(f)
    o = p.add_argument_group("output")
    o.add_argument("--format", type=_formats, default=None, metavar="LIST", help=_FORMAT_HELP)
    o.add_argument(
        "--grid-step",
        type=argument_type(GRID_STEP),  # the universe's side bounds it once the data are known
        default=None,
        metavar="M",
        help="step of the gridded outputs, metres (default the mask cell)",
    )
    o.add_argument(
        "--frame-id",
        default=None,
        help="ROS frame id of the map, recorded in map.json and the GridMap message (default: "
        "a bag message's header.frame_id when the map is in that frame: read in REP-103, no "
        "--transform, the scanner at the frame's origin; else map)",
    )
    o.add_argument("--no-plot", action="store_true", help="do not write map.png")
    o.add_argument(
        "--force",
        action="store_true",
        help="replace an existing output folder that holds only an earlier map output",
    )
