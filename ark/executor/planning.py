"""The supervisor's view of the planner: plan from a pose to a fixed goal, and add blockages.

:class:`GridRoutePlanner` wraps an ``ark.planner.Grid`` and a goal. It is immutable: :meth:`blocked_ahead`
returns a new planner whose grid carries one more permanent obstacle (``grid.with_obstacle``), so a
background thread can plan on it while the foreground keeps the old one.

The blockage put "directly in front of the robot" (:meth:`GridRoutePlanner.blockage_for`), first match wins:

1. ``door``: a door the grid plans as passable whose segment lies ahead of the robot (within the forward
   half-angle of the sonar's forward sector) and within ``avoid_distance + diameter + resolution`` of its
   centre, the distance at which door transit waits: the whole door becomes a wall (the supervisor
   replans without it);
2. ``ahead``: a wall across the robot's heading, centred ``radius + escape_distance`` ahead of its centre,
   as long as the robot is wide on each side (``diameter``);
3. ``route``: if that removes no free cell (it lies on structure already known), a disc of one cell's radius
   on the first pose of the current route more than ``radius + escape_distance`` ahead of the robot: that
   pose's cell is free, so the disc removes at least it.

Each replan therefore removes at least one free cell (a cell free for some heading), which bounds the
number of replans by :meth:`free_cells`; a blockage that still removes none is reported with
``cells_removed == 0`` and the supervisor ends the task rather than replan in a circle.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from ark.doors.approach import structure_clearance, through_doors
from ark.doors.geometry import door_ahead
from ark.params import RobotParams
from ark.planner.api import Endpoint, PlanResult, plan
from ark.planner.grid import Grid
from ark.types import Pose
from ark.world.model import Cylinder, Door, Wall

__all__ = ["Blockage", "GridRoutePlanner", "Route", "RoutePlanner", "route_from_result"]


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
        subgoals=tuple(result.subgoals()) if result.ok else (),
        cost=float(result.cost),
        length_m=float(result.length_m),
        certificate=summary,
        plan_ms=plan_ms,
        result=result,
    )


@dataclass(frozen=True, slots=True)
class Blockage:
    """A permanent obstacle added on a replan: its kind (``door``, ``ahead``, ``route``), the item, cells removed."""

    kind: str
    item: Wall | Cylinder
    cells_removed: int
    door: str | None = None

    def describe(self) -> dict[str, Any]:
        """A JSON-ready description for the event log."""
        if isinstance(self.item, Wall):
            shape: dict[str, Any] = {"wall": [list(self.item.start), list(self.item.end)]}
        else:
            shape = {"disc": [*self.item.center, self.item.radius]}
        return {"kind": self.kind, "door": self.door, "cells_removed": self.cells_removed, **shape}


class RoutePlanner(Protocol):
    """What the supervisor needs of a planner with a fixed goal."""

    def plan(self, start: Pose) -> Route:
        """Plan from ``start`` to the goal."""
        ...

    def free_cells(self) -> int:
        """Cells free for at least one heading: the bound on the number of replans."""
        ...

    def blockage_key(self, pose: Pose, route: Route) -> Any:
        """A hashable description of the blockage :meth:`blocked_ahead` would add at ``pose`` (cheap)."""
        ...

    def blocked_ahead(self, pose: Pose, route: Route) -> tuple[RoutePlanner, Blockage]:
        """A planner with the blockage ahead of ``pose`` added, and that blockage."""
        ...


@dataclass(frozen=True)
class GridRoutePlanner:
    """The planner over one :class:`~ark.planner.grid.Grid` towards ``goal`` with ``metric``."""

    grid: Grid
    goal: Endpoint
    params: RobotParams
    metric: str = "shortest"
    doors: tuple[Door, ...] = ()
    blocked: tuple[str, ...] = ()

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
        return replace(route, subgoals=subgoals)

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
        """Cells free for at least one heading."""
        return int(self.grid.free.any(axis=0).sum())

    def clearance(self, x: float, y: float) -> float:
        """Distance from ``(x, y)`` to the nearest structure the planner knows (its world, blockages included)."""
        if self.grid.world is not None:
            return structure_clearance(self.grid.world)(x, y)
        cell = self.grid.cell_of(x, y)  # a raster map: the distance field, less half a cell for the cell's extent
        return 0.0 if cell is None else float(self.grid.dist[cell]) - self.grid.resolution / 2

    def _door_ahead(self, pose: Pose) -> Door | None:
        reach = self.params.avoid_distance + 2 * self.params.radius + self.grid.resolution
        return door_ahead(pose, [d for d in self.doors if d.name not in self.blocked], self.params, reach)

    def _candidates(self, pose: Pose, route: Route) -> list[tuple[str, Wall | Cylinder, str | None]]:
        """The blockages to try at ``pose``, in order (see the module docstring)."""
        door = self._door_ahead(pose)
        if door is not None:
            return [("door", Wall(f"closed:{door.name}", door.start, door.end), door.name)]
        p = self.params
        ahead = p.radius + p.escape_distance
        c, s = math.cos(pose.theta), math.sin(pose.theta)
        cx, cy = pose.x + ahead * c, pose.y + ahead * s
        half = 2 * p.radius
        found: list[tuple[str, Wall | Cylinder, str | None]] = [
            ("ahead", Wall("blockage", (cx - half * s, cy + half * c), (cx + half * s, cy - half * c)), None)
        ]
        beyond = [q for q in route.poses if math.hypot(q.x - pose.x, q.y - pose.y) > ahead]
        if beyond or route.poses:
            q = beyond[0] if beyond else route.poses[-1]  # near the goal: block the goal itself
            found.append(("route", Cylinder("blockage", (q.x, q.y), self.grid.resolution), None))
        return found

    def blockage_key(self, pose: Pose, route: Route) -> Any:
        """What fixes the replan at ``pose``: the door ahead (if any), the start cell, the heading, the route.

        Two poses with equal keys start the search from the same lattice state and block the same door or the
        same spot ahead to within a cell, so a replan computed for one serves the other.
        """
        door = self._door_ahead(pose)
        return (door.name if door else None, self.grid.cell_of(pose.x, pose.y), _heading_bin(pose, self.grid),
                id(route))

    def blocked_ahead(self, pose: Pose, route: Route) -> tuple[GridRoutePlanner, Blockage]:
        """A planner whose grid has the blockage ahead of ``pose``, and the blockage."""
        before = self.free_cells()
        candidates = self._candidates(pose, route)
        for kind, item, door in candidates:
            grid = self.grid.with_obstacle(item)
            removed = before - int(grid.free.any(axis=0).sum())
            if removed > 0 or (kind, item, door) == candidates[-1]:
                break
        blocked = (*self.blocked, door) if door is not None else self.blocked
        new = GridRoutePlanner(grid, self.goal, self.params, self.metric, self.doors, blocked)
        return new, Blockage(kind, item, removed, door)


def _heading_bin(pose: Pose, grid: Grid) -> int:
    k = grid.headings
    return round(pose.theta / (2 * math.pi / k)) % k


def _point_segment(x: float, y: float, ax: float, ay: float, bx: float, by: float) -> tuple[float, tuple[float, float]]:
    dx, dy = bx - ax, by - ay
    n = dx * dx + dy * dy
    t = 0.0 if n == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / n))
    px, py = ax + t * dx, ay + t * dy
    return math.hypot(x - px, y - py), (px, py)
