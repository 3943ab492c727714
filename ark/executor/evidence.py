"""Evidence for a blockage: the sonar echoes that the map does not explain.

Each reading of the ring is compared with the range the map predicts along its beam: rays fanned across the
beam's width (``sonar.beam_width``) are cast from the robot's centre over the planner's occupancy grid (its
world as rasterised, with every blockage it holds), and the nearest occupied cell any of them meets, less the
robot's radius (ranges are measured from the rim), is the predicted range. A reading is *unexplained* when it
is shorter than the prediction by more than the tolerance ``evidence_slack + accuracy * r + 2 * resolution``
(the sonar's accuracy and the grid's quantisation; a longer reading, a specular miss, is never evidence) and lies
within ``reach`` of the rim (only what is in the robot's way matters). The echo is placed where it was sensed:
on the beam's axis at the measured range from the rim (a blanked reading at the sonar's minimum range).

An echo's surface lies somewhere on its arc (:func:`arc`) across the beam's width. Other rings narrow it: a ring
read from another pose or heading whose cone covers a point of the arc, and whose reading there is longer than
that point's distance from its sensor, saw through that point, which is then free floor (:func:`seen_through`).

A shut door seen obliquely is the exception the tolerance hides: the jamb beside the opening, or the wall it is
set in, lies in the same cone only a few centimetres farther, so the reading falls short of the map by less than
the tolerance. :func:`door_line_echoes` tests that case against the door's own line instead: a reading that the
opening explains (no farther than the nearest point of the opening in the cone, within the sonar's accuracy and
the governor margin, the test door transit waits on) and the map does not (its structure in the cone lies more
than a cell beyond that point) is evidence that the doorway is filled.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ark.params import RobotParams
from ark.planner.grid import Grid
from ark.types import Pose
from ark.world.model import Door

__all__ = ["ARC_POINTS", "EVIDENCE_SLACK", "VIEW_STEP_M", "VIEW_STEP_RAD", "Echo", "View", "arc", "door_line_echoes",
           "echoes", "opening_seen_through", "predicted_ranges", "seen_through", "sensed_at", "unexplained", "views_at"]

EVIDENCE_SLACK = 0.1  # m: beyond the sonar's accuracy and the grid's cells, what a reading must fall short by
_RAYS = 7  # rays fanned across one beam
ARC_POINTS = 5  # points across a beam's width on which an echo's surface may lie
_INNER_CONE = 0.8  # the part of a beam's half-width that a reading is trusted to have swept clear
VIEW_STEP_M, VIEW_STEP_RAD = 0.02, math.radians(5.0)  # what makes a view's pose distinct from another's


@dataclass(frozen=True, slots=True)
class Echo:
    """One reading compared with the map: beam bearing (robot frame), measured and predicted range from the rim,
    and where the echo was sensed (world frame)."""

    bearing: float
    range: float
    expected: float
    x: float
    y: float

    def describe(self) -> dict[str, Any]:
        """JSON-ready: bearing in degrees, ranges and position in metres."""
        return {"bearing_deg": round(math.degrees(self.bearing), 3), "range": round(self.range, 4),
                "map_range": round(self.expected, 4), "at": [round(self.x, 4), round(self.y, 4)]}


def predicted_ranges(grid: Grid, pose: Pose, bearings: Sequence[float], params: RobotParams) -> tuple[float, ...]:
    """The range from the rim the map predicts along each beam (``max_range`` when the map shows nothing there)."""
    res = grid.resolution
    steps = np.arange(0.0, params.radius + params.sonar_max_range, res / 2)
    half = params.sonar_beam_width / 2
    fan = np.linspace(-half, half, _RAYS)
    angles = pose.theta + np.asarray(bearings, dtype=float)[:, None] + fan[None, :]  # (beams, rays)
    xs = pose.x + np.cos(angles)[..., None] * steps  # (beams, rays, steps)
    ys = pose.y + np.sin(angles)[..., None] * steps
    cols = np.floor((xs - grid.origin[0]) / res + 0.5).astype(int)
    rows = np.floor((ys - grid.origin[1]) / res + 0.5).astype(int)
    nrows, ncols = grid.shape
    outside = (rows < 0) | (rows >= nrows) | (cols < 0) | (cols >= ncols)
    hit = outside.copy()
    inside = ~outside
    hit[inside] = grid.occupied_at(rows[inside], cols[inside])
    first = np.where(hit.any(axis=-1), hit.argmax(axis=-1), len(steps))  # (beams, rays): first hit step
    dist = np.where(first < len(steps), steps[np.minimum(first, len(steps) - 1)] - res / 2, np.inf)
    nearest = dist.min(axis=1) - params.radius
    return tuple(float(min(params.sonar_max_range, max(0.0, d))) for d in nearest)


def echoes(grid: Grid, pose: Pose, ranges: Sequence[float], bearings: Sequence[float],
           params: RobotParams) -> tuple[Echo, ...]:
    """Every reading of the ring with the map's prediction and the place it was sensed."""
    expected = predicted_ranges(grid, pose, bearings, params)
    found = []
    for r, b, e in zip(ranges, bearings, expected, strict=True):
        r = max(float(r), params.sonar_min_range)  # a blanked reading: something within the minimum range
        found.append(Echo(b, r, e, *sensed_at(pose, r, b, params)))
    return tuple(found)


