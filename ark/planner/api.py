"""``ark.plan``: the whole pipeline (grid, metric, search, certificate check, peephole) in one call.

High level::

    result = ark.plan(world, "RoboticsLab", "Jenkin", metric="shortest", resolution=0.05, headings=16)
    if result.ok:
        for pose in result.subgoals(): ...      # SETGOAL x y theta, one per straight segment
    else:
        result.reason, result.certificate       # e.g. "unreachable" with its closed reached set

Lower level (cheap replans: rasterise once, add blockages, search again)::

    grid = Grid.from_world(world)                       # ark.planner.Grid
    result = ark.plan(grid, here, "Jenkin")
    grid = grid.with_obstacle(Cylinder("blockage", (x, y), 0.3))
    result = ark.plan(grid, here, "Jenkin")

Endpoints are a place name, an ``ark.types.Pose`` (its ``theta`` in radians is honoured), ``(x, y)`` (any heading:
for a start, the robot may set off facing any way; for a goal, any arrival heading is accepted) or
``(x, y, theta_deg)``. Problems with the request (unknown metric or place, bad numbers) raise
``InvalidArgument``; answers (including "no path") are :class:`PlanResult` values with a certificate.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ark.errors import InvalidArgument
from ark.planner.certificate import Certificate, Verdict, check
from ark.planner.grid import DEFAULT_UNKNOWN_DOOR_COST, SPEED_BASE, SPEED_MULTIPLIER, Footprint, Grid
from ark.planner.label_certificate import LabelCertificate
from ark.planner.lattice import LatticeSpec, heading_angles, move_vectors, nearest_heading, state_index, state_parts
from ark.planner.metrics import CLEARANCE_DECAY, CLEARANCE_WEIGHT, METRICS, build_lattice
from ark.planner.peephole import Segment, segments_of, subgoals
from ark.planner.peephole import smooth as smooth_subgoals
from ark.planner.search import BYTES_PER_CELL, BYTES_PER_TOUCHED_STATE, shortest, uncertainty
from ark.types import Pose
from ark.world.model import World
from ark.world.raster import OccupancyRaster
from ark.world.rosmap import FilterMask, load_mask

__all__ = ["Endpoint", "PlanResult", "plan"]

Endpoint = str | Pose | Sequence[float]
IntArray = npt.NDArray[np.int64]

# Per cell, besides the search's tables: occupancy (1), free space as bits (1/8 a plane: counted as 1), region
# cost, weight and the heuristic (8 each), resampling and rasterising temporaries (about 24).
GRID_BYTES_PER_CELL = 1 + 1 + 8 + 8 + 8 + 24


def memory_available() -> int:
    """Bytes of memory the system can give this process now (``MemAvailable``, else free physical pages)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 1 << 62  # unknown: let the allocator decide


def bytes_needed(cells: int, headings: int) -> int:
    """The most memory one plan on a grid of ``cells`` cells can take: every state touched (a search that
    floods the lattice, as an unreachable goal makes it) plus the per-cell arrays."""
    return cells * headings * BYTES_PER_TOUCHED_STATE + cells * (BYTES_PER_CELL + GRID_BYTES_PER_CELL)

