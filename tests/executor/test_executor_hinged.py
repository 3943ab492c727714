"""A hinged door already swung open towards the robot: the controller, knowing only the map, still passes it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ark.doors.approach import through_doors
from ark.doors.geometry import standoffs
from ark.params import RobotParams
from ark.sim.runner import simulate
from ark.sim.scenario import load_scenario
from ark.types import Pose
from ark.world.model import Door

SCENARIO = Path(__file__).parents[2] / "scenarios" / "door-open-towards.json"


def test_open_towards_door_is_passed(params: RobotParams) -> None:
    """EXEC-11, EXEC-12: door-open-towards: the panel stands open on the robot's side from t = 0, lying along the
    approach of a robot that starts off the centre line; the shipped controller reaches GOAL beyond the door
    with no contact, crossing the door line between the jambs."""
    scenario = load_scenario(SCENARIO)
    result = simulate(scenario, params)
    assert result.outcome == "GOAL", result.outcome
    assert not result.contacts
    door = result.world.doors[0]
    line_y = door.start[1]
    crossing = [r for r in result.trace.rows if abs(r.y - line_y) < params.radius]
    assert crossing, "the robot never reached the door line"
    lo, hi = sorted((door.start[0], door.end[0]))
    assert all(lo + params.radius <= r.x <= hi - params.radius for r in crossing)


def test_standoff_lies_beyond_the_panels_reach(params: RobotParams) -> None:
    """EXEC-11: the centre-line waypoint before the door lies radius + governor_margin beyond a panel's reach
    (one door width) from the door line, the one after it at the near standoff (radius + avoid_distance); the
    near standoff is used before the door too where the far one has no room to turn (structure within
    radius + avoid_distance of it)."""
    door = Door("d", (1.5, 3.0), (2.4, 3.0), "open")
    far, near = standoffs(door, params)
    assert near == params.radius + params.avoid_distance
    assert far == pytest.approx(math.dist(door.start, door.end) + params.radius + params.governor_margin)
    poses = [Pose(1.95, 1.0, math.pi / 2), Pose(1.95, 5.0, math.pi / 2)]
    wide = through_doors([poses[-1]], poses, [door], params, lambda x, y: math.inf)
    assert [(g.x, round(g.y, 9)) for g in wide[:2]] == [(1.95, round(3.0 - far, 9)), (1.95, round(3.0 + near, 9))]
    # only the near standoff is free (walls close by, say): it is used instead
    tight = through_doors([poses[-1]], poses, [door], params,
                          lambda x, y: math.inf if abs(y - 3.0) <= near + 1e-9 else 0.0)
    # the far waypoint clear of structure by the robot's radius but not by radius + avoid_distance (a wall across
    # a hallway, say): no room to turn square there, the near standoff again
    room = params.radius + params.avoid_distance
    cramped = through_doors([poses[-1]], poses, [door], params,
                            lambda x, y: math.inf if abs(y - 3.0) <= near + 1e-9 else room - 0.01)
    assert [round(g.y, 9) for g in cramped[:2]] == [round(3.0 - near, 9), round(3.0 + near, 9)]
    assert [round(g.y, 9) for g in tight[:2]] == [round(3.0 - near, 9), round(3.0 + near, 9)]