def sensed_at(pose: Pose, r: float, bearing: float, params: RobotParams) -> tuple[float, float]:
    """Where a reading ``r`` (from the rim) on the beam at ``bearing`` puts its echo: on the beam's axis, in the
    world frame (a blanked reading at the sonar's minimum range)."""
    r = max(float(r), params.sonar_min_range)
    a = pose.theta + bearing
    return pose.x + (params.radius + r) * math.cos(a), pose.y + (params.radius + r) * math.sin(a)


def arc(pose: Pose, echo: Echo, params: RobotParams, points: int = ARC_POINTS) -> tuple[tuple[float, float], ...]:
    """Where the surface behind ``echo`` may be: ``points`` points across the beam's width at the echo's range.

    A sonar reports the nearest surface anywhere in its cone, so the surface lies on this arc, not necessarily on
    the beam's axis: a wall met obliquely is nearest at the cone's edge, and the axis point at that range is free
    floor short of it.
    """
    half = params.sonar_beam_width / 2
    reach = params.radius + echo.range
    angles = pose.theta + echo.bearing + np.linspace(-half, half, points)
    return tuple((pose.x + reach * float(np.cos(a)), pose.y + reach * float(np.sin(a))) for a in angles)


@dataclass(frozen=True, slots=True)
class View:
    """One ring as the supervisor kept it: the pose it was read at, its ranges (from the rim) and bearings."""

    pose: Pose
    ranges: tuple[float, ...]
    bearings: tuple[float, ...]


def seen_through(points: Sequence[tuple[float, float]], views: Sequence[View], params: RobotParams, *,
                 resolution: float) -> list[bool]:
    """For each point, whether some ring of ``views`` saw through it: a sensor (on the rim, at its bearing) whose
    beam covers the point within ``_INNER_CONE`` of its half-width read a range longer than the point's distance
    from the sensor by more than the sonar's accuracy, a cell and ``EVIDENCE_SLACK``. A blanked reading sees
    through nothing; a reading at the maximum range (no echo) sees through all of its beam."""
    if not points or not views:
        return [False] * len(points)
    px = np.array([q[0] for q in points])[:, None]
    py = np.array([q[1] for q in points])[:, None]
    half = _INNER_CONE * params.sonar_beam_width / 2
    through = np.zeros(len(points), dtype=bool)
    for view in views:
        axes = view.pose.theta + np.asarray(view.bearings, dtype=float)
        ranges = np.asarray(view.ranges, dtype=float)
        sx = view.pose.x + params.radius * np.cos(axes)
        sy = view.pose.y + params.radius * np.sin(axes)
        dx, dy = px - sx[None, :], py - sy[None, :]  # (points, sensors)
        dist = np.hypot(dx, dy)
        off = np.abs(np.remainder(np.arctan2(dy, dx) - axes[None, :] + math.pi, 2 * math.pi) - math.pi)
        margin = params.sonar_accuracy * ranges + resolution + EVIDENCE_SLACK
        clear = (ranges > params.sonar_min_range)[None, :] & (off <= half) & (dist + margin[None, :] < ranges[None, :])
        through |= clear.any(axis=1)
    return [bool(t) for t in through]


