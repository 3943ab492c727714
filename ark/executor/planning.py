"""The supervisor's view of the planner: plan from a pose to a fixed goal, and add blockages.

:class:`GridRoutePlanner` wraps an ``ark.planner.Grid`` and a goal. It is immutable: :meth:`~GridRoutePlanner.sensed`
and :meth:`~GridRoutePlanner.stalled` return a new planner whose grid carries the blockage
(``grid.with_obstacle``), so a background thread can plan on it while the foreground keeps the old one.

Blockages come only with evidence (:mod:`ark.executor.evidence`), first match wins:

1. ``door``: an unexplained echo lies on the segment (within the evidence tolerance) of a door the grid plans as
   passable, and no view read where the robot stands saw through part of the door's opening: the whole door
   becomes a wall (the supervisor replans without it);
2. ``sensed``: discs of one cell's radius across each unexplained echo's arc (:func:`ark.executor.evidence.arc`:
   the surface is somewhere on it, at the measured range within the beam's width), save any on the goal's disc and
   any that another ring the supervisor kept (a *view*) saw through (:func:`ark.executor.evidence.seen_through`);
   an echo whose whole arc was seen through adds nothing (it was not there a moment before);
3. ``stalls``: after ``k`` stalls at one place (the supervisor's count, no unexplained echo to show), the passage
   the robot could not get through: the echoes of its ring beside the route ahead, each widened to a disc reaching
   :func:`passing_half_width` from the surface (the berth avoid's flank rule needs); without such echoes, a disc of
   one cell's radius on the first pose of the current route more than ``radius + escape_distance`` ahead of the
   robot (that pose's cell is free, so the disc removes at least it); "k stalls here" is the evidence.

A blockage may *expire* (``expires_at``, robot time): :meth:`GridRoutePlanner.expire` drops it again, rebuilding the
grid from the permanent one. :meth:`free_cells` counts the cells free for some heading in the permanent grid.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from ark.behaviours.common import derive
from ark.doors.approach import structure_clearance, through_doors
from ark.doors.geometry import point_segment
from ark.executor.evidence import (
    EVIDENCE_SLACK,
    Echo,
    View,
    arc,
    door_line_echoes,
    echoes,
    opening_seen_through,
    seen_through,
    unexplained,
    views_at,
)
from ark.params import RobotParams
from ark.planner.api import Endpoint, PlanResult, plan
from ark.planner.grid import Grid
from ark.types import Pose
from ark.verify.ops import FLOAT
from ark.world.model import Cylinder, Door, Wall

__all__ = ["Blockage", "GridRoutePlanner", "Route", "RoutePlanner", "evidence_reach", "passing_half_width",
           "route_ahead", "route_from_result"]


@dataclass(frozen=True, slots=True)
class Route:
    """A planning answer as the supervisor uses it; ``result`` keeps the planner's own value (for plots)."""

    ok: bool
    reason: str
    poses: tuple[Pose, ...]
    subgoals: tuple[Pose, ...]
    cost: float
    length_m: float
    certificate: dict[str, Any]
    plan_ms: float
    result: Any = field(default=None, compare=False, repr=False)


def route_from_result(result: PlanResult, plan_ms: float) -> Route:
    """The :class:`Route` of a planner result, with a summary of its certificate and the checker's verdict."""
    cert = result.certificate
    summary: dict[str, Any] = {
        "kind": cert.kind,
        "checked": result.checked,
        "labelled_states": int(cert.labelled_states),
    }
    if result.verdict is not None and not result.verdict.ok:
        summary["rejected"] = result.verdict.message
    return Route(
        ok=result.ok,
        reason=result.reason,
        poses=tuple(result.poses),
        # a start already in the goal's cell has no move: its one subgoal is where it stands
        subgoals=(tuple(result.subgoals()) or tuple(result.poses[-1:])) if result.ok else (),
        cost=float(result.cost),
        length_m=float(result.length_m),
        certificate=summary,
        plan_ms=plan_ms,
        result=result,
    )


