"""Nav2 costmap-filter masks: keepout zones and percent speed limits, from map_server files (PLAN-17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ark
from ark.cli import main
from ark.planner.grid import Grid
from ark.world import rosmap

RES = 0.05


def _write_pgm(path: Path, grey: np.ndarray) -> None:
    """``grey`` (rows, cols; row 0 the bottom of the map) as a binary PGM, top row first."""
    rows, cols = grey.shape
    path.write_bytes(f"P5\n{cols} {rows}\n255\n".encode() + np.ascontiguousarray(grey[::-1], np.uint8).tobytes())


def _write_map(folder: Path, name: str, grey: np.ndarray, origin: tuple[float, float], *, res: float = RES,
               mode: str = "trinary", thresholds: tuple[float, float] = (0.65, 0.196)) -> Path:
    _write_pgm(folder / f"{name}.pgm", grey)
    yaml = folder / f"{name}.yaml"
    yaml.write_text(f"image: {name}.pgm\nresolution: {res}\norigin: [{origin[0]}, {origin[1]}, 0.0]\nnegate: 0\n"
                    f"occupied_thresh: {thresholds[0]}\nfree_thresh: {thresholds[1]}\nmode: {mode}\n")
    return yaml


@pytest.fixture()
def two_ways(tmp_path: Path) -> Path:
    """A 3 m x 2 m room split by a wall with a gap near each end; the plans below run across it."""
    grey = np.full((40, 60), 254, dtype=np.uint8)
    grey[[0, -1], :] = grey[:, [0, -1]] = 0
    grey[:, 29:31] = 0
    grey[4:12, 29:31] = 254  # the southern gap, on the direct route
    grey[28:36, 29:31] = 254  # the northern gap
    return _write_map(tmp_path, "map", grey, (-1.5, -1.0))


def _plan(map_yaml: Path, **kw: object) -> ark.PlanResult:
    raster = rosmap.load(map_yaml)
    return ark.plan(raster, (-1.0, -0.6), (1.0, -0.6), headings=8, footprint=0.12, **kw)  # type: ignore[arg-type]


def _zone(shape: tuple[int, int], value: int) -> np.ndarray:
    """A mask over the whole map: value in a block covering the southern gap, white (0) elsewhere."""
    grey = np.full(shape, 255, dtype=np.uint8)
    grey[0:16, 24:36] = value
    return grey


def test_plan_17_keepout_forbids_every_pose_and_the_plan_detours(two_ways: Path) -> None:
    """PLAN-17: keepout cells are occupied for the whole footprint; the plan takes the northern gap, certified."""
    free = _plan(two_ways)
    mask = _write_map(two_ways.parent, "keepout", _zone((40, 60), 0), (-1.5, -1.0))
    kept = _plan(two_ways, keepout=mask)
    assert free.ok and kept.ok and kept.checked and kept.cost > free.cost + 1.0
    keep = rosmap.load_mask(mask).values >= 100
    assert keep.sum() == 16 * 12 and kept.grid.occupied[keep].all()
    centres = np.array([[p.x, p.y] for p in kept.poses])
    rows, cols = np.nonzero(keep)
    cells = np.stack([-1.5 + (cols + 0.5) * RES, -1.0 + (rows + 0.5) * RES], axis=1)
    gap = np.abs(centres[:, None, :] - cells[None, :, :]) - RES / 2  # centre to each keepout square
    dist = np.hypot(*np.maximum(gap, 0.0).transpose(2, 0, 1))
    assert dist.min() >= 0.12  # no pose's footprint touches a keepout cell


def test_plan_17_speed_mask_multiplies_forward_cost_nav2_percent_semantics(two_ways: Path) -> None:
    """PLAN-17: with Nav2's tutorial coefficients (base 100, multiplier -1) a 70 % grey zone (value 70) limits
    speed to 30 %: forward cost there is 100 / 30 times; the plan weighs it like a region cost, certified."""
    mask = _write_map(two_ways.parent, "speed", _zone((40, 60), round(255 * 0.3)), (-1.5, -1.0), mode="scale",
                      thresholds=(1.0, 0.0))
    values = rosmap.load_mask(mask).values
    assert set(np.unique(values).tolist()) == {0, 70}
    grid = Grid.from_raster(rosmap.load(two_ways), headings=8, footprint=0.12).with_speed_mask(rosmap.load_mask(mask))
    assert np.allclose(grid.region_cost[values == 70], 100 / 30) and (grid.region_cost[values == 0] == 1).all()
    slow = _plan(two_ways, speed_mask=mask)
    free = _plan(two_ways)
    assert slow.ok and slow.checked and free.cost < slow.cost
    # a mild limit (base 100, multiplier -0.1: 93 %) is not worth the detour: same route, dearer
    mild = _plan(two_ways, speed_mask=mask, speed_multiplier=-0.1)
    assert mild.ok and mild.checked and mild.length_m == pytest.approx(free.length_m)
    assert free.cost < mild.cost < slow.cost


def test_plan_17_zero_limit_forbids_like_keepout(two_ways: Path) -> None:
    """PLAN-17: a limit of 0 % (a black speed-mask pixel with the tutorial's coefficients) stops the robot: the
    cells are forbidden."""
    mask = _write_map(two_ways.parent, "stop", _zone((40, 60), 0), (-1.5, -1.0), mode="scale", thresholds=(1.0, 0.0))
    keepout = _write_map(two_ways.parent, "keep", _zone((40, 60), 0), (-1.5, -1.0))
    assert _plan(two_ways, speed_mask=mask).cost == pytest.approx(_plan(two_ways, keepout=keepout).cost)


def test_plan_17_mask_resolution_and_origin(two_ways: Path) -> None:
    """PLAN-17: a mask at another resolution is resampled conservatively; a smaller mask placed on the map's
    cell grid covers only its cells; an origin off the grid is a clear error."""
    fine = np.kron(_zone((40, 60), 0), np.ones((2, 2), dtype=np.uint8))
    mask = _write_map(two_ways.parent, "fine", fine, (-1.5, -1.0), res=RES / 2)
    assert _plan(two_ways, keepout=mask).cost == pytest.approx(
        _plan(two_ways, keepout=_write_map(two_ways.parent, "same", _zone((40, 60), 0), (-1.5, -1.0))).cost)
    patch = np.zeros((16, 12), dtype=np.uint8)
    small = _write_map(two_ways.parent, "patch", patch, (-1.5 + 24 * RES, -1.0))
    grid = Grid.from_raster(rosmap.load(two_ways), headings=8, footprint=0.12)
    kept = grid.with_keepout(rosmap.load_mask(small))
    assert (kept.occupied & ~grid.occupied).sum() == (~grid.occupied[0:16, 24:36]).sum()
    off = _write_map(two_ways.parent, "off", patch, (-1.5 + 24.5 * RES, -1.0))
    with pytest.raises(ark.InvalidArgument, match="not on the map's cell grid"):
        grid.with_keepout(rosmap.load_mask(off))


def test_plan_17_cli_masks(two_ways: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """PLAN-17: ``ark plan --keepout`` / ``--speed-mask`` plan certified; a bad mask file exits 2 with its name."""
    mask = _write_map(two_ways.parent, "keepout", _zone((40, 60), 0), (-1.5, -1.0))
    args = ["plan", str(two_ways), "--from", "-1.0,-0.6", "--to", "1.0,-0.6", "--headings", "8"]
    assert main([*args, "--keepout", str(mask), "--speed-mask", str(mask)]) == 0
    assert "checked" in capsys.readouterr().out
    (two_ways.parent / "bad.yaml").write_text("image: nowhere.pgm\n")
    assert main([*args, "--keepout", str(two_ways.parent / "bad.yaml")]) == 2
    assert "bad.yaml" in capsys.readouterr().err


def test_plan_17_bundled_example_mask() -> None:
    """PLAN-17: the example keepout mask for the depot map loads and lands on its 3 m x 2 m block."""
    maps = Path(__file__).resolve().parents[2] / "maps"
    grid = Grid.from_raster(rosmap.load(maps / "ros" / "depot" / "depot.yaml"), resolution=0.1, headings=8)
    kept = grid.with_keepout(rosmap.load_mask(maps / "masks" / "depot_keepout.yaml"))
    added = kept.occupied & ~grid.occupied
    rows, cols = np.nonzero(added)
    assert added.sum() > 0 and rows.min() >= 60 and rows.max() < 80 and cols.min() >= 120 and cols.max() < 150
