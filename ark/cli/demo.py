"""``ark demo``: the main job on the bundled maps.

1. Validate every bundled map and render each one to ``demo-out/<name>.png`` (the ``.ark`` files in
   ``maps/`` and the ROS map_server maps ``maps/ros/*/*.yaml``, rendered under their folder's name).
2. Run the end-to-end task of the paper's Figures 3 and 8 on ``york-lab.ark`` (RoboticsLab to Jenkin,
   occupancy metric, an unmodelled railing, a walking person, a shut fire door that forces a replan):
   see :mod:`ark.executor.demo`. ``--maps-only`` skips it.
3. Run the paper's own task "go and point the video sensor at dial 3" on ``industrial-bay.ark``
   (:mod:`ark.executor.acquire_demo`), drawn with its fix cells and the camera's frustum.
4. Before the tasks, discharge the proof obligations (``ark prove --check-report``), so the task's report
   states a proofs status checked in this run; ``--no-proofs`` skips them.

The exit code is 1 if any map fails or the task does not succeed, 2 if the maps folder does not exist.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import signal
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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


def render_all(maps_dir: Path, out_dir: Path, on_result: Callable[[MapResult], None] | None = None
               ) -> list[MapResult]:
    """Load and render each bundled map; a failure is recorded, never raised (``on_result`` hears of each)."""
    from ark.cli.check import format_error
    from ark.world.loading import load_map
    from ark.world.render import render_map

    def one(name: str, path: Path) -> MapResult:
        try:
            loaded = load_map(path)
        except MapError as err:
            return MapResult(path, name, False, format_error(err))
        try:
            picture = render_map(loaded, out_dir / f"{name}.png")
        except (OSError, ValueError) as exc:  # an unwritable folder, or a map matplotlib cannot draw
            return MapResult(path, name, False, f"cannot render: {exc}")
        return MapResult(path, name, True, _summary(loaded), picture)

    results: list[MapResult] = []
    for name, path in bundled_maps(maps_dir):
        results.append(one(name, path))
        if on_result is not None:
            on_result(results[-1])
    return results


def _step(number: int, total: int, what: str) -> None:
    print(f"\n[{number}/{total}] {what}", flush=True)


def _prove_with_progress() -> int:
    """``ark prove --check-report``, printing each obligation's result as it comes (they take half a minute)."""
    from ark.cli import prove

    parser = argparse.ArgumentParser()
    prove.add_arguments(parser)
    args = parser.parse_args(["--check-report"])
    started = time.perf_counter()
    terminal = sys.stdout  # progress goes here while prove's own table is captured below

    def progress(done: int, total: int, obligation: Any, outcome: Any) -> None:
        print(f"  [{done:>2}/{total}] {obligation.id:<22} {outcome.result:<8} "
              f"{time.perf_counter() - started:5.1f} s", file=terminal, flush=True)

    args.progress = progress
    table = io.StringIO()
    with contextlib.redirect_stdout(table):  # the per-obligation lines above already say what the table says
        code = prove.run(args)
    lines = table.getvalue().splitlines()
    summary = next((i for i, line in enumerate(lines) if re.match(r"\d+/\d+ obligations proved", line)), 0)
    print("\n".join(lines if code != 0 else lines[summary:]), flush=True)  # all of it when something failed
    return code


