"""Door transit: geometry, mode transitions, both interpretations, and doors in the simulator."""

from __future__ import annotations

import dataclasses
import math
import random
from typing import Any

import pytest
import z3
from executor_worlds import two_door_world

from ark.arbiter.governor import stop_distance
from ark.behaviours.common import Inputs, derive
from ark.doors.approach import through_doors
from ark.doors.geometry import crossings, door_geometry, standoffs
from ark.doors.transit import DoorMode, DoorState, door_transit
from ark.errors import InvalidArgument
from ark.executor.simsession import SimSession
from ark.params import RobotParams, load
from ark.sim.scenario import DoorSchedule, Scenario
from ark.types import Pose, Status
from ark.verify.ops import FLOAT
from ark.verify.z3_ops import Z3Ops, bind, evaluate_like, fresh_like
from ark.world.model import Door

P = load()
D = derive(P, FLOAT)
DOOR = Door("d", (4.0, 1.0), (4.0, 2.0), "open")  # 1 m wide, on the line x = 4, midpoint (4, 1.5)
BEHAVIOUR = door_transit([DOOR], P)
G = door_geometry([DOOR], P)[0]


def _inputs(x: float, y: float, *, front: float = 10.0, left: float = 10.0, right: float = 10.0,
            bearing: float = 0.0, goal_dist: float = 2.0) -> Inputs[float, bool]:
    ranges = [P.sonar_max_range] * P.sonar_count
    ranges[0] = front
    ranges[3], ranges[9] = left, right  # bearings +90 and -90 degrees
    return Inputs(tuple(ranges), x, y, 0.0, 1.0, goal_dist * math.cos(bearing), goal_dist * math.sin(bearing),
                  bearing, 0.0, True, False)


def _step(inputs: Inputs[float, bool], mode: DoorMode = DoorMode.IDLE) -> tuple[Any, Any]:
    return BEHAVIOUR.step(DoorState(mode, 0.0), inputs, D, FLOAT)


def test_geometry_follows_the_parameters() -> None:
    """EXEC-10: zone depth, door speed and wait distance come from robot.toml by the stated formulas."""
    assert G.zone_depth == pytest.approx(P.avoid_distance + stop_distance(P.max_speed, D, FLOAT) + 2 * P.radius)
    clearance = (1.0 - 2 * P.radius) / 2
    assert G.speed == pytest.approx(P.max_speed * min(1.0, clearance / P.avoid_distance))
    assert G.speed < P.max_speed
    assert G.wait_distance == pytest.approx(P.avoid_distance + stop_distance(G.speed, D, FLOAT) + P.governor_margin)
    assert G.wait_distance > P.avoid_distance  # it stops before avoid would react to the door
    closed = Door("c", (0.0, 0.0), (1.0, 0.0), "closed")
    narrow = Door("n", (0.0, 0.0), (0.2, 0.0), "open")
    assert door_geometry([closed, narrow], P) == ()
    with pytest.raises(InvalidArgument):
        door_transit([closed], P)


def test_idle_outside_every_zone() -> None:
    """EXEC-10: away from doors door transit does not want control (move drives)."""
    state, proposal = _step(_inputs(1.0, 1.5))
    assert state.mode == DoorMode.IDLE and proposal.active is False
    _, beside = _step(_inputs(3.5, 2.6))  # in front of the wall next to the door, not of the opening
    assert beside.active is False


def test_passing_slows_to_door_speed() -> None:
    """EXEC-10: in the zone with the doorway clear it drives through at the door speed, aimed at the goal."""
    state, proposal = _step(_inputs(3.4, 1.5))
    assert state.mode == DoorMode.PASSING and proposal.active is True
    assert proposal.v == pytest.approx(G.speed)
    _, turning = _step(_inputs(3.4, 1.5, bearing=0.6))
    assert turning.v == 0.0 and turning.omega > 0  # not yet aimed through: turn in place first


