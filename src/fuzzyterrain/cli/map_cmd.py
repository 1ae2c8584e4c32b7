"""``fuzzyterrain map``: build a fuzzy elevation map from a scan (or the built-in demo scene).

The arguments are declared in :mod:`fuzzyterrain.cli.map_options`; :func:`run` turns the parsed
arguments into a call of :func:`map_command`, the typed command.
"""

from __future__ import annotations

import argparse
import logging
import math
from collections.abc import Sequence
from dataclasses import replace
from functools import cache, partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fuzzyterrain.cli.map_options import add_map_arguments
from fuzzyterrain.cli.map_report import map_report

if TYPE_CHECKING:
    from fuzzyterrain.mapping.config import MapConfig
    from fuzzyterrain.scan.pose import Frame

__all__ = ["add_parser", "map_command", "run"]

log = logging.getLogger(__name__)


def add_parser(sub: Any) -> None:
    """Register the ``map`` subcommand."""
    p = sub.add_parser(
        "map",
        help="build a fuzzy elevation map from one scan",
        description=(
            "Build a fuzzy elevation map z = H(x, y) with reliability mask v = V(x, y) from one "
            "scan: a range-image .npz, a point cloud (.pcd .ply .las .laz .e57 .xyz .txt .csv .asc "
            ".npy) or a ROS bag. With no SCAN, maps the simulated close-front scene."
        ),
    )
    add_map_arguments(p)
    p.set_defaults(run=run)


@cache
def _flags() -> dict[str, str]:
    """Parameters of ``fuzzyterrain.read`` (and the model's) -> the flags of ``map`` that set
    them (:func:`~fuzzyterrain.cli.vocabulary.option_flags`)."""
    from fuzzyterrain.cli.vocabulary import option_flags

    parser = argparse.ArgumentParser(add_help=False)
    add_map_arguments(parser)
    return option_flags(parser)


def _load_source(scan: Path | None, options: dict[str, Any], *, quiet: bool) -> Any:
    if scan is None:
        from fuzzyterrain.simulate import default_demo_scan

        log.info("no SCAN given: simulating the close-front scene (full resolution)")
        demo = default_demo_scan()
        if options["max_height_m"] is not None:
            from fuzzyterrain.scan.range_scan import drop_above

            demo = drop_above(demo, options["max_height_m"])
        return demo
    from fuzzyterrain.cli.progress import progress_bar
    from fuzzyterrain.scan.read import read

    with progress_bar(not quiet, unit="msg") as progress:
        return read(scan, **options, progress=progress)


def _source_problem(scan: Path | None, options: dict[str, Any]) -> str | None:
    """What contradicts the kind of SCAN (known from its name, before it is read), or ``None``."""
    from fuzzyterrain.scan.read import CLOUD_OPTIONS, check_read_options, cloud_only_message

    if scan is not None:
        try:
            check_read_options(scan, options, names=_flags())
        except ValueError as exc:
            return str(exc)
        return None
    if options["min_range_m"] is not None or options["max_range_m"] is not None:
        return "--min-range/--max-range apply to a SCAN, not to the built-in demo scene."
    given = [name for name in CLOUD_OPTIONS if options[name] is not None]
    return cloud_only_message(given, _flags(), "the built-in demo scene") if given else None


def _radians(pair: Sequence[float] | None) -> tuple[float, float] | None:
    return None if pair is None else (math.radians(pair[0]), math.radians(pair[1]))


def run(args: argparse.Namespace) -> int:
    """Run ``fuzzyterrain map`` from parsed arguments; returns the exit code."""
    from fuzzyterrain.cli.options import config_options
    from fuzzyterrain.cli.usage import UsageError
    from fuzzyterrain.mapping.config import MapConfig

    try:  # option values: usage errors, found before any data is read
        given = config_options(args, MapConfig)
        if "epochs" in given and given.get("train") != "hybrid":
            msg = "--epochs applies to --train hybrid only."
            raise UsageError(msg)
        config = MapConfig.preset(args.preset, **given)
    except (TypeError, ValueError) as exc:
        raise UsageError(str(exc)) from exc
    return map_command(
        scan=args.scan,
        out=args.out,
        config=config,
        transform=args.transform,
        frame=args.frame,
        rotation_axis=args.rotation_axis,
        resolution_deg=None if args.resolution_deg is None else tuple(args.resolution_deg),
        topic=args.topic,
        index=args.index,
        origin_m=args.origin,
        time_s=args.time,
        units=args.units,
        min_range_m=args.min_range,
        max_range_m=args.max_range,
        max_height_m=args.max_height,
        formats=args.format,
        grid_step_m=args.grid_step,
        frame_id=args.frame_id,
        plot=not args.no_plot,
        force=args.force,
        quiet=args.quiet,
    )


