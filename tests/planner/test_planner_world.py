"""The planner on worlds: rasterisation, footprint clearance, doors, regions, endpoints, cheap replans."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from planner_worlds import MAPS, ramp_choice, two_rooms

import ark
from ark.params import load as load_params
from ark.planner.grid import Grid
from ark.world.model import Cylinder, Wall, World
from ark.world.parser import load_world

RADIUS = load_params().radius


def _segment_distance(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def _clearance(world: World, p: tuple[float, float], closed: tuple[str, ...] = ()) -> float:
    """Exact distance from p to every wall, cylinder and closed door of the world."""
    best = math.inf
    for o in world.obstacles:
        if isinstance(o, Wall):
            best = min(best, _segment_distance(p, o.start, o.end))
        else:
            best = min(best, math.hypot(p[0] - o.center[0], p[1] - o.center[1]) - o.radius)
    for d in world.doors:
        if d.state == "closed" or d.name in closed:
            best = min(best, _segment_distance(p, d.start, d.end))
    return best


def _inside(p: tuple[float, float], poly: list[tuple[float, float]]) -> bool:
    """Whether p is strictly inside the convex polygon (vertices counter-clockwise)."""
    n = len(poly)
    edges = [(poly[i], poly[(i + 1) % n]) for i in range(n)]
    return all((q[0] - o[0]) * (p[1] - o[1]) - (q[1] - o[1]) * (p[0] - o[0]) > 0 for o, q in edges)


def _segment_meets_polygon(a: tuple[float, float], b: tuple[float, float], poly: list[tuple[float, float]]) -> bool:
    """Whether the segment a-b touches the convex polygon (crosses an edge or lies inside)."""
    def cross(o: tuple[float, float], p: tuple[float, float], q: tuple[float, float]) -> float:
        return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])

    if _inside(a, poly) or _inside(b, poly):
        return True
    n = len(poly)
    for i in range(n):
        c, d = poly[i], poly[(i + 1) % n]
        if cross(a, b, c) * cross(a, b, d) <= 0 and cross(c, d, a) * cross(c, d, b) <= 0:
            return True
    return False


def _assert_clear(result: ark.PlanResult, world: World, closed: tuple[str, ...] = ()) -> None:
    half_diag = result.grid.resolution * math.sqrt(2) / 2
    for pose in result.poses:
        assert _clearance(world, (pose.x, pose.y), closed) >= RADIUS - 1e-9, pose
    for a, b in zip(result.poses[:-1], result.poses[1:], strict=True):  # points between lattice poses
        for t in (0.25, 0.5, 0.75):
            p = (a.x + t * (b.x - a.x), a.y + t * (b.y - a.y))
            assert _clearance(world, p, closed) >= RADIUS - half_diag - 1e-9


@pytest.fixture(scope="module")
def york() -> World:
    return load_world(MAPS / "york-lab.ark")


@pytest.fixture(scope="module")
def york_grid(york: World) -> Grid:
    return Grid.from_world(york, resolution=0.05, headings=16)


def test_plan_1_rasterisation_marks_touched_cells() -> None:
    """PLAN-1: a wall occupies the cells its segment touches, a cylinder the cells its disc meets, nothing else."""
    items = (Wall("w", (0.25, 0.5), (1.25, 0.5)), Cylinder("c", (1.7, 0.3), 0.12))
    world = World("w", (0.0, 2.0), (0.0, 1.0), obstacles=items)
    grid = Grid.from_world(world, resolution=0.1, headings=4)
    rows, cols = np.nonzero(grid.occupied)
    cells = set(zip(rows.tolist(), cols.tolist(), strict=True))
    # y = 0.5 is the edge between rows 4 and 5; x 0.25..1.25 touches columns 2..12
    wall_cells = {(r, c) for r in (4, 5) for c in range(2, 13)}
    assert wall_cells <= cells
    disc = {(r, c) for r, c in cells if c >= 15}
    assert (3, 17) in disc and (2, 17) in disc and (4, 17) in disc and (3, 16) in disc and (3, 18) in disc
    def gap(r: int, c: int) -> float:
        return math.hypot(max(abs(0.05 + 0.1 * c - 1.7) - 0.05, 0), max(abs(0.05 + 0.1 * r - 0.3) - 0.05, 0))

    assert all(gap(r, c) <= 0.12 for r, c in disc)
    assert cells == wall_cells | disc


def test_plan_1_distance_field_is_exact_edt() -> None:
    """PLAN-1: the distance field is the Euclidean distance in metres to the nearest occupied cell (or the edge)."""
    world = World("w", (0.0, 3.0), (0.0, 3.0), obstacles=(Cylinder("c", (1.55, 1.55), 0.01),))
    grid = Grid.from_world(world, resolution=0.1, headings=4)
    assert grid.dist[15, 15] == 0.0
    assert grid.dist[15, 18] == pytest.approx(0.3)
    assert grid.dist[19, 19] == pytest.approx(0.4 * math.sqrt(2))
    assert grid.dist[0, 0] == pytest.approx(0.1)  # the cells just outside the map count as occupied


@pytest.mark.parametrize("name", ["york-lab", "uoft-ai-lab", "industrial-bay", "maze"])
def test_plan_2_bundled_map_plans_keep_footprint_clear(name: str) -> None:
    """PLAN-2 PLAN-8: on every bundled map, every pose of a certified plan keeps the footprint clear of every item."""
    world = load_world(MAPS / f"{name}.ark")
    first, last = world.places[0].name, world.places[-1].name
    if name == "maze":
        first, last = "MazeStart", "MazeGoal"
    res, heads = (0.05, 16) if name == "york-lab" else (0.1, 8)
    result = ark.plan(world, first, last, resolution=res, headings=heads)
    assert result.checked, result.reason
    if result.ok:
        _assert_clear(result, world)


def test_plan_2_polygon_footprint_is_clear_at_every_heading() -> None:
    """PLAN-2: a rectangular robot's corners stay clear of the walls at every pose of its plan."""
    rect = [(0.3, 0.15), (-0.3, 0.15), (-0.3, -0.15), (0.3, -0.15)]
    world = two_rooms()
    result = ark.plan(world, "West", "East", resolution=0.1, headings=8, footprint=rect)
    assert result.ok and result.checked
    for pose in result.poses:
        ct, st = math.cos(pose.theta), math.sin(pose.theta)
        poly = [(pose.x + ct * x - st * y, pose.y + st * x + ct * y) for x, y in rect]
        for o in world.obstacles:
            if isinstance(o, Wall):
                assert not _segment_meets_polygon(o.start, o.end, poly), (pose, o.name)
            else:
                gap = min(_segment_distance(o.center, poly[i], poly[(i + 1) % 4]) for i in range(4))
                assert gap > o.radius and not _inside(o.center, poly), (pose, o.name)
    circle = ark.plan(world, "West", "East", resolution=0.1, headings=8)
    assert circle.ok and result.grid.free.sum() < circle.grid.free.sum()  # the rectangle reaches farther
    assert not np.array_equal(result.grid.free[0], result.grid.free[2])  # and its free space depends on heading


