"""Doorway waypoints: make the subgoal list cross every door straight through its middle.

A lattice path may reach a doorway obliquely and turn inside it, where the jambs sit within avoid's
threshold of the forward sonars. For every door the planned path crosses, :func:`through_doors` replaces
the subgoals inside the door's approach box by two waypoints on the door's centre line, ``D`` before and
``D`` after it (``D = radius + avoid_distance``), so the robot arrives aligned with the door's normal and
drives through centred, where door transit and the side sonars keep it. A waypoint whose cell the planner
does not hold free for some heading is not inserted (the door keeps the planner's own subgoals).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ark.params import RobotParams
from ark.types import Pose
from ark.world.model import Door

__all__ = ["Crossing", "crossings", "through_doors"]


@dataclass(frozen=True, slots=True)
class Crossing:
    """The path crosses ``door`` between poses ``index`` and ``index + 1``, going to the side ``sign`` (+1/-1)."""

    door: Door
    index: int
    sign: float


def _frame(door: Door, x: float, y: float) -> tuple[float, float, float]:
    """(along from the midpoint, signed normal distance, half width) of point (x, y) for ``door``."""
    (ax, ay), (bx, by) = door.start, door.end
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    rx, ry = x - (ax + bx) / 2, y - (ay + by) / 2
    return ux * rx + uy * ry, ux * ry - uy * rx, length / 2


def crossings(poses: Sequence[Pose], doors: Sequence[Door]) -> list[Crossing]:
    """Where the path ``poses`` crosses each door's segment, in path order."""
    found: list[Crossing] = []
    for door in doors:
        if math.dist(door.start, door.end) == 0:
            continue
        for i in range(len(poses) - 1):
            a0, n0, h = _frame(door, poses[i].x, poses[i].y)
            a1, n1, _ = _frame(door, poses[i + 1].x, poses[i + 1].y)
            if (n0 < 0) != (n1 < 0) and n0 != n1:
                t = n0 / (n0 - n1)
                if abs(a0 + t * (a1 - a0)) <= h:
                    found.append(Crossing(door, i, 1.0 if n1 > n0 else -1.0))
    return sorted(found, key=lambda c: c.index)


def through_doors(
    subgoals: Sequence[Pose],
    poses: Sequence[Pose],
    doors: Sequence[Door],
    params: RobotParams,
    is_free: Callable[[float, float], bool],
) -> tuple[Pose, ...]:
    """``subgoals`` with each door crossing of ``poses`` replaced by the two centre-line waypoints."""
    depth = params.radius + params.avoid_distance
    result = list(subgoals)
    for crossing in crossings(poses, doors):
        door = crossing.door
        (ax, ay), (bx, by) = door.start, door.end
        length = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        nx, ny = -uy * crossing.sign, ux * crossing.sign  # the normal, pointing the way the path goes
        mx, my = (ax + bx) / 2, (ay + by) / 2
        heading = math.atan2(ny, nx)
        before = Pose(mx - depth * nx, my - depth * ny, heading)
        after = Pose(mx + depth * nx, my + depth * ny, heading)
        if not (is_free(before.x, before.y) and is_free(after.x, after.y)):
            continue
        inside = [i for i, g in enumerate(result) if _in_box(door, g, depth)]
        if not inside:
            # no subgoal near the door: insert both before the first subgoal beyond the crossing
            j = _first_beyond(result, poses, crossing.index)
            result[j:j] = [before, after]
        elif inside[-1] == len(result) - 1:
            result[inside[0] :] = [before, after, result[-1]]  # keep the final goal itself
        else:
            result[inside[0] : inside[-1] + 1] = [before, after]
    return tuple(result)


def _in_box(door: Door, g: Pose, depth: float) -> bool:
    along, normal, half = _frame(door, g.x, g.y)
    return abs(along) <= half and abs(normal) <= depth


def _first_beyond(subgoals: Sequence[Pose], poses: Sequence[Pose], index: int) -> int:
    """The first subgoal whose nearest path pose comes after pose ``index`` (the last one if none does)."""
    for j, g in enumerate(subgoals):
        k = min(range(len(poses)), key=lambda i: (poses[i].x - g.x) ** 2 + (poses[i].y - g.y) ** 2)
        if k > index:
            return j
    return max(len(subgoals) - 1, 0)
