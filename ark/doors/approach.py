"""Doorway waypoints: make the subgoal list cross every door straight through its middle.

A lattice path may reach a doorway obliquely and turn inside it, where the jambs sit within avoid's
threshold of the forward sonars. For every door the planned path crosses, :func:`through_doors` replaces
the subgoals inside the door's approach box by two waypoints on the door's centre line, ``D`` before and
``D`` after it, so the robot arrives aligned with the door's normal and drives through centred, where door
transit and the side sonars keep it. After the door ``D = radius + avoid_distance`` (the near standoff); before
it ``D`` is the door's width plus ``radius + governor_margin`` where that waypoint clears all known structure by
``radius + avoid_distance`` (room to turn square there without avoid taking over), else the near standoff. A
hinged panel swung open towards the robot lies along a jamb's normal, up to one door width from the door line: a robot
turning in from the side towards a standoff inside that reach sees the panel ahead as a closed door (door
transit waits); from beyond it, it turns square first and the panel lies beside its corridor. A near waypoint
closer than ``radius + governor_margin`` to structure is not inserted (the door keeps the planner's own
subgoals).

The crossing line is the door's centre line unless known structure (a box the supervisor marked in or beside the
doorway) comes within the *sensing berth* of it, ``radius + sonar min_range + governor_margin``: nearer than that a
sonar is blanked and the governor stops the robot on the line. Then it is the line parallel to the normal, a cell at
a time off the centre, nearest the centre whose whole length between the two waypoints keeps that berth; with none,
the centre line as before. A list that already crosses a door on such a pair of waypoints (the planner's, rewritten
with the blockages it knows) keeps them.

Both the planner (:class:`ark.executor.planning.GridRoutePlanner`) and the reactive layer (every goal list it
is given, :func:`doorway_goals`, used by :func:`ark.doors.controller.controller_for`) apply this rewrite with the
same clearance (:func:`structure_clearance` of their world), so a list the planner rewrote comes back from the
controller unchanged, and a robot driven by a raw planner route (``ark sim``) crosses centred too; the
controller first moves subgoals that hug a wall away from it (:func:`off_structure`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

from ark.doors.geometry import crossings, frame, in_box, point_segment, standoffs
from ark.params import RobotParams, sensing_berth
from ark.types import Pose
from ark.world.model import Door, Wall, World

__all__ = ["doorway_goals", "off_structure", "structure_clearance", "through_doors"]


def through_doors(
    subgoals: Sequence[Pose],
    poses: Sequence[Pose],
    doors: Sequence[Door],
    params: RobotParams,
    clearance: Callable[[float, float], float],
) -> tuple[Pose, ...]:
    """``subgoals`` with each door crossing of ``poses`` replaced by the two centre-line waypoints.

    ``clearance(x, y)`` is the distance from ``(x, y)`` to the nearest known structure (:func:`structure_clearance`).
    """
    result = list(subgoals)
    for crossing in crossings(poses, doors):
        door = crossing.door
        far = standoffs(door, params)[0]
        # the box is the farthest standoff's, so a second rewrite of the list finds the waypoints inside it
        inside = [i for i, g in enumerate(result) if in_box(door, g.x, g.y, far)]
        if _crosses_on_a_line(door, [result[i] for i in inside], params):
            continue  # already rewritten (by the planner, which knows the blockages): kept as it is
        pair = _waypoints(door, crossing.sign, params, clearance)
        if pair is None:
            continue
        before, after = pair
        if not inside:
            # no subgoal near the door: insert both before the first subgoal beyond the crossing
            j = _first_beyond(result, poses, crossing.index)
            result[j:j] = [before, after]
        elif inside[-1] == len(result) - 1:
            result[inside[0] :] = [before, after, result[-1]]  # keep the final goal itself
        else:
            result[inside[0] : inside[-1] + 1] = [before, after]
    return tuple(result)


def _waypoints(door: Door, sign: float, params: RobotParams,
               clearance: Callable[[float, float], float]) -> tuple[Pose, Pose] | None:
    """The two waypoints of ``door``'s crossing towards side ``sign`` (the module docstring), or None."""
    turn_room = params.radius + params.avoid_distance  # a robot turning in place here never sees a threat
    fits = params.radius + params.governor_margin
    berth = fits + sensing_berth(params)
    (ax, ay), (bx, by) = door.start, door.end
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    nx, ny = -uy * sign, ux * sign  # the normal, pointing the way the path goes
    mx, my = (ax + bx) / 2, (ay + by) / 2
    heading = math.atan2(ny, nx)
    far, near = standoffs(door, params)
    step = _LINE_STEP
    offsets = [0.0] + [k * step * side for k in range(1, math.floor(length / 2 / step) + 1) for side in (1, -1)]
    centre: tuple[Pose, Pose] | None = None
    for offset in offsets:
        ox, oy = mx + offset * ux, my + offset * uy
        for depth in (far, near):
            before = Pose(ox - depth * nx, oy - depth * ny, heading)
            after = Pose(ox + near * nx, oy + near * ny, heading)  # beyond the door: the standoff is behind it
            # a far standoff needs room to turn square: avoid_distance clear of the rim all round, so avoid never
            # takes over there (and drives the robot off the centre line) while move turns it to face the door
            room = turn_room if depth > near else fits
            if clearance(before.x, before.y) >= room and clearance(after.x, after.y) >= fits:
                break
        else:
            continue
        if offset == 0.0:
            centre = (before, after)
        if _line_clearance(before, after, clearance) >= berth:
            return before, after
    return centre