@dataclass(frozen=True, slots=True)
class Blockage:
    """An obstacle added on a replan, with its evidence.

    ``kind`` is ``door``, ``sensed`` or ``stalls``; ``items`` the walls/discs added; ``cells_removed`` the cells that
    stopped being free for every heading; ``blocked_xy`` the centres (m) of the grid cells it newly made occupied;
    ``evidence`` the unexplained echoes (readings and the map's ranges along their beams); ``stalls`` the stalls
    counted at the place (``stalls`` kind); ``expires_at`` the robot time at which it is dropped (``None``: never);
    ``narrowed`` the points of the echoes' arcs left out because another ring saw through them (``sensed`` kind).
    """

    kind: str
    items: tuple[Wall | Cylinder, ...]
    cells_removed: int
    door: str | None = None
    evidence: tuple[Echo, ...] = ()
    stalls: int = 0
    blocked_xy: tuple[tuple[float, float], ...] = ()
    expires_at: float | None = None
    narrowed: int = 0

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description for the event log."""
        shapes: list[dict[str, Any]] = []
        for item in self.items:
            if isinstance(item, Wall):
                shapes.append({"wall": [list(item.start), list(item.end)]})
            else:
                shapes.append({"disc": [*item.center, item.radius]})
        return {"kind": self.kind, "door": self.door, "cells_removed": self.cells_removed, "shapes": shapes,
                "evidence": [e.describe() for e in self.evidence], "stalls": self.stalls,
                "blocked_cells": len(self.blocked_xy), "narrowed": self.narrowed,
                "expires_at": None if self.expires_at is None else round(self.expires_at, 3)}


@dataclass(frozen=True, slots=True)
class _Held:
    """A blockage the planner holds until ``expires_at``."""

    items: tuple[Wall | Cylinder, ...]
    door: str | None
    expires_at: float


class RoutePlanner(Protocol):
    """What the supervisor needs of a planner with a fixed goal."""

    def plan(self, start: Pose) -> Route:
        """Plan from ``start`` to the goal."""
        ...

    def free_cells(self) -> int:
        """Cells free for at least one heading in the permanent grid (no blockage that expires)."""
        ...

    def places(self, size: float) -> int:
        """How many squares of side ``size`` cover the map: the number of places stalls are counted at."""
        ...

    def echoes(self, pose: Pose, ranges: Sequence[float], bearings: Sequence[float]) -> tuple[Echo, ...]:
        """The unexplained echoes of one sonar ring read at ``pose`` (:mod:`ark.executor.evidence`)."""
        ...

    def evidence_key(self, pose: Pose, echoes: Sequence[Echo], route: Route, views: Sequence[View] = ()) -> Any:
        """A hashable description of the replan :meth:`sensed` would make (cheap)."""
        ...

    def sensed(self, pose: Pose, echoes: Sequence[Echo], expires_at: float | None,
               views: Sequence[View] = ()) -> tuple[RoutePlanner, Blockage]:
        """A planner holding the blockage that ``echoes`` show (a door, or discs where they were sensed, less the
        points of their arcs that ``views``, other rings, saw through)."""
        ...

    def stalled(self, pose: Pose, route: Route, stalls: int,
                reading: tuple[Sequence[float], Sequence[float]] | None = None, *,
                expires_at: float | None = None) -> tuple[RoutePlanner, Blockage]:
        """A planner with the passage ahead on ``route`` closed after ``stalls`` stalls at ``pose`` (``reading``: the
        ring there, whose echoes beside the route show the passage), for good or until ``expires_at``."""
        ...

    def expire(self, t: float) -> RoutePlanner:
        """The planner without the blockages that have expired by robot time ``t``."""
        ...

    def next_expiry(self) -> float | None:
        """When the earliest expiring blockage held lapses (robot time), ``None`` when none is held."""
        ...


@dataclass(frozen=True)
class GridRoutePlanner:
    """The planner over one :class:`~ark.planner.grid.Grid` towards ``goal`` with ``metric``."""

    grid: Grid
    goal: Endpoint
    params: RobotParams
    metric: str = "shortest"
    doors: tuple[Door, ...] = ()
    blocked: tuple[str, ...] = ()  # doors walled off for good
    base: Grid | None = None  # the grid without the expiring blockages (None: ``grid`` itself)
    held: tuple[_Held, ...] = ()  # expiring blockages in ``grid``

    @classmethod
    def for_grid(cls, grid: Grid, goal: Endpoint, params: RobotParams, *, metric: str = "shortest") -> GridRoutePlanner:
        """A planner on ``grid``; doors come from the grid's world, except those it already treats as closed."""
        world = grid.world
        doors = tuple(d for d in world.doors if d.state != "closed") if world is not None else ()
        return cls(grid, goal, params, metric, doors)

    def plan(self, start: Pose) -> Route:
        """Plan from ``start``; if its cell is in collision (the robot strayed close to structure), from the
        nearest free cell within two robot radii (the reactive layer drives the short step there)."""
        t0 = time.perf_counter()
        result = plan(self.grid, start, self.goal, metric=self.metric)
        if not result.ok and result.reason == "start-in-collision":
            result = plan(self.grid, (start.x, start.y), self.goal, metric=self.metric)
            if not result.ok and result.reason == "start-in-collision":
                nearest = self._nearest_free(start)
                if nearest is not None:
                    result = plan(self.grid, nearest, self.goal, metric=self.metric)
        route = route_from_result(result, (time.perf_counter() - t0) * 1e3)
        if not route.ok:
            return route
        doors = [d for d in self.doors if d.name not in self.blocked]
        subgoals = through_doors(route.subgoals, route.poses, doors, self.params, self.clearance)
        goal = self._goal_xy()
        if goal is not None and subgoals:
            # the last subgoal is the goal asked for, not the centre of its cell: a cell's half-diagonal (3.5 cm
            # at 5 cm cells) is a third of the goal tolerance, and a goal near walls is hard enough to reach
            subgoals = (*subgoals[:-1], Pose(goal[0], goal[1], subgoals[-1].theta))
        return replace(route, subgoals=subgoals)

    @cached_property
    def _structure(self) -> Callable[[float, float], float] | None:
        """The clearance function of the grid's world (blockages included), built once for this planner."""
        return structure_clearance(self.grid.world) if self.grid.world is not None else None

    def clearance(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the nearest structure the planner knows (its world, blockages included)."""
        if self._structure is not None:
            return self._structure(x, y)
        cell = self.grid.cell_of(x, y)  # a raster map: the distance field, less half a cell for the cell's extent
        return 0.0 if cell is None else float(self.grid.dist[cell]) - self.grid.resolution / 2

    def is_free(self, x: float, y: float) -> bool:
        """Whether the cell at ``(x, y)`` is free for some heading."""
        cell = self.grid.cell_of(x, y)
        return cell is not None and bool(self.grid.free[:, cell[0], cell[1]].any())

    def _nearest_free(self, pose: Pose) -> tuple[float, float] | None:
        cell = self.grid.cell_of(pose.x, pose.y)
        if cell is None:
            return None
        reach = max(1, math.ceil(2 * self.params.radius / self.grid.resolution))
        free_any: npt.NDArray[np.bool_] = np.asarray(self.grid.free.any(axis=0))
        best: tuple[float, int, int] | None = None
        rows, cols = free_any.shape
        for r in range(max(0, cell[0] - reach), min(rows, cell[0] + reach + 1)):
            for c in range(max(0, cell[1] - reach), min(cols, cell[1] + reach + 1)):
                if free_any[r, c]:
                    d2 = float((r - cell[0]) ** 2 + (c - cell[1]) ** 2)
                    if best is None or d2 < best[0]:
                        best = (d2, r, c)
        return None if best is None else self.grid.centre_of(best[1], best[2])

    def free_cells(self) -> int:
        """Cells free for at least one heading in the permanent grid."""
        return int((self.base if self.base is not None else self.grid).free.any(axis=0).sum())

    def places(self, size: float) -> int:
        """How many squares of side ``size`` cover the grid."""
        rows, cols = self.grid.shape
        return math.ceil(cols * self.grid.resolution / size) * math.ceil(rows * self.grid.resolution / size)

    def _closed_doors(self) -> set[str]:
        return {*self.blocked, *(h.door for h in self.held if h.door is not None)}

    def echoes(self, pose: Pose, ranges: Sequence[float], bearings: Sequence[float]) -> tuple[Echo, ...]:
        """The echoes of one ring within ``evidence_reach`` of the rim that the grid (blockages included) does not
        explain, and those a passable door's line explains where the map does not (a filled doorway seen obliquely,
        :func:`~ark.executor.evidence.door_line_echoes`)."""
        found = echoes(self.grid, pose, ranges, bearings, self.params)
        reach = evidence_reach(self.params)
        loose = unexplained(found, self.grid, self.params, reach=reach)
        closed = self._closed_doors()
        doors = [d for d in self.doors if d.name not in closed]
        rest = [e for e in found if e not in loose]
        return loose + door_line_echoes(rest, pose, doors, self.params, reach=reach, resolution=self.grid.resolution)

    def _door_of(self, pose: Pose, found: Sequence[Echo], views: Sequence[View] = ()) -> Door | None:
        """A passable door on whose segment an unexplained echo's arc (:func:`~ark.executor.evidence.arc`) lies (the
        nearest such echo's), if any, unless a view read where the robot stands saw through part of its opening
        (:func:`~ark.executor.evidence.opening_seen_through`): then the door is open, and what the echo shows
        (a box in or just beyond the doorway) is marked where it was sensed instead."""
        closed = self._closed_doors()
        tol = EVIDENCE_SLACK + 2 * self.grid.resolution
        here = views_at(views, pose)
        best: tuple[float, Door] | None = None
        for e in found:
            for door in self.doors:
                if door.name in closed or opening_seen_through(door, here, self.params,
                                                               resolution=self.grid.resolution):
                    continue
                dist = min(point_segment(x, y, door.start, door.end)[0] for x, y in arc(pose, e, self.params))
                if dist <= tol and (best is None or dist < best[0]):
                    best = (dist, door)
        return None if best is None else best[1]

    def _sensed_items(self, pose: Pose, found: Sequence[Echo],
                      views: Sequence[View]) -> tuple[tuple[Wall | Cylinder, ...], Door | None, int]:
        """The shut door the echoes show, else discs of one cell's radius across each echo's arc (the surface is
        somewhere on it, so a blockage never lies wholly on free floor) less the points ``views`` saw through; and
        how many points those were."""
        door = self._door_of(pose, found, views)
        if door is not None:
            return (Wall(f"closed:{door.name}", door.start, door.end),), door, 0
        keep = self.params.radius + self.grid.resolution
        goal = self._goal_xy()
        res = self.grid.resolution
        items: list[Wall | Cylinder] = []
        narrowed = 0
        for e in found:
            points = [xy for xy in arc(pose, e, self.params)
                      if goal is None or math.hypot(xy[0] - goal[0], xy[1] - goal[1]) > keep]
            if not points:
                continue
            through = seen_through(points, views, self.params, resolution=res)
            left = [xy for xy, t in zip(points, through, strict=True) if not t]
            narrowed += len(points) - len(left)
            # an arc seen through everywhere shows what was not there a moment before (someone walking in): it adds
            # nothing, and a failure with nothing else to show is a stall
            items.extend(Cylinder("sensed", xy, res) for xy in left)
        return tuple(items), None, narrowed

    def _goal_xy(self) -> tuple[float, float] | None:
        """The goal's point, whose disc a sensed arc never closes: the map leaves it free, and an obstacle truly
        on it is found by the stalls there (EXEC-19), not by an arc's overreach."""
        goal = self.goal
        if isinstance(goal, str):
            world = self.grid.world
            if world is None:
                return None
            place = world.place(goal)
            return place.x, place.y
        if isinstance(goal, Pose):
            return goal.x, goal.y
        return float(goal[0]), float(goal[1])

    def evidence_key(self, pose: Pose, found: Sequence[Echo], route: Route, views: Sequence[View] = ()) -> Any:
        """What fixes the replan at ``pose``: the cells the echoes fall in (or the door), the start cell, the heading,
        the route, the views that narrow the arcs; two keys equal means one replan serves both."""
        door = self._door_of(pose, found, views)
        cells = frozenset(self.grid.cell_of(e.x, e.y) for e in found) if door is None else None
        seen = tuple(views) if door is None else ()
        return (door.name if door else None, cells, self.grid.cell_of(pose.x, pose.y), _heading_bin(pose, self.grid),
                id(route), seen)

    def with_items(self, items: Sequence[Wall | Cylinder], door: str | None,
                   expires_at: float | None) -> tuple[GridRoutePlanner, int, tuple[tuple[float, float], ...]]:
        """This planner with ``items`` added (for good, or until ``expires_at``), the cells removed and the centres
        of the cells newly occupied."""
        grid = self.grid
        for item in items:
            grid = grid.with_obstacle(item)
        before = int(self.grid.free.any(axis=0).sum())
        removed = before - int(grid.free.any(axis=0).sum())
        rows, cols = np.nonzero(grid.occupied & ~self.grid.occupied)
        xy = tuple((round(float(x), 6), round(float(y), 6))
                   for x, y in (grid.centre_of(int(r), int(c)) for r, c in zip(rows, cols, strict=True)))
        if expires_at is None:
            base = self.base
            if base is not None:
                for item in items:
                    base = base.with_obstacle(item)
            blocked = (*self.blocked, door) if door is not None else self.blocked
            return replace(self, grid=grid, blocked=blocked, base=base), removed, xy
        base = self.base if self.base is not None else self.grid
        held = (*self.held, _Held(tuple(items), door, expires_at))
        return replace(self, grid=grid, base=base, held=held), removed, xy

    def sensed(self, pose: Pose, found: Sequence[Echo], expires_at: float | None,
               views: Sequence[View] = ()) -> tuple[GridRoutePlanner, Blockage]:
        """A planner holding the obstacle the unexplained echoes ``found`` show (less what ``views`` saw through),
        and that blockage."""
        items, door, narrowed = self._sensed_items(pose, found, views)
        new, removed, xy = self.with_items(items, door.name if door else None, expires_at)
        kind = "door" if door is not None else "sensed"
        return new, Blockage(kind, items, removed, door.name if door else None, tuple(found), 0, xy, expires_at,
                             narrowed)

    def stalled(self, pose: Pose, route: Route, stalls: int,
                reading: tuple[Sequence[float], Sequence[float]] | None = None, *,
                expires_at: float | None = None) -> tuple[GridRoutePlanner, Blockage]:
        """A planner with the passage ahead closed after ``stalls`` stalls at ``pose``, for good or until
        ``expires_at``.

        With a ring (``reading``: ranges and bearings) whose echoes lie beside the route ahead, the passage between
        them is what the controller could not get through: each such echo becomes a disc reaching
        :func:`passing_half_width` from the surface, less the robot's radius (the grid's footprint adds that), so
        the replanned route keeps the berth avoid needs from it. Otherwise, or when those discs remove no free
        cell, the first route pose beyond ``radius + escape_distance`` of ``pose`` is closed.
        """
        if reading is not None:
            narrowed = self._narrowed(pose, route, stalls, reading, expires_at)
            if narrowed is not None:
                return narrowed
        ahead = self.params.radius + self.params.escape_distance
        beyond = [q for q in route.poses if math.hypot(q.x - pose.x, q.y - pose.y) > ahead]
        if not beyond and not route.poses:
            return self, Blockage("stalls", (), 0, stalls=stalls)
        q = beyond[0] if beyond else route.poses[-1]  # near the goal: the goal itself
        items = (Cylinder("stalls", (q.x, q.y), self.grid.resolution),)
        new, removed, xy = self.with_items(items, None, expires_at)
        return new, Blockage("stalls", items, removed, None, (), stalls, xy, expires_at)

    def _narrowed(self, pose: Pose, route: Route, stalls: int, reading: tuple[Sequence[float], Sequence[float]],
                  expires_at: float | None) -> tuple[GridRoutePlanner, Blockage] | None:
        """:meth:`stalled` with the ring's echoes beside the route ahead widened to the passing berth, if that removes
        a free cell."""
        half = passing_half_width(self.params)
        reach = evidence_reach(self.params)
        ahead = [q for q in route_ahead(route, pose) if math.hypot(q.x - pose.x, q.y - pose.y) <= reach]
        beside = tuple(e for e in echoes(self.grid, pose, *reading, self.params)
                       if e.range <= reach and any(math.hypot(e.x - q.x, e.y - q.y) <= half for q in ahead))
        if not beside:
            return None
        disc = max(self.grid.resolution, half - self.params.radius)
        items = tuple(Cylinder("stalls", (e.x, e.y), disc) for e in beside)
        new, removed, xy = self.with_items(items, None, expires_at)
        if removed == 0:
            return None
        return new, Blockage("stalls", items, removed, None, beside, stalls, xy, expires_at)

    def next_expiry(self) -> float | None:
        """When the earliest expiring blockage lapses (robot time), ``None`` when none is held."""
        return min((h.expires_at for h in self.held), default=None)

    def expire(self, t: float) -> GridRoutePlanner:
        """The planner without the blockages whose time has come (the grid rebuilt from the permanent one)."""
        keep = tuple(h for h in self.held if h.expires_at > t)
        if len(keep) == len(self.held):
            return self
        base = self.base if self.base is not None else self.grid
        grid = base
        for h in keep:
            for item in h.items:
                grid = grid.with_obstacle(item)
        return replace(self, grid=grid, base=base if keep else None, held=keep)


