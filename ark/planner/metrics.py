"""Metrics: how a :class:`~ark.planner.grid.Grid` becomes a weighted :class:`~ark.planner.lattice.LatticeSpec`.

Every forward move from cell a to cell b along heading k costs ``step_cost[k] * (w(a) + w(b)) / 2`` and every
rotation step costs ``turn_cost``; the metrics differ only in ``step_cost``, ``w`` and ``turn_cost``:

- ``steps`` (the paper's breadth-first search): every move costs 1 (``w = 1``, regions ignored).
- ``shortest``: ``step_cost[k]`` is the move's length in metres, ``w = region_cost`` (ramps, rough floor,
  unknown doors multiply forward cost), ``turn_cost`` defaults to the arc the robot's rim travels in one
  heading step, ``radius * 2*pi / K``.
- ``clearance``: as ``shortest`` with ``w = region_cost * (1 + alpha * exp(-beta * max(0, d - radius)))``
  where ``d`` is the distance field: Nav2's exponential inflation decay (its ``cost_scaling_factor`` is
  ``beta``) added to the length, so a path trades ``alpha`` metres of length per metre near a wall.
- ``uncertainty``: the paper's metric, exactly (:mod:`ark.planner.uncertainty`: the distance driven since the last
  camera fix, carried in the search's labels); its lattice is the ``shortest`` one, its secondary cost.
- ``uncertainty-bound``: a cheaper lower bound on it. A *fix cell* is a cell that some landmark sees: within
  ``fix_range`` (default: the sonar's maximum range) and reached by a ray from the landmark before any occupied
  cell (rays half a cell apart at full range, quarter-cell steps); the start cell is a fix too (its pose is
  given). Odometry uncertainty grows linearly with the distance travelled since the last fix, so the field
  ``u(c)`` = Euclidean distance (m) from c to the nearest fix cell is a lower bound, in metres of dead
  reckoning, on the uncertainty any path has at c (sigma is ``u`` times the odometry drift rate, a constant
  factor that does not change the optimum). The planner minimises the maximum of ``u`` over every cell the
  path's centre passes through, and among those paths the ``shortest`` cost.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt
from scipy import ndimage

from ark.errors import InvalidArgument
from ark.params import load as load_params
from ark.planner.grid import Grid
from ark.planner.lattice import LatticeSpec, move_vectors, swept_offsets

__all__ = ["METRICS", "build_lattice", "fix_cells", "uncertainty_field"]

METRICS = ("steps", "shortest", "clearance", "uncertainty", "uncertainty-bound")

# Defaults of the clearance metric (dimensionless weight alpha, decay beta in 1/m; see the module docstring).
CLEARANCE_WEIGHT = 4.0
CLEARANCE_DECAY = 5.0

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@numba.njit(cache=True, nogil=True)
def _visible_from(occupied: BoolArray, lr: float, lc: float, reach: float, out: BoolArray) -> None:  # pragma: no cover
    """Mark the cells within ``reach`` cells of (lr, lc) that a ray from it reaches before any occupied cell.

    Rays leave every ``0.5 / reach`` radians (half a cell apart at full reach) and step a quarter cell. The
    landmark's own cell may be occupied (a dial on a wall): rays start outside it.
    """
    rows, cols = occupied.shape
    n_rays = math.ceil(2.0 * math.pi * reach / 0.5) + 1
    n_steps = math.ceil(reach * 4.0)
    home_r = math.floor(lr + 0.5)
    home_c = math.floor(lc + 0.5)
    for i in range(n_rays):
        a = 2.0 * math.pi * i / n_rays
        dr = math.sin(a) * 0.25
        dc = math.cos(a) * 0.25
        for j in range(n_steps + 1):
            r = math.floor(lr + j * dr + 0.5)
            c = math.floor(lc + j * dc + 0.5)
            if r < 0 or r >= rows or c < 0 or c >= cols:
                break
            if occupied[r, c]:
                if r == home_r and c == home_c:
                    continue
                break
            out[r, c] = True


def fix_cells(grid: Grid, fix_range: float | None = None) -> BoolArray:
    """Cells from which some landmark is within ``fix_range`` metres with line of sight."""
    reach_m = load_params().sonar_max_range if fix_range is None else fix_range
    out = np.zeros(grid.shape, dtype=bool)
    occupied = grid.occupied
    for x, y in grid.landmarks:
        lc = (x - grid.origin[0]) / grid.resolution
        lr = (y - grid.origin[1]) / grid.resolution
        _visible_from(occupied, float(lr), float(lc), float(reach_m / grid.resolution), out)
    return out


def uncertainty_field(grid: Grid, start_cell: tuple[int, int], fix_range: float | None = None) -> FloatArray:
    """``u(c)``: metres from c to the nearest fix cell (the start cell counts as a fix)."""
    fixes = fix_cells(grid, fix_range)
    fixes[start_cell] = True
    u: FloatArray = ndimage.distance_transform_edt(~fixes) * grid.resolution
    return u


def build_lattice(
    grid: Grid,
    metric: str,
    *,
    start_cell: tuple[int, int] | None = None,
    turn_cost: float | None = None,
    clearance_weight: float = CLEARANCE_WEIGHT,
    clearance_decay: float = CLEARANCE_DECAY,
    fix_range: float | None = None,
) -> LatticeSpec:
    """The weighted lattice of ``grid`` under ``metric`` (``start_cell`` is needed for ``uncertainty-bound``)."""
    if metric not in METRICS:
        raise InvalidArgument(f"unknown metric {metric!r} (choose from {', '.join(METRICS)})")
    K = grid.headings
    vecs = move_vectors(K)
    swept, swept_n = swept_offsets(K)
    if metric == "steps":
        return LatticeSpec(grid.free_bits, np.ones(grid.shape), np.ones(K), 1.0, vecs, swept, swept_n)
    if turn_cost is None:
        turn_cost = grid.robot_radius * 2 * math.pi / K
    if not (math.isfinite(turn_cost) and turn_cost > 0):
        raise InvalidArgument(f"turn_cost must be a positive number of metres, got {turn_cost!r}")
    step = np.hypot(vecs[:, 0], vecs[:, 1]).astype(np.float64) * grid.resolution
    weight = grid.region_cost
    bottleneck = None
    if metric == "clearance":
        if clearance_weight < 0 or clearance_decay <= 0:
            raise InvalidArgument("clearance_weight must be >= 0 and clearance_decay > 0")
        near = np.exp(-clearance_decay * np.maximum(0.0, grid.dist - grid.robot_radius))
        weight = grid.region_cost * (1.0 + clearance_weight * near)
    elif metric == "uncertainty-bound":
        if start_cell is None:
            raise InvalidArgument("the uncertainty-bound metric needs the start cell")
        bottleneck = uncertainty_field(grid, start_cell, fix_range)
    weight = np.ascontiguousarray(weight)
    return LatticeSpec(grid.free_bits, weight, step, float(turn_cost), vecs, swept, swept_n, bottleneck)
