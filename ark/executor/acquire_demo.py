"""The paper's own task in the demo: "go and point the video sensor at dial 3" on ``maps/industrial-bay.ark``.

From the bay centre, the robot plans (occupancy metric) to the cheapest pose from which dial 3 (on the turbine
mock-up's north face) can be acquired over the floor clutter, drives there, pans and tilts the camera, and the
simulator checks against the true world that the dial is in view. :func:`draw_acquire` draws the run: the map,
the planned and the actual path, the fix cells (poses from which some landmark is acquirable: where the
uncertainty metric's dead reckoning resets), the goal set, and the camera's frustum at the end.
:func:`run_acquire_demo` writes ``acquire.png``, ``acquire-events.jsonl`` and ``acquire.json``.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from ark.executor.acquire import AcquireReport, run_acquire
from ark.params import load
from ark.types import Pose
from ark.world.model import World

__all__ = ["ACQUIRE_LANDMARK", "ACQUIRE_MAP", "ACQUIRE_START", "draw_acquire", "run_acquire_demo"]

ACQUIRE_MAP = Path(__file__).resolve().parents[2] / "maps" / "industrial-bay.ark"
ACQUIRE_START = "BayCentre"
ACQUIRE_LANDMARK = "dial_3"
_RESOLUTION = 0.1


def draw_acquire(world: World, report: AcquireReport, session: Any, out: str | Path, *,
                 title: str | None = None) -> Path:
    """Draw an acquisition run: paths, fix cells, goal set and the camera's frustum at the end."""
    from matplotlib.patches import Polygon

    from ark.planner.acquire import acquire_goals
    from ark.planner.grid import Grid
    from ark.planner.uncertainty import fix_states
    from ark.world.render import make_figure, save_figure
    from ark.world.visibility import Camera, find_landmark

    camera = Camera.from_params(session.params)
    fig, ax = make_figure(world, title=title or f"{world.landscape}: point the camera at {report.landmark}, "
                                                f"{report.outcome.value}")
    grid = Grid.from_world(world, resolution=0.25, headings=8)
    x0, y0 = grid.origin
    rows, cols = grid.shape
    extent = (x0 - grid.resolution / 2, x0 + (cols - 0.5) * grid.resolution,
              y0 - grid.resolution / 2, y0 + (rows - 0.5) * grid.resolution)
    fixes = fix_states(grid, camera).any(axis=0)
    goal = acquire_goals(grid, find_landmark(world, report.landmark), camera).any(axis=0)
    ax.imshow(np.where(fixes, 1.0, np.nan), origin="lower", extent=extent, cmap="Greens", vmin=0, vmax=2,
              alpha=0.35, zorder=1)
    ax.imshow(np.where(goal, 1.0, np.nan), origin="lower", extent=extent, cmap="Oranges", vmin=0, vmax=1.5,
              alpha=0.45, zorder=1)
    ax.plot([], [], color="#98df8a", lw=6, label="fix cells (some landmark acquirable)")
    ax.plot([], [], color="#fdae6b", lw=6, label=f"poses acquiring {report.landmark}")
    for r in report.rounds:
        for route in (q for q in r.routes if q.ok):
            ax.plot([p.x for p in route.poses], [p.y for p in route.poses], ls="--", lw=1.2, color="#1f77b4",
                    label="plan")
    if session.path:
        ax.plot([p[1] for p in session.path], [p[2] for p in session.path], color="black", lw=1.4,
                label="actual path")
    lm = find_landmark(world, report.landmark)
    ax.plot(*lm.position, marker="*", color="#d62728", markersize=12, zorder=8, label=report.landmark)
    if report.true_pose is not None and report.pan is not None:
        p = report.true_pose
        axis = p.theta + report.pan
        reach = min(camera.range, 1.3 * math.hypot(lm.position[0] - p.x, lm.position[1] - p.y))
        half = camera.hfov / 2
        corners = [(p.x, p.y), (p.x + reach * math.cos(axis - half), p.y + reach * math.sin(axis - half)),
                   (p.x + reach * math.cos(axis + half), p.y + reach * math.sin(axis + half))]
        ax.add_patch(Polygon(corners, closed=True, color="#d62728", alpha=0.25, zorder=6, label="camera frustum"))
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    ax.legend(unique.values(), unique.keys(), loc="upper right", fontsize=7)
    return save_figure(fig, out)


def run_acquire_demo(out_dir: str | Path = "demo-out") -> int:
    """Run the dial-3 task and write its outputs into ``out_dir``; 0 on SUCCESS, else 1."""
    from ark.world.parser import load_world

    t0 = time.monotonic()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    world = load_world(ACQUIRE_MAP)
    place = world.place(ACQUIRE_START)
    report, session = run_acquire(world, Pose(place.x, place.y, 0.0), ACQUIRE_LANDMARK, load(), metric="clearance",
                                  resolution=_RESOLUTION, log_path=out / "acquire-events.jsonl")
    figure = draw_acquire(world, report, session, out / "acquire.png")
    doc = report.to_json() | {"map": ACQUIRE_MAP.name, "from": ACQUIRE_START, "resolution_m": _RESOLUTION,
                              "wall_s": round(time.monotonic() - t0, 3)}
    (out / "acquire.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    aim = ("" if report.pan is None or report.tilt is None else
           f" from ({doc['pose'][0]:.2f}, {doc['pose'][1]:.2f}), pan {doc['pan_deg']:.1f} deg, "
           f"tilt {doc['tilt_deg']:.1f} deg")
    print(f"demo: point the camera at {ACQUIRE_LANDMARK}: {doc['outcome']} ({doc['reason']}){aim}, "
          f"t = {doc['time_s']:.1f} s, {doc['wall_s']:.1f} s wall; wrote {figure}")
    return 0 if report.outcome.value == "SUCCESS" else 1
