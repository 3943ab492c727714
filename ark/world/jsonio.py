"""The JSON form of a world (``ark check MAP --json``), in metres, and its validating reader.

Shape::

    {"landscape": str, "unit": "meter", "bounds": [[xmin, xmax], [ymin, ymax]],
     "elevation": [low, high] | null,
     "places": [{"name", "x", "y"}],
     "obstacles": [{"name", "kind": "wall", "start", "end", "elevation"}
                   | {"name", "kind": "cylinder", "center", "radius", "elevation"}],
     "landmarks": [{"name", "kind", "position", "elevation"}],
     "regions": [{"name", "kind", "polygon", "cost"}],
     "doors": [{"name", "start", "end", "state"}]}

Points are ``[x, y]`` lists; an item's ``elevation`` is ``[low, high]`` or ``null``. ``unit`` is always
``"meter"`` because every length is already converted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, cast

from ark.errors import MapError
from ark.world.model import DOOR_STATES, Cylinder, Door, DoorState, Landmark, Place, Point, Region, Wall, World
from ark.world.validate import problems

__all__ = ["world_from_json", "world_to_json"]

JSON = dict[str, Any]


def _pt(p: Point) -> list[float]:
    return [p[0], p[1]]


def _rng(r: tuple[float, float] | None) -> list[float] | None:
    return None if r is None else [r[0], r[1]]


def world_to_json(world: World) -> JSON:
    """The world as plain JSON-ready data (the ``ark check --json`` shape), lengths in metres."""
    obstacles: list[JSON] = []
    for o in world.obstacles:
        if isinstance(o, Wall):
            wall = {"name": o.name, "kind": "wall", "start": _pt(o.start), "end": _pt(o.end)}
            obstacles.append({**wall, "elevation": _rng(o.elevation)})
        else:
            obstacles.append(
                {
                    "name": o.name,
                    "kind": "cylinder",
                    "center": _pt(o.center),
                    "radius": o.radius,
                    "elevation": _rng(o.elevation),
                }
            )
    return {
        "landscape": world.landscape,
        "unit": "meter",
        "bounds": [_rng(world.x_range), _rng(world.y_range)],
        "elevation": _rng(world.elevation),
        "places": [{"name": p.name, "x": p.x, "y": p.y} for p in world.places],
        "obstacles": obstacles,
        "landmarks": [
            {"name": m.name, "kind": m.kind, "position": _pt(m.position), "elevation": _rng(m.elevation)}
            for m in world.landmarks
        ],
        "regions": [
            {"name": r.name, "kind": r.kind, "polygon": [_pt(p) for p in r.polygon], "cost": r.cost}
            for r in world.regions
        ],
        "doors": [{"name": d.name, "start": _pt(d.start), "end": _pt(d.end), "state": d.state} for d in world.doors],
    }


class _Reader:
    """Typed access to untrusted JSON; every failure is a ``MapError`` naming the JSON path."""

    def __init__(self, path: str) -> None:
        self.path = path

    def fail(self, where: str, message: str) -> MapError:
        return MapError(f"{where}: {message}", path=self.path)

    def obj(self, data: object, where: str, keys: Sequence[str], optional: Sequence[str] = ()) -> Mapping[str, Any]:
        if not isinstance(data, Mapping):
            raise self.fail(where, "expected an object")
        allowed = set(keys) | set(optional)
        for key in data:
            if key not in allowed:
                raise self.fail(where, f"unknown key {key!r}")
        for key in keys:
            if key not in data:
                raise self.fail(where, f"missing key {key!r}")
        return cast(Mapping[str, Any], data)

    def num(self, data: object, where: str) -> float:
        # bool is an int subclass; a JSON true is not a number.
        if isinstance(data, bool) or not isinstance(data, int | float):
            raise self.fail(where, "expected a number")
        try:
            value = float(data)
        except OverflowError:
            raise self.fail(where, "number out of range") from None
        if not math.isfinite(value):
            raise self.fail(where, "expected a finite number")
        return value

    def text(self, data: object, where: str) -> str:
        if not isinstance(data, str):
            raise self.fail(where, "expected a string")
        return data

    def seq(self, data: object, where: str) -> list[Any]:
        if not isinstance(data, list | tuple):
            raise self.fail(where, "expected a list")
        return list(data)

    def pair(self, data: object, where: str) -> tuple[float, float]:
        items = self.seq(data, where)
        if len(items) != 2:
            raise self.fail(where, "expected two numbers")
        return self.num(items[0], f"{where}[0]"), self.num(items[1], f"{where}[1]")

    def opt_pair(self, data: object, where: str) -> tuple[float, float] | None:
        return None if data is None else self.pair(data, where)


def _items(r: _Reader, data: Mapping[str, Any], key: str) -> list[tuple[str, Any]]:
    return [(f"{key}[{i}]", item) for i, item in enumerate(r.seq(data.get(key, []), key))]


def world_from_json(data: object, path: str = "<json>", *, check: bool = True) -> World:
    """Build a ``World`` from its JSON form, validating types and shape.

    With ``check`` (the default) the world must also satisfy every semantic rule of
    ``ark.world.validate``; the first problem is raised. Every failure is a ``MapError`` whose message
    names the JSON path at fault (line and column are 0: JSON has no source positions here).
    """
    r = _Reader(path)
    top = r.obj(
        data,
        "world",
        ("landscape", "bounds"),
        ("unit", "elevation", "places", "obstacles", "landmarks", "regions", "doors"),
    )
    unit = top.get("unit", "meter")
    if unit not in ("meter", "metre"):
        raise r.fail("unit", "JSON worlds are in metres: expected 'meter'")
    bounds = r.seq(top["bounds"], "bounds")
    if len(bounds) != 2:
        raise r.fail("bounds", "expected [[xmin, xmax], [ymin, ymax]]")
    places = []
    for where, item in _items(r, top, "places"):
        o = r.obj(item, where, ("name", "x", "y"))
        x, y = r.num(o["x"], f"{where}.x"), r.num(o["y"], f"{where}.y")
        places.append(Place(r.text(o["name"], f"{where}.name"), x, y))
    obstacles: list[Wall | Cylinder] = []
    for where, item in _items(r, top, "obstacles"):
        kind = r.obj(item, where, ("kind",), ("name", "start", "end", "center", "radius", "elevation"))["kind"]
        if kind == "wall":
            o = r.obj(item, where, ("name", "kind", "start", "end"), ("elevation",))
            obstacles.append(
                Wall(
                    r.text(o["name"], f"{where}.name"),
                    r.pair(o["start"], f"{where}.start"),
                    r.pair(o["end"], f"{where}.end"),
                    r.opt_pair(o.get("elevation"), f"{where}.elevation"),
                )
            )
        elif kind == "cylinder":
            o = r.obj(item, where, ("name", "kind", "center", "radius"), ("elevation",))
            obstacles.append(
                Cylinder(
                    r.text(o["name"], f"{where}.name"),
                    r.pair(o["center"], f"{where}.center"),
                    r.num(o["radius"], f"{where}.radius"),
                    r.opt_pair(o.get("elevation"), f"{where}.elevation"),
                )
            )
        else:
            raise r.fail(f"{where}.kind", "expected 'wall' or 'cylinder'")
    landmarks = []
    for where, item in _items(r, top, "landmarks"):
        o = r.obj(item, where, ("name", "kind", "position"), ("elevation",))
        landmarks.append(
            Landmark(
                r.text(o["name"], f"{where}.name"),
                r.text(o["kind"], f"{where}.kind"),
                r.pair(o["position"], f"{where}.position"),
                r.opt_pair(o.get("elevation"), f"{where}.elevation"),
            )
        )
    regions = []
    for where, item in _items(r, top, "regions"):
        o = r.obj(item, where, ("name", "kind", "polygon", "cost"))
        points = r.seq(o["polygon"], f"{where}.polygon")
        polygon = tuple(r.pair(p, f"{where}.polygon[{i}]") for i, p in enumerate(points))
        name, kind = r.text(o["name"], f"{where}.name"), r.text(o["kind"], f"{where}.kind")
        regions.append(Region(name, kind, polygon, r.num(o["cost"], f"{where}.cost")))
    doors = []
    for where, item in _items(r, top, "doors"):
        o = r.obj(item, where, ("name", "start", "end"), ("state",))
        state = o.get("state", "unknown")
        if state not in DOOR_STATES:
            raise r.fail(f"{where}.state", "expected 'open', 'closed' or 'unknown'")
        doors.append(
            Door(
                r.text(o["name"], f"{where}.name"),
                r.pair(o["start"], f"{where}.start"),
                r.pair(o["end"], f"{where}.end"),
                cast(DoorState, state),
            )
        )
    world = World(
        landscape=r.text(top["landscape"], "landscape"),
        x_range=r.pair(bounds[0], "bounds[0]"),
        y_range=r.pair(bounds[1], "bounds[1]"),
        elevation=r.opt_pair(top.get("elevation"), "elevation"),
        places=tuple(places),
        obstacles=tuple(obstacles),
        landmarks=tuple(landmarks),
        regions=tuple(regions),
        doors=tuple(doors),
    )
    if check:
        found = problems(world)
        if found:
            first = found[0]
            raise MapError(f"{first.item}: {first.message}" if first.item else first.message, path=path)
    return world
