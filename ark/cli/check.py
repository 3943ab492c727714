"""``ark check MAP [--json]``: validate a world-language file or a ROS map_server YAML.

On success prints a one-line summary (or, with ``--json``, the parsed map) and exits 0. On a bad map
prints ``MAP:LINE:COL: error: MESSAGE``, the source line and a caret under the column, and exits 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ark.errors import MapError
from ark.world.jsonio import world_to_json
from ark.world.loading import load_map
from ark.world.model import World
from ark.world.raster import OccupancyRaster

__all__ = ["add_arguments", "format_error", "run"]

# Lines longer than this are shown as a window around the column, so a one-line megabyte file stays readable.
_WINDOW = 120


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("map", metavar="MAP", help="a world-language file (.ark) or a ROS map_server .yaml")
    parser.add_argument("--json", action="store_true", help="print the parsed map as JSON (lengths in metres)")


def _source_line(path: str, line: int) -> str | None:
    try:
        with open(path, "rb") as f:
            text = f.read().decode("utf-8", errors="replace").removeprefix("\ufeff")
    except OSError:
        return None
    lines = text.split("\n")
    return lines[line - 1].rstrip("\r") if 1 <= line <= len(lines) else None


def format_error(err: MapError) -> str:
    """The compiler-style report of ``err``: the positioned message, the source line and a caret."""
    if err.line <= 0:
        return f"{err.path}: error: {err.message}"
    head = f"{err.path}:{err.line}:{err.column}: error: {err.message}"
    source = _source_line(err.path, err.line)
    if source is None:
        return head
    col = max(err.column - 1, 0)
    start = max(0, col - _WINDOW // 2) if len(source) > _WINDOW else 0
    shown = "".join(c if c.isprintable() or c == "\t" else "?" for c in source[start : start + _WINDOW])
    # Tabs stay tabs under the caret so it lines up however the terminal expands them.
    pad = "".join("\t" if c == "\t" else " " for c in shown[: col - start])
    return f"{head}\n{shown}\n{pad}^"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def _world_summary(path: str, w: World) -> str:
    return (
        f"{path}: ok: landscape {w.landscape}, {w.width!r} m x {w.height!r} m, {_count(len(w.places), 'place')}, "
        f"{_count(len(w.obstacles), 'obstacle')} ({_count(len(w.walls), 'wall')}, "
        f"{_count(len(w.cylinders), 'cylinder')}), {_count(len(w.landmarks), 'landmark')}, "
        f"{_count(len(w.regions), 'region')}, {_count(len(w.doors), 'door')}"
    )


def raster_to_json(r: OccupancyRaster) -> dict[str, Any]:
    """Size, resolution, origin and cell counts of a raster, as JSON-ready data."""
    rows, cols = r.shape
    occupied, unknown = int(r.occupied.sum()), int(r.unknown.sum())
    return {
        "kind": "raster",
        "rows": rows,
        "cols": cols,
        "resolution": r.resolution,
        "origin": [r.origin[0], r.origin[1]],
        "yaw": r.yaw,
        "occupied": occupied,
        "free": int(r.free.sum()),
        "unknown": unknown,
    }


def _raster_summary(path: str, r: OccupancyRaster) -> str:
    d = raster_to_json(r)
    return (
        f"{path}: ok: {d['cols']} x {d['rows']} cells at {d['resolution']!r} m, origin ({d['origin'][0]!r}, "
        f"{d['origin'][1]!r}), {d['occupied']} occupied, {d['free']} free, {d['unknown']} unknown"
    )


def run(args: argparse.Namespace) -> int:
    """Check ``args.map``; 0 when it is valid, 2 when it is not."""
    path = str(args.map)
    try:
        loaded = load_map(path)
    except MapError as err:
        print(format_error(err), file=sys.stderr)
        return 2
    if isinstance(loaded, World):
        print(json.dumps(world_to_json(loaded), indent=2) if args.json else _world_summary(path, loaded))
    else:
        print(json.dumps(raster_to_json(loaded), indent=2) if args.json else _raster_summary(path, loaded))
    return 0
