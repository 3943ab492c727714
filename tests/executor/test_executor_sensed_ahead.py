"""EXEC-20, EXEC-25: an echo's blockage covers its arc, never the goal; echoes on the route ahead replan at once."""

from __future__ import annotations

import math

import pytest

from ark.executor.evidence import ARC_POINTS, Echo, arc
from ark.executor.planning import GridRoutePlanner
from ark.executor.supervisor import Outcome, SupervisorConfig
from ark.executor.task import run_in_process
from ark.params import RobotParams
from ark.planner.grid import Grid
from ark.sim.scenario import Box, Scenario
from ark.types import Pose
from ark.world.model import Door, Wall, World


def _hall(doors: tuple[Door, ...] = ()) -> World:
    """A 6 m x 3 m hall."""
    walls = (Wall("s", (0.0, 0.0), (6.0, 0.0)), Wall("e", (6.0, 0.0), (6.0, 3.0)),
             Wall("n", (6.0, 3.0), (0.0, 3.0)), Wall("w", (0.0, 3.0), (0.0, 0.0)))
    return World("hall", (0.0, 6.0), (0.0, 3.0), None, (), walls, (), (), doors)


def _echo(pose: Pose, bearing: float, r: float, p: RobotParams) -> Echo:
    a = pose.theta + bearing
    return Echo(bearing, r, 5.0, pose.x + (p.radius + r) * math.cos(a), pose.y + (p.radius + r) * math.sin(a))


def test_the_arc_spans_the_beam_at_the_echo_range(params: RobotParams) -> None:
    """EXEC-20: the arc's points lie at radius + range from the centre, across the beam's width, the axis among them."""
    pose = Pose(1.0, 1.0, 0.3)
    echo = _echo(pose, 0.5, 0.6, params)
    points = arc(pose, echo, params)
    assert len(points) == ARC_POINTS
    for x, y in points:
        assert math.hypot(x - pose.x, y - pose.y) == pytest.approx(params.radius + 0.6)
    angles = [math.atan2(y - pose.y, x - pose.x) - (pose.theta + 0.5) for x, y in points]
    assert min(angles) == pytest.approx(-params.sonar_beam_width / 2)
    assert max(angles) == pytest.approx(params.sonar_beam_width / 2)
    assert (echo.x, echo.y) == pytest.approx(points[ARC_POINTS // 2])


def test_a_sensed_blockage_covers_the_arc_and_spares_the_goal(params: RobotParams) -> None:
    """EXEC-2, EXEC-20: one disc per arc point; with the goal on the arc the discs on the goal's disc are left out."""
    grid = Grid.from_world(_hall(), resolution=0.05, headings=16)
    pose = Pose(1.0, 1.5, 0.0)
    echo = _echo(pose, 0.0, 0.5, params)
    far = GridRoutePlanner.for_grid(grid, (5.0, 1.5), params)
    _, blockage = far.sensed(pose, (echo,), None)
    assert blockage.kind == "sensed" and len(blockage.items) == ARC_POINTS and blockage.cells_removed > 0
    goal = arc(pose, echo, params)[0]  # the goal on the arc's first point
    on_goal = GridRoutePlanner.for_grid(grid, goal, params)
    new, spared = on_goal.sensed(pose, (echo,), None)
    kept = [item.center for item in spared.items]  # type: ignore[union-attr]
    assert 0 < len(kept) < ARC_POINTS
    assert all(math.dist(c, goal) > params.radius + grid.resolution for c in kept)
    assert new.plan(pose).ok  # the goal stays reachable


def test_an_oblique_echo_off_the_door_line_still_closes_the_door(params: RobotParams) -> None:
    """EXEC-2: a shut door met obliquely: the axis point lies short of the door line, beyond the door tolerance, but
    the beam's edge meets the door, so the blockage is the door, not a disc on free floor."""
    door = Door("d", (3.0, 1.0), (3.0, 2.0), "unknown")  # type: ignore[arg-type]
    world = _hall((door,))
    grid = Grid.from_world(world, resolution=0.05, headings=16)
    planner = GridRoutePlanner.for_grid(grid, (5.0, 1.5), params)
    pose = Pose(2.2, 0.6, 0.0)
    bearing = math.radians(60.0)
    # the nearest point of the door in a beam centred 60 degrees off its normal lies on the beam's edge (45 degrees)
    edge = bearing - params.sonar_beam_width / 2
    r = (3.0 - pose.x) / math.cos(edge) - params.radius
    echo = _echo(pose, bearing, r, params)
    assert 3.0 - echo.x > 0.2 and 1.0 < echo.y < 2.0  # the axis point: free floor, over the tolerance short of it
    _, blockage = planner.sensed(pose, (echo,), None)
    assert blockage.kind == "door" and blockage.door == "d"


def test_a_box_on_the_route_is_mapped_before_the_robot_must_turn(params: RobotParams) -> None:
    """EXEC-25: an unmodelled box across the route is a `sensed ahead` blockage with its echoes, the robot replans
    around it at once and reaches the goal with no BLOCKED, no stall and no contact."""
    world = _hall()
    start, goal = Pose(0.8, 1.5, 0.0), Pose(5.2, 1.5, 0.0)
    scenario = Scenario(start=(start.x, start.y, 0.0), world=world,
                        boxes=(Box("crate", (3.0, 1.5), (0.4, 0.6), 0.0),))
    run = run_in_process(world, start, goal, params, scenario=scenario,
                         config=SupervisorConfig(concurrent=False, sense_ahead=True))
    r = run.result
    assert r.outcome is Outcome.SUCCESS, r.reason
    ahead = [p for p in r.replans if p.cause == "sensed ahead"]
    assert ahead and all(p.blockage.evidence for p in ahead)
    assert all(math.hypot(e.x - 3.0, e.y - 1.5) < 0.8 for p in ahead for e in p.blockage.evidence)
    assert not r.recoveries and all(p.cause == "sensed ahead" for p in r.replans)
    assert not [e for e in run.log.events if e["kind"] == "failure"]
    assert run.session.contacts == 0


def test_a_box_beside_the_route_adds_nothing(params: RobotParams) -> None:
    """EXEC-25: echoes of a box well off the route ahead change neither the map nor the plan."""
    world = _hall()
    start, goal = Pose(0.8, 0.8, 0.0), Pose(5.2, 0.8, 0.0)
    scenario = Scenario(start=(start.x, start.y, 0.0), world=world, boxes=(Box("crate", (3.0, 2.5), (0.4, 0.4), 0.0),))
    run = run_in_process(world, start, goal, params, scenario=scenario,
                         config=SupervisorConfig(concurrent=False, sense_ahead=True))
    assert run.result.outcome is Outcome.SUCCESS, run.result.reason
    assert run.result.replans == () and run.result.recoveries == ()
