"""Door geometry: every quantity the executor and the door-transit behaviour derive from a map door.

Frame of a door ``[a, b]``: ``m`` its midpoint, ``u = (b - a) / |b - a|`` the unit vector along it, ``n`` its
normal, ``h = |b - a| / 2`` its half width. A point's *frame* is (offset along ``u`` from ``m``, signed
offset along ``n``). On top of that frame:

* :func:`door_geometry`: the transit zone, door speed and wait distance per door (the formulas are in
  :mod:`ark.doors.transit`), with :func:`door_frame` / :func:`in_zone` written against ``ops`` so the behaviour
  runs on floats and yields z3 terms;
* :func:`crossings`: where a polyline crosses a door's opening;
* :func:`standoffs`: the centre-line waypoint distances used by :mod:`ark.doors.approach`;
* :func:`door_ahead`: the passable door in front of a robot pose (the door a robot waiting at it faces).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from ark.arbiter.governor import stop_distance
from ark.behaviours.common import derive
from ark.params import RobotParams
from ark.types import Pose
from ark.verify.ops import FLOAT, Ops
from ark.world.model import Door

__all__ = ["Crossing", "DoorGeometry", "crossings", "door_ahead", "door_frame", "door_geometry", "frame", "in_box",
           "in_zone", "point_segment", "standoffs"]

R = TypeVar("R")
B = TypeVar("B")


@dataclass(frozen=True, slots=True)
class DoorGeometry:
    """One doorway: midpoint, unit vector along it, half width, zone depth, door speed and wait distance."""

    name: str
    mx: float
    my: float
    ux: float
    uy: float
    half_width: float
    zone_depth: float
    speed: float
    wait_distance: float

    @property
    def width(self) -> float:
        """The doorway's width (m)."""
        return 2.0 * self.half_width


def door_geometry(doors: Sequence[Door], params: RobotParams) -> tuple[DoorGeometry, ...]:
    """The transit geometry of every door not modelled closed (formulas: :mod:`ark.doors.transit`)."""
    d = derive(params, FLOAT)
    zone = params.avoid_distance + stop_distance(params.max_speed, d, FLOAT) + 2.0 * params.radius
    result = []
    for door in doors:
        if door.state == "closed":
            continue
        (ax, ay), (bx, by) = door.start, door.end
        length = math.hypot(bx - ax, by - ay)
        if length <= 2.0 * params.radius:
            continue  # too narrow for the robot: the planner never routes through it
        clearance = (length - 2.0 * params.radius) / 2.0
        speed = params.max_speed * min(1.0, clearance / params.avoid_distance)
        wait = params.avoid_distance + stop_distance(speed, d, FLOAT) + params.governor_margin
        result.append(
            DoorGeometry(door.name, (ax + bx) / 2, (ay + by) / 2, (bx - ax) / length, (by - ay) / length,
                         length / 2, zone, speed, wait)
        )
    return tuple(result)


def door_frame(g: DoorGeometry, x: R, y: R, ops: Ops[R, B]) -> tuple[R, R]:
    """Position ``(x, y)`` in door ``g``'s frame: (offset along the door from its midpoint, distance from its line)."""
    rx, ry = ops.sub(x, ops.const(g.mx)), ops.sub(y, ops.const(g.my))
    along = ops.add(ops.mul(ops.const(g.ux), rx), ops.mul(ops.const(g.uy), ry))
    normal = ops.sub(ops.mul(ops.const(g.ux), ry), ops.mul(ops.const(g.uy), rx))
    return along, ops.abs(normal)


def in_zone(g: DoorGeometry, x: R, y: R, ops: Ops[R, B]) -> B:
    """Whether position ``(x, y)`` is in door ``g``'s zone."""
    along, normal = door_frame(g, x, y, ops)
    return ops.and_(ops.le(ops.abs(along), ops.const(g.half_width)), ops.le(normal, ops.const(g.zone_depth)))


