"""Doors in the simulator: generated doors and schedules, hinged panels, and a door that opens towards the robot."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, Phase, find, given, settings
from hypothesis import strategies as st
from sim_testkit import CHARGE

import ark.params
from ark.arbiter.controller import ReactiveController
from ark.errors import InvalidArgument, ScenarioError
from ark.params import RobotParams
from ark.sim.properties import check
from ark.sim.runner import ControllerFactory, simulate
from ark.sim.scenario import DoorSchedule, Scenario, scenario_from_json, scenario_to_json
from ark.sim.strategies import door_schedules, scenarios, worlds
from ark.sim.world import SimWorld
from ark.world.model import Door, Wall, World

P = ark.params.load()
FIND = settings(max_examples=300, database=None, suppress_health_check=list(HealthCheck), deadline=None)
GENERATE = settings(FIND, phases=(Phase.generate,))  # whole scenarios shrink slowly: only find one here


# --- strategies ------------------------------------------------------------------------------------------------

@settings(max_examples=40, database=None, deadline=None)
@given(worlds())
def test_generated_doors_sit_in_a_gap_of_their_partition(world: World) -> None:
    """SIM-14: every generated door lies inside the room, 0.8 to 1.2 m wide, and its partition walls end at its
    jambs, so the doorway is the only way across the partition."""
    for door in world.doors:
        assert door.state in ("open", "closed", "unknown")
        assert 0.8 - 1e-9 <= math.dist(door.start, door.end) <= 1.2 + 1e-9
        for x, y in (door.start, door.end):
            assert world.x_range[0] <= x <= world.x_range[1] and world.y_range[0] <= y <= world.y_range[1]
        index = door.name.removeprefix("door")
        walls = [o for o in world.obstacles if isinstance(o, Wall) and o.name.startswith(f"partition{index}")]
        ends = {p for w in walls for p in (w.start, w.end)}
        inner = [p for p in (door.start, door.end) if p not in ends]
        on_boundary = [p for p in inner if p[0] in world.x_range or p[1] in world.y_range]
        assert inner == on_boundary  # a jamb without a partition wall is on the room's own wall


def test_worlds_draw_every_door_state_and_validate_bounds() -> None:
    """SIM-14: doors come open, closed and unknown; max_doors is validated eagerly."""
    for state in ("open", "closed", "unknown"):
        w = find(worlds(), lambda w, s=state: any(d.state == s for d in w.doors), settings=FIND)
        assert len(w.doors) == 1  # shrunk: one door, the state asked for
    second = find(worlds(max_doors=2), lambda w: len(w.doors) == 2, settings=FIND).doors[1]
    assert second.start[1] == second.end[1]  # the second door's partition runs the other way: horizontal
    with pytest.raises(InvalidArgument):
        worlds(max_doors=3)
    with pytest.raises(InvalidArgument):
        door_schedules(World("w", (0.0, 1.0), (0.0, 1.0)), max_speed=2.0 * P.person_speed)


def test_scenarios_draw_door_schedules() -> None:
    """SIM-14: scenarios() schedules the doors of its worlds, sliding and hinged, one or two events in time order
    at whole seconds; ``doors=False`` leaves them as the map has them."""
    for kind in ("sliding", "hinged"):
        s = find(scenarios(), lambda s, k=kind: any(d.kind == k for d in s.doors), settings=GENERATE)
        assert {d.door for d in s.doors} <= {d.name for d in s.resolve_world().doors}
        assert scenario_from_json(scenario_to_json(s)) == s
    both = find(scenarios(), lambda s: any(len(d.events) == 2 for d in s.doors), settings=GENERATE)
    times = [t for t, _ in next(d for d in both.doors if len(d.events) == 2).events]
    assert times == sorted(times) and all(t == int(t) for t in times)
    assert find(scenarios(doors=False), lambda s: bool(s.world and s.world.doors), settings=GENERATE).doors == ()


def test_door_schedules_shrink_to_a_readable_schedule() -> None:
    """SIM-14: a shrunk hinged schedule reads like a hand-written one: one door, one event at time 0, the
    hinge at the door's start, swinging left, at the slowest speed."""
    world = World("one", (0.0, 4.0), (0.0, 4.0), doors=(Door("a", (1.0, 2.0), (2.0, 2.0)),
                                                       Door("b", (2.0, 1.0), (2.0, 0.0))))
    found = find(door_schedules(world), lambda ds: any(d.kind == "hinged" for d in ds), settings=FIND)
    # which of the two doors survives depends on how far the shrinker gets (skipping the first door is
    # lexicographically smaller); everything else about the schedule must be minimal
    assert len(found) == 1 and found[0].door in ("a", "b")
    assert found[0] == DoorSchedule(found[0].door, ((0.0, "open"),), "hinged", "start", "left", 0.1)