def test_waits_before_a_closed_door() -> None:
    """EXEC-10: the door seen ahead within the wait distance, echo on the door's line: stop and wait."""
    normal = G.wait_distance + P.radius - 0.02  # the robot's centre from the door line
    front = normal - P.radius  # what the front sonar reads from the door face
    state, proposal = _step(_inputs(4.0 - normal, 1.5, front=front))
    assert state.mode == DoorMode.WAITING
    assert proposal.active is True and proposal.v == 0.0 and proposal.omega == 0.0


def test_oblique_echo_or_goal_behind_is_not_a_closed_door() -> None:
    """EXEC-10: a nearer echo than the door line's (a jamb seen obliquely is farther) or a goal behind the
    robot does not make it wait."""
    normal = 0.8
    state, _ = _step(_inputs(4.0 - normal, 1.5, front=normal / math.cos(P.front_half_angle) + 0.05))
    assert state.mode == DoorMode.PASSING  # the echo is beyond the door line: the doorway is open
    state, proposal = _step(_inputs(4.0 - normal, 1.5, front=normal - P.radius, bearing=math.pi))
    assert state.mode == DoorMode.PASSING and proposal.v == 0.0  # goal behind: turn round, do not wait


def test_centring_turns_towards_the_roomier_side() -> None:
    """EXEC-10: between the jambs, the side sonars steer towards the middle of the doorway."""
    _, towards_left = _step(_inputs(4.0, 1.4, left=0.45, right=0.25))
    _, towards_right = _step(_inputs(4.0, 1.6, left=0.25, right=0.45))
    _, centred = _step(_inputs(4.0, 1.5, left=0.35, right=0.35))
    assert towards_left.omega > 0 > towards_right.omega
    assert centred.omega == pytest.approx(0.0, abs=1e-12)


def _on_z3(behaviour: Any, args: tuple[Any, ...]) -> Any:
    """The behaviour's step on z3 terms for ``args``, evaluated under the model that pins them."""
    ops = Z3Ops()
    symbolic = fresh_like(args, ops, "a")
    term = behaviour.step(*symbolic, derive(P, ops), ops)
    solver = z3.Solver()
    solver.add(ops.assumptions(), *bind(symbolic, args))
    assert solver.check() == z3.sat
    return evaluate_like(term, solver.model())


def test_both_interpretations_agree() -> None:
    """EXEC-10: the transition is written against ops: on random inputs z3 (under a model) equals floats."""
    rng = random.Random(7)
    for _ in range(20):
        args = (DoorState(float(rng.choice(list(DoorMode))), rng.uniform(0, 5)),
                _inputs(rng.uniform(2.5, 5.5), rng.uniform(0.5, 2.5), front=rng.uniform(0.2, 3.0),
                        left=rng.uniform(0.2, 1.0), right=rng.uniform(0.2, 1.0), bearing=rng.uniform(-3, 3)))
        expected = BEHAVIOUR.step(*args, D, FLOAT)
        got = _on_z3(BEHAVIOUR, args)
        assert float(got[0].mode) == float(expected[0].mode)
        assert bool(got[1].active) == bool(expected[1].active)
        assert float(got[1].v) == pytest.approx(expected[1].v, abs=1e-9)
        assert float(got[1].omega) == pytest.approx(expected[1].omega, abs=1e-9)


def test_waypoints_cross_doors_on_the_centre_line() -> None:
    """EXEC-11: a path through a door gets two subgoals on the door's centre line, before and after it."""
    poses = [Pose(3.0 + 0.1 * i, 1.2 + 0.03 * i, 0.0) for i in range(21)]  # an oblique crossing at y ~ 1.5
    found = crossings(poses, [DOOR])
    assert [c.door.name for c in found] == ["d"] and found[0].index == 10
    subgoals = through_doors([Pose(3.9, 1.47, 0.0), poses[-1]], poses, [DOOR], P, lambda x, y: math.inf)
    far, depth = standoffs(DOOR, P)  # before: beyond a panel's reach; after: the near standoff
    assert subgoals[0] == Pose(4.0 - far, 1.5, 0.0)
    assert subgoals[1] == Pose(4.0 + depth, 1.5, 0.0)
    assert subgoals[-1] == poses[-1]
    unchanged = through_doors([poses[-1]], poses, [DOOR], P, lambda x, y: 0.0)  # waypoints in structure: keep
    assert unchanged == (poses[-1],)


