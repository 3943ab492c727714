"""Doorway waypoints: make the subgoal list cross every door straight through its middle.

A lattice path may reach a doorway obliquely and turn inside it, where the jambs sit within avoid's
threshold of the forward sonars. For every door the planned path crosses, :func:`through_doors` replaces
the subgoals inside the door's approach box by two waypoints on the door's centre line, ``D`` before and
``D`` after it, so the robot arrives aligned with the door's normal and drives through centred, where door
transit and the side sonars keep it. After the door ``D = radius + avoid_distance`` (the near standoff); before
it ``D`` is the door's width plus ``radius + governor_margin``, where that waypoint and the point
``avoid_distance`` farther out are free (room to turn square there), else the near standoff. A hinged panel
swung open towards the robot lies along a jamb's normal, up to one door width from the door line: a robot
turning in from the side towards a standoff inside that reach sees the panel ahead as a closed door (door
transit waits); from beyond it, it turns square first and the panel lies beside its corridor. A waypoint
whose cell the planner does not hold free for some heading is not inserted (the door keeps the planner's own
subgoals).

The reactive layer applies the same rewrite to every goal list it is given (:func:`doorway_goals`, used by
:func:`ark.executor.controller.controller_for`), with the world's own geometry deciding which waypoints are
free (:func:`clear_of_structure`), so a robot driven by a raw planner route (``ark sim``) crosses centred too;
it first moves subgoals that hug a wall away from it (:func:`off_structure`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ark.params import RobotParams
from ark.types import Pose
from ark.world.model import Door, Wall, World

__all__ = ["Crossing", "clear_of_structure", "crossings", "doorway_goals", "off_structure", "standoffs",
           "through_doors"]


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


def through_doors(
    subgoals: Sequence[Pose],
    poses: Sequence[Pose],
    doors: Sequence[Door],
    params: RobotParams,
    is_free: Callable[[float, float], bool],
) -> tuple[Pose, ...]:
    """``subgoals`` with each door crossing of ``poses`` replaced by the two centre-line waypoints."""
    result = list(subgoals)
    for crossing in crossings(poses, doors):
        door = crossing.door
        (ax, ay), (bx, by) = door.start, door.end
        length = math.hypot(bx - ax, by - ay)
        ux, uy = (bx - ax) / length, (by - ay) / length
        nx, ny = -uy * crossing.sign, ux * crossing.sign  # the normal, pointing the way the path goes
        mx, my = (ax + bx) / 2, (ay + by) / 2
        heading = math.atan2(ny, nx)
        far, near = standoffs(door, params)
        for depth in (far, near):
            before = Pose(mx - depth * nx, my - depth * ny, heading)
            after = Pose(mx + near * nx, my + near * ny, heading)  # beyond the door: the standoff is behind it
            # a far standoff needs room: free avoid_distance farther out too, so the robot can turn square there
            room = params.avoid_distance if depth > near else 0.0
            if (is_free(before.x, before.y) and is_free(after.x, after.y)
                    and is_free(before.x - room * nx, before.y - room * ny)):
                break
        else:
            continue
        # the box is the farthest standoff's, so a second rewrite of the list finds the waypoints inside it
        inside = [i for i, g in enumerate(result) if _in_box(door, g, far)]
        if not inside:
            # no subgoal near the door: insert both before the first subgoal beyond the crossing
            j = _first_beyond(result, poses, crossing.index)
            result[j:j] = [before, after]
        elif inside[-1] == len(result) - 1:
            result[inside[0] :] = [before, after, result[-1]]  # keep the final goal itself
        else:
            result[inside[0] : inside[-1] + 1] = [before, after]
    return tuple(result)


def standoffs(door: Door, params: RobotParams) -> tuple[float, float]:
    """The centre-line waypoints' distances from ``door``'s line, preferred first: beyond a panel's reach (the
    door's width) by ``radius + governor_margin``, then the near standoff ``radius + avoid_distance``."""
    near = params.radius + params.avoid_distance
    return max(near, math.dist(door.start, door.end) + params.radius + params.governor_margin), near


def _in_box(door: Door, g: Pose, depth: float) -> bool:
    along, normal, half = _frame(door, g.x, g.y)
    # a hair of slack keeps waypoints already on the box's edge inside it, so a second rewrite changes nothing
    return abs(along) <= half and abs(normal) <= depth + 1e-9


