"""The pymunk space built from a :class:`~ark.world.model.World` and a scenario's extra obstacles.

Walls are thick segments, cylinders circles, boxes four thick segments, railings thin segments (all on the
static body); doors are kinematic bodies moving on the scenario's schedule (sliding along their own line,
or a hinged panel turning about its hinge; a door touching the robot stalls, as a door closer does, unless it
moves away from the robot); people are kinematic circles walking their waypoint paths (they pass through the robot
rather than shove it: a contact with a person is recorded, the robot's motion stays its own). Shapes carry collision
categories so that the sonar's ray queries (the dense-fan reference, the raw-pymunk benchmark) see obstacles and never
the robot, and a collision handler records every time the robot starts touching an obstacle.
"""

from __future__ import annotations

import abc
import itertools
import math

import pymunk

from ark.doors.geometry import point_segment
from ark.errors import ScenarioError
from ark.sim.geometry import ObstacleInfo, Primitives, capsule_parts
from ark.sim.scenario import DEFAULT_DOOR_SPEED, DoorSchedule, Person, Scenario
from ark.sim.sonar import FloatArray, IntArray
from ark.world.model import Cylinder, Door, Wall, World

__all__ = ["DOOR_SPEED", "OBSTACLE_FILTER", "ROBOT_CATEGORY", "SimWorld", "hinged_sweep", "person_position"]

ROBOT_CATEGORY = 0b01
OBSTACLE_CATEGORY = 0b10
COLLIDE_ROBOT = 1
COLLIDE_OBSTACLE = 2
# what a sonar ray query sees: every obstacle, never the robot itself
OBSTACLE_FILTER = pymunk.ShapeFilter(mask=OBSTACLE_CATEGORY)
DOOR_SPEED = DEFAULT_DOOR_SPEED  # m/s, unless the schedule says otherwise


def person_position(person: Person, t: float) -> tuple[float, float]:
    """Where ``person`` is at time ``t``: walking the path back and forth at constant speed."""
    pts = person.path
    lengths = [math.dist(a, b) for a, b in itertools.pairwise(pts)]
    total = sum(lengths)
    if total == 0 or person.speed == 0 or t <= person.start_time:
        return pts[0]
    s = math.fmod(person.speed * (t - person.start_time), 2 * total)
    if s > total:
        s = 2 * total - s
    for (a, b), seg in zip(itertools.pairwise(pts), lengths, strict=False):
        if s <= seg and seg > 0:
            f = s / seg
            return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
        s -= seg
    return pts[-1]


class _ScheduledDoor(abc.ABC):
    """A door of the map that moves on the scenario's schedule; records when it was in motion."""

    shape: pymunk.Segment

    def __init__(self, door: Door, ident: int, schedule: DoorSchedule, radius: float) -> None:
        self.door = door
        self.ident = ident
        self.events = schedule.events
        self.length = math.dist(door.start, door.end)
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.spans: list[list[float]] = []  # [t0, t1] intervals in which the door moved
        self.position = 0.0  # 0 is shut, ``self.open_position`` fully open (metres or radians)
        self.open_position = 0.0
        self.rate = 0.0  # the largest rate of change of ``position`` (m/s or rad/s)
        self.target = 0.0

    def _start(self) -> None:
        self.position = self.open_position if self.door.state == "open" else 0.0
        self.target = self.position

    def advance(self, t: float, dt: float, *, touching: tuple[float, float] | None = None) -> None:
        """Follow the schedule: move towards the latest event's target at the door's speed; while ``touching`` the
        robot (its centre) stall rather than shove it across the floor, as a door closer or an obstruction-sensing
        slider does, unless the move takes the door away from the robot (a door held shut by a robot still opens)."""
        for when, state in self.events:
            if when <= t:
                self.target = self.open_position if state == "open" else 0.0
        gap = self.target - self.position
        # within a nanometre (or nano-radian) counts as there: the integrator's rounding is not motion
        step = 0.0 if abs(gap) <= 1e-9 else max(-self.rate * dt, min(self.rate * dt, gap))
        if touching is not None and step != 0.0 and \
                _point_capsule(touching, self.capsule_at(self.position + step)) <= \
                _point_capsule(touching, self.capsule_at(self.position)):
            step = 0.0
        if step != 0.0:
            if self.spans and self.spans[-1][1] >= t:
                self.spans[-1][1] = t + dt
            else:
                self.spans.append([t, t + dt])
        self._drive(step / dt if dt > 0 else 0.0)

    def moved_between(self, t0: float, t1: float) -> bool:
        """Whether the door was in motion at some time in ``[t0, t1]``."""
        return any(a <= t1 and b >= t0 for a, b in self.spans)

    @abc.abstractmethod
    def _drive(self, rate: float) -> None:
        """Set the body's velocity so that ``position`` changes at ``rate`` during the next step."""

    @abc.abstractmethod
    def sync(self) -> None:
        """Read the position back from the body after a physics step."""

    def capsule(self) -> tuple[float, float, float, float]:
        """The door's current segment (world frame)."""
        return self.capsule_at(self.position)

    @abc.abstractmethod
    def capsule_at(self, position: float) -> tuple[float, float, float, float]:
        """The door's segment (world frame) at ``position`` (metres slid or radians open)."""


