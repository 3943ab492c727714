"""Hypothesis strategies for simulated scenarios (public: fuzz your own behaviours with them).

Every coordinate is drawn as a whole number of centimetres or decimetres, so a shrunk failure reads like
a hand-written scenario: a small room, one box, one goal. :func:`scenarios` drives the reactive layer
through a goal list; :func:`tasks` are whole navigation tasks (a floor plan of rooms, a corridor and doors;
one goal the executor plans to) for :mod:`ark.executor.tasks`. Bounds are keyword-only and validated eagerly
(:class:`ark.errors.InvalidArgument`).

    from hypothesis import given
    from ark.sim.strategies import scenarios
    from ark.sim import simulate

    @given(scenarios())
    def test_no_sensed_contact(s):
        assert all(c.cls != "sensed" for c in simulate(s).contacts)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

from hypothesis import strategies as st

from ark.errors import InvalidArgument
from ark.params import RobotParams
from ark.params import load as load_params
from ark.sim.scenario import Box, DoorSchedule, Person, Railing, Scenario
from ark.world.model import Cylinder, Door, DoorState, Obstacle, Wall, World

__all__ = ["door_schedules", "floorplans", "people", "scenarios", "tasks", "unmodelled_obstacles", "worlds"]

Draw = Callable[[st.SearchStrategy[object]], object]


def _check(ok: bool, message: str) -> None:
    if not ok:
        raise InvalidArgument(message)


def _metres(lo_dm: int, hi_dm: int) -> st.SearchStrategy[float]:
    """Whole decimetres in ``[lo_dm, hi_dm]``, as metres (shrinks towards ``lo_dm``)."""
    return st.integers(lo_dm, hi_dm).map(lambda k: k / 10.0)


def worlds(*, min_size: float = 3.0, max_size: float = 8.0, max_pillars: int = 2,
           max_walls: int = 1, max_doors: int = 1) -> st.SearchStrategy[World]:
    """Rectangular rooms (four walls) with a few pillars, interior wall stubs and doors, all on the map.

    Door ``i`` sits in a partition across the room (vertical for even ``i``, horizontal for odd), a gap
    of 0.8 to 1.2 m whose map state is open, closed or unknown.
    """
    _check(0 < min_size <= max_size, f"need 0 < min_size <= max_size, got {min_size}, {max_size}")
    _check(max_pillars >= 0 and max_walls >= 0, "max_pillars and max_walls must not be negative")
    _check(0 <= max_doors <= 2, f"max_doors must be 0, 1 or 2, got {max_doors}")
    _check(min_size >= 2.0 or max_doors == 0, f"doors need rooms of at least 2 m, got min_size {min_size}")

    @st.composite
    def build(draw: st.DrawFn) -> World:
        w = draw(_metres(round(min_size * 10), round(max_size * 10)))
        h = draw(_metres(round(min_size * 10), round(max_size * 10)))
        corners = ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))
        obstacles: list[Obstacle] = [Wall(f"wall{i}", corners[i], corners[(i + 1) % 4]) for i in range(4)]
        for i in range(draw(st.integers(0, max_pillars))):
            r = draw(_metres(1, 4))
            obstacles.append(Cylinder(f"pillar{i}", (draw(_metres(5, round(w * 10) - 5)),
                                                     draw(_metres(5, round(h * 10) - 5))), r))
        for i in range(draw(st.integers(0, max_walls))):
            x0, y0 = draw(_metres(5, round(w * 10) - 5)), draw(_metres(5, round(h * 10) - 5))
            length, vertical = draw(_metres(5, 20)), draw(st.booleans())
            end = (x0, min(h - 0.5, y0 + length)) if vertical else (min(w - 0.5, x0 + length), y0)
            if end != (x0, y0):
                obstacles.append(Wall(f"stub{i}", (x0, y0), end))
        doors = []
        for i in range(draw(st.integers(0, max_doors))):
            across, along = (w, h) if i % 2 == 0 else (h, w)
            at = draw(_metres(10, round(across * 10) - 10))  # where the partition crosses the room
            width = draw(_metres(8, 12))
            lo = draw(_metres(0, max(0, round((along - width) * 10)))) if along > width else 0.0
            hi = min(along, round(lo + width, 1))
            state: DoorState = draw(st.sampled_from(("closed", "open", "unknown")))

            def point(u: float, at: float = at, i: int = i) -> tuple[float, float]:
                return (at, u) if i % 2 == 0 else (u, at)

            obstacles += [Wall(f"partition{i}{k}", point(a), point(b)) for k, (a, b) in
                          enumerate(((0.0, lo), (hi, along))) if b > a]
            doors.append(Door(f"door{i}", point(lo), point(hi), state))
        return World("fuzz", (0.0, w), (0.0, h), obstacles=tuple(obstacles), doors=tuple(doors))

    return build()


def _inside(world: World, margin_dm: int) -> st.SearchStrategy[tuple[float, float]]:
    x0, x1 = round(world.x_range[0] * 10) + margin_dm, round(world.x_range[1] * 10) - margin_dm
    y0, y1 = round(world.y_range[0] * 10) + margin_dm, round(world.y_range[1] * 10) - margin_dm
    return st.tuples(st.integers(x0, max(x0, x1)), st.integers(y0, max(y0, y1))).map(lambda p: (p[0] / 10, p[1] / 10))


def unmodelled_obstacles(world: World, *, max_boxes: int = 2,
                         max_railings: int = 1) -> st.SearchStrategy[tuple[tuple[Box, ...], tuple[Railing, ...]]]:
    """Boxes and thin railings that are not in the map, placed inside the world's bounds."""
    _check(max_boxes >= 0 and max_railings >= 0, "max_boxes and max_railings must not be negative")

    @st.composite
    def build(draw: st.DrawFn) -> tuple[tuple[Box, ...], tuple[Railing, ...]]:
        boxes = tuple(
            Box(f"box{i}", draw(_inside(world, 5)), (draw(_metres(2, 8)), draw(_metres(2, 8))),
                float(draw(st.integers(0, 8)) * 10))
            for i in range(draw(st.integers(0, max_boxes))))
        railings = []
        for i in range(draw(st.integers(0, max_railings))):
            a = draw(_inside(world, 5))
            angle = math.radians(draw(st.integers(0, 17)) * 10)
            length = draw(_metres(5, 20))
            b = (round(a[0] + length * math.cos(angle), 2), round(a[1] + length * math.sin(angle), 2))
            railings.append(Railing(f"railing{i}", a, b))
        return boxes, tuple(railings)

    return build()


