"""The scenario file (JSON): a world, a start, goals, what the map does not know, and how to run it.

Shape (every length in metres, times in seconds, angles in degrees)::

    {"map": "maps/york-lab.ark"            # a world file, relative to the scenario file ...
     "world": {...},                       # ... or an inline world in the ark JSON form (ark check --json)
     "start": [x, y, theta_deg] | "Place",
     "goals": [[x, y], [x, y, theta_deg], "Place", ...],   # a goal list for the reactive layer ...
     "goal": "Place" | [x, y],             # ... or one goal the planner plans a path to
     "boxes": [{"name", "center": [x, y], "size": [w, h], "angle": deg}],
     "railings": [{"name", "start": [x, y], "end": [x, y], "thickness": m}],
     "people": [{"name", "path": [[x, y], ...], "speed": m/s, "radius": m, "start_time": s}],
     "doors": [{"door": name, "events": [[t, "open" | "closed"], ...],
                "kind": "sliding" | "hinged", "hinge": "start" | "end", "swing": "left" | "right",
                "speed": m/s}],        # kind and the rest optional: a sliding door at 0.3 m/s
     "seed": int, "duration": s, "wall_thickness": m, "noise": 1.0, "specular_deg": null | deg,
     "odometry_drift": [scale_v, scale_omega], "substeps": int,   # physics steps per control period
     "metric": "shortest"}                 # the planner's metric, when "goal" is given

Boxes and railings are unmodelled static obstacles; people walk their waypoint path back and forth
at ``speed`` (at most the parameter ``safety.person_speed``). A scheduled door of the map either slides
along its own line (``sliding``, the default) or is a panel turning about its ``hinge`` end (``hinged``),
opening by a quarter turn towards the ``swing`` side: ``left`` or ``right`` of the map's door line seen
from its start towards its end. ``speed`` is how fast the door moves: the sliding speed, or the hinged
panel's tip speed (the passive governor's guarantee assumes it is at most ``safety.person_speed``).
Errors are :class:`ark.errors.ScenarioError` naming the file and the field.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from ark.errors import ArkError, MapError, ScenarioError
from ark.world.model import World

__all__ = [
    "Box",
    "DoorSchedule",
    "Person",
    "Railing",
    "Scenario",
    "load_scenario",
    "scenario_from_json",
    "scenario_to_json",
]

Target = tuple[float, float, float | None] | str  # (x, y, theta_deg or None) or a place name

DEFAULT_WALL_THICKNESS = 0.05  # a thin partition; the map gives centre lines only
DEFAULT_RAILING_THICKNESS = 0.02
DEFAULT_PERSON_RADIUS = 0.25
DEFAULT_DOOR_SPEED = 0.3  # m/s: a door slides open or shut in a few seconds
DOOR_KINDS = ("sliding", "hinged")


@dataclass(frozen=True, slots=True)
class Box:
    """An unmodelled rectangular box: centre, size (w along its own x, h), rotation in degrees."""

    name: str
    center: tuple[float, float]
    size: tuple[float, float]
    angle: float = 0.0

    def corners(self) -> tuple[tuple[float, float], ...]:
        """The four corners, counter-clockwise."""
        c, s = math.cos(math.radians(self.angle)), math.sin(math.radians(self.angle))
        hw, hh = self.size[0] / 2.0, self.size[1] / 2.0
        pts = ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))
        return tuple((self.center[0] + c * x - s * y, self.center[1] + s * x + c * y) for x, y in pts)


@dataclass(frozen=True, slots=True)
class Railing:
    """An unmodelled thin railing: a thick segment (thickness = full width)."""

    name: str
    start: tuple[float, float]
    end: tuple[float, float]
    thickness: float = DEFAULT_RAILING_THICKNESS


@dataclass(frozen=True, slots=True)
class Person:
    """A person walking a waypoint path back and forth at ``speed`` from ``start_time`` on."""

    name: str
    path: tuple[tuple[float, float], ...]
    speed: float
    radius: float = DEFAULT_PERSON_RADIUS
    start_time: float = 0.0


@dataclass(frozen=True, slots=True)
class DoorSchedule:
    """When a door of the map opens and closes: ``(time, "open" | "closed")`` events in time order."""

    door: str
    events: tuple[tuple[float, str], ...]
    kind: str = "sliding"  # or "hinged": a panel turning about its hinge
    hinge: str = "start"  # a hinged door's hinge: the map door's "start" or "end"
    swing: str = "left"  # the side a hinged door opens to, seen from the door's start towards its end
    speed: float = DEFAULT_DOOR_SPEED  # sliding speed, or the hinged panel's tip speed (m/s)


@dataclass(frozen=True)
class Scenario:
    """A whole simulated run; see the module docstring for the JSON form."""

    start: Target
    goals: tuple[Target, ...] = ()
    goal: Target | None = None
    map: str | None = None
    world: World | None = None
    boxes: tuple[Box, ...] = ()
    railings: tuple[Railing, ...] = ()
    people: tuple[Person, ...] = ()
    doors: tuple[DoorSchedule, ...] = ()
    seed: int = 0
    duration: float = 60.0
    wall_thickness: float = DEFAULT_WALL_THICKNESS
    noise: float = 1.0
    specular_deg: float | None = None
    odometry_drift: tuple[float, float] = (0.0, 0.0)
    substeps: int = 1
    metric: str = "shortest"
    source: str = field(default="<scenario>", compare=False)

    def with_(self, **changes: Any) -> Scenario:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def resolve_world(self) -> World:
        """The scenario's world: the inline one, or the map file loaded (relative to the scenario's folder)."""
        if self.world is not None:
            return self.world
        if self.map is None:
            raise ScenarioError("needs a 'map' file or an inline 'world'", path=self.source, field="map")
        base = Path(self.source).parent if self.source not in ("", "<scenario>") else Path.cwd()
        candidates = [base / self.map, Path(self.map)]  # next to the scenario, else from the working folder
        target = next((c for c in candidates if c.exists()), candidates[0])
        try:
            from ark.world.parser import load_world
        except ImportError:  # pragma: no cover - the parser ships with ark
            raise ScenarioError("the world parser is not available", path=self.source, field="map") from None
        try:
            return load_world(target)
        except ArkError:
            raise
        except OSError as exc:
            raise ScenarioError(f"cannot read map {target}: {exc.strerror or exc}", path=self.source,
                                field="map") from None


class _Reader:
    """Typed access to untrusted scenario JSON; failures name the file and the field."""

    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, where: str, message: str) -> ScenarioError:
        return ScenarioError(message, path=self.path, field=where)

    def obj(self, data: object, where: str, allowed: tuple[str, ...],
            required: tuple[str, ...] = ()) -> Mapping[str, Any]:
        if not isinstance(data, Mapping):
            raise self.fail(where, "expected an object")
        for key in data:
            if key not in allowed:
                raise self.fail(f"{where}.{key}" if where else key, "unknown field")
        for key in required:
            if key not in data:
                raise self.fail(f"{where}.{key}" if where else key, "missing")
        return data

    def num(self, data: object, where: str, *, positive: bool = False, nonneg: bool = False) -> float:
        if isinstance(data, bool) or not isinstance(data, int | float) or not math.isfinite(float(data)):
            raise self.fail(where, "expected a finite number")
        value = float(data)
        if positive and value <= 0:
            raise self.fail(where, f"must be positive, got {value:g}")
        if nonneg and value < 0:
            raise self.fail(where, f"must not be negative, got {value:g}")
        return value

    def seq(self, data: object, where: str) -> list[Any]:
        if not isinstance(data, list):
            raise self.fail(where, "expected a list")
        return data

    def text(self, data: object, where: str) -> str:
        if not isinstance(data, str) or not data:
            raise self.fail(where, "expected a non-empty string")
        return data

    def choice(self, data: object, where: str, options: tuple[str, ...]) -> str:
        if data not in options:
            raise self.fail(where, "expected one of " + ", ".join(f'"{o}"' for o in options))
        return str(data)

    def pair(self, data: object, where: str) -> tuple[float, float]:
        items = self.seq(data, where)
        if len(items) != 2:
            raise self.fail(where, "expected [x, y]")
        return self.num(items[0], f"{where}[0]"), self.num(items[1], f"{where}[1]")

    def target(self, data: object, where: str) -> Target:
        if isinstance(data, str):
            return self.text(data, where)
        items = self.seq(data, where)
        if len(items) not in (2, 3):
            raise self.fail(where, "expected a place name, [x, y] or [x, y, theta_deg]")
        theta = self.num(items[2], f"{where}[2]") if len(items) == 3 else None
        return self.num(items[0], f"{where}[0]"), self.num(items[1], f"{where}[1]"), theta


_FIELDS = ("map", "world", "start", "goals", "goal", "boxes", "railings", "people", "doors", "seed", "duration",
           "wall_thickness", "noise", "specular_deg", "odometry_drift", "substeps", "metric", "comment")


def scenario_from_json(data: object, path: str = "<scenario>") -> Scenario:
    """Validate scenario JSON data and build a :class:`Scenario`."""
    r = _Reader(path)
    top = r.obj(data, "", _FIELDS, ("start",))
    world: World | None = None
    if "world" in top:
        from ark.world.jsonio import world_from_json

        try:
            world = world_from_json(top["world"], path)
        except MapError as exc:
            # the world reader names its JSON path ("obstacles[2].start: ..."): fold it into the field
            sub, _, rest = exc.message.partition(": ")
            if not rest:
                raise r.fail("world", exc.message) from None
            raise r.fail("world" if sub == "world" else f"world.{sub}", rest) from None
    map_path = r.text(top["map"], "map") if "map" in top else None
    if (world is None) == (map_path is None):
        raise r.fail("map", "give exactly one of 'map' and 'world'")
    goals = tuple(r.target(g, f"goals[{i}]") for i, g in enumerate(r.seq(top.get("goals", []), "goals")))
    goal = r.target(top["goal"], "goal") if "goal" in top else None
    if bool(goals) == (goal is not None):
        raise r.fail("goals", "give exactly one of 'goals' (a goal list) and 'goal' (planned to)")
    boxes = []
    for i, item in enumerate(r.seq(top.get("boxes", []), "boxes")):
        w = f"boxes[{i}]"
        o = r.obj(item, w, ("name", "center", "size", "angle"), ("center", "size"))
        size = r.pair(o["size"], f"{w}.size")
        if min(size) <= 0:
            raise r.fail(f"{w}.size", "must be positive")
        boxes.append(Box(str(o.get("name", f"box{i}")), r.pair(o["center"], f"{w}.center"), size,
                         r.num(o.get("angle", 0.0), f"{w}.angle")))
    railings = []
    for i, item in enumerate(r.seq(top.get("railings", []), "railings")):
        w = f"railings[{i}]"
        o = r.obj(item, w, ("name", "start", "end", "thickness"), ("start", "end"))
        railings.append(Railing(str(o.get("name", f"railing{i}")), r.pair(o["start"], f"{w}.start"),
                                r.pair(o["end"], f"{w}.end"),
                                r.num(o.get("thickness", DEFAULT_RAILING_THICKNESS), f"{w}.thickness", positive=True)))
    people = []
    for i, item in enumerate(r.seq(top.get("people", []), "people")):
        w = f"people[{i}]"
        o = r.obj(item, w, ("name", "path", "speed", "radius", "start_time"), ("path", "speed"))
        pts = tuple(r.pair(p, f"{w}.path[{j}]") for j, p in enumerate(r.seq(o["path"], f"{w}.path")))
        if not pts:
            raise r.fail(f"{w}.path", "needs at least one waypoint")
        people.append(Person(str(o.get("name", f"person{i}")), pts, r.num(o["speed"], f"{w}.speed", nonneg=True),
                             r.num(o.get("radius", DEFAULT_PERSON_RADIUS), f"{w}.radius", positive=True),
                             r.num(o.get("start_time", 0.0), f"{w}.start_time", nonneg=True)))
    doors = []
    for i, item in enumerate(r.seq(top.get("doors", []), "doors")):
        w = f"doors[{i}]"
        o = r.obj(item, w, ("door", "events", "kind", "hinge", "swing", "speed"), ("door", "events"))
        events = []
        for j, ev in enumerate(r.seq(o["events"], f"{w}.events")):
            pair = r.seq(ev, f"{w}.events[{j}]")
            if len(pair) != 2 or pair[1] not in ("open", "closed"):
                raise r.fail(f"{w}.events[{j}]", "expected [time, \"open\" | \"closed\"]")
            events.append((r.num(pair[0], f"{w}.events[{j}][0]", nonneg=True), str(pair[1])))
        if [t for t, _ in events] != sorted(t for t, _ in events):
            raise r.fail(f"{w}.events", "events must be in time order")
        doors.append(DoorSchedule(r.text(o["door"], f"{w}.door"), tuple(events),
                                  r.choice(o.get("kind", "sliding"), f"{w}.kind", DOOR_KINDS),
                                  r.choice(o.get("hinge", "start"), f"{w}.hinge", ("start", "end")),
                                  r.choice(o.get("swing", "left"), f"{w}.swing", ("left", "right")),
                                  r.num(o.get("speed", DEFAULT_DOOR_SPEED), f"{w}.speed", positive=True)))
    seed = top.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise r.fail("seed", "expected a non-negative integer")
    substeps = top.get("substeps", 1)
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 50:
        raise r.fail("substeps", "expected an integer from 1 to 50")
    specular = top.get("specular_deg")
    drift = r.pair(top.get("odometry_drift", [0.0, 0.0]), "odometry_drift")
    scenario = Scenario(
        start=r.target(top["start"], "start"),
        goals=goals,
        goal=goal,
        map=map_path,
        world=world,
        boxes=tuple(boxes),
        railings=tuple(railings),
        people=tuple(people),
        doors=tuple(doors),
        seed=seed,
        duration=r.num(top.get("duration", 60.0), "duration", positive=True),
        wall_thickness=r.num(top.get("wall_thickness", DEFAULT_WALL_THICKNESS), "wall_thickness", positive=True),
        noise=r.num(top.get("noise", 1.0), "noise", nonneg=True),
        specular_deg=None if specular is None else r.num(specular, "specular_deg", positive=True),
        odometry_drift=drift,
        substeps=substeps,
        metric=r.text(top.get("metric", "shortest"), "metric"),
        source=path,
    )
    return scenario


def _target_json(t: Target) -> object:
    if isinstance(t, str):
        return t
    return [t[0], t[1]] if t[2] is None else [t[0], t[1], t[2]]


def scenario_to_json(s: Scenario) -> dict[str, Any]:
    """The scenario as JSON-ready data (inverse of :func:`scenario_from_json`)."""
    out: dict[str, Any] = {}
    if s.world is not None:
        from ark.world.jsonio import world_to_json

        out["world"] = world_to_json(s.world)
    else:
        out["map"] = s.map
    out["start"] = _target_json(s.start)
    if s.goal is not None:
        out["goal"] = _target_json(s.goal)
    else:
        out["goals"] = [_target_json(g) for g in s.goals]
    out["boxes"] = [{"name": b.name, "center": list(b.center), "size": list(b.size), "angle": b.angle} for b in s.boxes]
    out["railings"] = [asdict(r) | {"start": list(r.start), "end": list(r.end)} for r in s.railings]
    out["people"] = [{"name": p.name, "path": [list(q) for q in p.path], "speed": p.speed, "radius": p.radius,
                      "start_time": p.start_time} for p in s.people]
    out["doors"] = [{"door": d.door, "events": [[t, e] for t, e in d.events], "kind": d.kind, "hinge": d.hinge,
                     "swing": d.swing, "speed": d.speed} for d in s.doors]
    out.update(seed=s.seed, duration=s.duration, wall_thickness=s.wall_thickness, noise=s.noise,
               specular_deg=s.specular_deg, odometry_drift=list(s.odometry_drift), substeps=s.substeps,
               metric=s.metric)
    return out


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    target = Path(path)
    try:
        text = target.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"cannot read: {exc.strerror or exc}", path=str(target)) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ScenarioError(f"{exc.lineno}:{exc.colno}: invalid JSON: {exc.msg}", path=str(target)) from None
    return scenario_from_json(data, str(target))
