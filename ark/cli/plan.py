"""``ark plan MAP --from A --to B``: plan on a world (.ark) or a ROS map_server .yaml, with a checked certificate.

Places are names from the map or ``x,y`` / ``x,y,theta_deg`` (metres, degrees). Exit 0 with a plan, 1 when
there is no path (the reason and its certificate are reported), 2 on bad input. ``--json`` prints the result
document; ``--plot out.png`` draws the plan over the map; ``--export-grid grid.npz`` writes the lattice
(``free`` as (K, H, W) booleans, ``resolution``, ``origin`` = (x, y) of cell (0, 0)'s centre, ``headings``,
``vectors``, the swept cells, the metric's weights and the plan's states) so anyone can re-check the plan.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ark.cli import wrote
from ark.errors import InvalidArgument, MapError
from ark.params import load as load_params
from ark.planner.api import Endpoint, PlanResult, plan
from ark.planner.grid import SPEED_BASE, SPEED_MULTIPLIER
from ark.planner.lattice import HEADING_COUNTS
from ark.planner.metrics import METRICS
from ark.world.endpoints import check_endpoints, point_of
from ark.world.loading import load_map
from ark.world.model import World
from ark.world.raster import OccupancyRaster

__all__ = ["add_arguments", "parse_endpoint", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("map", metavar="MAP", help="a world-language file (.ark) or a ROS map_server .yaml")
    parser.add_argument("--from", dest="start", required=True, metavar="A", help="a place name, x,y or x,y,theta_deg")
    parser.add_argument("--to", dest="goal", required=True, metavar="B", help="a place name, x,y or x,y,theta_deg")
    parser.add_argument("--metric", choices=METRICS, default="shortest", help="what to minimise (default shortest)")
    parser.add_argument("--resolution", type=float, default=None, metavar="R",
                        help="cell size in metres (default 0.05 for a world, the raster's own for a ROS map)")
    parser.add_argument("--headings", type=int, choices=HEADING_COUNTS, default=16, metavar="K",
                        help="headings: 4, 8 or 16 (default 16)")
    parser.add_argument("--margin", type=float, default=0.0, help="safety margin around the footprint, metres")
    parser.add_argument("--closed-door", action="append", default=[], metavar="NAME",
                        help="treat this door as closed (repeatable)")
    parser.add_argument("--through-unknown", action="store_true",
                        help="ROS maps: plan through unknown cells (default: they count as occupied)")
    parser.add_argument("--keepout", metavar="MASK", help="a Nav2 keepout filter mask (map_server .yaml): its "
                        "occupied cells are forbidden to the whole footprint")
    parser.add_argument("--speed-mask", metavar="MASK", help="a Nav2 percent speed filter mask (map_server .yaml): "
                        "forward cost in a cell limited to L %% is multiplied by 100 / L")
    parser.add_argument("--speed-base", type=float, default=SPEED_BASE,
                        help=f"speed limit %% = base + multiplier * mask value (default {SPEED_BASE:g})")
    parser.add_argument("--speed-multiplier", type=float, default=SPEED_MULTIPLIER,
                        help=f"see --speed-base (default {SPEED_MULTIPLIER:g})")
    parser.add_argument("--smooth", action="store_true",
                        help="shortcut the subgoals along clear lines of sight (off by default)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--plot", metavar="OUT", help="draw the plan over the map (.png or .svg)")
    parser.add_argument("--export-grid", metavar="NPZ", help="write the lattice and the plan as a .npz file")


def parse_endpoint(text: str) -> Endpoint:
    """``x,y`` or ``x,y,theta_deg`` as numbers; anything else is a place name."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) in (2, 3):
        try:
            values = [float(p) for p in parts]
        except ValueError:
            return text
        if not all(math.isfinite(v) for v in values):
            raise InvalidArgument(f"{text!r}: coordinates must be finite numbers")
        return tuple(values)
    return text


