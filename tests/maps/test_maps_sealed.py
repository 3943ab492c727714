"""The bundled maps' geometry: sealed walls, the York lab's routes, door widths, corridor widths.

The maps are rasterised here at 0.05 m, independently of the planner: a cell is blocked when its centre
lies within ``clearance`` of a wall, a cylinder or a closed door. With a clearance of 0.75 cells a wall is
a 4-connected barrier, so a flood fill that crosses it found a real gap; with the robot's radius as the
clearance a flood fill that passes an opening proves the robot's centre fits through it.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from matplotlib.path import Path as PolyPath
from scipy import ndimage

import ark.params
from ark.world.model import World
from ark.world.parser import load_world

MAPS = Path(__file__).resolve().parents[2] / "maps"
RES = 0.05
THIN = 0.75 * RES  # a wall drawn this thick has no 4-connected leak


@cache
def _world(name: str) -> World:
    return load_world(MAPS / name)


def _segment_distance(px: np.ndarray, py: np.ndarray, a: tuple[float, float], b: tuple[float, float]) -> np.ndarray:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0)
    return np.hypot(px - ax - t * dx, py - ay - t * dy)


class Grid:
    """Blocked cells of a world at ``RES``; door states as given, ``closed``/``opened`` override them."""

    def __init__(self, world: World, clearance: float, *, closed: Iterable[str] = (), opened: Iterable[str] = (),
                 blocked_regions: Iterable[str] = (), all_doors_open: bool = False) -> None:
        self.world = world
        self.x0, self.y0 = world.x_range[0], world.y_range[0]
        cols = round(world.width / RES)
        rows = round(world.height / RES)
        px, py = np.meshgrid(self.x0 + (np.arange(cols) + 0.5) * RES, self.y0 + (np.arange(rows) + 0.5) * RES)
        blocked = np.zeros((rows, cols), dtype=bool)
        closed, opened = set(closed), set(opened)
        segments = [(w.start, w.end) for w in world.walls]
        for d in world.doors:
            is_closed = d.name in closed or (d.state == "closed" and d.name not in opened and not all_doors_open)
            if is_closed:
                segments.append((d.start, d.end))
        for a, b in segments:
            box = self._box(min(a[0], b[0]), max(a[0], b[0]), min(a[1], b[1]), max(a[1], b[1]), clearance)
            blocked[box] |= _segment_distance(px[box], py[box], a, b) <= clearance
        for c in world.cylinders:
            reach = c.radius + clearance
            box = self._box(c.center[0], c.center[0], c.center[1], c.center[1], reach)
            blocked[box] |= np.hypot(px[box] - c.center[0], py[box] - c.center[1]) <= reach
        pts = np.column_stack([px.ravel(), py.ravel()])
        for r in world.regions:
            if r.name in set(blocked_regions):
                blocked |= PolyPath(r.polygon).contains_points(pts).reshape(rows, cols)
        self.blocked = blocked
        self.labels, _ = ndimage.label(~blocked)

    def _box(self, xlo: float, xhi: float, ylo: float, yhi: float, pad: float) -> tuple[slice, slice]:
        """The cells whose centres may lie within ``pad`` of the box (only these need a distance test)."""
        def span(lo: float, hi: float, origin: float) -> slice:
            return slice(max(0, int((lo - pad - origin) / RES) - 1), int((hi + pad - origin) / RES) + 2)

        return span(ylo, yhi, self.y0), span(xlo, xhi, self.x0)

    def cell(self, x: float, y: float) -> tuple[int, int]:
        return int((y - self.y0) / RES), int((x - self.x0) / RES)

    def component(self, x: float, y: float) -> int:
        label = int(self.labels[self.cell(x, y)])
        assert label != 0, f"({x}, {y}) is inside an obstacle"
        return label

    def connected(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        return self.component(*a) == self.component(*b)

    def place(self, name: str) -> tuple[float, float]:
        p = self.world.place(name)
        return p.x, p.y

    def reaches(self, a: str, b: str) -> bool:
        return self.connected(self.place(a), self.place(b))

    def distance(self, a: str, b: str) -> float:
        """Length in metres of the shortest 4-connected path of free cells (inf when there is none)."""
        start, goal = self.cell(*self.place(a)), self.cell(*self.place(b))
        rows, cols = self.blocked.shape
        seen = np.full(self.blocked.shape, -1, dtype=np.int64)
        seen[start] = 0
        queue = deque([start])
        while queue:
            r, c = queue.popleft()
            if (r, c) == goal:
                return float(seen[r, c]) * RES
            for nr, nc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
                if 0 <= nr < rows and 0 <= nc < cols and seen[nr, nc] < 0 and not self.blocked[nr, nc]:
                    seen[nr, nc] = seen[r, c] + 1
                    queue.append((nr, nc))
        return float("inf")


@pytest.fixture(scope="module")
def robot_radius() -> float:
    return ark.params.load().radius


YORK = "york-lab.ark"


def test_york_building_is_sealed() -> None:
    """MAPS-2: with every door open and thin walls, nothing inside the building connects to the outside."""
    g = Grid(_world(YORK), THIN, all_doors_open=True)
    outside = (22.7, 12.2)
    for p in _world(YORK).places:
        assert not g.connected((p.x, p.y), outside), p.name


def test_york_lab_door_is_the_only_way_out() -> None:
    """MAPS-3: closing lab_door (every other door open, thin walls) leaves RoboticsLab reaching no other place."""
    g = Grid(_world(YORK), THIN, closed={"lab_door"}, all_doors_open=True)
    others = [p.name for p in _world(YORK).places if p.name != "RoboticsLab" and g.reaches("RoboticsLab", p.name)]
    assert others == []
    open_g = Grid(_world(YORK), THIN, all_doors_open=True)
    assert open_g.reaches("RoboticsLab", "Jenkin")


def test_york_ramp_is_on_the_only_route() -> None:
    """MAPS-3: treating the ramp as a wall cuts the lab (and the ramp's foot) off from the hallway."""
    world = _world(YORK)
    (ramp,) = [r for r in world.regions if r.kind == "ramp"]
    assert 2.5 <= ramp.cost <= 3.5
    g = Grid(world, THIN, blocked_regions={ramp.name}, all_doors_open=True)
    assert g.reaches("RoboticsLab", "RampFoot")
    assert not g.reaches("RoboticsLab", "Hallway")


def test_york_robot_reaches_places_by_door_state(robot_radius: float) -> None:
    """MAPS-4: with the robot's radius as clearance, open and unknown doors pass it and closed ones stop it."""
    g = Grid(_world(YORK), robot_radius)
    reached = {p.name for p in _world(YORK).places if g.reaches("RoboticsLab", p.name)}
    assert reached == {p.name for p in _world(YORK).places} - {"Milios", "Bains"}
    assert _world(YORK).door("milios_door").state == "closed"
    assert Grid(_world(YORK), robot_radius, opened={"milios_door"}).reaches("RoboticsLab", "Milios")


def test_york_fire_door_has_a_longer_detour(robot_radius: float) -> None:
    """MAPS-4: the shortest lab-to-Jenkin route uses hall_fire_door; closed, a longer one via the common room."""
    world = _world(YORK)
    assert world.door("hall_fire_door").state == "unknown"
    via_door = Grid(world, robot_radius).distance("RoboticsLab", "Jenkin")
    detour = Grid(world, robot_radius, closed={"hall_fire_door"}).distance("RoboticsLab", "Jenkin")
    assert via_door < detour < float("inf")
    assert detour - via_door > 5.0
    no_common = Grid(world, robot_radius, closed={"hall_fire_door", "common_south_door"})
    assert not no_common.reaches("RoboticsLab", "Jenkin")


def test_york_corridors_are_wide() -> None:
    """MAPS-5: the hallway, ramp corridor, west cross corridor and north corridor are at least 1.5 m wide."""
    # every door closed but the fire door, which spans the hallway's full width
    g = Grid(_world(YORK), 0.74, closed={d.name for d in _world(YORK).doors} - {"hall_fire_door"})
    points = [(38.45, 17.5), (35.0, 20.5), (26.0, 20.5), (23.8, 23.5), (30.0, 26.2), (38.5, 26.2), (42.0, 20.5)]
    for p in points[1:]:
        assert g.connected(points[0], p), p


def test_york_keeps_figure1() -> None:
    """MAPS-5: Figure 1's bounds, elevation, walls boundary2/boundary6 and places Elevator/RoboticsLab are kept."""
    world = _world(YORK)
    fig1 = load_world(MAPS / "figure1.ark") if (MAPS / "figure1.ark").exists() else None
    assert world.x_range == (22.5, 45.5) and world.y_range == (12.0, 28.5) and world.elevation == (0.0, 2.2)
    assert world.place("Elevator") == replace(world.place("Elevator"), x=43.541718, y=23.182617)
    assert (world.place("RoboticsLab").x, world.place("RoboticsLab").y) == (33.43375, 17.05164)
    walls = {w.name: w for w in world.walls}
    assert walls["boundary2"].start == (39.849998, 25.200001) and walls["boundary2"].end == (39.849998, 21.4)
    assert walls["boundary6"].start == (38.496956, 12.395) and walls["boundary6"].end == (38.496956, 12.065001)
    if fig1 is not None:
        for w in fig1.walls:
            assert walls[w.name] == w
        for p in fig1.places:
            assert world.place(p.name) == p


def test_york_doors_and_names() -> None:
    """MAPS-5: lab_door is 0.9-1.0 m wide and open; every door is at least 0.9 m wide; the required places exist."""
    world = _world(YORK)
    lab = world.door("lab_door")
    width = float(np.hypot(lab.end[0] - lab.start[0], lab.end[1] - lab.start[1]))
    assert 0.9 <= width <= 1.0 and lab.state == "open"
    for d in world.doors:
        assert np.hypot(d.end[0] - d.start[0], d.end[1] - d.start[1]) >= 0.9, d.name
    for name in ("Jenkin", "Hallway", "CommonRoom", "Elevator", "RoboticsLab", "Wilkes", "Milios"):
        world.place(name)
    assert {m.kind for m in world.landmarks} >= {"sign", "dial"}


@pytest.mark.parametrize("name", ["york-lab.ark", "uoft-ai-lab.ark", "industrial-bay.ark", "maze.ark"])
def test_maps_sealed_and_places_connected(name: str, robot_radius: float) -> None:
    """MAPS-2: every bundled map is sealed (no place leaks to its edge); doors open, the robot reaches every place."""
    world = _world(name)
    thin = Grid(world, THIN, all_doors_open=True)
    edge = thin.labels[[0, -1], :].ravel().tolist() + thin.labels[:, [0, -1]].ravel().tolist()
    edge_labels = {int(v) for v in edge} - {0}
    for p in world.places:
        assert int(thin.labels[thin.cell(p.x, p.y)]) not in edge_labels, f"{p.name} leaks to the map's edge"
    g = Grid(world, robot_radius, all_doors_open=True)
    first = world.places[0].name
    for p in world.places:
        assert g.reaches(first, p.name), f"{p.name} unreachable from {first}"


def test_maze_start_reaches_goal_far_away(robot_radius: float) -> None:
    """MAPS-6: the maze's start and goal are connected for the robot, by a route much longer than the straight line."""
    world = _world("maze.ark")
    g = Grid(world, robot_radius)
    d = g.distance("MazeStart", "MazeGoal")
    a, b = world.place("MazeStart"), world.place("MazeGoal")
    assert float(np.hypot(a.x - b.x, a.y - b.y)) * 1.5 < d < float("inf")


def test_maps2_sealing_check_finds_a_gap() -> None:
    """MAPS-2: the sealing check is not vacuous: without one exterior wall the York lab leaks to the outside."""
    world = _world(YORK)
    leaky = replace(world, obstacles=tuple(o for o in world.obstacles if o.name != "ext_north"))
    g = Grid(leaky, THIN, all_doors_open=True)
    assert g.connected(g.place("NorthCorridor"), (22.7, 28.3))
    # and a door narrowed below the robot's diameter stops the robot
    narrow = replace(world, obstacles=(*world.obstacles, replace(world.walls[0], name="plug",
                                                                   start=(37.5, 15.0), end=(37.5, 15.7))))
    assert not Grid(narrow, ark.params.load().radius).reaches("RoboticsLab", "Hallway")


def test_maps6_maze_is_the_generator_output() -> None:
    """MAPS-6: maps/maze.ark is exactly what maps/tools/make_maze.py writes for its recorded seed."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_maze_tool", MAPS / "tools" / "make_maze.py")
    assert spec is not None and spec.loader is not None
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    text = (MAPS / "maze.ark").read_text()
    seed = int(text.split("--seed ", 1)[1].split(";", 1)[0])
    assert tool.render(seed) == text
    assert tool.render(seed + 1) != text
