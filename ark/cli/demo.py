"""``ark demo``: the main job on the bundled maps.

1. Validate every bundled map and render each one to ``demo-out/<name>.png`` (the ``.ark`` files in
   ``maps/`` and the ROS map_server maps ``maps/ros/*/*.yaml``, rendered under their folder's name).
2. Run the end-to-end task of the paper's Figures 3 and 8 on ``york-lab.ark`` (RoboticsLab to Jenkin,
   occupancy metric, an unmodelled railing, a walking person, a shut fire door that forces a replan):
   see :mod:`ark.executor.demo`. ``--maps-only`` skips it.
3. Before the task, discharge the proof obligations (``ark prove --check-report``), so the task's report
   states a proofs status checked in this run; ``--no-proofs`` skips them.

The exit code is 1 if any map fails or the task does not succeed, 2 if the maps folder does not exist.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ark.errors import MapError
from ark.world.model import World

__all__ = ["MapResult", "add_arguments", "bundled_maps", "render_all", "run"]

DEFAULT_MAPS = Path(__file__).resolve().parents[2] / "maps"


@dataclass(frozen=True, slots=True)
class MapResult:
    """The outcome for one map: what it is, where its picture went, or why it failed."""

    source: Path
    name: str
    ok: bool
    detail: str
    picture: Path | None = None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's options."""
    parser.add_argument("--maps", type=Path, default=DEFAULT_MAPS, metavar="DIR",
                        help="folder of bundled maps (default: the repository's maps/)")
    parser.add_argument("--out", type=Path, default=Path("demo-out"), metavar="DIR",
                        help="folder for the rendered pictures (default: demo-out)")
    parser.add_argument("--maps-only", action="store_true",
                        help="only validate and render the maps; skip the proofs and the end-to-end task")
    parser.add_argument("--no-proofs", action="store_true",
                        help="skip discharging the proof obligations before the task")


def bundled_maps(maps_dir: Path) -> list[tuple[str, Path]]:
    """(picture name, file) for every ``.ark`` map and every ROS ``ros/*/*.yaml`` map under ``maps_dir``."""
    found = [(p.stem, p) for p in sorted(maps_dir.glob("*.ark"))]
    found += [(p.parent.name, p) for p in sorted(maps_dir.glob("ros/*/*.yaml"))]
    return found


def _summary(loaded: object) -> str:
    if isinstance(loaded, World):
        return (f"{len(loaded.places)} places, {len(loaded.obstacles)} obstacles, {len(loaded.doors)} doors, "
                f"{len(loaded.regions)} regions, {len(loaded.landmarks)} landmarks")
    from ark.world.raster import OccupancyRaster

    assert isinstance(loaded, OccupancyRaster)
    rows, cols = loaded.shape
    return f"{cols} x {rows} cells at {loaded.resolution:g} m"


def render_all(maps_dir: Path, out_dir: Path) -> list[MapResult]:
    """Load and render each bundled map; a failure is recorded, never raised."""
    from ark.cli.check import format_error
    from ark.world.loading import load_map
    from ark.world.render import render_map

    results: list[MapResult] = []
    for name, path in bundled_maps(maps_dir):
        try:
            loaded = load_map(path)
        except MapError as err:
            results.append(MapResult(path, name, False, format_error(err)))
            continue
        try:
            picture = render_map(loaded, out_dir / f"{name}.png")
        except (OSError, ValueError) as exc:  # an unwritable folder, or a map matplotlib cannot draw
            results.append(MapResult(path, name, False, f"cannot render: {exc}"))
            continue
        results.append(MapResult(path, name, True, _summary(loaded), picture))
    return results


def run(args: argparse.Namespace) -> int:
    """Validate and render the bundled maps; 0 when all succeed, 1 when any fails, 2 without a maps folder."""
    maps_dir: Path = args.maps
    if not maps_dir.is_dir():
        print(f"ark demo: error: no maps folder at {maps_dir}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    results = render_all(maps_dir, args.out)
    if not results:
        print(f"ark demo: error: no maps (*.ark, ros/*/*.yaml) in {maps_dir}", file=sys.stderr)
        return 1
    width = max(len(r.name) for r in results)
    for r in results:
        if r.ok:
            print(f"ok    {r.name.ljust(width)}  {r.detail}; wrote {r.picture}")
        else:
            print(f"FAIL  {r.name.ljust(width)}  {r.detail}")
    failed = sum(not r.ok for r in results)
    print(f"{len(results) - failed}/{len(results)} maps valid and rendered in {time.perf_counter() - start:.1f} s "
          f"(pictures in {args.out})")
    if failed:
        return 1
    if args.maps_only:
        return 0
    if not args.no_proofs:
        from ark.cli import main as ark_main

        print("\nark prove --check-report", flush=True)
        if ark_main(["prove", "--check-report"]) != 0:
            print("ark demo: the proofs did not all hold (see above)", file=sys.stderr)
            return 1
        print(flush=True)
    from ark.executor.demo import run_demo

    return run_demo(args.out / "task")
