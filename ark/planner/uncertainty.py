"""The paper's uncertainty metric, exactly: minimise the largest position uncertainty along the path, then length.

The robot's position uncertainty grows with the distance it drives since its last landmark fix (odometry drift
is proportional to distance; the drift rate is a constant factor that does not change the optimum, so uncertainty
is measured in metres of dead reckoning). A *fix* happens at a pose from which some landmark is acquirable by the
camera (:mod:`ark.world.visibility`: 2½-D line of sight, range, pan and tilt stops); the start is a fix too (its
pose is given). Because the value depends on the path and not only on the state reached, the search carries the
distance since the last fix in its labels (:mod:`ark.planner.labels`): first the least largest uncertainty
``B*`` over every path to the goal, then the cheapest ``shortest`` cost among paths whose uncertainty never
exceeds ``B*``, each phase with a certificate the independent checker verifies
(:mod:`ark.planner.label_certificate`).

The lower-bound metric that came before (the distance from each cell to the nearest fix cell, minimised as a
bottleneck) remains available as ``uncertainty-bound``: cheaper, but only a bound on this one.
"""

from __future__ import annotations

import time

import numpy as np
import numpy.typing as npt

from ark.params import load as load_params
from ark.planner.api import PlanResult
from ark.planner.goalset import move_lengths, solve, to_result
from ark.planner.grid import Grid
from ark.planner.label_certificate import LabelProblem
from ark.planner.lattice import LatticeSpec, heading_angles
from ark.world.visibility import Camera, acquirable, occluders

__all__ = ["cell_centres", "fix_states", "plan_exact"]

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


def cell_centres(grid: Grid) -> tuple[FloatArray, FloatArray]:
    """The x of each column's and the y of each row's cell centre."""
    rows, cols = grid.shape
    xs = grid.origin[0] + grid.resolution * np.arange(cols, dtype=np.float64)
    ys = grid.origin[1] + grid.resolution * np.arange(rows, dtype=np.float64)
    return xs, ys


def fix_states(grid: Grid, camera: Camera | None = None) -> BoolArray:
    """``out[k, r, c]``: some landmark of the grid's world is acquirable from the state (none without a world)."""
    out = np.zeros(grid.free.shape, dtype=bool)
    world = grid.world
    if world is None or not world.landmarks:
        return out
    cam = camera if camera is not None else Camera.from_params(load_params())
    occ = occluders(world)
    xs, ys = cell_centres(grid)
    heads = heading_angles(grid.headings)
    for lm in world.landmarks:
        out |= acquirable(occ, world, lm, cam, xs, ys, heads)
    return out


def plan_exact(
    grid: Grid,
    lattice: LatticeSpec,
    starts: IntArray,
    goal_cell: int,
    goal_k: int,
    *,
    verify: bool,
    timings: dict[str, float],
    t0: float,
    camera: Camera | None = None,
) -> PlanResult:
    """The exact ``uncertainty`` plan to one goal cell (heading ``goal_k``, -1 any) from free ``starts``."""
    t = time.perf_counter()
    goal = np.zeros(grid.free.shape, dtype=bool)
    r, c = divmod(goal_cell, grid.shape[1])
    if goal_k < 0:
        goal[:, r, c] = True
    else:
        goal[goal_k, r, c] = True
    problem = LabelProblem(lattice, starts, goal & lattice.free, fix_states(grid, camera), move_lengths(grid))
    timings["fixes"] = (time.perf_counter() - t) * 1e3
    t = time.perf_counter()
    cert = solve(problem, "uncertainty")
    timings["search"] = (time.perf_counter() - t) * 1e3
    return to_result(grid, lattice, "uncertainty", problem, cert, verify=verify, timings=timings, t0=t0)
