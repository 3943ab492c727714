"""EXEC-20 (a filled doorway seen beside its jamb), EXEC-26 (sightings recalled at a failure), EXEC-19 (stalls close
a narrow passage at its sides)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import pytest
from executor_worlds import two_door_world

from ark.executor.evidence import echoes, unexplained
from ark.executor.planning import GridRoutePlanner, evidence_reach, passing_half_width
from ark.executor.simsession import SimSession
from ark.executor.supervisor import Supervisor, SupervisorConfig
from ark.params import RobotParams
from ark.planner.grid import Grid
from ark.sim.scenario import DoorSchedule, Scenario
from ark.types import Pose, Status
from ark.world.model import Cylinder, Wall, World

# 0.9 m from door_a's line (x = 4), 0.3 m below the top of its opening: the front cones span the opening and the
# corner of the wall above it, as a robot held by door transit off the door's centre line sees it
OBLIQUE = Pose(3.1, 1.7, 0.0)


def _ring(world: World, params: RobotParams, pose: Pose, door_a: str) -> tuple[float, ...]:
    """The simulated ring at ``pose`` with door_a ``door_a`` (door_b open)."""
    doors = (DoorSchedule("door_a", ((0.0, door_a),)), DoorSchedule("door_b", ((0.0, "open"),)))
    scenario = Scenario(start=(pose.x, pose.y, math.degrees(pose.theta)), world=world, doors=doors, noise=0.0)
    robot = SimSession.create(world, params, pose, scenario).robot
    for _ in range(round(3.0 / params.control_period)):  # a door slides to its scheduled state over a second or two
        robot.wait(params.control_period)
    return tuple(robot.read_sonar().ranges)


def _planner(world: World, params: RobotParams) -> GridRoutePlanner:
    return GridRoutePlanner.for_grid(Grid.from_world(world, resolution=0.05, headings=16), "Goal", params)


def test_a_shut_door_beside_its_jamb_is_evidence(params: RobotParams) -> None:
    """EXEC-20: the front echo of a shut door, with the wall beside it in the same cone a few centimetres farther,
    is within the generic tolerance of the map; the door's line explains it and the map does not, so it is
    evidence, and its blockage is the door. With the door open the same pose gives no evidence."""
    world = two_door_world()
    planner = _planner(world, params)
    shut = _ring(world, params, OBLIQUE, "closed")
    every = echoes(planner.grid, OBLIQUE, shut, params.sonar_bearings, params)
    assert unexplained(every, planner.grid, params, reach=evidence_reach(params)) == ()  # the case the rule is for
    found = planner.echoes(OBLIQUE, shut, params.sonar_bearings)
    assert 0.0 in [e.bearing for e in found]
    _, blockage = planner.sensed(OBLIQUE, found, None)
    assert blockage.kind == "door" and blockage.door == "door_a" and blockage.cells_removed > 0
    assert planner.echoes(OBLIQUE, _ring(world, params, OBLIQUE, "open"), params.sonar_bearings) == ()


def test_a_door_already_closed_is_no_evidence_again(params: RobotParams) -> None:
    """EXEC-20: once the planner holds door_a shut, the map explains the echo."""
    world = two_door_world()
    planner = _planner(world, params)
    shut = _ring(world, params, OBLIQUE, "closed")
    closed, _ = planner.sensed(OBLIQUE, planner.echoes(OBLIQUE, shut, params.sonar_bearings), None)
    assert closed.echoes(OBLIQUE, shut, params.sonar_bearings) == ()


START = Pose(1.5, 1.5, 0.0)  # facing the goal (6.5, 1.5) along the route


class TurnedAway:
    """A robot at START that drives with something ``ahead(t)`` on its front sonar for ``seen_s`` seconds, is then
    turned aside (the ring clear), and reports BLOCKED from ``blocked_at`` on."""

    def __init__(self, params: RobotParams, ahead: Sequence[float], seen_s: float, blocked_at: float) -> None:
        self.params, self.ahead, self.seen_s, self.blocked_at = params, ahead, seen_s, blocked_at
        self.pose, self.t, self.goals = START, 0.0, []  # type: list[Pose]

    def setpos(self, pose: Pose) -> None:
        self.pose = pose

    def getpos(self) -> Pose:
        return self.pose if self.t < self.seen_s else Pose(START.x, START.y, math.pi / 2)

    def setgoal(self, goals: Sequence[Pose]) -> None:
        self.goals = list(goals)

    def getstat(self) -> Status:
        return Status.BLOCKED if self.t >= self.blocked_at else Status.MOVING

    def now(self) -> float:
        return self.t

    def wait(self, seconds: float) -> None:
        self.t += seconds

    def sonar(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        p = self.params
        front = self.ahead[min(int(self.t / 0.5), len(self.ahead) - 1)] if self.t < self.seen_s else p.sonar_max_range
        return tuple(front if i == 0 else p.sonar_max_range for i in range(p.sonar_count)), p.sonar_bearings


def test_an_obstacle_sensed_before_the_robot_turned_away_is_the_blockage(params: RobotParams) -> None:
    """EXEC-26: an echo 0.4 m ahead on the route, seen for 2 s, then the robot turned aside and BLOCKED with a clear
    ring: the blockage is the sighting's arc (recalled, no patience wait), not a stall."""
    world = two_door_world()
    link = TurnedAway(params, [0.4], seen_s=2.0, blocked_at=6.0)
    result = Supervisor(params, SupervisorConfig(concurrent=False, max_replans=1)).run(_planner(world, params), link)
    assert result.recoveries == ()
    replan = result.replans[0]
    assert replan.recalled and replan.blockage.kind == "sensed" and replan.blockage.cells_removed > 0
    echo = replan.blockage.evidence[0]
    assert (echo.x, echo.y) == pytest.approx((START.x + params.radius + 0.4, START.y))
    assert replan.t < 6.0 + 1.0  # at the failure: the robot was not held for the patience wait


