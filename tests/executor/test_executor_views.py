"""EXEC-27: rings read from other poses (views) narrow a sensed echo's arc to where the surface can be."""

from __future__ import annotations

import math

from executor_worlds import two_door_world

from ark.executor.evidence import View, arc, seen_through
from ark.executor.planning import GridRoutePlanner
from ark.executor.simsession import SimSession
from ark.params import RobotParams
from ark.planner.grid import Grid
from ark.sim.scenario import Box, DoorSchedule, Scenario
from ark.types import Pose

BOX = Box("box", (2.6, 1.5), (0.2, 0.2))  # unmodelled, 1.1 m ahead of FACING: its echo's arc is 0.6 m wide
FACING = Pose(1.4, 1.5, 0.0)


def _ring(params: RobotParams, pose: Pose) -> tuple[float, ...]:
    world = two_door_world()
    doors = tuple(DoorSchedule(n, ((0.0, "open"),)) for n in ("door_a", "door_b"))
    scenario = Scenario(start=(pose.x, pose.y, math.degrees(pose.theta)), world=world, doors=doors, boxes=(BOX,),
                        noise=0.0)
    return tuple(SimSession.create(world, params, pose, scenario).robot.read_sonar().ranges)


def _off_box(x: float, y: float) -> float:
    """Distance from ``(x, y)`` to the box's square."""
    (cx, cy), (w, h) = BOX.center, BOX.size
    return math.hypot(max(abs(x - cx) - w / 2, 0.0), max(abs(y - cy) - h / 2, 0.0))


def test_a_longer_reading_sees_through_a_point_in_its_beam(params: RobotParams) -> None:
    """A beam reading 2 m clears a point 1 m down its axis; not one outside its cone, beyond its reading, or under a
    blanked reading; a ring without echoes (maximum range) clears its whole beam."""
    bearings = params.sonar_bearings
    far = View(Pose(0.0, 0.0, 0.0), (2.0,) + (0.3,) * (len(bearings) - 1), bearings)  # the others read short
    points = [(1.0, 0.0), (1.0, 0.5), (2.5, 0.0)]
    assert seen_through(points, [far], params, resolution=0.05) == [True, False, False]
    blanked = View(Pose(0.0, 0.0, 0.0), (params.sonar_min_range,) * len(bearings), bearings)
    assert seen_through(points, [blanked], params, resolution=0.05) == [False, False, False]
    empty = View(Pose(0.0, 0.0, 0.0), (params.sonar_max_range,) * len(bearings), bearings)
    assert seen_through([(5.0, 0.0)], [empty], params, resolution=0.05) == [True]
    assert seen_through(points, [], params, resolution=0.05) == [False, False, False]


def test_other_headings_narrow_the_arc_onto_the_box(params: RobotParams) -> None:
    """EXEC-27: the front echo of a 0.2 m box puts discs across a 0.6 m arc, most of them on free floor; rings read
    while turning 20 degrees each way see past the box on either side, and the discs left lie on it. The ring of the
    blockage itself narrows nothing."""
    planner = GridRoutePlanner.for_grid(Grid.from_world(two_door_world(), resolution=0.05, headings=16), "Goal",
                                        params)
    ranges = _ring(params, FACING)
    found = planner.echoes(FACING, ranges, params.sonar_bearings)
    front = [e for e in found if e.bearing == 0.0]
    assert front, found
    wide = [xy for xy in arc(FACING, front[0], params)]
    assert max(_off_box(*xy) for xy in wide) > 0.15  # the arc's ends lie on free floor
    own = View(FACING, ranges, params.sonar_bearings)
    _, alone = planner.sensed(FACING, front, None, (own,))
    assert alone.narrowed == 0 and len(alone.items) == len(wide)
    turned = [View(q, _ring(params, q), params.sonar_bearings)
              for q in (Pose(FACING.x, FACING.y, math.radians(a)) for a in (-20.0, -10.0, 10.0, 20.0))]
    _, narrow = planner.sensed(FACING, front, None, (own, *turned))
    assert narrow.kind == "sensed" and narrow.narrowed > 0 and narrow.cells_removed > 0
    assert len(narrow.items) < len(wide)
    assert all(_off_box(*item.center) <= 0.1 for item in narrow.items)  # type: ignore[union-attr]
    assert narrow.describe()["narrowed"] == narrow.narrowed


