"""``ark show MAP -o OUT``: render a world-language file or a ROS map_server YAML to a PNG or SVG picture.

A bad map is reported as ``ark check`` reports it (``MAP:LINE:COL: error: ...`` with the source line and
a caret) and exits 2; so does an output name that is neither ``.png`` nor ``.svg``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ark.cli import wrote
from ark.cli.check import format_error
from ark.errors import MapError
from ark.world.loading import load_map

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("map", metavar="MAP", help="a world-language file (.ark) or a ROS map_server .yaml")
    parser.add_argument("-o", "--output", required=True, metavar="OUT", help="the picture to write: .png or .svg")
    parser.add_argument("--title", default=None, help="the picture's title (default: the landscape or file name)")


def run(args: argparse.Namespace) -> int:
    """Render ``args.map`` to ``args.output``; 0 on success, 2 on a bad map or output name."""
    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".svg"):
        print(f"ark show: error: output must end in .png or .svg, got {out.name!r}", file=sys.stderr)
        return 2
    try:
        loaded = load_map(str(args.map))
    except MapError as err:
        print(format_error(err), file=sys.stderr)
        return 2
    from ark.world.render import render_map  # matplotlib only once the map is known to be good

    try:
        written = render_map(loaded, out, title=args.title)
    except OSError as exc:
        print(f"ark show: error: cannot write {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    wrote(written)
    return 0