def test_plan_2_york_lab_every_place_plan_is_clear(york: World, york_grid: Grid) -> None:
    """PLAN-2 PLAN-8: plans from the lab to every other place of york-lab are certified and keep the footprint clear."""
    for place in york.places:
        if place.name == "RoboticsLab":
            continue
        result = ark.plan(york_grid, "RoboticsLab", place.name)
        assert result.checked, (place.name, result.reason)
        if result.ok:
            _assert_clear(result, york)
        # exactly the offices behind closed doors are out of reach
        assert result.ok == (place.name not in ("Milios", "Bains")), (place.name, result.reason)


def test_plan_6_doors_closed_open_unknown(york: World, york_grid: Grid) -> None:
    """PLAN-6: the shortest route to Jenkin goes through the unknown fire door; closed, the longer route is taken;
    with the lab door closed no path exists, certified."""
    through = ark.plan(york_grid, "RoboticsLab", "Jenkin")
    assert through.ok and through.checked

    def crosses_fire_door(result: ark.PlanResult) -> bool:
        return any(
            (a.x - 32.0) * (b.x - 32.0) <= 0 and 19.6 < a.y < 21.4
            for a, b in zip(result.poses[:-1], result.poses[1:], strict=True)
            if (a.x, a.y) != (b.x, b.y)
        )

    assert crosses_fire_door(through)
    closed = ark.plan(york, "RoboticsLab", "Jenkin", closed_doors=["hall_fire_door"])
    assert closed.ok and closed.checked and closed.cost > through.cost
    assert not crosses_fire_door(closed)
    _assert_clear(closed, york, ("hall_fire_door",))
    sealed = ark.plan(york, "RoboticsLab", "Jenkin", closed_doors=["lab_door"])
    assert sealed.reason == "unreachable" and sealed.checked and not sealed.ok