def test_a_blockage_beside_the_centre_line_moves_the_crossing_off_it(params: RobotParams) -> None:
    """EXEC-11: a marked box just beyond door_a, 0.25 m from its centre line (nearer than the sensing berth), moves
    the crossing line along the door to the nearest one that keeps the berth over its whole length; the controller,
    which knows only the map, keeps that line; a box nothing can pass leaves the centre line."""
    from ark.doors.approach import structure_clearance
    from ark.doors.controller import controller_for
    from ark.world.model import Cylinder

    world = two_door_world()
    door = world.doors[0]  # x = 4, y from 1 to 2
    berth = params.radius + params.governor_margin + params.sonar_min_range
    poses = [Pose(3.0 + 0.1 * i, 1.5, 0.0) for i in range(21)]
    box = Cylinder("sensed", (4.25, 1.2), 0.05)  # its edge 0.25 m below the centre line, beyond the door
    marked = structure_clearance(dataclasses.replace(world, obstacles=(*world.obstacles, box)))
    before, after, last = through_doors([poses[-1]], poses, [door], params, marked)
    assert before.y == after.y > 1.5 and before.theta == after.theta == 0.0  # off the centre, away from the box
    assert math.isclose(round((before.y - 1.5) / 0.05), (before.y - 1.5) / 0.05, abs_tol=1e-9)
    for k in range(41):  # the whole line keeps the berth; the centre line does not
        x = before.x + (after.x - before.x) * k / 40
        assert marked(x, before.y) >= berth - 1e-9
    assert min(marked(4.0 + 0.05 * k, 1.5) for k in range(10)) < berth
    assert last == poses[-1]
    ctl = controller_for(world, params)
    ctl.setpos(Pose(2.5, 1.5, 0.0))
    ctl.setgoal([before, after, last])
    assert ctl.goals == (before, after, last)  # the map alone would centre it; the planner's line stays
    sealed = structure_clearance(dataclasses.replace(world, obstacles=(*world.obstacles,
                                                                       Cylinder("sensed", (4.2, 1.5), 0.2))))
    centred = through_doors([poses[-1]], poses, [door], params, sealed)
    assert centred[0].y == centred[1].y == 1.5  # no line keeps the berth: the centre line, as before


def _run(params: RobotParams, schedule: tuple[tuple[float, str], ...], seconds: float,
         until: Status = Status.GOAL) -> SimSession:
    """Drive from (1.5, 1.5) towards (6.5, 1.5) through door_a until GETSTAT says ``until`` or time runs out."""
    world = two_door_world()
    start = Pose(1.5, 1.5, 0.0)
    scenario = Scenario(start=(1.5, 1.5, 0.0), world=world, doors=(DoorSchedule("door_a", schedule),))
    session = SimSession.create(world, params, start, scenario)
    session.controller.setgoal([Pose(6.5, 1.5, 0.0)])  # straight through door_a's middle
    while session.sim.time < seconds and session.controller.getstat() is not until:
        session.loop.cycle()
    return session


def test_sim_open_door_is_passed_without_avoid(params: RobotParams) -> None:
    """EXEC-10: through an open 1 m door, door transit takes the robot across and avoid never has to act."""
    session = _run(params, ((0.0, "open"),), 30.0)
    assert session.controller.getstat() is Status.GOAL
    assert session.winners.get("door_transit", 0) > 0
    assert session.winners.get("avoid", 0) == 0
    assert session.contacts == 0