def _summary(result: PlanResult, start: str, goal: str, smooth: bool) -> str:
    cert = result.certificate
    check = "checked" if result.checked else "NOT checked"
    if not result.ok:
        return (f"no path from {start} to {goal}: {result.reason} (certificate: {cert.kind}, "
                f"{cert.labelled_states} states, {check})")
    lines = [
        f"plan from {start} to {goal} ({result.metric}): cost {result.cost:.4f}, {result.length_m:.2f} m, "
        f"{len(result.poses)} poses, {len(result.segments)} segments, {len(result.subgoals(smooth=smooth))} subgoals",
        f"certificate: {cert.kind}, {cert.labelled_states} labelled states, {check}",
    ]
    if result.bottleneck is not None:
        lines.append(f"largest distance from a landmark fix on the path: {result.bottleneck:.2f} m")
    lines.append("timings (ms): " + ", ".join(f"{k} {v:.1f}" for k, v in result.timings_ms.items()))
    lines += [f"  SETGOAL {p.x:.3f} {p.y:.3f} {p.theta_deg:.1f}" for p in result.subgoals(smooth=smooth)]
    return "\n".join(lines)


def _plot(map_: World | OccupancyRaster, result: PlanResult, out: str, title: str) -> None:
    from ark.world.render import finish_legend, line, make_figure, points, save_figure  # matplotlib when asked

    fig, ax = make_figure(map_, title=title)
    if result.poses:
        line(ax, "plan", [p.x for p in result.poses], [p.y for p in result.poses])
        goals = result.subgoals()
        points(ax, "subgoal", [p.x for p in goals], [p.y for p in goals])
        points(ax, "start", [result.poses[0].x], [result.poses[0].y])
        points(ax, "goal", [result.poses[-1].x], [result.poses[-1].y])
        finish_legend(ax)
    save_figure(fig, out)


def _export(result: PlanResult, out: str) -> None:
    grid, lat = result.grid, result.lattice
    data: dict[str, Any] = {
        "free": grid.free,
        "resolution": np.float64(grid.resolution),
        "origin": np.array(grid.origin),
        "headings": np.int64(grid.headings),
        "vectors": lat.vectors if lat is not None else np.zeros((0, 2), dtype=np.int64),
        "states": result.states,
    }
    if lat is not None:
        data.update(swept=lat.swept, swept_n=lat.swept_n, weight=lat.weight, step_cost=lat.step_cost,
                    turn_cost=np.float64(lat.turn_cost))
    np.savez_compressed(out, **data)


def run(args: argparse.Namespace) -> int:
    """Plan; 0 with a plan, 1 when there is no path, 2 on bad input."""
    path = str(args.map)
    try:
        map_ = load_map(path)
    except MapError as err:
        from ark.cli.check import format_error

        print(format_error(err), file=sys.stderr)
        return 2
    except OSError as err:
        print(f"{path}: error: {err.strerror or err}", file=sys.stderr)
        return 2
    try:
        from ark.world.rosmap import load_mask

        keepout = load_mask(args.keepout) if args.keepout else None
        speed = load_mask(args.speed_mask) if args.speed_mask else None
    except MapError as err:
        from ark.cli.check import format_error

        print(format_error(err), file=sys.stderr)
        return 2
    try:
        start, goal = parse_endpoint(args.start), parse_endpoint(args.goal)
        if isinstance(map_, World):  # the shared start and goal check: bad input, as in run, sim and serve
            radius = load_params().radius
            check_endpoints(map_, radius, start=point_of(map_, start), goal=point_of(map_, goal))
        result = plan(
            map_,
            start,
            goal,
            metric=args.metric,
            resolution=args.resolution,
            headings=args.headings,
            margin=args.margin,
            closed_doors=tuple(args.closed_door),
            unknown_as_occupied=not args.through_unknown,
            keepout=keepout,
            speed_mask=speed,
            speed_base=args.speed_base,
            speed_multiplier=args.speed_multiplier,
        )
    except InvalidArgument as err:
        print(f"ark plan: error: {err}", file=sys.stderr)
        return 2
    doc = json.dumps(result.to_json(smooth=args.smooth), indent=2) if args.json else None
    print(doc if doc is not None else _summary(result, args.start, args.goal, args.smooth))
    try:
        if args.plot:
            title = f"{Path(path).stem}: {args.start} to {args.goal} ({args.metric})"
            _plot(map_, result, args.plot, title)
            wrote(args.plot, json_mode=args.json)
        if args.export_grid:
            _export(result, args.export_grid)
            wrote(args.export_grid, json_mode=args.json)
    except (OSError, ValueError) as err:
        print(f"ark plan: error: cannot write output: {err}", file=sys.stderr)
        return 2
    return 0 if result.ok else 1