def test_plan_6_unknown_door_costs_extra() -> None:
    """PLAN-6: an unknown door is passable at its stated extra cost; a closed one is a wall."""
    open_ = ark.plan(two_rooms("open"), "West", "East", resolution=0.1, headings=8)
    unknown = ark.plan(two_rooms("unknown"), "West", "East", resolution=0.1, headings=8)
    closed = ark.plan(two_rooms("closed"), "West", "East", resolution=0.1, headings=8)
    assert open_.ok and unknown.ok and unknown.cost > open_.cost
    assert unknown.length_m == pytest.approx(open_.length_m, abs=0.5)
    assert closed.reason == "unreachable"


def test_plan_7_regions_multiply_cost_and_are_avoided() -> None:
    """PLAN-7: of two equally long corridors the cheaper floor wins; the ramp is crossed once the other is blocked."""
    world = ramp_choice()
    grid = Grid.from_world(world, resolution=0.1, headings=8)
    flat = ark.plan(grid, "West", "East")
    assert flat.ok and all(p.y > 2.5 for p in flat.poses[5:-5])  # north, over the cheaper rough floor
    blocked = ark.plan(grid.with_obstacle(Wall("jam", (5.0, 3.5), (5.0, 5.0))), "West", "East")
    assert blocked.ok and blocked.checked and any(p.y < 1.5 for p in blocked.poses)
    assert blocked.cost > flat.cost
    steps = ark.plan(grid, "West", "East", metric="steps")  # steps ignores region costs
    assert steps.ok and steps.checked


def test_plan_7_york_ramp_only_where_required(york: World, york_grid: Grid) -> None:
    """PLAN-7: on york-lab the ramp is crossed (once) on routes out of the lab, never on routes that do not need it."""
    ramp = next(r for r in york.regions if r.kind == "ramp")
    xs = [x for x, _ in ramp.polygon]
    ys = [y for _, y in ramp.polygon]

    def on_ramp(result: ark.PlanResult) -> list[bool]:
        return [min(xs) <= p.x <= max(xs) and min(ys) <= p.y <= max(ys) for p in result.poses]

    out_of_lab = ark.plan(york_grid, "RoboticsLab", "Elevator")
    flags = on_ramp(out_of_lab)
    assert out_of_lab.checked and any(flags)
    runs = sum(1 for a, b in zip([False, *flags], flags, strict=False) if b and not a)
    assert runs == 1
    for a, b in (("Jenkin", "Elevator"), ("Hallway", "Bains"), ("CommonRoom", "Wilkes")):
        result = ark.plan(york_grid, a, b)
        if result.ok:
            assert not any(on_ramp(result)), (a, b)


def test_plan_11_endpoint_reasons(york_grid: Grid) -> None:
    """PLAN-11: outside the map, start or goal in collision are results with reasons, not exceptions."""
    assert ark.plan(york_grid, (0.0, 0.0), "Jenkin").reason == "start-outside-map"
    assert ark.plan(york_grid, "Jenkin", (100.0, 20.0)).reason == "goal-outside-map"
    assert ark.plan(york_grid, (31.8, 16.8), "Jenkin").reason == "start-in-collision"  # inside a pillar
    result = ark.plan(york_grid, "Jenkin", (31.8, 16.8))
    assert result.reason == "goal-in-collision" and result.checked and not result.poses
    with pytest.raises(ark.InvalidArgument):
        ark.plan(york_grid, "Nowhere", "Jenkin")
    with pytest.raises(ark.InvalidArgument):
        ark.plan(york_grid, "Jenkin", "Hallway", metric="fastest")


