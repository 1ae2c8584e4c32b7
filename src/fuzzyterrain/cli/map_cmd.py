"""``fuzzyterrain map``: build a fuzzy elevation map from a scan (or the built-in demo scene)."""

from __future__ import annotations

import argparse
import logging
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from fuzzyterrain._checks import Integer, Real
from fuzzyterrain.cli.options import (
    MAX_RANGE_M,
    add_config_options,
    add_filter_arguments,
    add_pose_arguments,
    argument_type,
)
from fuzzyterrain.mapping.config import MapConfig

__all__ = ["add_parser", "run"]

log = logging.getLogger(__name__)

_FORMAT_HELP = (
    "comma-separated outputs: json (map.json), grid (grid.npz), png (map.png), geotiff (map.tif), "
    "gridmap (map_gridmap/, a ROS 2 bag), ply (map.ply), obj (map.obj); summary.json is always "
    "written (default: json,grid,png)"
)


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
    return [part.strip() for part in text.split(",")]


def add_parser(sub: Any) -> None:
    """Register the ``map`` subcommand."""
    p = sub.add_parser(
        "map",
        help="build a fuzzy elevation map from one scan",
        description=(
            "Build a fuzzy elevation map z = H(x, y) with reliability mask v = V(x, y) from one "
            "scan: a range-image .npz, a point cloud (.pcd .ply .las .laz .e57 .xyz .txt .csv "
            ".npy) or a ROS bag. With no SCAN, maps the simulated close-front scene."
        ),
    )
    p.add_argument("scan", nargs="?", type=Path, metavar="SCAN", help="input scan (default: demo)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output folder")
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
    c.add_argument("--topic", help="bag topic with sensor_msgs/PointCloud2")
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
        help="first message at or after S seconds from the bag start",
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
        type=float,
        default=0.1,
        metavar="M",
        help="step of the gridded outputs, metres (default 0.1)",
    )
    o.add_argument("--frame-id", default="map", help="frame id of the GridMap message (map)")
    o.add_argument("--no-plot", action="store_true", help="do not write map.png")
    o.add_argument("--force", action="store_true", help="replace an existing output folder")
    p.set_defaults(run=run)


def _load_source(args: argparse.Namespace) -> Any:
    from fuzzyterrain.scan import read_scan

    if args.scan is None:
        from fuzzyterrain.simulate import default_demo_scan

        log.info("no SCAN given: simulating the close-front scene (full resolution)")
        scan = default_demo_scan()
    elif args.scan.suffix.lower() == ".npz":
        scan = read_scan(args.scan, min_range_m=args.min_range, max_range_m=args.max_range)
    else:
        from fuzzyterrain.cli.progress import progress_bar
        from fuzzyterrain.scan.readers import read_point_cloud

        with progress_bar(not args.quiet, unit="msg") as progress:
            return read_point_cloud(
                args.scan,
                transform=args.transform,
                frame=args.frame or "paper",
                rotation_axis=args.rotation_axis,
                resolution_rad=_radians(args.resolution_deg),
                origin_m=args.origin,
                topic=args.topic,
                index=args.index,
                time_s=args.time,
                min_range_m=args.min_range,
                max_height_m=args.max_height,
                progress=progress,
            )
    if args.max_height is not None:
        from fuzzyterrain.scan.range_scan import drop_above

        scan = drop_above(scan, args.max_height)
    return scan


_CLOUD_ONLY = (
    ("--transform", "transform"),
    ("--frame", "frame"),
    ("--rotation-axis", "rotation_axis"),
    ("--resolution-deg", "resolution_deg"),
    ("--topic", "topic"),
    ("--index", "index"),
    ("--origin", "origin"),
    ("--time", "time"),
)