def map_command(
    *,
    scan: Path | None,
    out: Path,
    config: MapConfig,
    transform: Path | None = None,
    frame: Frame | None = None,
    rotation_axis: str | None = None,
    resolution_deg: tuple[float, float] | None = None,
    topic: str | None = None,
    index: int | None = None,
    origin_m: tuple[float, float, float] | None = None,
    time_s: float | None = None,
    units: str | None = None,
    min_range_m: float | None = None,
    max_range_m: float | None = None,
    max_height_m: float | None = None,
    formats: Sequence[str] | None = None,
    grid_step_m: float | None = None,
    frame_id: str | None = None,
    plot: bool = True,
    force: bool = False,
    quiet: bool = False,
) -> int:
    """``fuzzyterrain map``: map ``scan`` (``None``: the demo scene) with ``config`` into the
    folder ``out``; returns the exit code. The reader options are those of
    :func:`fuzzyterrain.read` (``resolution_deg`` in degrees); ``formats`` default json, grid and
    png (without ``plot``: no png); ``frame_id`` default the map frame's
    (:func:`~fuzzyterrain.mapping.frame.frame_of`: a bag message's frame, or ``"map"``).

    Raises
    ------
    UsageError
        If options contradict each other or the kind of ``scan`` (before anything is read).
    """
    from fuzzyterrain.cli.map_options import GRID_STEP
    from fuzzyterrain.cli.options import checked_option
    from fuzzyterrain.cli.safety import check_output_folder
    from fuzzyterrain.cli.usage import UsageError
    from fuzzyterrain.export.grid import check_grid_step, sample_grid
    from fuzzyterrain.export.gridmap import check_frame_id
    from fuzzyterrain.export.outdir import staged_output_dir
    from fuzzyterrain.export.outputs import (
        DEFAULT_FORMATS,
        EXPORTS,
        MAP_LAYOUT,
        check_formats,
        write_outputs,
        write_summary,
    )
    from fuzzyterrain.mapping.pipeline import build_map

    # Everything that can be checked without the data is checked before any work is done.
    if formats is None:
        from fuzzyterrain.export.plot import plot_available

        formats = [f for f in DEFAULT_FORMATS if f != "png" or (plot_available() and plot)]
    formats = list(check_formats(formats))  # unknown names, missing optional libraries
    if not plot and "png" in formats:
        msg = "--no-plot contradicts --format png; drop one of them."
        raise UsageError(msg)
    try:
        if frame_id is not None:
            check_frame_id(frame_id)
    except ValueError as exc:
        raise UsageError(str(exc)) from None  # "frame_id must ...": the CLI says --frame-id
    options = {
        "min_range_m": min_range_m,
        "max_range_m": max_range_m,
        "max_height_m": max_height_m,
        "transform": transform,
        "frame": frame,
        "rotation_axis": rotation_axis,
        "resolution_rad": _radians(resolution_deg),
        "origin_m": origin_m,
        "topic": topic,
        "index": index,
        "time_s": time_s,
        "units": units,
    }
    problem = _source_problem(scan, options)
    if problem is not None:
        raise UsageError(problem)
    if transform is not None:  # a folder given as the transform is named so, not as an input
        from fuzzyterrain._files import existing_input  # folder that holds the output (a bag)
        from fuzzyterrain.errors import TransformNotFoundError

        existing_input(transform, "Transform file", error=TransformNotFoundError)
    check_output_folder(out, [scan, transform], force=force, layout=MAP_LAYOUT)
    fixed = config.universe == "front" and config.u_max_m is not None
    gridded = any(EXPORTS[f].samples_grid for f in formats)
    if grid_step_m is not None and not gridded:  # was: checked against the universe, exit 1
        sampled = ", ".join(name for name, export in EXPORTS.items() if export.samples_grid)
        msg = (
            f"--grid-step is the step of the formats that sample the grid ({sampled}); "
            f"--format {','.join(formats)} writes none of them."
        )
        raise UsageError(msg)
    try:
        if grid_step_m is not None:
            checked_option(GRID_STEP, "--grid-step", grid_step_m)
            if fixed and gridded:  # the universe is known before the data
                check_grid_step(config.partition(), grid_step_m, name="--grid-step")
    except (TypeError, ValueError) as exc:
        raise UsageError(str(exc)) from exc
    source = _load_source(scan, options, quiet=quiet)
    result = build_map(source, config)
    if frame_id is not None:  # summary.json and every output then record the name given
        result = replace(
            result, map=result.map.with_frame(replace(result.map.frame, frame_id=frame_id))
        )
    fuzzy_map = result.map
    step_m = fuzzy_map.cell_m if grid_step_m is None else grid_step_m
    name = "--grid-step" if grid_step_m is not None else "the grid step (--cell; see --grid-step)"
    if gridded:
        check_grid_step(fuzzy_map.partition, step_m, name=name)  # the data's universe: exit 1
    grid = partial(sample_grid, fuzzy_map, step_m=step_m)  # sampled only if a format needs it
    summary = result.summary()
    summary["source"] = str(getattr(source, "source", scan))
    with staged_output_dir(out, layout=MAP_LAYOUT, force=force) as stage:
        written = write_outputs(stage, fuzzy_map, grid, formats, title=summary["source"])
        written.append(write_summary(stage, summary))
    if not quiet:
        print(map_report(summary, out, written))
    return 0