class _SlidingDoor(_ScheduledDoor):
    """A door that slides along its own line: offset 0 is shut, its length is fully open."""

    def __init__(self, door: Door, ident: int, schedule: DoorSchedule, radius: float) -> None:
        super().__init__(door, ident, schedule, radius)
        self.unit = ((door.end[0] - door.start[0]) / self.length, (door.end[1] - door.start[1]) / self.length) \
            if self.length > 0 else (0.0, 0.0)
        self.open_position, self.rate = self.length, schedule.speed
        self._start()
        self.shape = pymunk.Segment(self.body, door.start, door.end, radius)
        self.body.position = (-self.unit[0] * self.position, -self.unit[1] * self.position)

    def _drive(self, rate: float) -> None:
        self.body.velocity = (-self.unit[0] * rate, -self.unit[1] * rate)

    def sync(self) -> None:
        """Read the offset back from the body after a physics step."""
        self.position = -(self.body.position.x * self.unit[0] + self.body.position.y * self.unit[1])

    def capsule_at(self, position: float) -> tuple[float, float, float, float]:
        """The door's segment (world frame) slid ``position`` metres into its pocket."""
        dx, dy = -self.unit[0] * position, -self.unit[1] * position
        s, e = self.door.start, self.door.end
        return s[0] + dx, s[1] + dy, e[0] + dx, e[1] + dy


def hinged_sweep(door: Door, schedule: DoorSchedule) -> tuple[tuple[float, float], float, float, float]:
    """A hinged door's geometry: ``(hinge, length, shut angle, turn sign)``; open is ``shut + sign * pi/2``."""
    hinge, tip = (door.start, door.end) if schedule.hinge == "start" else (door.end, door.start)
    # turning the hinge-to-tip direction counter-clockwise reaches the left of start->end from the start hinge
    sign = 1.0 if (schedule.hinge == "start") == (schedule.swing == "left") else -1.0
    return hinge, math.dist(hinge, tip), math.atan2(tip[1] - hinge[1], tip[0] - hinge[0]), sign


class _HingedDoor(_ScheduledDoor):
    """A panel turning about its hinge: angle 0 is shut (along the door line), a quarter turn fully open.

    It opens towards the schedule's ``swing`` side; its tip moves at the schedule's ``speed``, so the
    panel turns at ``speed / length`` rad/s.
    """

    def __init__(self, door: Door, ident: int, schedule: DoorSchedule, radius: float) -> None:
        super().__init__(door, ident, schedule, radius)
        hinge, _, self.closed_angle, self.sign = hinged_sweep(door, schedule)
        self.open_position = math.pi / 2.0
        self.rate = schedule.speed / self.length if self.length > 0 else 0.0
        self._start()
        self.hinge = hinge
        self.shape = pymunk.Segment(self.body, (0.0, 0.0), (self.length, 0.0), radius)
        self.body.position = hinge
        self.body.angle = self.closed_angle + self.sign * self.position

    def _drive(self, rate: float) -> None:
        self.body.angular_velocity = self.sign * rate

    def sync(self) -> None:
        """Read the opening angle back from the body after a physics step."""
        self.position = (self.body.angle - self.closed_angle) * self.sign

    def capsule_at(self, position: float) -> tuple[float, float, float, float]:
        """The panel's segment, hinge to tip (world frame), ``position`` radians open."""
        a = self.closed_angle + self.sign * position
        hx, hy = self.hinge
        return hx, hy, hx + self.length * math.cos(a), hy + self.length * math.sin(a)