REASONS = ("ok", "start-outside-map", "goal-outside-map", "start-in-collision", "goal-in-collision", "unreachable")


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A planning answer. ``ok`` plans have ``poses`` (one per lattice state), ``cost`` in the metric's units,
    ``length_m`` (metres driven), ``segments`` (peephole output); every result has a ``reason`` (``ok`` or why
    there is no path), a ``certificate`` and whether it ``checked`` (the independent checker's verdict)."""

    ok: bool
    reason: str
    metric: str
    poses: tuple[Pose, ...]
    cost: float
    length_m: float
    segments: tuple[Segment, ...]
    certificate: Certificate | LabelCertificate
    verdict: Verdict | None
    grid: Grid
    lattice: LatticeSpec | None
    states: IntArray
    bottleneck: float | None = None
    timings_ms: dict[str, float] = field(default_factory=dict)

    @property
    def checked(self) -> bool:
        """True when the certificate was checked and passed."""
        return self.verdict is not None and self.verdict.ok

    def subgoals(self, *, smooth: bool = False) -> list[Pose]:
        """The subgoals (x, y, theta) for SETGOAL: one per straight segment (see ``ark.planner.peephole``);
        ``smooth=True`` shortcuts them along clear lines of sight (outside the certificate's optimality claim)."""
        goals = subgoals(list(self.segments))
        if smooth and self.poses:
            return smooth_subgoals(self.poses[0], goals, self.grid)
        return goals

    def to_json(self, *, smooth: bool = False) -> dict[str, Any]:
        """The CLI's ``--json`` document (``smooth`` smooths the subgoals)."""
        doc: dict[str, Any] = {
            "status": "ok" if self.ok else "no-path",
            "reason": self.reason,
            "metric": self.metric,
            "cost": self.cost if self.ok else None,
            "length_m": self.length_m if self.ok else None,
            "poses": [[p.x, p.y, p.theta_deg] for p in self.poses],
            "segments": [s.to_json() for s in self.segments],
            "subgoals": [[p.x, p.y, p.theta_deg] for p in self.subgoals(smooth=smooth)],
            "certificate": {
                "kind": self.certificate.kind,
                "checked": self.checked,
                "labelled_states": self.certificate.labelled_states,
            },
            "timings_ms": dict(self.timings_ms),
        }
        if self.bottleneck is not None:
            doc["bottleneck_m"] = self.bottleneck
        return doc


def _resolve(grid: Grid, spec: Endpoint, what: str) -> tuple[tuple[int, int] | None, int]:
    """(cell or None when outside, heading index or -1 for any)."""
    if isinstance(spec, str):
        if spec not in grid.places:
            known = ", ".join(sorted(grid.places)) or "none"
            raise InvalidArgument(f"{what}: no place named {spec!r} (known: {known})")
        x, y = grid.places[spec]
        theta: float | None = None
    elif isinstance(spec, Pose):
        x, y, theta = spec.x, spec.y, spec.theta
    else:
        values = [float(v) for v in spec]
        if len(values) not in (2, 3) or not all(math.isfinite(v) for v in values):
            raise InvalidArgument(f"{what}: expected a place name, (x, y) or (x, y, theta_deg), got {spec!r}")
        x, y = values[0], values[1]
        theta = math.radians(values[2]) if len(values) == 3 else None
    k = -1 if theta is None else nearest_heading(theta, grid.headings)
    return grid.cell_of(x, y), k


def _check_size(
    map_: World | OccupancyRaster | Grid, resolution: float | None, headings: int, limit: int | None
) -> None:
    """Refuse, before allocating anything, a lattice larger than ``limit`` states or than memory can hold."""
    if isinstance(map_, Grid):
        cells, headings = map_.shape[0] * map_.shape[1], map_.headings
    else:
        if isinstance(map_, World):
            res = 0.05 if resolution is None else resolution
            width, height = map_.width, map_.height
        elif isinstance(map_, OccupancyRaster):
            res = map_.resolution if resolution is None else resolution
            width, height = map_.shape[1] * map_.resolution, map_.shape[0] * map_.resolution
        else:
            return
        if not (math.isfinite(res) and res > 0):
            return  # the grid builder reports it
        approx = (width / res) * (height / res)  # a float first: a tiny resolution overflows to inf, not ceil()
        if not approx * headings <= 1e15:
            raise InvalidArgument(
                f"{approx * headings:.3g} states (cells x {headings} headings) is far more than any machine holds:"
                " plan at a coarser --resolution"
            )
        cells = math.ceil(width / res - 1e-9) * math.ceil(height / res - 1e-9)
    n = cells * headings
    if limit is not None and n > limit:
        raise InvalidArgument(
            f"{n} states (cells x {headings} headings) is more than {limit}: plan at a coarser --resolution"
        )
    need, available = bytes_needed(cells, headings), memory_available()
    if need > available:
        raise InvalidArgument(
            f"{n} states (cells x {headings} headings) may need {need} bytes but {available} are available: "
            "plan at a coarser --resolution or with fewer --headings"
        )


def _to_grid(
    map_: World | OccupancyRaster | Grid,
    resolution: float | None,
    headings: int,
    footprint: Footprint | None,
    margin: float,
    unknown_door_cost: float,
    closed_doors: Sequence[str],
    unknown_as_occupied: bool,
) -> Grid:
    if isinstance(map_, Grid):
        return map_
    if isinstance(map_, World):
        return Grid.from_world(
            map_,
            resolution=0.05 if resolution is None else resolution,
            headings=headings,
            footprint=footprint,
            margin=margin,
            unknown_door_cost=unknown_door_cost,
            closed_doors=closed_doors,
        )
    if isinstance(map_, OccupancyRaster):
        return Grid.from_raster(
            map_,
            resolution=resolution,
            headings=headings,
            footprint=footprint,
            margin=margin,
            unknown_as_occupied=unknown_as_occupied,
        )
    raise InvalidArgument(f"cannot plan on a {type(map_).__name__}: give a World, an OccupancyRaster or a Grid")


def plan(
    map_: World | OccupancyRaster | Grid,
    start: Endpoint,
    goal: Endpoint,
    *,
    metric: str = "shortest",
    resolution: float | None = None,
    headings: int = 16,
    footprint: Footprint | None = None,
    margin: float = 0.0,
    turn_cost: float | None = None,
    unknown_door_cost: float = DEFAULT_UNKNOWN_DOOR_COST,
    closed_doors: Sequence[str] = (),
    unknown_as_occupied: bool = True,
    clearance_weight: float = CLEARANCE_WEIGHT,
    clearance_decay: float = CLEARANCE_DECAY,
    fix_range: float | None = None,
    verify: bool = True,
    max_states: int | None = None,
    keepout: FilterMask | str | Path | None = None,
    speed_mask: FilterMask | str | Path | None = None,
    speed_base: float = SPEED_BASE,
    speed_multiplier: float = SPEED_MULTIPLIER,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` on a world, raster or prepared :class:`Grid` (see the module docstring).

    ``resolution`` defaults to 0.05 m for a world and to the raster's own for a raster; a :class:`Grid` keeps its
    own resolution, headings, footprint and margin. ``verify`` runs the independent certificate checker.
    ``keepout`` and ``speed_mask`` are Nav2 costmap-filter masks (a :class:`~ark.world.rosmap.FilterMask` or
    its map_server YAML path): see :meth:`Grid.with_keepout` and :meth:`Grid.with_speed_mask` (``speed_base``
    and ``speed_multiplier`` convert mask values to percent limits; the defaults are Nav2's tutorial's).
    A lattice whose worst case (every state touched, see :func:`bytes_needed`) needs more memory than is
    available, or of more than ``max_states`` states, is refused with ``InvalidArgument`` naming both figures.
    """
    t0 = time.perf_counter()
    timings: dict[str, float] = {}
    if metric not in METRICS:
        raise InvalidArgument(f"unknown metric {metric!r} (choose from {', '.join(METRICS)})")
    _check_size(map_, resolution, headings, max_states)
    grid = _to_grid(map_, resolution, headings, footprint, margin, unknown_door_cost, closed_doors, unknown_as_occupied)
    if keepout is not None:
        grid = grid.with_keepout(keepout if isinstance(keepout, FilterMask) else load_mask(keepout))
    if speed_mask is not None:
        mask = speed_mask if isinstance(speed_mask, FilterMask) else load_mask(speed_mask)
        grid = grid.with_speed_mask(mask, base=speed_base, multiplier=speed_multiplier)
    t1 = time.perf_counter()
    timings["grid"] = (t1 - t0) * 1e3
    shape = grid.shape
    K = grid.headings
    start_cell, start_k = _resolve(grid, start, "start")
    goal_cell, goal_k = _resolve(grid, goal, "goal")
    heads = range(K) if start_k < 0 else (start_k,)
    starts = np.array([state_index(k, *start_cell, shape) for k in heads] if start_cell else [], dtype=np.int64)
    flat_goal = goal_cell[0] * shape[1] + goal_cell[1] if goal_cell else -1

    def endpoint(reason: str, which: str, cell: tuple[int, int] | None) -> PlanResult:
        cert = Certificate("endpoint", starts, flat_goal, goal_k, which=which, cell=cell or (-1, -1))
        lat = build_lattice(grid, "steps")
        return _result(grid, metric, reason, cert, lat, verify, timings, t0)

    if start_cell is None:
        return endpoint("start-outside-map", "start", None)
    if goal_cell is None:
        return endpoint("goal-outside-map", "goal", None)
    free_start = np.array([s for s in starts.tolist() if grid.state_free(*state_parts(s, shape))], dtype=np.int64)
    if len(free_start) == 0:
        return endpoint("start-in-collision", "start", start_cell)
    goal_heads = range(K) if goal_k < 0 else (goal_k,)
    if not any(grid.state_free(k, goal_cell[0], goal_cell[1]) for k in goal_heads):
        return endpoint("goal-in-collision", "goal", goal_cell)
    starts = free_start
    lattice = build_lattice(
        grid,
        metric,
        start_cell=start_cell,
        turn_cost=turn_cost,
        clearance_weight=clearance_weight,
        clearance_decay=clearance_decay,
        fix_range=fix_range,
    )
    t2 = time.perf_counter()
    timings["lattice"] = (t2 - t1) * 1e3
    if metric == "uncertainty":  # path-dependent: its own label search and certificate
        from ark.planner.uncertainty import plan_exact

        return plan_exact(grid, lattice, starts, flat_goal, goal_k, verify=verify, timings=timings, t0=t0)
    if metric == "uncertainty-bound":
        out, limit, below = uncertainty(lattice, starts, flat_goal, goal_k)
    else:
        out, limit, below = shortest(lattice, starts, flat_goal, goal_k), None, None
    timings["search"] = (time.perf_counter() - t2) * 1e3
    if out.goal < 0:
        cert = Certificate("unreachable", starts, flat_goal, goal_k, reached=out.states)
        return _result(grid, metric, "unreachable", cert, lattice, verify, timings, t0)
    path = out.path()
    cert = Certificate(
        "optimal",
        starts,
        flat_goal,
        goal_k,
        cost=out.label(out.goal),
        labels=out.labels,
        pred=out.pred,
        path=path,
        bottleneck=limit,
        below=below,
        heuristic=out.heuristic,
        labelled=out.states,
    )
    del out  # the search's tables (a label per touched state): the certificate has what the checker reads
    return _result(grid, metric, "ok", cert, lattice, verify, timings, t0)


def path_poses(grid: Grid, path: IntArray) -> tuple[list[Pose], float]:
    """The pose of each state of ``path`` (cell centre, heading angle) and the metres its forward moves drive."""
    angles = heading_angles(grid.headings).tolist()
    poses = []
    length_cells = 0.0
    vecs = move_vectors(grid.headings)
    prev: tuple[int, int, int] | None = None
    for s in path.tolist():
        k, r, c = state_parts(s, grid.shape)
        x, y = grid.centre_of(r, c)
        poses.append(Pose(x, y, angles[k]))
        if prev is not None and (prev[1], prev[2]) != (r, c):
            length_cells += math.hypot(float(vecs[k, 0]), float(vecs[k, 1]))
        prev = (k, r, c)
    return poses, length_cells * grid.resolution


def _result(
    grid: Grid,
    metric: str,
    reason: str,
    cert: Certificate,
    lattice: LatticeSpec,
    verify: bool,
    timings: dict[str, float],
    t0: float,
) -> PlanResult:
    t = time.perf_counter()
    verdict = check(cert, lattice) if verify else None
    timings["check"] = (time.perf_counter() - t) * 1e3
    ok = reason == "ok"
    if verdict is not None and not verdict.ok:
        # A rejected certificate means a defect in the planner; never hand out an unproven plan.
        ok, reason = False, f"certificate-rejected: {verdict.message}"
    t = time.perf_counter()
    path = cert.path if ok and cert.path is not None else np.zeros(0, dtype=np.int64)
    poses, length_m = path_poses(grid, path)
    segments = tuple(segments_of(path, grid.shape, grid.headings, grid.origin, grid.resolution)) if ok else ()
    timings["peephole"] = (time.perf_counter() - t) * 1e3
    timings["total"] = (time.perf_counter() - t0) * 1e3
    return PlanResult(
        ok=ok,
        reason=reason,
        metric=metric,
        poses=tuple(poses),
        cost=cert.cost if ok else math.inf,
        length_m=length_m if ok else math.inf,
        segments=segments,
        certificate=cert,
        verdict=verdict,
        grid=grid,
        lattice=lattice,
        states=path,
        bottleneck=cert.bottleneck if ok else None,
        timings_ms=timings,
    )
