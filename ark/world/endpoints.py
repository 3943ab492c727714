"""The one check of a task's start and goal against the map, shared by plan, run, sim and serve.

A start or goal is bad input when its point lies outside the map's ``width`` x ``height`` rectangle (a
non-finite coordinate included) or when the robot's disc there overlaps modelled structure: a wall, a
cylinder or a closed door (touching is not overlapping). Every verb and API entry point that takes an
endpoint calls :func:`check_endpoints` before doing anything with it, so the message is the same everywhere.
"""

from __future__ import annotations

import math

from ark.errors import InvalidArgument
from ark.world.model import Cylinder, Point, Wall, World

__all__ = ["check_endpoints", "endpoint_problem", "point_of"]


def _segment_distance(p: Point, a: Point, b: Point) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - (a[0] + t * dx), p[1] - (a[1] + t * dy))


def _fmt(v: float) -> str:
    return f"{v:g}"


def endpoint_problem(world: World, x: float, y: float, radius: float, which: str) -> str | None:
    """Why the robot (a disc of ``radius`` metres) cannot stand at ``(x, y)`` as the task's ``which``
    (``start`` or ``goal``), or ``None`` when it can."""
    where = f"{which} ({_fmt(x)}, {_fmt(y)})"
    (x0, x1), (y0, y1) = world.x_range, world.y_range
    if not (math.isfinite(x) and math.isfinite(y) and x0 <= x <= x1 and y0 <= y <= y1):
        return f"{where} is outside the map (x {_fmt(x0)} to {_fmt(x1)}, y {_fmt(y0)} to {_fmt(y1)})"
    here = (x, y)
    for o in world.obstacles:
        if isinstance(o, Wall) and _segment_distance(here, o.start, o.end) < radius:
            return f"{where} is in collision: the robot (radius {_fmt(radius)} m) there overlaps wall {o.name!r}"
        if isinstance(o, Cylinder) and math.hypot(x - o.center[0], y - o.center[1]) < radius + o.radius:
            return f"{where} is in collision: the robot (radius {_fmt(radius)} m) there overlaps cylinder {o.name!r}"
    for d in world.doors:
        if d.state == "closed" and _segment_distance(here, d.start, d.end) < radius:
            return f"{where} is in collision: the robot (radius {_fmt(radius)} m) there overlaps closed door {d.name!r}"
    return None


def point_of(world: World, endpoint: object) -> tuple[float, float] | None:
    """The point of an endpoint given as a place name, ``(x, y)``, ``(x, y, theta)`` or a pose (``.x``, ``.y``);
    ``None`` when it names no place of ``world`` or has no point (whoever resolves it reports that)."""
    if isinstance(endpoint, str):
        place = next((p for p in world.places if p.name == endpoint), None)
        return None if place is None else (place.x, place.y)
    if isinstance(endpoint, tuple | list) and len(endpoint) in (2, 3):
        x, y = endpoint[0], endpoint[1]
    else:
        x, y = getattr(endpoint, "x", None), getattr(endpoint, "y", None)
    if isinstance(x, int | float) and isinstance(y, int | float):
        return float(x), float(y)
    return None


def check_endpoints(world: World, radius: float, **endpoints: tuple[float, float] | None) -> None:
    """Raise ``InvalidArgument`` naming the first bad endpoint (keyword order), e.g.
    ``check_endpoints(world, 0.135, start=(37.5, 17.0), goal=(26.5, 23.4))``; ``None`` endpoints are skipped."""
    for which, point in endpoints.items():
        if point is None:
            continue
        problem = endpoint_problem(world, float(point[0]), float(point[1]), radius, which)
        if problem is not None:
            raise InvalidArgument(problem)