def test_plan_11_goal_heading_is_honoured() -> None:
    """PLAN-11: a goal with theta ends at that heading; without, any heading; the start heading is the given one."""
    world = two_rooms()
    with_theta = ark.plan(world, (1.0, 1.0, 0.0), (7.0, 3.0, 90.0), resolution=0.1, headings=8)
    assert with_theta.ok and with_theta.poses[-1].theta_deg == pytest.approx(90.0)
    assert with_theta.poses[0].theta_deg == pytest.approx(0.0)
    free_heading = ark.plan(world, (1.0, 1.0, 0.0), (7.0, 3.0), resolution=0.1, headings=8)
    assert free_heading.cost <= with_theta.cost


def test_plan_12_with_obstacle_equals_rebuild(york: World, york_grid: Grid) -> None:
    """PLAN-12: grid.with_obstacle gives exactly the grid rasterised with that obstacle, and replans avoid it."""
    block = Cylinder("blockage", (34.8, 20.5), 0.3)
    cheap = york_grid.with_obstacle(block)
    full = Grid.from_world(dataclasses.replace(york, obstacles=(*york.obstacles, block)), resolution=0.05, headings=16)
    assert np.array_equal(cheap.occupied, full.occupied)
    assert np.array_equal(cheap.free, full.free)
    assert np.allclose(cheap.dist, full.dist)
    before = ark.plan(york_grid, "RoboticsLab", "Jenkin")
    after = ark.plan(cheap, "RoboticsLab", "Jenkin")
    assert after.checked and after.cost >= before.cost
    assert all(math.hypot(p.x - 34.8, p.y - 20.5) >= 0.3 + RADIUS - 1e-9 for p in after.poses)


def test_plan_4_metrics_differ_as_documented() -> None:
    """PLAN-4: clearance paths keep farther from walls than shortest paths; steps counts moves."""
    world = two_rooms()
    short = ark.plan(world, "West", "East", resolution=0.1, headings=8)
    clear = ark.plan(world, "West", "East", resolution=0.1, headings=8, metric="clearance")
    steps = ark.plan(world, "West", "East", resolution=0.1, headings=8, metric="steps")
    assert short.ok and clear.ok and steps.ok
    assert clear.length_m >= short.length_m - 1e-9
    mean_d = [float(np.mean([r.grid.dist[r.grid.cell_of(p.x, p.y)] for p in r.poses])) for r in (short, clear)]  # type: ignore[index]
    assert mean_d[1] > mean_d[0]
    assert steps.cost == len(steps.poses) - 1


def test_plan_5_fix_cells_need_range_and_line_of_sight() -> None:
    """PLAN-5: a landmark fixes cells in range with a clear line of sight, not cells behind a wall or out of range."""
    from ark.planner.metrics import fix_cells, uncertainty_field
    from ark.world.model import Landmark

    world = World("fix", (0.0, 10.0), (0.0, 4.0), obstacles=(Wall("screen", (5.0, 0.0), (5.0, 4.0)),),
                  landmarks=(Landmark("dial", "dial", (2.0, 2.0)),))
    grid = Grid.from_world(world, resolution=0.1, headings=4)
    fixes = fix_cells(grid, fix_range=2.5)
    assert fixes[grid.cell_of(3.0, 2.0)] and fixes[grid.cell_of(0.5, 0.5)]  # type: ignore[index]
    assert not fixes[grid.cell_of(6.0, 2.0)]  # type: ignore[index]  # behind the screen
    assert not fixes[grid.cell_of(4.9, 3.9)]  # type: ignore[index]  # beyond 2.5 m
    u = uncertainty_field(grid, grid.cell_of(9.0, 2.0), fix_range=2.5)  # type: ignore[arg-type]
    assert u[grid.cell_of(9.0, 2.0)] == 0.0 and u[grid.cell_of(3.0, 2.0)] == 0.0  # type: ignore[index]
    assert u[grid.cell_of(7.0, 2.0)] == pytest.approx(2.0, abs=0.11)  # type: ignore[index]