@settings(max_examples=30, database=None, deadline=None)
@given(st.data())
def test_door_schedules_stay_within_the_passive_bound(data: st.DataObject) -> None:
    """SIM-14: every drawn schedule names a door of the world, keeps its events in time order, and moves no
    faster than person_speed."""
    world = data.draw(worlds(max_doors=2))
    for d in data.draw(door_schedules(world)):
        assert d.door in {door.name for door in world.doors}
        assert 0 < d.speed <= P.person_speed and d.kind in ("sliding", "hinged")
        assert [t for t, _ in d.events] == sorted(t for t, _ in d.events)


# --- the scenario file -----------------------------------------------------------------------------------------

BASE = {"world": {"landscape": "room", "bounds": [[0, 4], [0, 4]], "obstacles": [],
                  "doors": [{"name": "d", "start": [1, 2], "end": [2, 2], "state": "closed"}]},
        "start": [0.5, 0.5], "goals": [[3, 3]]}


def test_hinged_door_fields_round_trip_and_default_to_sliding() -> None:
    """SIM-13: a door schedule's kind, hinge, swing and speed read from JSON, default to a 0.3 m/s sliding door,
    and survive scenario_to_json."""
    plain = scenario_from_json(BASE | {"doors": [{"door": "d", "events": [[1, "open"]]}]})
    assert plain.doors[0] == DoorSchedule("d", ((1.0, "open"),), "sliding", "start", "left", 0.3)
    hinged = scenario_from_json(BASE | {"doors": [{"door": "d", "events": [[1, "open"]], "kind": "hinged",
                                                   "hinge": "end", "swing": "right", "speed": 0.8}]})
    assert hinged.doors[0] == DoorSchedule("d", ((1.0, "open"),), "hinged", "end", "right", 0.8)
    assert scenario_from_json(scenario_to_json(hinged)) == hinged


@pytest.mark.parametrize(("extra", "field"), [
    ({"kind": "revolving"}, "doors[0].kind"),
    ({"hinge": "middle"}, "doors[0].hinge"),
    ({"swing": "up"}, "doors[0].swing"),
    ({"speed": 0}, "doors[0].speed"),
    ({"colour": "red"}, "doors[0]"),
])
def test_bad_door_fields_name_the_field(extra: dict[str, object], field: str) -> None:
    """SIM-13: a bad kind, hinge, swing or speed is a ScenarioError naming the field."""
    with pytest.raises(ScenarioError) as err:
        scenario_from_json(BASE | {"doors": [{"door": "d", "events": [[1, "open"]]} | extra]}, "s.json")
    assert err.value.field is not None and err.value.field.startswith(field)


# --- hinged panels ---------------------------------------------------------------------------------------------

LINE = World("line", (0.0, 4.0), (0.0, 4.0), doors=(Door("d", (1.0, 2.0), (2.0, 2.0), "closed"),))


