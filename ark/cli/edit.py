"""``ark edit MAP [--port P]``: serve the graphical map editor for one map on 127.0.0.1.

The command opens nothing but the listening socket: it prints the page's address and serves until
interrupted. A MAP that does not exist yet starts as an empty world of ``--size W H`` metres and is
created by the first save. A MAP with an error is reported as ``ark check`` reports it and opened in the
page's text view, where it can be fixed; a MAP that cannot be read as text exits 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ark.errors import MapError

__all__ = ["add_arguments", "run"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``ark edit``."""
    parser.add_argument("map", type=Path, help="the .ark world file to edit (created on first save if missing)")
    parser.add_argument("--port", type=int, default=8765, help="TCP port on 127.0.0.1 (0: any free port)")
    parser.add_argument(
        "--size",
        type=float,
        nargs=2,
        metavar=("W", "H"),
        default=(20.0, 15.0),
        help="width and height in metres of a new map (default 20 15)",
    )


def _report(err: MapError) -> None:
    where = f"{err.path}:{err.line}:{err.column}" if err.line else err.path
    print(f"{where}: error: {err.message}", file=sys.stderr)
    if err.line:
        try:
            source = Path(err.path).read_text(encoding="utf-8").splitlines()[err.line - 1]
        except (OSError, UnicodeDecodeError, IndexError):
            return
        print(source, file=sys.stderr)
        print(" " * max(err.column - 1, 0) + "^", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    """Serve the editor until interrupted; 2 when the map or the port is unusable."""
    # Imported here so that other verbs never pay for the editor.
    from ark.editor.api import MapDocument, blank_world
    from ark.editor.server import EditorServer

    path: Path = args.map
    if not 0 <= args.port <= 65535:
        print(f"ark edit: --port must be 0..65535, got {args.port}", file=sys.stderr)
        return 2
    if path.suffix.lower() in (".yaml", ".yml"):
        print(f"ark edit: {path}: the editor edits .ark worlds, not ROS occupancy maps", file=sys.stderr)
        return 2
    broken = False
    try:
        initial = None if path.exists() else blank_world(path, *args.size)
        document = MapDocument(path, initial=initial)
        document.load()
    except MapError as err:
        _report(err)
        if not err.line:  # unreadable, or not text: nothing the page could show
            return 2
        broken = True  # the page opens the text view with the error marked
    try:
        server = EditorServer(document, args.port, quiet=True)
    except OSError as err:
        print(f"ark edit: cannot listen on 127.0.0.1:{args.port}: {err.strerror or err}", file=sys.stderr)
        return 2
    if not path.resolve().parent.is_dir():
        print(f"ark edit: warning: the folder {path.parent} does not exist, so saving {path.name} will fail "
              "until it is created", file=sys.stderr, flush=True)
    state = "editing" if initial is None else "new map (written on first save)"
    if broken:
        state = "has errors: opened as text"
    print(f"ark edit: {path} ({state}) at {server.url}  (Ctrl-C to stop)", flush=True)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("ark edit: stopped", file=sys.stderr)
    finally:
        server.server_close()
    return 0