def test_sim_waits_for_a_door_that_opens(params: RobotParams) -> None:
    """EXEC-10: a shut door that opens within the waiting time: the robot waits at a safe distance, then goes."""
    session = _run(params, ((0.0, "closed"), (8.0, "open")), 40.0)
    assert session.controller.getstat() is Status.GOAL
    stopped = [x for t, x, _ in session.path if 6.0 <= t <= 8.0]
    assert stopped and max(stopped) < 4.0 - P.radius - P.avoid_distance  # waited outside avoid's threshold
    assert session.contacts == 0


def test_sim_door_closing_in_the_robots_face(params: RobotParams) -> None:
    """EXEC-12: a door panel sliding shut across the robot's way while it approaches (at several moments): the
    robot stops short, no contact, and the controller reports BLOCKED while the door stays shut."""
    for closing in (3.0, 4.5, 6.5):
        session = _run(params, ((0.0, "open"), (closing, "closed")), 30.0, until=Status.BLOCKED)
        assert session.contacts == 0
        assert session.controller.getstat() is Status.BLOCKED
        assert session.robot.pose.x < 4.0 - P.radius


def test_controller_sends_goal_lists_through_door_centres(params: RobotParams) -> None:
    """EXEC-11: the executor's controller rewrites an off-centre, oblique goal list crossing a door into the two
    centre-line waypoints (a list already centred is left as it is); a waypoint in a wall is not inserted."""
    from ark.doors.approach import structure_clearance
    from ark.doors.controller import controller_for

    world = two_door_world()
    ctl = controller_for(world, params)
    ctl.setpos(Pose(2.5, 1.1, 0.0))
    hugging = [Pose(3.95, 1.85, 0.5), Pose(4.05, 1.85, 0.5), Pose(6.5, 1.5, 0.0)]  # 15 cm off a jamb
    ctl.setgoal(hugging)
    far, depth = standoffs(world.doors[0], params)
    before, after, last = ctl.goals
    assert (before.x, before.y, before.theta) == pytest.approx((4.0 - far, 1.5, 0.0))
    assert (after.x, after.y, after.theta) == pytest.approx((4.0 + depth, 1.5, 0.0))
    assert last == hugging[-1]
    ctl.setgoal(ctl.goals)
    assert ctl.goals == (before, after, last)
    clearance = structure_clearance(world)
    fits = params.radius + params.governor_margin
    assert clearance(2.0, 2.5) >= fits and clearance(4.0, 2.5) < fits and clearance(0.05, 1.0) == pytest.approx(0.05)


def test_planned_route_through_lab_door_crosses_centred(params: RobotParams) -> None:
    """EXEC-11: york-lab-planned: the planner's route hugs lab_door's frame and the corner at the ramp
    corridor's top, yet the robot crosses the doorway within a few centimetres of its centre line, square to
    it, and reaches GOAL with no contact."""
    from pathlib import Path

    from ark.sim.runner import simulate
    from ark.sim.scenario import load_scenario

    scenario = load_scenario(Path(__file__).parents[2] / "scenarios" / "york-lab-planned.json")
    result = simulate(scenario, params)
    assert result.outcome == "GOAL" and not result.contacts
    door = result.world.doors[[d.name for d in result.world.doors].index("lab_door")]
    mid_y = (door.start[1] + door.end[1]) / 2
    crossing = [r for r in result.trace.rows if abs(r.x - door.start[0]) <= params.radius and abs(r.y - mid_y) < 1.0]
    assert crossing, "the robot never reached the doorway"
    assert max(abs(r.y - mid_y) for r in crossing) < 0.05
    assert max(abs(math.remainder(r.theta, 2 * math.pi)) for r in crossing) < math.radians(10)
    assert max(r.x for r in result.trace.rows) > door.start[0] + params.radius + params.avoid_distance / 2