@pytest.mark.parametrize(("hinge", "swing", "tip"), [
    ("start", "left", (1.0, 3.0)), ("start", "right", (1.0, 1.0)),
    ("end", "left", (2.0, 3.0)), ("end", "right", (2.0, 1.0)),
])
def test_hinged_panel_opens_a_quarter_turn_to_its_swing_side(hinge: str, swing: str,
                                                             tip: tuple[float, float]) -> None:
    """SIM-17: a hinged door turns about its hinge end and comes to rest perpendicular to its line on the swing
    side (left or right of start -> end), its tip moving at the schedule's speed; the sonar sees the panel."""
    speed, dt = 0.5, P.control_period
    s = Scenario(start=(3.5, 3.5, 0.0), goals=((3.5, 3.5, None),), world=LINE,
                 doors=(DoorSchedule("d", ((0.0, "open"),), "hinged", hinge, swing, speed),))
    sim = SimWorld(LINE, s)
    door = sim.doors[0]
    before = door.capsule()
    sim.step(dt)
    after = door.capsule()
    hinge_point = (1.0, 2.0) if hinge == "start" else (2.0, 2.0)
    assert after[:2] == pytest.approx(hinge_point, abs=1e-12)
    assert math.dist(before[2:], after[2:]) == pytest.approx(speed * dt, rel=1e-3)
    for _ in range(round(5.0 / dt)):  # a quarter turn of a 1 m panel at 0.5 m/s takes pi s
        sim.step(dt)
    assert door.capsule()[2:] == pytest.approx(tip, abs=1e-6)
    assert sim.door_moved(door.ident, 0.0, 1.0) and not sim.door_moved(door.ident, 4.0, 5.0)
    circles = sim.sonar_arrays()[1]  # the panel's end caps are the last circles the sonar sees
    assert [*circles[-2, :2], *circles[-1, :2]] == pytest.approx([*hinge_point, *tip], abs=1e-6)


# --- a door that opens towards the robot (the paper's Section 4 hazard) ----------------------------------------

# a room split by a partition at y = 3 with a 0.9 m doorway hinged at its west jamb, opening south: towards a
# robot that starts 2 m south of it and drives north through it
HALL = World("hall", (0.0, 4.0), (0.0, 6.0), obstacles=(
    Wall("s", (0.0, 0.0), (4.0, 0.0)), Wall("e", (4.0, 0.0), (4.0, 6.0)), Wall("n", (4.0, 6.0), (0.0, 6.0)),
    Wall("w", (0.0, 6.0), (0.0, 0.0)), Wall("pw", (0.0, 3.0), (1.5, 3.0)), Wall("pe", (2.4, 3.0), (4.0, 3.0))),
    doors=(Door("d", (1.5, 3.0), (2.4, 3.0), "unknown"),))


def _swing(speed: float, opens_at: float) -> Scenario:
    door = DoorSchedule("d", ((0.0, "closed"), (opens_at, "open")), "hinged", "start", "right", speed)
    return Scenario(start=(1.95, 1.0, 90.0), goals=((1.95, 5.0, None),), world=HALL, doors=(door,), duration=25.0)


def _charging(passive: bool) -> ControllerFactory:
    def factory(p: RobotParams) -> ReactiveController:
        return ReactiveController(p, behaviours=(CHARGE,), passive=passive)
    return factory


def test_a_door_swinging_open_towards_the_robot_is_handled_by_the_passive_governor() -> None:
    """SIM-17, SIM-11, SAFE-2: the panel swings towards a robot that charges at the doorway; with its tip no
    faster than person_speed, the passive governor alone (the behaviour always asks for full speed) slows and
    stops the robot short of the panel, no contact happens, and the robot goes through once the door is open.
    The static governor, which assumes nothing moves, lets the same robot run into the panel while moving."""
    s = _swing(speed=0.5, opens_at=1.0)
    assert P.person_speed >= 0.5  # the assumption the passive bound is built on
    governed = simulate(s, controller=_charging(True))
    assert governed.passive and governed.contacts == [] and governed.outcome == "GOAL"
    swinging = [r for r in governed.trace.rows if 1.0 <= r.t <= 1.0 + math.pi / 2 * 0.9 / 0.5]
    assert any(r.clamped for r in swinging) and min(r.v for r in swinging) < 0.05  # it held back for the panel
    assert check(governed) == []
    static = simulate(s, controller=_charging(False))
    assert [(c.obstacle, c.kind, c.cls) for c in static.contacts] == [("d", "door", "moving")]
    assert not static.contacts[0].stopped
    assert [f.prop for f in check(static)] == ["moving-contact"]
    shipped = simulate(s)  # the shipped controller runs passive by default when a door moves
    assert shipped.passive and shipped.contacts == []


