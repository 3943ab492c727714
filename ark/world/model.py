"""The frozen world model: what a parsed ``.ark`` file means, in metres.

Items keep their order of appearance so the canonical printer is stable. ``World.source_unit``
records the unit the file was written in; it is informative only and takes no part in equality
(every length is already in metres).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

__all__ = [
    "DOOR_STATES",
    "MAX_COORDINATE",
    "MAX_COST",
    "REGION_KINDS",
    "UNITS",
    "Cylinder",
    "Door",
    "DoorState",
    "Item",
    "Landmark",
    "Obstacle",
    "Place",
    "Point",
    "Region",
    "Wall",
    "World",
]

Point = tuple[float, float]
DoorState = Literal["open", "closed", "unknown"]
DOOR_STATES: tuple[DoorState, ...] = ("open", "closed", "unknown")

# Metres per unit, for every unit the language accepts.
UNITS: dict[str, float] = {
    "meter": 1.0,
    "metre": 1.0,
    "centimeter": 0.01,
    "millimeter": 0.001,
    "foot": 0.3048,
    "inch": 0.0254,
}

# The largest magnitude of any length or coordinate, in metres: a thousand kilometres is far beyond any
# building, and keeps every derived quantity (areas, cell counts, squared distances) well inside a float.
MAX_COORDINATE = 1.0e6

# The largest region cost multiplier: beyond it a region is a wall, which the map should say instead.
MAX_COST = 1.0e6

# Region kinds with a documented meaning; other identifiers are accepted and treated alike.
REGION_KINDS: dict[str, str] = {
    "ramp": "a sloped floor (e.g. the ramp out of the York lab): passable, at a cost",
    "rough": "rough floor such as cable trays or drainage covers: passable, at a cost",
}


@dataclass(frozen=True, slots=True)
class Place:
    """A named location (``name (x, y) "Label";``)."""

    name: str
    x: float
    y: float


@dataclass(frozen=True, slots=True)
class Wall:
    """A planar wall segment from ``start`` to ``end``, with an optional elevation range."""

    name: str
    start: Point
    end: Point
    elevation: tuple[float, float] | None = None


@dataclass(frozen=True, slots=True)
class Cylinder:
    """A circular obstacle (a pillar) of ``radius`` around ``center``."""

    name: str
    center: Point
    radius: float
    elevation: tuple[float, float] | None = None


Obstacle = Wall | Cylinder


@dataclass(frozen=True, slots=True)
class Landmark:
    """A visually identifiable landmark of some ``kind`` (e.g. ``dial``) used for localisation."""

    name: str
    kind: str
    position: Point
    elevation: tuple[float, float] | None = None


@dataclass(frozen=True, slots=True)
class Region:
    """A floor region (ramp, rough floor) whose forward motion cost is multiplied by ``cost`` (>= 1)."""

    name: str
    kind: str
    polygon: tuple[Point, ...]
    cost: float


@dataclass(frozen=True, slots=True)
class Door:
    """A door spanning ``start`` to ``end``; ``state`` is open, closed or unknown (the default)."""

    name: str
    start: Point
    end: Point
    state: DoorState = "unknown"


Item = Place | Wall | Cylinder | Landmark | Region | Door


@dataclass(frozen=True, slots=True)
class World:
    """A whole landscape: bounds, elevation range and items, all in metres."""

    landscape: str
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    elevation: tuple[float, float] | None = None
    places: tuple[Place, ...] = ()
    obstacles: tuple[Obstacle, ...] = ()
    landmarks: tuple[Landmark, ...] = ()
    regions: tuple[Region, ...] = ()
    doors: tuple[Door, ...] = ()
    source_unit: str = field(default="meter", compare=False)

    @property
    def walls(self) -> tuple[Wall, ...]:
        """The obstacles that are walls."""
        return tuple(o for o in self.obstacles if isinstance(o, Wall))

    @property
    def cylinders(self) -> tuple[Cylinder, ...]:
        """The obstacles that are cylinders."""
        return tuple(o for o in self.obstacles if isinstance(o, Cylinder))

    @property
    def width(self) -> float:
        """Extent along x in metres."""
        return self.x_range[1] - self.x_range[0]

    @property
    def height(self) -> float:
        """Extent along y in metres."""
        return self.y_range[1] - self.y_range[0]

    def place(self, label: str) -> Place:
        """The named place ``label``; raises ``KeyError`` listing the known names when absent."""
        for p in self.places:
            if p.name == label:
                return p
        known = ", ".join(repr(p.name) for p in self.places) or "none"
        raise KeyError(f"no place named {label!r} (known: {known})")

    def door(self, name: str) -> Door:
        """The door called ``name``; raises ``KeyError`` when absent."""
        for d in self.doors:
            if d.name == name:
                return d
        raise KeyError(f"no door named {name!r}")