def _segment_distance(x: float, y: float, a: tuple[float, float], b: tuple[float, float]) -> float:
    dx, dy = b[0] - a[0], b[1] - a[1]
    span = dx * dx + dy * dy
    t = 0.0 if span == 0 else max(0.0, min(1.0, ((x - a[0]) * dx + (y - a[1]) * dy) / span))
    return math.hypot(x - a[0] - t * dx, y - a[1] - t * dy)


def clear_of_structure(world: World, params: RobotParams) -> Callable[[float, float], bool]:
    """Whether the robot centred at ``(x, y)`` keeps ``governor_margin`` off every modelled obstacle and closed door."""
    clearance = params.radius + params.governor_margin
    segments = [(w.start, w.end) for w in world.obstacles if isinstance(w, Wall)]
    segments += [(d.start, d.end) for d in world.doors if d.state == "closed"]
    circles = [(c.center, c.radius) for c in world.obstacles if not isinstance(c, Wall)]

    def free(x: float, y: float) -> bool:
        if not (world.x_range[0] + clearance <= x <= world.x_range[1] - clearance
                and world.y_range[0] + clearance <= y <= world.y_range[1] - clearance):
            return False
        return (all(_segment_distance(x, y, a, b) >= clearance for a, b in segments)
                and all(math.dist((x, y), c) - r >= clearance for c, r in circles))

    return free


def doorway_goals(goals: Sequence[Pose], start: Pose, doors: Sequence[Door], params: RobotParams,
                  is_free: Callable[[float, float], bool]) -> tuple[Pose, ...]:
    """The goal list ``goals`` (driven from ``start``) crossing every door of ``doors`` on its centre line.

    The polyline from ``start`` through the goals stands for the path, so a goal list that already crosses
    centred (one from :func:`through_doors`) comes back unchanged. A door whose approach box the robot is
    already in (give or take twice the goal tolerance) is left alone: it has passed the standoff waypoint,
    and sending it back there would undo it.
    """
    if not goals:
        return tuple(goals)
    # within a goal tolerance (twice, for the estimate's drift) of the box: the standoff counts as reached
    slack = 2.0 * params.goal_tolerance
    ahead = [d for d in doors
             if math.dist(d.start, d.end) > 0 and not _in_box(d, start, standoffs(d, params)[0] + slack)]
    return through_doors(goals, (start, *goals), ahead, params, is_free)


def _first_beyond(subgoals: Sequence[Pose], poses: Sequence[Pose], index: int) -> int:
    """The first subgoal whose nearest path pose comes after pose ``index`` (the last one if none does)."""
    for j, g in enumerate(subgoals):
        k = min(range(len(poses)), key=lambda i: (poses[i].x - g.x) ** 2 + (poses[i].y - g.y) ** 2)
        if k > index:
            return j
    return max(len(subgoals) - 1, 0)


def off_structure(goals: Sequence[Pose], world: World, params: RobotParams) -> tuple[Pose, ...]:
    """``goals`` with every subgoal but the last moved straight away from the nearest wall or closed door to
    ``diameter + escape_distance`` from it, where that point is farther from all structure than the subgoal.

    A planner route hugs corners at little more than the robot's radius; there avoid and escape keep the robot
    from ever getting within the goal tolerance, and the controller reports BLOCKED. At the new distance the
    robot, even turned towards the structure, reads a robot radius more than ``escape_distance``.
    """
    want = 2.0 * params.radius + params.escape_distance
    segments = [(w.start, w.end) for w in world.obstacles if isinstance(w, Wall)]
    segments += [(d.start, d.end) for d in world.doors if d.state == "closed"]
    if not segments or len(goals) < 2:
        return tuple(goals)

    def nearest(x: float, y: float) -> tuple[float, float, float]:
        best = (math.inf, x, y)
        for (ax, ay), (bx, by) in segments:
            dx, dy = bx - ax, by - ay
            span = dx * dx + dy * dy
            t = 0.0 if span == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / span))
            px, py = ax + t * dx, ay + t * dy
            d = math.hypot(x - px, y - py)
            if d < best[0]:
                best = (d, px, py)
        return best

    moved = []
    for g in goals[:-1]:
        d, px, py = nearest(g.x, g.y)
        if 0 < d < want:
            k = want / d
            candidate = Pose(px + (g.x - px) * k, py + (g.y - py) * k, g.theta)
            if nearest(candidate.x, candidate.y)[0] > d:
                g = candidate
        moved.append(g)
    return (*moved, goals[-1])