def test_a_panel_faster_than_the_bound_is_a_recorded_moving_contact() -> None:
    """SIM-17, SIM-8, SIM-11: a panel whose tip outruns person_speed breaks the passive governor's assumption:
    the contact is recorded as a moving contact with the door, and the property fails when the robot was still
    moving; opening on a robot waiting in its sweep, it is a moving contact with the robot stopped."""
    fast = 4.0 * P.person_speed
    late = simulate(_swing(speed=fast, opens_at=3.5), controller=_charging(True))
    assert [(c.obstacle, c.kind, c.cls) for c in late.contacts] == [("d", "door", "moving")]
    assert not late.contacts[0].stopped
    assert "moving-contact" in [f.prop for f in check(late)]
    waiting = simulate(_swing(speed=fast, opens_at=8.0), controller=_charging(True))
    assert [(c.kind, c.cls, c.stopped) for c in waiting.contacts] == [("door", "moving", True)]
    assert check(waiting) == []
    # the same panel standing still in the doorway is an ordinary static obstacle: never a moving contact
    assert not SimWorld(HALL, _swing(fast, 8.0)).door_moved(len(HALL.obstacles), 0.0, 8.0)


# --- a closing door meets a robot standing in its sweep ----------------------------------------------------------

# a 3 m room split at x = 1.5 with a 1 m doorway hinged at its south jamb; the panel stands open into the east
# half and closes at 0.2 m/s onto a robot that rests, at its goal, inside the sweep
ROOM3 = World("room3", (0.0, 3.0), (0.0, 3.0), obstacles=(
    Wall("s", (0.0, 0.0), (3.0, 0.0)), Wall("e", (3.0, 0.0), (3.0, 3.0)), Wall("n", (3.0, 3.0), (0.0, 3.0)),
    Wall("w", (0.0, 3.0), (0.0, 0.0)), Wall("ps", (1.5, 0.0), (1.5, 1.0)), Wall("pn", (1.5, 2.0), (1.5, 3.0))),
    doors=(Door("d", (1.5, 1.0), (1.5, 2.0), "open"),))


def test_a_closing_door_stalls_on_a_robot_at_rest_instead_of_shoving_it() -> None:
    """SIM-19, SIM-8, CTL-10: the panel closing at 0.2 m/s reaches a robot resting at its goal in its sweep: the
    door stalls against it, as a door closer does, so the robot is not shoved across the floor into the
    partition; the one contact is the door's, a moving contact with the robot stopped, and no property fails."""
    door = DoorSchedule("d", ((0.0, "open"), (1.0, "closed")), "hinged", "start", "right", 0.2)
    s = Scenario(start=(2.0, 1.6, 0.0), goals=((2.0, 1.6, None),), world=ROOM3, doors=(door,), duration=15.0)
    angles: list[float] = []
    result = simulate(s, stop_on_status=False, observe=lambda robot, *_: angles.append(robot.sim.doors[0].position))
    last = result.trace.rows[-1]
    assert math.dist((last.x, last.y), (2.0, 1.6)) < 0.05  # pressed against, not pushed away
    assert [(c.obstacle, c.cls, c.stopped) for c in result.contacts] == [("d", "moving", True)]
    assert check(result) == []
    assert angles[0] == pytest.approx(math.pi / 2)  # it starts open; the schedule gives it 14 s to shut (7.9 s
    assert 0.3 < angles[-1] < 1.2  # needed), yet it stands where it met the robot's rim


def test_a_door_stalled_on_a_robot_still_opens_away_from_it() -> None:
    """SIM-19: the panel that stalled against the resting robot opens again when the schedule says so: a closer
    holds a door against what is in its way, it does not lock it there (a robot pinned in the sweep for good is
    the simulator's artefact, not the world's)."""
    door = DoorSchedule("d", ((0.0, "open"), (1.0, "closed"), (12.0, "open")), "hinged", "start", "right", 0.2)
    s = Scenario(start=(2.0, 1.6, 0.0), goals=((2.0, 1.6, None),), world=ROOM3, doors=(door,), duration=25.0)
    seen: list[tuple[float, float]] = []
    result = simulate(s, stop_on_status=False,
                      observe=lambda robot, *_: seen.append((robot.sim.time, robot.sim.doors[0].position)))
    stalled = [a for t, a in seen if 10.0 < t < 12.0]
    assert stalled and all(0.3 < a < 1.2 for a in stalled)  # against the rim, as above
    assert seen[-1][1] == pytest.approx(math.pi / 2)  # and open again at the end
    assert check(result) == []
