"""Peephole optimisation: a lattice path as straight segments and rotations, and the subgoals for SETGOAL.

Consecutive forward moves along one heading merge into one straight ``forward`` segment; consecutive rotation
steps the same way merge into one ``rotate`` segment. :func:`expand` turns segments back into the lattice
states, so the merged plan provably covers exactly the original's poses (and therefore its swept cells).

:func:`subgoals` gives the reactive layer's goals: the end of every straight segment, facing the heading the
plan takes next there (a rotation in place folds into the subgoal before it; a rotation before any motion
becomes a subgoal at the start position).

:func:`smooth` (off by default) drops subgoals that a straight line of sight makes unnecessary: from each kept
subgoal it jumps to the farthest later one whose connecting segment touches only cells free at every heading
(:meth:`Grid.line_clear`, checked cell by cell). Smoothed subgoals leave the lattice, so the certificate's
optimality claim is about the unsmoothed plan; the clearance guarantee is the same as for lattice moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
import numpy.typing as npt

from ark.planner.grid import Grid
from ark.planner.lattice import heading_angles, move_vectors, state_index, state_parts
from ark.types import Pose

__all__ = ["Segment", "expand", "segments_of", "smooth", "subgoals"]

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True, slots=True)
class Segment:
    """A straight run (``forward``: ``steps`` moves along heading ``k_from``) or a turn in place (``rotate``:
    ``steps`` heading steps, ``direction`` +1 counter-clockwise or -1 clockwise, from ``k_from`` to ``k_to``)."""

    kind: str
    start: Pose
    end: Pose
    steps: int
    k_from: int
    k_to: int
    direction: int = 0
    cell_from: tuple[int, int] = (0, 0)

    def to_json(self) -> dict[str, object]:
        """A JSON-ready dict (angles in degrees)."""
        return {
            "kind": self.kind,
            "from": [self.start.x, self.start.y, self.start.theta_deg],
            "to": [self.end.x, self.end.y, self.end.theta_deg],
            "steps": self.steps,
        }


def _pose(k: int, r: int, c: int, origin: tuple[float, float], res: float, angles: list[float]) -> Pose:
    return Pose(origin[0] + c * res, origin[1] + r * res, angles[k])


def segments_of(
    path: IntArray, shape: tuple[int, int], headings: int, origin: tuple[float, float], resolution: float
) -> list[Segment]:
    """Merge a lattice path (state numbers) into segments."""
    angles = heading_angles(headings).tolist()
    parts = [state_parts(int(s), shape) for s in path]
    out: list[Segment] = []
    for (k0, r0, c0), (k1, r1, c1) in pairwise(parts):
        if (r0, c0) == (r1, c1):
            direction = 1 if (k1 - k0) % headings == 1 else -1
            kind = "rotate"
        else:
            direction = 0
            kind = "forward"
        last = out[-1] if out else None
        same_run = kind == "rotate" or k0 == k1 == last.k_to if last is not None else False
        if last is not None and last.kind == kind and last.direction == direction and same_run:
            out[-1] = Segment(
                kind, last.start, _pose(k1, r1, c1, origin, resolution, angles), last.steps + 1,
                last.k_from, k1, direction, last.cell_from,
            )
        else:
            out.append(
                Segment(
                    kind, _pose(k0, r0, c0, origin, resolution, angles), _pose(k1, r1, c1, origin, resolution, angles),
                    1, k0, k1, direction, (r0, c0),
                )
            )
    return out


def expand(segments: list[Segment], shape: tuple[int, int], headings: int) -> IntArray:
    """The lattice states the segments pass through, start included (the inverse of :func:`segments_of`)."""
    if not segments:
        return np.zeros(0, dtype=np.int64)
    vecs = move_vectors(headings)
    k = segments[0].k_from
    r, c = segments[0].cell_from
    states = [state_index(k, r, c, shape)]
    for seg in segments:
        for _ in range(seg.steps):
            if seg.kind == "rotate":
                k = (k + seg.direction) % headings
            else:
                c, r = c + int(vecs[k, 0]), r + int(vecs[k, 1])
            states.append(state_index(k, r, c, shape))
    return np.array(states, dtype=np.int64)


def subgoals(segments: list[Segment]) -> list[Pose]:
    """The (x, y, theta) subgoals for the reactive layer's SETGOAL, in order."""
    goals: list[Pose] = []
    previous: Segment | None = None
    for seg in segments:
        if seg.kind == "forward":
            goals.append(seg.end)
        elif previous is not None and previous.kind == "forward":
            goals[-1] = Pose(goals[-1].x, goals[-1].y, seg.end.theta)
        else:
            goals.append(Pose(seg.start.x, seg.start.y, seg.end.theta))
        previous = seg
    return goals


def smooth(start: Pose, goals: list[Pose], grid: Grid) -> list[Pose]:
    """Shortcut ``goals`` (reached in order from ``start``) along clear lines of sight; the last goal is kept.

    Each kept subgoal faces along the leg that leaves it; the last keeps the plan's final heading.
    """
    if not goals:
        return []
    points = [start, *goals]
    kept: list[Pose] = []
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1 and not grid.line_clear((points[i].x, points[i].y), (points[j].x, points[j].y)):
            j -= 1
        kept.append(points[j])
        i = j
    out = [
        Pose(a.x, a.y, math.atan2(b.y - a.y, b.x - a.x) if (a.x, a.y) != (b.x, b.y) else a.theta)
        for a, b in pairwise(kept)
    ]
    return [*out, kept[-1]]