def run(args: argparse.Namespace) -> int:
    """Validate and render the bundled maps; 0 when all succeed, 1 when any fails, 2 without a maps folder."""
    maps_dir: Path = args.maps
    if not maps_dir.is_dir():
        print(f"ark demo: error: no maps folder at {maps_dir}", file=sys.stderr)
        return 2
    steps = 1 if args.maps_only else 3 if args.no_proofs else 4
    found = bundled_maps(maps_dir)
    if not found:
        print(f"ark demo: error: no maps (*.ark, ros/*/*.yaml) in {maps_dir}", file=sys.stderr)
        return 1
    # the proofs take most of the demo's time on their two workers; they begin now, beside the maps
    proving = None if args.maps_only or args.no_proofs else _Beside(_prove_with_progress)
    _step(1, steps, f"validate and render the {len(found)} bundled maps")
    width = max(len(name) for name, _ in found)

    def show(r: MapResult) -> None:
        if r.ok:
            print(f"ok    {r.name.ljust(width)}  {r.detail}; wrote {r.picture}", flush=True)
        else:
            print(f"FAIL  {r.name.ljust(width)}  {r.detail}", flush=True)

    start = time.perf_counter()
    results = render_all(maps_dir, args.out, show)
    failed = sum(not r.ok for r in results)
    print(f"{len(results) - failed}/{len(results)} maps valid and rendered in {time.perf_counter() - start:.1f} s "
          f"(pictures in {args.out})")
    if failed:
        if proving is not None:
            proving.cancel()
        return 1
    if not args.maps_only:
        compile_kernels()  # on the core the maps leave free, while the proofs go on
    if proving is not None:
        _step(2, steps, "discharge the proof obligations (ark prove --check-report, begun beside the maps)")
        if proving.show() != 0:
            print("ark demo: the proofs did not all hold (see above)", file=sys.stderr)
            return 1
    from ark.executor.demo import run_demo

    # the two tasks are independent: the dial-3 task runs on the second core while York's prints as it goes
    acquire = _Beside(lambda: _acquire_task(args.out / "task"))
    _step(steps - 1, steps, "the York lab task: plan, drive past a railing and a person, wait at the shut fire door, "
                            "replan")
    status = run_demo(args.out / "task")
    _step(steps, steps, "the paper's task on the industrial bay: go and point the camera at dial 3")
    return max(status, acquire.show())


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the jitted kernels both tasks run, in this process.

    The demo calls it while the proofs run, before it forks the dial-3 task, so the task inherits the compiled
    code: on a fresh checkout each task would otherwise compile its own copy of the planner's kernels (some
    15 s of CPU), side by side. Small plans of the tasks' own types compile the same specialisations.
    """
    import numpy as np

    import ark
    from ark.executor.acquire_demo import ACQUIRE_LANDMARK, ACQUIRE_MAP, ACQUIRE_START
    from ark.executor.demo import DEMO_MAP
    from ark.params import load
    from ark.planner.acquire import plan_acquire
    from ark.sim.sonar import SonarRing
    from ark.world.parser import load_world

    ark.plan(load_world(DEMO_MAP), "RoboticsLab", "Jenkin", metric="clearance", resolution=0.2)
    plan_acquire(load_world(ACQUIRE_MAP), ACQUIRE_START, ACQUIRE_LANDMARK, metric="clearance", resolution=0.4)
    SonarRing(load()).true_ranges(0.0, 0.0, 0.0, np.zeros((1, 4)), np.zeros((1, 3)), np.zeros(1, dtype=np.int64),
                                  np.zeros(1, dtype=np.int64))


def _acquire_task(out_dir: Path) -> int:
    from ark.executor.acquire_demo import run_acquire_demo

    return run_acquire_demo(out_dir)


class _Beside:
    """A step run in a forked child beside the one in front; what it prints is held until :meth:`show`.

    Its output goes to a temporary file that :meth:`show` copies to the terminal as it grows, until the child
    exits, so a step still running when shown reports its progress live. Where there is no fork, or one core,
    or stdout is not a file, the step runs inline when shown.
    """

    def __init__(self, step: Callable[[], int]) -> None:
        self._step = step
        self._pid = 0
        try:
            stdout = sys.stdout.fileno()
        except (AttributeError, OSError, ValueError):  # e.g. a captured stdout in a test
            return
        if not hasattr(os, "fork") or (os.cpu_count() or 1) < 2:
            return
        self._out = tempfile.TemporaryFile()  # noqa: SIM115 -- open until show() or cancel() has its last byte
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the child: stdout into the file; the exit status is the step's
            code = 1
            try:
                os.dup2(self._out.fileno(), stdout)
                code = step()
            except Exception as exc:  # reported by the parent's exit status; say what it was
                print(f"ark demo: error: {type(exc).__name__}: {exc}", file=sys.stderr)
            finally:
                sys.stdout.flush()
                os._exit(code)
        self._pid = pid

    def show(self) -> int:
        """Copy the step's output to stdout as it comes and return its exit status."""
        if not self._pid:
            return self._step()
        offset, status = 0, None
        while True:
            if status is None:
                pid, raw = os.waitpid(self._pid, os.WNOHANG)
                if pid:
                    status = os.waitstatus_to_exitcode(raw)
            chunk = os.pread(self._out.fileno(), 1 << 16, offset)
            offset += len(chunk)
            if chunk:
                sys.stdout.write(chunk.decode("utf-8", "replace"))
                sys.stdout.flush()
            elif status is not None:
                self._out.close()
                return status if status >= 0 else 1  # a negative status: killed by a signal
            else:
                time.sleep(0.05)

    def cancel(self) -> None:
        """Stop the step (its output is dropped)."""
        if self._pid:
            os.kill(self._pid, signal.SIGTERM)
            os.waitpid(self._pid, 0)
            self._out.close()
            self._pid = 0