def people(world: World, *, max_people: int = 1, max_speed: float | None = None,
           params: RobotParams | None = None) -> st.SearchStrategy[tuple[Person, ...]]:
    """People walking two- or three-waypoint paths inside the world at up to ``max_speed``.

    ``max_speed`` defaults to, and may not exceed, the parameters' ``safety.person_speed``.
    """
    p = params if params is not None else load_params()
    top = p.person_speed if max_speed is None else max_speed
    _check(max_people >= 0, "max_people must not be negative")
    _check(0 < top <= p.person_speed, f"max_speed must be in (0, {p.person_speed:g}], got {top}")
    steps = max(1, int(top * 10))

    @st.composite
    def build(draw: st.DrawFn) -> tuple[Person, ...]:
        out = []
        for i in range(draw(st.integers(0, max_people))):
            path = tuple(draw(st.lists(_inside(world, 4), min_size=2, max_size=3)))
            speed = min(top, draw(st.integers(1, steps)) / 10.0)
            out.append(Person(f"person{i}", path, speed, start_time=float(draw(st.integers(0, 5)))))
        return tuple(out)

    return build()


def door_schedules(world: World, *, max_speed: float | None = None,
                   params: RobotParams | None = None) -> st.SearchStrategy[tuple[DoorSchedule, ...]]:
    """Schedules for some of the world's doors: sliding or hinged, one or two open/closed events.

    Times are whole seconds; ``max_speed`` (the sliding speed or a hinged panel's tip speed) defaults to,
    and may not exceed, ``safety.person_speed``, the bound the passive governor assumes. Shrinks towards
    no schedule, then a sliding door with one event at time 0.
    """
    p = params if params is not None else load_params()
    top = p.person_speed if max_speed is None else max_speed
    _check(0 < top <= p.person_speed, f"max_speed must be in (0, {p.person_speed:g}], got {top}")
    steps = max(1, int(top * 10))

    @st.composite
    def build(draw: st.DrawFn) -> tuple[DoorSchedule, ...]:
        out = []
        for door in world.doors:
            if not draw(st.booleans()):
                continue
            first = float(draw(st.integers(0, 10)))
            times = [first] if not draw(st.booleans()) else [first, first + draw(st.integers(1, 10))]
            events = tuple((t, draw(st.sampled_from(("open", "closed")))) for t in times)
            out.append(DoorSchedule(door.name, events, draw(st.sampled_from(("sliding", "hinged"))),
                                    draw(st.sampled_from(("start", "end"))), draw(st.sampled_from(("left", "right"))),
                                    min(top, draw(st.integers(1, steps)) / 10.0)))
        return tuple(out)

    return build()