def test_a_passer_by_is_not_recalled(params: RobotParams) -> None:
    """EXEC-26: echoes on the route that never stay put (someone walking ahead) confirm no sighting: the failure is
    a stall, and the map is left alone."""
    world = two_door_world()
    link = TurnedAway(params, [0.4, 0.6, 0.8, 1.0], seen_s=2.0, blocked_at=6.0)
    result = Supervisor(params, SupervisorConfig(concurrent=False, max_replans=1)).run(_planner(world, params), link)
    assert result.replans == ()
    assert [r.kind for r in result.recoveries] == ["replan"]


def _partition() -> World:
    """A 6 m x 3 m hall split at x = 3 by a partition with a 0.6 m gap (y 1.2 to 1.8) and a 1 m one (y 2 to 3)."""
    walls = (Wall("s", (0.0, 0.0), (6.0, 0.0)), Wall("e", (6.0, 0.0), (6.0, 3.0)),
             Wall("n", (6.0, 3.0), (0.0, 3.0)), Wall("w", (0.0, 3.0), (0.0, 0.0)),
             Wall("low", (3.0, 0.0), (3.0, 1.2)), Wall("mid", (3.0, 1.8), (3.0, 2.0)))
    return World("partition", (0.0, 6.0), (0.0, 3.0), None, (), walls, (), (), ())


def test_stalls_close_the_narrow_passage_at_its_sides(params: RobotParams) -> None:
    """EXEC-19: the stalls_per_place-th stall in a gap narrower than avoid's flank rule lets the robot pass widens
    the surfaces beside the route to the passing berth: discs on the sensed walls (not on the free floor between
    them), and the replanned route takes the wider gap."""
    world = _partition()
    grid = Grid.from_world(world, resolution=0.05, headings=16)
    planner = GridRoutePlanner.for_grid(grid, (5.0, 1.5), params)
    pose = Pose(2.75, 1.5, 0.0)
    route = planner.plan(pose)
    assert route.ok and all(1.2 < q.y < 1.8 for q in route.poses if abs(q.x - 3.0) < 0.05)  # through the gap
    scenario = Scenario(start=(pose.x, pose.y, 0.0), world=world, noise=0.0)
    ring = tuple(SimSession.create(world, params, pose, scenario).robot.read_sonar().ranges)
    closed, blockage = planner.stalled(pose, route, 3, (ring, params.sonar_bearings))
    assert blockage.kind == "stalls" and blockage.stalls == 3 and blockage.evidence and blockage.cells_removed > 0
    half = passing_half_width(params)
    for item in blockage.items:
        assert isinstance(item, Cylinder) and item.radius == pytest.approx(half - params.radius)
        x, y = item.center
        assert min(abs(y - 1.2), abs(y - 1.8), math.hypot(x - 3.0, 0.0)) < 0.1  # on a wall of the gap
    after = closed.plan(pose)
    assert after.ok and any(q.y > 2.0 for q in after.poses if abs(q.x - 3.0) < 0.05)  # through the wide gap
    assert planner.stalled(pose, route, 3)[1].items[0].radius == grid.resolution  # no ring: the route disc