def views_at(views: Sequence[View], pose: Pose) -> tuple[View, ...]:
    """The views read where ``pose`` is: within ``VIEW_STEP_M`` and ``VIEW_STEP_RAD`` of it (the supervisor keeps no
    second view closer than that, so these are the rings of a robot that has stood there since)."""
    return tuple(v for v in views if math.hypot(v.pose.x - pose.x, v.pose.y - pose.y) < VIEW_STEP_M
                 and abs(math.remainder(v.pose.theta - pose.theta, 2 * math.pi)) < VIEW_STEP_RAD)


def opening_seen_through(door: Door, views: Sequence[View], params: RobotParams, *, resolution: float) -> bool:
    """Whether a ring of ``views`` saw through some point of ``door``'s opening (:func:`seen_through`, one point a
    cell along the segment, its ends left out): then the door is not shut, whatever fills the rest of it."""
    (ax, ay), (bx, by) = door.start, door.end
    n = max(1, math.floor(math.dist(door.start, door.end) / resolution))
    points = [(ax + (bx - ax) * k / n, ay + (by - ay) * k / n) for k in range(1, n)]
    return any(seen_through(points, views, params, resolution=resolution))


def door_line_echoes(found: Sequence[Echo], pose: Pose, doors: Sequence[Door], params: RobotParams, *,
                     reach: float, resolution: float) -> tuple[Echo, ...]:
    """The echoes of ``found`` (one ring read at ``pose``) within ``reach`` of the rim that a passable door's opening
    explains and the map does not (the module docstring): the doorway in that beam is filled."""
    half = params.sonar_beam_width / 2
    out = []
    for e in found:
        if e.range > reach or e.range >= params.sonar_max_range:
            continue
        axis = pose.theta + e.bearing
        for door in doors:
            near = _opening_in_cone(pose, axis, half, door, params.radius)
            if near is None:
                continue
            rim = near - params.radius
            slack = params.sonar_accuracy * e.range + params.governor_margin
            if e.range <= rim + slack and e.expected > rim + resolution:
                out.append(e)
                break
    return tuple(out)


def _opening_in_cone(pose: Pose, axis: float, half: float, door: Door, radius: float) -> float | None:
    """The distance from ``pose`` to the nearest point of ``door``'s opening within ``half`` of bearing ``axis``,
    ``None`` when the cone misses the opening or the robot stands in it."""
    (ax, ay), (bx, by) = door.start, door.end
    t = np.linspace(0.0, 1.0, 41)
    xs, ys = ax + t * (bx - ax) - pose.x, ay + t * (by - ay) - pose.y
    dist = np.hypot(xs, ys)
    off = np.abs(np.remainder(np.arctan2(ys, xs) - axis + math.pi, 2 * math.pi) - math.pi)
    inside = off <= half
    if not inside.any():
        return None
    near = float(dist[inside].min())
    return near if near > radius else None


def unexplained(found: Sequence[Echo], grid: Grid, params: RobotParams, *, reach: float,
                slack: float = EVIDENCE_SLACK) -> tuple[Echo, ...]:
    """The echoes within ``reach`` of the rim that fall short of the map's prediction by more than the tolerance."""
    out = []
    for e in found:
        if e.range >= params.sonar_max_range or e.range > reach:
            continue
        tolerance = slack + params.sonar_accuracy * e.range + 2 * grid.resolution
        if e.range + tolerance < e.expected:
            out.append(e)
    return tuple(out)