def _clear(point: tuple[float, float], world: World, extra: float) -> bool:
    """Whether a robot-sized disc (plus ``extra``) at ``point`` keeps clear of the world's obstacles and doors."""
    if any(_segment_distance(point, d.start, d.end) < extra for d in world.doors):
        return False
    for o in world.obstacles:
        if isinstance(o, Cylinder):
            if math.dist(point, o.center) < o.radius + extra:
                return False
        elif _segment_distance(point, o.start, o.end) < extra:
            return False
    return True


def _segment_distance(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.dist(p, (a[0] + t * dx, a[1] + t * dy))


def _box_clear(point: tuple[float, float], box: Box, extra: float) -> bool:
    corners = box.corners()
    sides = zip(corners, corners[1:] + corners[:1], strict=True)
    return all(_segment_distance(point, a, b) >= extra for a, b in sides) \
        and math.dist(point, box.center) >= extra + max(box.size) / 2


def scenarios(*, worlds_: st.SearchStrategy[World] | None = None, max_goals: int = 2, unmodelled: bool = True,
              moving: bool = True, doors: bool = True, specular: bool = False, max_duration: float = 3600.0,
              params: RobotParams | None = None) -> st.SearchStrategy[Scenario]:
    """Whole scenarios: a world, a clear start, one or more clear goals, unmodelled obstacles and people.

    Obstacles that would overlap the start (or a goal) are dropped, not rejected, so shrinking stays
    smooth. ``doors`` draws schedules for the world's doors (:func:`door_schedules`). ``specular`` turns
    specular loss on (a 60 degree threshold). The duration is the liveness bound of the straight-line path
    (:func:`ark.sim.properties.time_bound`), capped at ``max_duration``; runs end at GOAL or BLOCKED, so few
    last long.
    """
    _check(max_goals >= 1, f"max_goals must be at least 1, got {max_goals}")
    _check(max_duration > 0, "max_duration must be positive")
    p = params if params is not None else load_params()
    base = worlds_ if worlds_ is not None else worlds()
    clearance = p.radius + 0.15  # the robot's radius and a little room to turn

    @st.composite
    def build(draw: st.DrawFn) -> Scenario:
        from ark.sim.properties import time_bound

        world = draw(base)
        start = draw(_inside(world, 4).filter(lambda q: _clear(q, world, clearance)))
        heading = float(draw(st.integers(0, 7)) * 45)
        goals = draw(st.lists(_inside(world, 4).filter(lambda q: _clear(q, world, clearance)), min_size=1,
                              max_size=max_goals))
        keep = [start, *goals]
        boxes, railings = draw(unmodelled_obstacles(world)) if unmodelled else ((), ())
        boxes = tuple(b for b in boxes if all(_box_clear(q, b, clearance) for q in keep))
        railings = tuple(r for r in railings if all(_segment_distance(q, r.start, r.end) >= clearance for q in keep))
        walkers = draw(people(world, params=p)) if moving else ()
        walkers = tuple(w for w in walkers if math.dist(w.path[0], start) >= clearance + w.radius)
        schedules = draw(door_schedules(world, params=p)) if doors else ()
        length = sum(math.dist(a, b) for a, b in itertools.pairwise(keep))
        duration = min(max_duration, math.ceil(time_bound(length, len(goals), p)) + 1.0)
        return Scenario(start=(start[0], start[1], heading), goals=tuple((g[0], g[1], None) for g in goals),
                        world=world, boxes=boxes, railings=railings, people=walkers, doors=schedules,
                        seed=draw(st.integers(0, 2**16)), duration=duration,
                        specular_deg=60.0 if specular else None, source="<strategy>")

    return build()


Area = tuple[float, float, float, float]  # x0, x1, y0, y1


@st.composite
def _floorplan(draw: st.DrawFn, min_rooms: int, max_rooms: int, links: bool) -> tuple[World, tuple[Area, ...]]:
    """A floor plan and its areas (the corridor first, then the rooms); see :func:`floorplans`."""
    n = draw(st.integers(min_rooms, max_rooms))
    corridor, depth = draw(_metres(12, 20)), draw(_metres(25, 40))
    widths = [draw(_metres(25, 40)) for _ in range(n)]
    xs = [0.0]
    for w in widths:
        xs.append(round(xs[-1] + w, 1))
    width, height = xs[-1], round(corridor + depth, 1)
    corners = ((0.0, 0.0), (width, 0.0), (width, height), (0.0, height))
    obstacles: list[Obstacle] = [Wall(f"wall{i}", corners[i], corners[(i + 1) % 4]) for i in range(4)]
    doors: list[Door] = []
    # a door's map state: mostly open; shrinks towards open
    states: st.SearchStrategy[DoorState] = st.sampled_from(("open", "open", "open", "open", "unknown", "closed"))

    def gap(lo: float, hi: float) -> tuple[float, float]:
        """A doorway 0.8 to 1.1 m wide in the span ``[lo, hi]``, 0.3 m from its far end and one door width
        from its near end: an open door's panel slides that way into its pocket, which stays in this span."""
        w = draw(_metres(8, 11))
        first = round((lo + w) * 10)
        at = draw(_metres(first, max(first, round((hi - w) * 10) - 3)))
        return at, round(at + w, 1)

    front: list[float] = [0.0]  # the corridor's wall, broken by each room's door
    for i in range(n):
        a, b = gap(xs[i], xs[i + 1])
        front += [a, b]
        doors.append(Door(f"door{i}", (a, corridor), (b, corridor), draw(states)))
    front.append(width)
    obstacles += [Wall(f"front{k}", (front[2 * k], corridor), (front[2 * k + 1], corridor))
                  for k in range(len(front) // 2) if front[2 * k + 1] > front[2 * k]]
    for i in range(1, n):
        x = xs[i]
        if links and draw(st.booleans()):
            a, b = gap(corridor, height)
            obstacles += [Wall(f"side{i}a", (x, corridor), (x, a)), Wall(f"side{i}b", (x, b), (x, height))]
            doors.append(Door(f"link{i}", (x, a), (x, b), draw(states)))
        else:
            obstacles.append(Wall(f"side{i}", (x, corridor), (x, height)))
    areas = ((0.0, width, 0.0, corridor), *((xs[i], xs[i + 1], corridor, height) for i in range(n)))
    world = World("floorplan", (0.0, width), (0.0, height), obstacles=tuple(obstacles), doors=tuple(doors))
    return world, areas


def _check_rooms(min_rooms: int, max_rooms: int) -> None:
    _check(1 <= min_rooms <= max_rooms <= 6, f"need 1 <= min_rooms <= max_rooms <= 6, got {min_rooms}, {max_rooms}")


def floorplans(*, min_rooms: int = 1, max_rooms: int = 3, links: bool = True) -> st.SearchStrategy[World]:
    """Floor plans: a corridor (1.2 to 2 m wide) along a row of rooms (2.5 to 4 m square-ish), all on the map.

    Each room opens onto the corridor through a door (0.8 to 1.1 m) in the corridor's wall; with ``links``
    neighbouring rooms may share a door in their partition. Doors are mostly ``open`` on the map, else
    ``unknown`` or ``closed`` (the simulator shuts ``unknown`` ones unless scheduled).
    """
    _check_rooms(min_rooms, max_rooms)
    return _floorplan(min_rooms, max_rooms, links).map(lambda plan: plan[0])


def _in_area(area: Area, margin_dm: int) -> st.SearchStrategy[tuple[float, float]]:
    """Whole-decimetre points at least ``margin_dm`` decimetres inside ``area``."""
    x0, x1 = round(area[0] * 10) + margin_dm, round(area[1] * 10) - margin_dm
    y0, y1 = round(area[2] * 10) + margin_dm, round(area[3] * 10) - margin_dm
    return st.tuples(st.integers(x0, max(x0, x1)), st.integers(y0, max(y0, y1))).map(lambda q: (q[0] / 10, q[1] / 10))


def tasks(*, min_rooms: int = 1, max_rooms: int = 3, max_boxes: int = 2, max_railings: int = 0,
          max_people: int = 1, moving: bool = True, doors: bool = True, specular: bool = False,
          params: RobotParams | None = None) -> st.SearchStrategy[Scenario]:
    """Whole navigation tasks: a floor plan (:func:`floorplans`), a start and one planner goal, what the map
    does not know, and (with ``moving`` and ``doors``) people and door schedules.

    Start and goal lie in drawn areas (the corridor or a room), 0.4 m inside them and at least 1 m apart;
    boxes (and railings) come from :func:`unmodelled_obstacles` and are dropped where they would overlap the
    start or the goal; each person walks inside one area, starting clear of the robot; ``doors`` draws
    :func:`door_schedules`. The scenario's ``goal`` makes the executor (and ``ark sim``) plan to it with the
    ``clearance`` metric.
    ``moving=False, doors=False`` gives the static tasks of ``ark fuzz --tasks --static``.
    """
    _check_rooms(min_rooms, max_rooms)
    _check(max_boxes >= 0 and max_railings >= 0 and max_people >= 0,
           "max_boxes, max_railings and max_people must not be negative")
    p = params if params is not None else load_params()
    clearance = p.radius + 0.15  # as in scenarios(): the robot's radius and a little room to turn
    steps = max(1, int(p.person_speed * 10))

    @st.composite
    def build(draw: st.DrawFn) -> Scenario:
        from ark.sim.properties import time_bound

        world, areas = draw(_floorplan(min_rooms, max_rooms, True))

        # 0.4 m inside an area keeps a point clear of the plan's walls and doors, which lie on the areas' edges
        spots = st.one_of([_in_area(a, 4) for a in areas])
        start = draw(spots)

        def apart(q: tuple[float, float]) -> bool:  # a goal at the start is no task
            return math.dist(q, start) >= 1.0

        goal = draw(spots.filter(apart))
        heading = float(draw(st.integers(0, 7)) * 45)
        boxes, railings = draw(unmodelled_obstacles(world, max_boxes=max_boxes, max_railings=max_railings))
        boxes = tuple(b for b in boxes if all(_box_clear(q, b, clearance) for q in (start, goal)))
        railings = tuple(r for r in railings
                         if all(_segment_distance(q, r.start, r.end) >= clearance for q in (start, goal)))
        walkers: list[Person] = []
        for i in range(draw(st.integers(0, max_people)) if moving else 0):
            area = draw(st.sampled_from(areas))
            path = tuple(draw(st.lists(_in_area(area, 3), min_size=2, max_size=3)))
            person = Person(f"person{i}", path, min(p.person_speed, draw(st.integers(1, steps)) / 10.0),
                            start_time=float(draw(st.integers(0, 5))))
            if math.dist(path[0], start) >= clearance + person.radius:
                walkers.append(person)
        schedules = draw(door_schedules(world, params=p)) if doors else ()
        duration = min(3600.0, math.ceil(time_bound(math.dist(start, goal), 1, p)) + 1.0)
        return Scenario(start=(start[0], start[1], heading), goal=(goal[0], goal[1], None), world=world,
                        boxes=boxes, railings=railings, people=tuple(walkers), doors=schedules,
                        seed=draw(st.integers(0, 2**16)), duration=duration,
                        specular_deg=60.0 if specular else None, metric="clearance", source="<strategy>")

    return build()
