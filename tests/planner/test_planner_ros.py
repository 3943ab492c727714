"""Plans on the real ROS map_server maps are certified like any other; unknown cells are occupied by default."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planner_worlds import ROS

import ark
from ark.planner.grid import Grid
from ark.world.raster import OccupancyRaster
from ark.world.rosmap import load

MAPS = {
    "turtlebot3_world": ROS / "turtlebot3_world" / "map.yaml",
    "depot": ROS / "depot" / "depot.yaml",
    "aws_small_warehouse_002": ROS / "aws_small_warehouse_002" / "map.yaml",
}


def _far_free_cells(grid: Grid, seed: int) -> tuple[tuple[float, float], tuple[float, float]]:
    """Two free cells far apart, chosen with a fixed seed."""
    rows, cols = np.nonzero(grid.free[0])
    rng = np.random.default_rng(seed)
    i = rng.integers(len(rows))
    far = np.argsort(np.hypot(rows - rows[i], cols - cols[i]))[-max(1, len(rows) // 50):]
    j = far[rng.integers(len(far))]
    return grid.centre_of(int(rows[i]), int(cols[i])), grid.centre_of(int(rows[j]), int(cols[j]))


@pytest.mark.parametrize("name", sorted(MAPS))
def test_plan_14_ros_maps_plans_are_certified(name: str) -> None:
    """PLAN-14: on each real ROS map, plans between free cells come with a checked certificate (ok or no-path)."""
    raster = load(MAPS[name])
    resolution = 0.1 if raster.resolution <= 0.05 else None
    grid = Grid.from_raster(raster, resolution=resolution, headings=8)
    assert grid.source == raster.source
    for seed in (1, 2):
        a, b = _far_free_cells(grid, seed)
        result = ark.plan(grid, a, b)
        assert result.checked, (name, result.reason)
        assert result.reason in ("ok", "unreachable")
        for p in result.poses:
            assert grid.free[0][grid.cell_of(p.x, p.y)]  # type: ignore[index]


def test_plan_14_unknown_cells_occupied_unless_asked() -> None:
    """PLAN-14: unknown cells block by default; with the option, the planner may cross them."""
    raster = load(MAPS["turtlebot3_world"])
    strict = Grid.from_raster(raster, headings=8)
    loose = Grid.from_raster(raster, headings=8, unknown_as_occupied=False)
    assert strict.free.sum() < loose.free.sum()
    unknown_cell = np.argwhere(raster.unknown & ~strict.free[0] & loose.free[0])[0]
    assert not strict.free[0][tuple(unknown_cell)] and loose.free[0][tuple(unknown_cell)]


def _overlap_oracle(fine: np.ndarray, res: float, coarse_res: float) -> np.ndarray:
    """Cell by cell: a coarse cell is set when any fine cell its square overlaps with positive area is set,
    or when it reaches beyond the raster."""
    rows = int(np.ceil(fine.shape[0] * res / coarse_res - 1e-9))
    cols = int(np.ceil(fine.shape[1] * res / coarse_res - 1e-9))
    out = np.zeros((rows, cols), dtype=bool)
    for i in range(rows):
        for j in range(cols):
            y0, y1, x0, x1 = i * coarse_res, (i + 1) * coarse_res, j * coarse_res, (j + 1) * coarse_res
            if y1 > fine.shape[0] * res + 1e-9 or x1 > fine.shape[1] * res + 1e-9:
                out[i, j] = True
                continue
            for r in range(fine.shape[0]):
                for c in range(fine.shape[1]):
                    overlap = min(y1, (r + 1) * res) - max(y0, r * res) > 1e-9 and \
                        min(x1, (c + 1) * res) - max(x0, c * res) > 1e-9
                    out[i, j] |= bool(fine[r, c]) and overlap
    return out


@pytest.mark.parametrize("coarse", [0.05, 0.07, 0.1, 0.125, 0.03])
def test_plan_14_any_resolution_is_resampled_conservatively(coarse: float) -> None:
    """PLAN-14: a resolution that is not an integer multiple of the raster's is resampled conservatively, cell
    for cell as the overlap rule says; unknown cells follow the unknown policy."""
    from ark.planner.grid import resample

    rng = np.random.default_rng(int(coarse * 1000))
    fine = rng.random((17, 23)) < 0.08
    assert np.array_equal(resample(fine, 0.05, coarse), _overlap_oracle(fine, 0.05, coarse))
    unknown = rng.random(fine.shape) < 0.05
    raster = OccupancyRaster(fine, unknown & ~fine, 0.05, (-1.0, -2.0))
    strict = Grid.from_raster(raster, resolution=coarse, headings=4, footprint=0.01)
    loose = Grid.from_raster(raster, resolution=coarse, headings=4, footprint=0.01, unknown_as_occupied=False)
    assert np.array_equal(strict.occupied, _overlap_oracle(fine | unknown, 0.05, coarse))
    assert np.array_equal(loose.occupied, _overlap_oracle(fine, 0.05, coarse))
    assert strict.resolution == coarse and strict.origin == (-1.0 + coarse / 2, -2.0 + coarse / 2)


def test_plan_14_warehouse_plans_at_a_non_multiple_resolution() -> None:
    """PLAN-14: the 0.02 m warehouse map plans, certified, at 0.07 m."""
    raster = load(MAPS["aws_small_warehouse_002"])
    grid = Grid.from_raster(raster, resolution=0.07, headings=8)
    start, goal = _far_free_cells(grid, 3)
    result = ark.plan(grid, start, goal)
    assert result.checked and result.reason in ("ok", "unreachable")
    assert grid.shape == (math.ceil(1504 * 0.02 / 0.07 - 1e-9), math.ceil(1536 * 0.02 / 0.07 - 1e-9))