def test_an_echo_seen_through_everywhere_adds_nothing(params: RobotParams) -> None:
    """EXEC-27: the box's echo against rings read from the same pose before the box was there (someone who has just
    stepped in): its whole arc was seen through, the blockage removes no cell, and the supervisor counts a stall."""
    world = two_door_world()
    planner = GridRoutePlanner.for_grid(Grid.from_world(world, resolution=0.05, headings=16), "Goal", params)
    found = [e for e in planner.echoes(FACING, _ring(params, FACING), params.sonar_bearings) if e.bearing == 0.0]
    doors = tuple(DoorSchedule(n, ((0.0, "open"),)) for n in ("door_a", "door_b"))
    before = []
    for a in (-10.0, 0.0, 10.0):
        q = Pose(FACING.x, FACING.y, math.radians(a))
        scenario = Scenario(start=(q.x, q.y, a), world=world, doors=doors, noise=0.0)  # no box yet
        before.append(View(q, tuple(SimSession.create(world, params, q, scenario).robot.read_sonar().ranges),
                           params.sonar_bearings))
    _, blockage = planner.sensed(FACING, found, None, before)
    assert blockage.items == () and blockage.cells_removed == 0 and blockage.narrowed == len(arc(FACING, found[0],
                                                                                                     params))


def test_a_box_beyond_an_open_door_is_not_the_door_shut(params: RobotParams) -> None:
    """EXEC-27: a box just beyond door_a's line echoes within the door test's tolerance of the door; the ring read
    where the robot stands saw through the rest of the opening, so the blockage is the box, where it was sensed,
    not the door closed. Without that ring the door is taken for shut, and so it is when it is shut."""
    world = two_door_world(door_a="open")
    planner = GridRoutePlanner.for_grid(Grid.from_world(world, resolution=0.05, headings=16), "Goal", params)
    pose = Pose(3.4, 1.5, 0.0)
    box = Box("beyond", (4.25, 1.3), (0.2, 0.2))

    def ring(door_a: str) -> View:
        doors = (DoorSchedule("door_a", ((0.0, door_a),)), DoorSchedule("door_b", ((0.0, "open"),)))
        scenario = Scenario(start=(pose.x, pose.y, 0.0), world=world, doors=doors, boxes=(box,), noise=0.0)
        robot = SimSession.create(world, params, pose, scenario).robot
        for _ in range(round(3.0 / params.control_period)):  # a door slides to its scheduled state in a second or two
            robot.wait(params.control_period)
        return View(pose, tuple(robot.read_sonar().ranges), params.sonar_bearings)

    open_ring = ring("open")
    found = planner.echoes(pose, open_ring.ranges, open_ring.bearings)
    assert found
    _, blind = planner.sensed(pose, found, None, ())
    assert blind.kind == "door" and blind.door == "door_a"
    _, seen = planner.sensed(pose, found, None, (open_ring,))
    assert seen.kind == "sensed" and seen.door is None and seen.cells_removed > 0
    elsewhere = View(Pose(2.0, 1.5, 0.0), open_ring.ranges, open_ring.bearings)  # not read where the robot stands
    assert planner.sensed(pose, found, None, (elsewhere,))[1].kind == "door"
    shut = ring("closed")
    _, closed = planner.sensed(pose, planner.echoes(pose, shut.ranges, shut.bearings), None, (shut,))
    assert closed.kind == "door" and closed.door == "door_a"
