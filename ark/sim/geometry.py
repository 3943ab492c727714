"""The obstacles of a simulated scene as primitives: what the physics engine and the sonar both see.

Every obstacle gets an integer id and a kind; it is made of thick segments (capsules of a given radius)
and circles. For the sonar a capsule is decomposed exactly into its two side segments and two end circles,
so the exact cone model and the physics engine agree on the surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ark.sim.sonar import FloatArray, IntArray

__all__ = ["KINDS", "MOVING_KINDS", "ObstacleInfo", "Primitives", "capsule_parts"]

# mapped: in the world file; unmodelled: placed by the scenario only; moving: people
KINDS = ("wall", "cylinder", "door", "box", "railing", "person")
MOVING_KINDS = frozenset({"person"})


@dataclass(frozen=True, slots=True)
class ObstacleInfo:
    """An obstacle's identity in a run: id (index), name and kind (one of :data:`KINDS`)."""

    ident: int
    name: str
    kind: str

    @property
    def moving(self) -> bool:
        """Whether the obstacle moves by itself (a person)."""
        return self.kind in MOVING_KINDS


def capsule_parts(x0: float, y0: float, x1: float, y1: float,
                  radius: float) -> tuple[list[list[float]], list[list[float]]]:
    """The surface of a capsule (segment thickened by ``radius``): two side segments and two end circles."""
    if radius <= 0:
        return [[x0, y0, x1, y1]], []
    length = math.hypot(x1 - x0, y1 - y0)
    circles = [[x0, y0, radius], [x1, y1, radius]]
    if length == 0:
        return [], circles[:1]
    nx, ny = -(y1 - y0) / length * radius, (x1 - x0) / length * radius
    segments = [[x0 + nx, y0 + ny, x1 + nx, y1 + ny], [x0 - nx, y0 - ny, x1 - nx, y1 - ny]]
    return segments, circles


class Primitives:
    """Accumulates sonar primitives (segments, circles) tagged by obstacle id, then freezes them to arrays."""

    def __init__(self) -> None:
        self._segments: list[list[float]] = []
        self._segment_ids: list[int] = []
        self._circles: list[list[float]] = []
        self._circle_ids: list[int] = []

    def add_capsule(self, ident: int, x0: float, y0: float, x1: float, y1: float, radius: float) -> None:
        """Add a thick segment belonging to obstacle ``ident``."""
        segments, circles = capsule_parts(x0, y0, x1, y1, radius)
        self._segments += segments
        self._segment_ids += [ident] * len(segments)
        self._circles += circles
        self._circle_ids += [ident] * len(circles)

    def add_circle(self, ident: int, cx: float, cy: float, radius: float) -> None:
        """Add a circle belonging to obstacle ``ident``."""
        self._circles.append([cx, cy, radius])
        self._circle_ids.append(ident)

    def arrays(self) -> tuple[FloatArray, FloatArray, IntArray, IntArray]:
        """``(segments (N, 4), circles (M, 3), segment ids, circle ids)`` as numpy arrays."""
        return (
            np.array(self._segments, dtype=np.float64).reshape(-1, 4),
            np.array(self._circles, dtype=np.float64).reshape(-1, 3),
            np.array(self._segment_ids, dtype=np.int64),
            np.array(self._circle_ids, dtype=np.int64),
        )