def test_subgoals_are_moved_off_structure(params: RobotParams) -> None:
    """EXEC-11: a subgoal hugging a wall is moved straight away from it to diameter + escape_distance; one
    already that far, and the final goal, stay where they are."""
    from ark.doors.approach import off_structure

    world = two_door_world()
    want = 2 * params.radius + params.escape_distance
    hugging, clear, final = Pose(2.0, 0.2, 0.3), Pose(2.0, 2.5, 0.0), Pose(7.9, 2.5, 0.0)
    moved = off_structure([hugging, clear, final], world, params)
    assert (moved[0].x, moved[0].y, moved[0].theta) == pytest.approx((2.0, want, 0.3))
    assert moved[1:] == (clear, final)


def test_door_hold_waits_for_a_filled_doorway_and_passes_beside_the_jambs() -> None:
    """EXEC-22: door hold takes over from avoid on a door's crossing (square, centred, within a panel's reach plus
    avoid_distance on either side, or in the opening) when avoid sees a threat: it stops while the threat is in
    the corridor ahead and passes at the door speed while only the jambs beside the corridor are near (avoid
    would turn at them); it lets go with no threat, off the centre line, heading off the goal's theta, or beyond
    the reach; it agrees on z3 terms."""
    from ark.doors.transit import door_hold

    hold = door_hold([DOOR], P)
    state = hold.init(D, FLOAT)
    reach = 1.0 + P.radius + P.governor_margin + P.avoid_distance

    def step(x: float, y: float, front: float, dtheta: float = 0.0, jamb: float = 10.0) -> tuple[Any, Any]:
        inputs = _inputs(x, y, front=front)._replace(goal_dtheta=dtheta)
        ranges = list(inputs.ranges)
        ranges[2] = ranges[10] = jamb  # the sonars at +-60 degrees: a jamb beside the corridor's mouth
        new, proposal = hold.step(state, inputs._replace(ranges=tuple(ranges)), D, FLOAT)
        assert bool(proposal.active) == (new.mode != DoorMode.IDLE)
        return new, proposal

    def active(x: float, y: float, front: float, dtheta: float = 0.0) -> bool:
        new, proposal = step(x, y, front, dtheta)
        if proposal.active:  # a threat in the corridor: wait, turning in place at most
            assert proposal.v == 0.0 and new.mode == DoorMode.WAITING
        return bool(proposal.active)

    near = P.avoid_distance / 2  # a threat in the corridor ahead
    assert active(4.0 - 1.2, 1.5, near)
    assert active(4.0 - P.radius / 2, 1.5, near)  # in the opening too
    assert not active(4.0 - 1.2, 1.5, 10.0)  # nothing ahead
    assert not active(4.0 - 1.2, 1.5 + 0.5 - P.radius + 0.01, near)  # not centred: the jambs are in the way
    assert not active(4.0 - 1.2, 1.5, near, dtheta=3 * P.heading_tolerance)  # oblique: avoid turns it square
    assert not active(4.0 - reach - 0.05, 1.5, near)  # too far out: ordinary avoidance
    jamb = P.avoid_distance * math.cos(math.radians(60)) - 0.05  # within avoid's flank threshold at 60 degrees
    for x in (4.0 - 0.5, 4.0, 4.0 + 0.3):  # before, in and just past the opening
        new, proposal = step(x, 1.5, 10.0, jamb=jamb)
        assert new.mode == DoorMode.PASSING and 0.0 < proposal.v <= G.speed + 1e-12
    assert not step(4.0 - 0.5, 1.5, 10.0)[1].active  # nothing near at all: move and door transit drive
    for x, front in ((2.8, near), (2.8, 10.0), (1.0, near)):
        got = _on_z3(hold, (DoorState(0.0, 0.0), _inputs(x, 1.5, front=front)))
        assert bool(got[1].active) == active(x, 1.5, front)