def evidence_reach(params: RobotParams) -> float:
    """How far from the rim an unexplained echo counts as evidence: what is in the robot's way, within the
    distance at which door transit waits or avoid turns plus two diameters (m)."""
    return params.avoid_distance + 4 * params.radius + params.governor_margin + EVIDENCE_SLACK


def passing_half_width(params: RobotParams) -> float:
    """How far from a surface beside it the robot's centre must pass for avoid's flank rule to stay quiet (m): the
    largest lateral offset, over the flank sonars, of the point on the beam's axis at the flank threshold
    (``(radius + avoid_distance cos b) sin b``); ``radius + governor_margin`` on a ring without flank sonars."""
    bearings = [abs(params.sonar_bearings[i]) for i in derive(params, FLOAT).flank]
    return max(((params.radius + params.avoid_distance * math.cos(b)) * math.sin(b) for b in bearings),
               default=params.radius + params.governor_margin)


def route_ahead(route: Route, pose: Pose) -> tuple[Pose, ...]:
    """The route's poses from the one nearest ``pose`` on."""
    poses = route.poses
    if not poses:
        return ()
    i = min(range(len(poses)), key=lambda k: (poses[k].x - pose.x) ** 2 + (poses[k].y - pose.y) ** 2)
    return poses[i:]


def _heading_bin(pose: Pose, grid: Grid) -> int:
    k = grid.headings
    return round(pose.theta / (2 * math.pi / k)) % k