def _point_capsule(p: tuple[float, float], seg: tuple[float, float, float, float]) -> float:
    """Distance from ``p`` to the segment ``(x0, y0, x1, y1)``."""
    return point_segment(p[0], p[1], (seg[0], seg[1]), (seg[2], seg[3]))[0]


def _door_segment(door: Door) -> tuple[tuple[float, float], tuple[float, float]]:
    """An unscheduled door as the map has it: open doors sit in their pocket (slid by their length)."""
    if door.state != "open":
        return door.start, door.end
    dx, dy = door.end[0] - door.start[0], door.end[1] - door.start[1]
    return (door.start[0] - dx, door.start[1] - dy), door.start


class SimWorld:
    """The physics space with every obstacle, their ids, and the static sonar primitives."""

    def __init__(self, world: World, scenario: Scenario) -> None:
        self.world = world
        self.scenario = scenario
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.obstacles: list[ObstacleInfo] = []
        self.time = 0.0
        self.touches: list[tuple[float, int]] = []
        self._shape_ids: dict[pymunk.Shape, int] = {}
        static = Primitives()
        half = scenario.wall_thickness / 2.0
        for item in world.obstacles:
            if isinstance(item, Wall):
                ident = self._add_info(item.name, "wall")
                self._static_segment(ident, item.start, item.end, half)
                static.add_capsule(ident, *item.start, *item.end, half)
            elif isinstance(item, Cylinder):
                ident = self._add_info(item.name, "cylinder")
                self._register(pymunk.Circle(self.space.static_body, item.radius, item.center), ident)
                static.add_circle(ident, item.center[0], item.center[1], item.radius)
        for box in scenario.boxes:
            ident = self._add_info(box.name, "box")
            corners = box.corners()
            for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
                self._static_segment(ident, a, b, 0.0)
                static.add_capsule(ident, *a, *b, 0.0)
        for rail in scenario.railings:
            ident = self._add_info(rail.name, "railing")
            self._static_segment(ident, rail.start, rail.end, rail.thickness / 2.0)
            static.add_capsule(ident, *rail.start, *rail.end, rail.thickness / 2.0)
        self.doors: list[_ScheduledDoor] = []
        schedules = {d.door: d for d in scenario.doors}
        known = {d.name for d in world.doors}
        for name in schedules:
            if name not in known:
                raise ScenarioError(f"no door named {name!r} in the map", path=scenario.source, field="doors")
        for door in world.doors:
            ident = self._add_info(door.name, "door")
            if door.name not in schedules:
                # a door without a schedule stays as the map has it: a static thick segment, shut or in its pocket
                a, b = _door_segment(door)
                self._static_segment(ident, a, b, half)
                static.add_capsule(ident, *a, *b, half)
                continue
            schedule = schedules[door.name]
            kind: type[_ScheduledDoor] = _HingedDoor if schedule.kind == "hinged" else _SlidingDoor
            moving = kind(door, ident, schedule, half)
            self.space.add(moving.body)
            self._register(moving.shape, ident)
            self.doors.append(moving)
        self.people: list[tuple[Person, int, pymunk.Body]] = []
        for person in scenario.people:
            ident = self._add_info(person.name, "person")
            body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            body.position = person_position(person, 0.0)
            self.space.add(body)
            self._register(pymunk.Circle(body, person.radius), ident)
            self.people.append((person, ident, body))
        # the sonar's arrays: static primitives first, then one slot per moving primitive, updated in place
        for person, ident, _ in self.people:
            static.add_circle(ident, 0.0, 0.0, person.radius)
        for moving in self.doors:
            static.add_capsule(moving.ident, *moving.capsule(), half)
        self._arrays = static.arrays()
        self._n_static_circles = self._arrays[1].shape[0] - len(self.people) - 2 * len(self.doors)
        self._n_static_segments = self._arrays[0].shape[0] - 2 * len(self.doors)
        self._people_shapes = {shape for shape, ident in self._shape_ids.items() if self.obstacles[ident].moving}
        self._door_ids = {d.ident for d in self.doors}
        self._touching: set[int] = set()  # scheduled doors in contact with the robot in the last physics step
        self._robot: pymunk.Body | None = None
        self.space.on_collision(COLLIDE_ROBOT, None, begin=self._begin, pre_solve=self._pre_solve)

    def _add_info(self, name: str, kind: str) -> int:
        self.obstacles.append(ObstacleInfo(len(self.obstacles), name, kind))
        return len(self.obstacles) - 1

    def _register(self, shape: pymunk.Shape, ident: int) -> None:
        shape.filter = pymunk.ShapeFilter(categories=OBSTACLE_CATEGORY)
        shape.collision_type = COLLIDE_OBSTACLE
        shape.friction = 0.0
        self._shape_ids[shape] = ident
        self.space.add(shape)

    def _static_segment(self, ident: int, a: tuple[float, float], b: tuple[float, float], radius: float) -> None:
        self._register(pymunk.Segment(self.space.static_body, a, b, radius), ident)

    def _pre_solve(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        # a person is recorded on contact but never shoves the robot: the robot's motion stays the controller's
        if any(shape in self._people_shapes for shape in arbiter.shapes):
            arbiter.process_collision = False
        for shape in arbiter.shapes:
            ident = self._shape_ids.get(shape)
            if ident is not None and ident in self._door_ids:
                self._touching.add(ident)

    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._pre_solve(arbiter, space, data)
        for shape in arbiter.shapes:
            ident = self._shape_ids.get(shape)
            # one contact per obstacle per step, however many of its shapes the robot touches at once
            if ident is not None and (self.time, ident) not in self.touches[-4:]:
                self.touches.append((self.time, ident))

    def add_robot(self, shape: pymunk.Shape) -> None:
        """Put the robot's shape (and its body) into the space, in the robot's collision category."""
        shape.filter = pymunk.ShapeFilter(categories=ROBOT_CATEGORY, mask=OBSTACLE_CATEGORY)
        shape.collision_type = COLLIDE_ROBOT
        shape.friction = 0.0
        assert shape.body is not None
        self._robot = shape.body
        self.space.add(shape.body, shape)

    def step(self, dt: float) -> None:
        """Advance people, doors and physics by ``dt`` seconds."""
        t_next = self.time + dt
        for person, _, body in self.people:
            x0, y0 = person_position(person, self.time)
            x1, y1 = person_position(person, t_next)
            body.position = (x0, y0)
            body.velocity = ((x1 - x0) / dt, (y1 - y0) / dt)
        touching, self._touching = self._touching, set()
        robot = None if self._robot is None else (float(self._robot.position.x), float(self._robot.position.y))
        for door in self.doors:
            door.advance(self.time, dt, touching=robot if door.ident in touching else None)
        self.space.step(dt)  # pre_solve records which doors touch the robot in this step, for the next one
        for door in self.doors:
            door.sync()
        self.time = t_next

    def door_moved(self, ident: int, t0: float, t1: float) -> bool:
        """Whether obstacle ``ident`` is a scheduled door that was in motion at some time in ``[t0, t1]``."""
        return any(d.ident == ident and d.moved_between(t0, t1) for d in self.doors)

    def sonar_arrays(self) -> tuple[FloatArray, FloatArray, IntArray, IntArray]:
        """Every primitive the sonar sees now: the static ones, and people and doors where they are now."""
        segments, circles, _, _ = self._arrays
        k = self._n_static_circles
        for person, _, _body in self.people:
            circles[k, 0], circles[k, 1] = person_position(person, self.time)
            k += 1
        j = self._n_static_segments
        half = self.scenario.wall_thickness / 2.0
        for door in self.doors:
            segs, circs = capsule_parts(*door.capsule(), half)
            segments[j:j + 2] = segs
            circles[k:k + 2] = circs
            j += 2
            k += 2
        return self._arrays