def test_plan_5_uncertainty_prefers_the_route_past_landmarks() -> None:
    """PLAN-5: with two routes round an island, the uncertainty metric takes the one that passes the landmarks,
    even when it is longer; shortest takes the other."""
    from ark.world.model import Landmark, Place

    world = World(
        "routes",
        (0.0, 12.0),
        (0.0, 7.0),
        places=(Place("A", 1.0, 3.0), Place("B", 11.0, 3.0)),
        obstacles=(Wall("i_s", (2.5, 2.0), (9.5, 2.0)), Wall("i_n", (2.5, 5.0), (9.5, 5.0)),
                   Wall("i_w", (2.5, 2.0), (2.5, 5.0)), Wall("i_e", (9.5, 2.0), (9.5, 5.0))),
        landmarks=(Landmark("n1", "sign", (4.0, 6.9)), Landmark("n2", "sign", (8.0, 6.9))),
    )
    short = ark.plan(world, "A", "B", resolution=0.1, headings=8)
    safe = ark.plan(world, "A", "B", resolution=0.1, headings=8, metric="uncertainty-bound", fix_range=1.5)
    assert short.ok and safe.ok and safe.checked and safe.bottleneck is not None
    assert all(p.y < 5.0 for p in short.poses)  # the southern corridor is the shorter way
    assert any(p.y > 5.0 for p in safe.poses)   # the northern one passes the signs
    assert safe.length_m > short.length_m
    u = safe.lattice.bottleneck  # type: ignore[union-attr]
    assert u is not None
    worst_short = max(float(u[short.grid.cell_of(p.x, p.y)]) for p in short.poses)  # type: ignore[index]
    assert safe.bottleneck < worst_short


def test_plan_2_polygon_turns_in_place_keep_clear() -> None:
    """PLAN-2: a rectangular robot turning in place at a corridor corner sweeps no wall (every rotation's sweep,
    sampled densely, stays clear)."""
    rect = [(0.28, 0.12), (-0.28, 0.12), (-0.28, -0.12), (0.28, -0.12)]
    walls = (
        Wall("s", (0.0, 0.0), (4.0, 0.0)), Wall("e", (4.0, 0.0), (4.0, 4.0)),
        Wall("n", (0.0, 0.75), (3.25, 0.75)), Wall("w", (3.25, 0.75), (3.25, 4.0)),
    )
    world = World("corner", (0.0, 4.0), (0.0, 4.0), obstacles=walls)
    result = ark.plan(world, (0.5, 0.375, 0.0), (3.625, 3.5, 90.0), resolution=0.025, headings=8, footprint=rect)
    assert result.ok and result.checked
    turns = 0
    for a, b in zip(result.poses[:-1], result.poses[1:], strict=True):
        if (a.x, a.y) != (b.x, b.y):
            continue
        turns += 1
        delta = math.remainder(b.theta - a.theta, 2 * math.pi)
        for t in np.linspace(0.0, 1.0, 41):
            th = a.theta + t * delta
            ct, st = math.cos(th), math.sin(th)
            poly = [(a.x + ct * x - st * y, a.y + st * x + ct * y) for x, y in rect]
            assert not any(_segment_meets_polygon(w.start, w.end, poly) for w in walls), (a, th)
    assert turns >= 2


def test_plan_2_polygon_cannot_turn_where_only_the_sweep_hits() -> None:
    """PLAN-2: in a corridor where a rectangle fits at 45 and at 90 degrees but not in between, it is not allowed
    to turn from one to the other."""
    rect = [(0.28, 0.12), (-0.28, 0.12), (-0.28, -0.12), (0.28, -0.12)]
    # 0.605 m wide: the rectangle spans 0.566 m across at 45 degrees, 0.56 m at 90, 0.609 m at 66.8
    walls = (Wall("s", (0.0, 0.0025), (4.0, 0.0025)), Wall("n", (0.0, 0.6075), (4.0, 0.6075)))
    world = World("narrow", (0.0, 4.0), (0.0, 0.8), obstacles=walls)
    here = (3.005, 0.305)  # a cell centre at 0.01 m

    def clear(theta_deg: float) -> bool:
        th = math.radians(theta_deg)
        ct, st = math.cos(th), math.sin(th)
        poly = [(here[0] + ct * x - st * y, here[1] + st * x + ct * y) for x, y in rect]
        return not any(_segment_meets_polygon(w.start, w.end, poly) for w in walls)

    assert clear(45.0) and clear(90.0) and not clear(66.8)  # the end poses fit, the sweep between does not
    result = ark.plan(world, (0.505, 0.305, 0.0), (*here, 90.0), resolution=0.01, headings=8, footprint=rect)
    assert result.reason in ("unreachable", "goal-in-collision") and result.checked