def _source_problem(args: argparse.Namespace) -> str | None:
    """What contradicts the kind of SCAN (known from its name, before it is read), or ``None``."""
    from fuzzyterrain.scan.pose import axis_vector
    from fuzzyterrain.scan.readers import BAG_SUFFIXES

    scan: Path | None = args.scan
    lo, hi = args.min_range, args.max_range
    if lo is not None and hi is not None and lo >= hi:
        return f"--min-range {lo:g} must be below --max-range {hi:g}."
    given = [flag for flag, name in _CLOUD_ONLY if getattr(args, name) is not None]
    if scan is None or scan.suffix.lower() == ".npz":
        if scan is None and (args.min_range is not None or args.max_range is not None):
            return "--min-range/--max-range apply to a SCAN, not to the built-in demo scene."
        what = "the built-in demo scene" if scan is None else "range images (.npz)"
        return f"{', '.join(given)}: for point clouds and bags only, not {what}." if given else None
    if args.max_range is not None:
        return "--max-range applies to range images; crop point clouds with --max-height."
    is_bag = scan.suffix.lower() in BAG_SUFFIXES or scan.is_dir()  # a ROS 2 bag folder
    if not is_bag and (args.topic is not None or args.time is not None):
        return f"--topic/--time apply to ROS bags ({', '.join(BAG_SUFFIXES)}, a folder) only."
    if args.index is not None and args.time is not None:
        return "give --index or --time, not both."
    if args.index is not None and not is_bag and scan.suffix.lower() != ".e57":
        return "--index applies to ROS bags and E57 files only."
    if args.rotation_axis is not None:
        try:
            axis_vector(args.rotation_axis)
        except ValueError as exc:
            return f"--rotation-axis: {exc}"
    return None


def _radians(pair: list[float] | None) -> tuple[float, float] | None:
    return None if pair is None else (math.radians(pair[0]), math.radians(pair[1]))


def _report(summary: dict[str, Any], out: Path, written: list[str]) -> str:
    s = summary
    reliable = s["reliable_rmse_m"]
    return (
        f"fuzzy elevation map {s['rule_grid']} rules ({s['parameters']} parameters) "
        f"from {s['training_points']} training points\n"
        f"RMSE {s['rmse_m'] * 100:.2f} cm over {s['raw_points_in_universe']} raw points in the "
        f"universe; reliable area RMSE {'n/a' if reliable is None else f'{reliable * 100:.2f} cm'}"
        f"\ntimes: sub-sampling {s['subsample_time_s'] * 1e3:.1f} ms, training "
        f"{s['train_time_s'] * 1e3:.1f} ms, mask {s['mask_time_s'] * 1e3:.1f} ms\n"
        f"wrote {out}/: {', '.join(sorted(written))}"
    )


def run(args: argparse.Namespace) -> int:
    """Execute ``fuzzyterrain map``; returns the exit code."""
    from fuzzyterrain.cli.options import config_options
    from fuzzyterrain.cli.safety import check_output_args
    from fuzzyterrain.cli.usage import UsageError
    from fuzzyterrain.export.grid import check_grid_step, sample_grid
    from fuzzyterrain.export.gridmap import check_frame_id
    from fuzzyterrain.export.outdir import staged_output_dir
    from fuzzyterrain.export.outputs import (
        DEFAULT_FORMATS,
        MAP_LAYOUT,
        check_formats,
        write_outputs,
        write_summary,
    )
    from fuzzyterrain.export.plot import plot_available
    from fuzzyterrain.mapping.pipeline import build_map

    # Everything that can be checked without the data is checked before any work is done.
    if args.format is None:
        formats = [
            f for f in DEFAULT_FORMATS if f != "png" or (plot_available() and not args.no_plot)
        ]
    else:
        formats = args.format
    formats = list(check_formats(formats))  # unknown names, missing optional libraries
    if args.no_plot and "png" in formats:
        msg = "--no-plot contradicts --format png; drop one of them."
        raise UsageError(msg)
    try:
        check_frame_id(args.frame_id)
    except ValueError as exc:
        msg = f"--frame-id: {exc}"
        raise UsageError(msg) from None
    problem = _source_problem(args)
    if problem is not None:
        raise UsageError(problem)
    check_output_args(args, MAP_LAYOUT)
    try:  # option values: usage errors, found before any data is read
        given = config_options(args, MapConfig)
        if "epochs" in given and given.get("train") != "hybrid":
            msg = "--epochs applies to --train hybrid only."
            raise UsageError(msg)
        config = MapConfig(**given)
        check_grid_step(config.partition(), args.grid_step)
    except (TypeError, ValueError) as exc:
        raise UsageError(str(exc)) from exc
    source = _load_source(args)
    result = build_map(source, config)
    fuzzy_map = result.map.with_frame(replace(result.map.frame, frame_id=args.frame_id))
    grid = sample_grid(fuzzy_map, step_m=args.grid_step)
    summary = result.summary()
    summary["source"] = str(getattr(source, "source", args.scan))
    with staged_output_dir(args.out, layout=MAP_LAYOUT, force=args.force) as stage:
        written = write_outputs(stage, fuzzy_map, grid, formats, title=summary["source"])
        written.append(write_summary(stage, summary))
    if not args.quiet:
        print(_report(summary, args.out, written))
    return 0
