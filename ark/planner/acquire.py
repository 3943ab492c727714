"""``ark.plan_acquire``: plan to the cheapest pose from which a landmark can be acquired by the camera.

The paper's task "go and point the video sensor at dial 3" needs a path to *some* pose from which the dial is in
sight, not to a named place. The goal set is every free lattice state (cell centre, heading) from which the
landmark is acquirable (:func:`ark.world.visibility.acquirable`); the plan is optimal over that whole set under
any metric (:mod:`ark.planner.goalset`), and its certificate says so, or, when no such state can be reached, the
closed set of labelled states holds none of them, which proves the task cannot be done on the map::

    answer = ark.plan_acquire(world, "BayCentre", "dial_3", resolution=0.1)
    if answer.ok:
        answer.plan.subgoals(), answer.pose, answer.sight.pan, answer.sight.tilt
    else:
        answer.plan.reason, answer.plan.certificate       # e.g. unreachable, with its closed labelled set

Unknown landmark names raise :class:`~ark.errors.InvalidArgument` listing the known ones.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ark.errors import InvalidArgument
from ark.params import load as load_params
from ark.planner.api import Endpoint, PlanResult, _check_size, _resolve
from ark.planner.goalset import move_lengths, solve, to_result
from ark.planner.grid import Grid
from ark.planner.label_certificate import LabelCertificate, LabelProblem
from ark.planner.lattice import heading_angles, state_index
from ark.planner.metrics import METRICS, build_lattice
from ark.planner.uncertainty import cell_centres, fix_states
from ark.types import Pose
from ark.world.model import Landmark, World
from ark.world.visibility import Camera, Sight, acquirable, find_landmark, occluders, sight

__all__ = ["AcquirePlan", "acquire_goals", "plan_acquire"]

BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class AcquirePlan:
    """The answer to an acquisition request: the ``plan`` (an ``ark.PlanResult`` to the chosen pose), the
    ``landmark``, the ``pose`` reached (None without a plan), how to aim the camera there (``sight``) and how many
    lattice states could acquire it (``goal_states``)."""

    plan: PlanResult
    landmark: Landmark
    pose: Pose | None
    sight: Sight | None
    goal_states: int

    @property
    def ok(self) -> bool:
        """True when there is a checked plan to an acquiring pose."""
        return self.plan.ok


def acquire_goals(grid: Grid, landmark: Landmark, camera: Camera, exclude: Sequence[tuple[int, int]] = (), *,
                  margin: float = 0.0, heading_margin: float = 0.0) -> BoolArray:
    """The goal mask: free states of ``grid`` from which ``landmark`` is acquirable, less the ``exclude`` cells.

    With ``margin`` (metres) a state counts only if the landmark is acquirable, at its heading, from every cell
    centre within ``margin`` of it; with ``heading_margin`` (radians) the pan must stay that far inside its stops:
    a robot that stops within those tolerances of the planned pose can still acquire the landmark.
    """
    world = grid.world
    if world is None:
        raise InvalidArgument("acquiring a landmark needs a grid built from a world (elevations)")
    if heading_margin > 0:
        if 2 * heading_margin >= camera.pan_max - camera.pan_min:
            raise InvalidArgument("heading_margin leaves no pan range")
        camera = replace(camera, pan_min=camera.pan_min + heading_margin, pan_max=camera.pan_max - heading_margin)
    xs, ys = cell_centres(grid)
    goal = acquirable(occluders(world), world, landmark, camera, xs, ys, heading_angles(grid.headings))
    reach = math.floor(margin / grid.resolution + 1e-9)
    if reach > 0:
        offsets = np.arange(-reach, reach + 1)
        disc = np.hypot(offsets[:, None], offsets[None, :]) * grid.resolution <= margin + 1e-9
        for k in range(goal.shape[0]):
            goal[k] = ndimage.binary_erosion(goal[k], structure=disc, border_value=0)
    for r, c in exclude:
        goal[:, r, c] = False
    out: BoolArray = goal & grid.free
    return out


def plan_acquire(
    map_: World | Grid,
    start: Endpoint,
    landmark: str,
    *,
    metric: str = "shortest",
    resolution: float = 0.05,
    headings: int = 16,
    camera: Camera | None = None,
    exclude: Sequence[tuple[int, int]] = (),
    margin: float = 0.0,
    heading_margin: float = 0.0,
    verify: bool = True,
    max_states: int | None = None,
) -> AcquirePlan:
    """Plan from ``start`` to the cheapest lattice state from which ``landmark`` is acquirable (module docstring).

    ``map_`` is a world or a :class:`~ark.planner.Grid` built from one (its resolution and headings then apply);
    ``exclude`` lists (row, col) cells not to end in (poses from which acquisition was tried and failed);
    ``margin`` and ``heading_margin`` keep the goal set clear of the edge of visibility (:func:`acquire_goals`).
    """
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    if metric not in METRICS:
        raise InvalidArgument(f"unknown metric {metric!r} (choose from {', '.join(METRICS)})")
    if isinstance(map_, World):
        _check_size(map_, resolution, headings, max_states)
        grid = Grid.from_world(map_, resolution=resolution, headings=headings)
    elif isinstance(map_, Grid):
        grid = map_
    else:
        raise InvalidArgument(f"cannot plan an acquisition on a {type(map_).__name__}: give a World or a Grid")
    if grid.world is None:
        raise InvalidArgument("acquiring a landmark needs a grid built from a world (elevations)")
    world = grid.world
    lm = find_landmark(world, landmark)
    cam = camera if camera is not None else Camera.from_params(load_params())
    start_cell, start_k = _resolve(grid, start, "start")
    K = grid.headings
    heads = range(K) if start_k < 0 else (start_k,)
    starts = np.array([state_index(k, *start_cell, grid.shape) for k in heads] if start_cell else [], dtype=np.int64)
    lattice = build_lattice(grid, metric, start_cell=start_cell or (0, 0))
    goal = acquire_goals(grid, lm, cam, exclude, margin=margin, heading_margin=heading_margin)
    fix = fix_states(grid, cam) if metric == "uncertainty" else np.zeros(grid.free.shape, dtype=bool)
    timings["goals"] = (time.perf_counter() - t0) * 1e3
    free_starts = starts[grid.free.reshape(-1)[starts]] if len(starts) else starts
    problem = LabelProblem(lattice, starts, goal, fix, move_lengths(grid))
    t = time.perf_counter()
    if len(free_starts) == 0:
        cert = LabelCertificate("endpoint", 0, math.inf)
    else:
        problem = LabelProblem(lattice, free_starts, goal, fix, move_lengths(grid))
        cert = solve(problem, metric)
    timings["search"] = (time.perf_counter() - t) * 1e3
    result = to_result(grid, lattice, metric, problem, cert, verify=verify, timings=timings, t0=t0)
    if start_cell is None and not result.ok:
        result = _with_reason(result, "start-outside-map")
    pose = result.poses[-1] if result.ok else None
    aim = None
    if pose is not None:
        aim = sight(occluders(world), (pose.x, pose.y, pose.theta), lm, cam, world_for_defaults=world)
    return AcquirePlan(result, lm, pose, aim, int(goal.sum()))


def _with_reason(result: PlanResult, reason: str) -> PlanResult:
    return replace(result, reason=reason)
