"""Plans on the real ROS map_server maps are certified like any other; unknown cells are occupied by default."""

from __future__ import annotations

import numpy as np
import pytest
from planner_worlds import ROS

import ark
from ark.planner.grid import Grid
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
    with pytest.raises(ark.InvalidArgument):
        Grid.from_raster(raster, resolution=0.07)