_LINE_STEP = 0.05  # m: how far apart the crossing lines tried off a door's centre lie


def _line_clearance(a: Pose, b: Pose, clearance: Callable[[float, float], float]) -> float:
    """The least clearance to structure along the segment from ``a`` to ``b`` (sampled every ``_LINE_STEP``)."""
    n = max(1, math.ceil(math.hypot(b.x - a.x, b.y - a.y) / _LINE_STEP))
    return min(clearance(a.x + (b.x - a.x) * k / n, a.y + (b.y - a.y) * k / n) for k in range(n + 1))


def _crosses_on_a_line(door: Door, inside: Sequence[Pose], params: RobotParams) -> bool:
    """Whether two consecutive subgoals of ``inside`` (those in the door's box) cross its line on one normal, at
    least the near standoff either side, heading along it: a crossing :func:`through_doors` wrote."""
    near = params.radius + params.avoid_distance - 1e-6
    (sx, sy), (ex, ey) = door.start, door.end
    for a, b in itertools.pairwise(inside):
        fa, fb = frame(door, a.x, a.y), frame(door, b.x, b.y)
        # the normal towards b's side: the door's direction turned a quarter left or right
        heading = math.atan2(ey - sy, ex - sx) + math.copysign(math.pi / 2, fb[1] - fa[1])
        square = all(abs(math.remainder(g.theta - heading, math.tau)) < 1e-6 for g in (a, b))
        if abs(fa[0] - fb[0]) < 1e-6 and fa[1] * fb[1] < 0 and min(abs(fa[1]), abs(fb[1])) >= near and square:
            return True
    return False


def structure_clearance(world: World) -> Callable[[float, float], float]:
    """The distance from ``(x, y)`` to the nearest modelled wall, cylinder, closed door or map edge (blockages the
    planner added to its world included): what decides where door waypoints may go, for the planner and the
    controller alike, so both rewrite a route the same way."""
    segments = [(w.start, w.end) for w in world.obstacles if isinstance(w, Wall)]
    segments += [(d.start, d.end) for d in world.doors if d.state == "closed"]
    circles = [(c.center, c.radius) for c in world.obstacles if not isinstance(c, Wall)]

    def clearance(x: float, y: float) -> float:
        edge = min(x - world.x_range[0], world.x_range[1] - x, y - world.y_range[0], world.y_range[1] - y)
        walls = min((point_segment(x, y, a, b)[0] for a, b in segments), default=math.inf)
        discs = min((math.dist((x, y), c) - r for c, r in circles), default=math.inf)
        return min(edge, walls, discs)

    return clearance


def doorway_goals(goals: Sequence[Pose], start: Pose, doors: Sequence[Door], params: RobotParams,
                  clearance: Callable[[float, float], float]) -> tuple[Pose, ...]:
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
             if math.dist(d.start, d.end) > 0 and not in_box(d, start.x, start.y, standoffs(d, params)[0] + slack)]
    return through_doors(goals, (start, *goals), ahead, params, clearance)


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