def frame(door: Door, x: float, y: float) -> tuple[float, float, float]:
    """(along from the midpoint, signed normal distance, half width) of point (x, y) for ``door``."""
    (ax, ay), (bx, by) = door.start, door.end
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    rx, ry = x - (ax + bx) / 2, y - (ay + by) / 2
    return ux * rx + uy * ry, ux * ry - uy * rx, length / 2


def in_box(door: Door, x: float, y: float, depth: float) -> bool:
    """Whether ``(x, y)`` lies in front of ``door``'s opening within ``depth`` of its line (either side)."""
    along, normal, half = frame(door, x, y)
    # a hair of slack keeps points already on the box's edge inside it, so a second rewrite changes nothing
    return abs(along) <= half and abs(normal) <= depth + 1e-9


@dataclass(frozen=True, slots=True)
class Crossing:
    """The path crosses ``door`` between poses ``index`` and ``index + 1``, going to the side ``sign`` (+1/-1)."""

    door: Door
    index: int
    sign: float


def crossings(poses: Sequence[Pose], doors: Sequence[Door]) -> list[Crossing]:
    """Where the path ``poses`` crosses each door's segment, in path order."""
    found: list[Crossing] = []
    if len(poses) < 2:
        return found
    xy = np.array([(p.x, p.y) for p in poses], dtype=float)
    for door in doors:
        (ax, ay), (bx, by) = door.start, door.end
        length = math.hypot(bx - ax, by - ay)
        if length == 0:
            continue
        ux, uy = (bx - ax) / length, (by - ay) / length
        rx, ry = xy[:, 0] - (ax + bx) / 2, xy[:, 1] - (ay + by) / 2
        along, normal = ux * rx + uy * ry, ux * ry - uy * rx
        n0, n1, a0, a1 = normal[:-1], normal[1:], along[:-1], along[1:]
        # a step whose ends lie on opposite sides of the door's line, meeting it within the opening
        changes = np.flatnonzero(((n0 < 0) != (n1 < 0)) & (n0 != n1))
        for i in changes:
            t = n0[i] / (n0[i] - n1[i])
            if abs(a0[i] + t * (a1[i] - a0[i])) <= length / 2:
                found.append(Crossing(door, int(i), 1.0 if n1[i] > n0[i] else -1.0))
    return sorted(found, key=lambda c: c.index)


def standoffs(door: Door, params: RobotParams) -> tuple[float, float]:
    """The centre-line waypoints' distances from ``door``'s line, preferred first: beyond a panel's reach (the
    door's width) by ``radius + governor_margin``, then the near standoff ``radius + avoid_distance``."""
    near = params.radius + params.avoid_distance
    return max(near, math.dist(door.start, door.end) + params.radius + params.governor_margin), near


def point_segment(x: float, y: float, a: tuple[float, float],
                  b: tuple[float, float]) -> tuple[float, tuple[float, float]]:
    """Distance from ``(x, y)`` to segment ``[a, b]`` and the nearest point of it."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    span = dx * dx + dy * dy
    t = 0.0 if span == 0 else max(0.0, min(1.0, ((x - a[0]) * dx + (y - a[1]) * dy) / span))
    px, py = a[0] + t * dx, a[1] + t * dy
    return math.hypot(x - px, y - py), (px, py)


def door_ahead(pose: Pose, doors: Sequence[Door], params: RobotParams, reach: float) -> Door | None:
    """The nearest of ``doors`` whose segment is within ``reach`` of ``pose`` and within the forward half-angle of
    its heading (a robot standing on the door's line counts as facing it), or ``None``."""
    best: tuple[float, Door] | None = None
    for door in doors:
        dist, (px, py) = point_segment(pose.x, pose.y, door.start, door.end)
        if dist > reach:
            continue
        bearing = abs(math.remainder(math.atan2(py - pose.y, px - pose.x) - pose.theta, 2 * math.pi))
        if dist > 1e-9 and bearing > params.forward_half_angle:
            continue
        if best is None or dist < best[0]:
            best = (dist, door)
    return None if best is None else best[1]
