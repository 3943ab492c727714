"""Semantic rules of the world language, checked on the model alone (no source text needed).

The parser calls ``located_problems`` and reports the first problem at the offending item's source
position; the map editor calls ``problems`` on worlds it builds from JSON. Geometry tests (polygon
self-intersection) are exact: floats are converted to ``Fraction`` for every orientation test.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction

from ark.world.model import DOOR_STATES, Cylinder, Point, Wall, World

__all__ = ["IDENT", "Locus", "Problem", "located_problems", "problems"]

# The language's identifiers; names and kinds must match so the printed text parses back.
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True, slots=True)
class Problem:
    """A semantic problem: ``item`` is the identifier or place label at fault, ``None`` for the header."""

    item: str | None
    message: str

    def __str__(self) -> str:
        return f"{self.item}: {self.message}" if self.item is not None else self.message


@dataclass(frozen=True, slots=True)
class Locus:
    """Where a problem sits in the model: a header field (``landscape``, ``width``, ``height``,
    ``elevation``) with index 0, or the ``index``-th entry of an item tuple (``places``, ``obstacles``,
    ``landmarks``, ``regions``, ``doors``)."""

    field: str
    index: int = 0


def _fmt(p: Point) -> str:
    return f"({p[0]!r}, {p[1]!r})"


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _cross(o: Point, a: Point, b: Point) -> Fraction:
    ox, oy = Fraction(o[0]), Fraction(o[1])
    return (Fraction(a[0]) - ox) * (Fraction(b[1]) - oy) - (Fraction(a[1]) - oy) * (Fraction(b[0]) - ox)


def _sign(v: Fraction) -> int:
    return (v > 0) - (v < 0)


def _on_segment(a: Point, b: Point, p: Point) -> bool:
    """``p`` (already collinear with a-b) lies within the segment's bounding box."""
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _boxes_meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    return max(min(a[0], b[0]), min(c[0], d[0])) <= min(max(a[0], b[0]), max(c[0], d[0])) and max(
        min(a[1], b[1]), min(c[1], d[1])
    ) <= min(max(a[1], b[1]), max(c[1], d[1]))


def segments_meet(a: Point, b: Point, c: Point, d: Point) -> bool:
    """Whether closed segments a-b and c-d share at least one point (exact)."""
    if not _boxes_meet(a, b, c, d):
        return False
    d1, d2 = _sign(_cross(c, d, a)), _sign(_cross(c, d, b))
    d3, d4 = _sign(_cross(a, b, c)), _sign(_cross(a, b, d))
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True
    return (
        (d1 == 0 and _on_segment(c, d, a))
        or (d2 == 0 and _on_segment(c, d, b))
        or (d3 == 0 and _on_segment(a, b, c))
        or (d4 == 0 and _on_segment(a, b, d))
    )


def polygon_defect(polygon: tuple[Point, ...]) -> str | None:
    """Why ``polygon`` (>= 3 points) is not a simple polygon, or ``None`` when it is."""
    n = len(polygon)
    seen: dict[Point, int] = {}
    for i, v in enumerate(polygon):
        if v in seen:
            return f"is self-intersecting: points {seen[v] + 1} and {i + 1} coincide at {_fmt(v)}"
        seen[v] = i
    edges = [(polygon[i], polygon[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        a, b = edges[i]
        for j in range(i + 1, n):
            c, d = edges[j]
            if j == i + 1 or (i == 0 and j == n - 1):
                # Adjacent edges share one vertex; they may only meet there, so folding back is a defect.
                shared, p, q = (b, a, d) if j == i + 1 else (a, b, c)
                if _cross(shared, p, q) == 0 and (
                    (Fraction(p[0]) - Fraction(shared[0])) * (Fraction(q[0]) - Fraction(shared[0]))
                    + (Fraction(p[1]) - Fraction(shared[1])) * (Fraction(q[1]) - Fraction(shared[1]))
                    > 0
                ):
                    return f"is self-intersecting: edges {i + 1} and {j + 1} overlap"
            elif segments_meet(a, b, c, d):
                return f"is self-intersecting: edges {i + 1} and {j + 1} cross"
    return None


def _range_problem(name: str, r: tuple[float, float], strict: bool) -> str | None:
    low, high = r
    if not _finite(low, high):
        return f"{name}: bounds must be finite numbers"
    if strict and low >= high:
        return f"{name}: the low bound {low!r} must be below the high bound {high!r}"
    if not strict and low > high:
        return f"{name}: the low bound {low!r} must not exceed the high bound {high!r}"
    return None


def located_problems(world: World) -> list[tuple[Problem, Locus]]:
    """Every semantic problem of ``world`` with its place in the model, header first, then items by kind."""
    found: list[tuple[Problem, Locus]] = []
    if not IDENT.fullmatch(world.landscape):
        found.append((Problem(None, f"landscape name {world.landscape!r} is not an identifier"), Locus("landscape")))
    for field, r, strict in (("width", world.x_range, True), ("height", world.y_range, True)):
        msg = _range_problem(field, r, strict)
        if msg:
            found.append((Problem(None, msg), Locus(field)))
    if world.elevation is not None:
        msg = _range_problem("elevation", world.elevation, False)
        if msg:
            found.append((Problem(None, msg), Locus("elevation")))
    found += [(p, Locus(f, i)) for f, i, p in _item_problems(world)]
    return found


def problems(world: World) -> list[Problem]:
    """Every semantic problem of ``world`` (empty when it is valid)."""
    return [p for p, _ in located_problems(world)]


def _item_problems(world: World) -> Iterator[tuple[str, int, Problem]]:
    (x0, x1), (y0, y1) = world.x_range, world.y_range
    bounds_ok = _finite(x0, x1, y0, y1)

    def point(p: Point) -> str | None:
        if not _finite(*p):
            return f"point {_fmt(p)} is not finite"
        if bounds_ok and not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            return f"point {_fmt(p)} is outside the world (x {x0!r} to {x1!r}, y {y0!r} to {y1!r})"
        return None

    def points(*ps: Point) -> str | None:
        for p in ps:
            msg = point(p)
            if msg:
                return msg
        return None

    def elevation(r: tuple[float, float] | None) -> str | None:
        return None if r is None else _range_problem("elevation", r, False)

    labels: set[str] = set()
    for i, place in enumerate(world.places):
        msg = None
        if '"' in place.name or "\n" in place.name or "\r" in place.name:
            msg = "a place name may not contain a double quote or a line break"
        elif place.name in labels:
            msg = f"duplicate place name {place.name!r}"
        else:
            msg = point((place.x, place.y))
        labels.add(place.name)
        if msg:
            yield "places", i, Problem(place.name, msg)

    idents: set[str] = set()

    def ident(name: str, kind: str | None = None) -> str | None:
        if not IDENT.fullmatch(name):
            return f"{name!r} is not an identifier"
        if kind is not None and not IDENT.fullmatch(kind):
            return f"kind {kind!r} is not an identifier"
        if name in idents:
            return f"duplicate identifier {name!r}"
        return None

    for i, o in enumerate(world.obstacles):
        msg = ident(o.name)
        if msg is None:
            if isinstance(o, Wall):
                msg = points(o.start, o.end)
                if msg is None and o.start == o.end:
                    msg = f"zero-length wall: both ends are {_fmt(o.start)}"
            elif isinstance(o, Cylinder):
                if not _finite(o.radius) or o.radius <= 0:
                    msg = f"radius must be positive, found {o.radius!r}"
                else:
                    msg = point(o.center)
        msg = msg or elevation(o.elevation)
        idents.add(o.name)
        if msg:
            yield "obstacles", i, Problem(o.name, msg)

    for i, m in enumerate(world.landmarks):
        msg = ident(m.name, m.kind) or point(m.position) or elevation(m.elevation)
        idents.add(m.name)
        if msg:
            yield "landmarks", i, Problem(m.name, msg)

    for i, r in enumerate(world.regions):
        msg = ident(r.name, r.kind)
        if msg is None:
            if len(r.polygon) < 3:
                msg = f"a polygon needs at least 3 points, found {len(r.polygon)}"
            else:
                msg = points(*r.polygon)
                if msg is None:
                    defect = polygon_defect(r.polygon)
                    msg = None if defect is None else f"polygon {defect}"
        if msg is None and (not _finite(r.cost) or r.cost < 1):
            msg = f"cost must be at least 1, found {r.cost!r}"
        idents.add(r.name)
        if msg:
            yield "regions", i, Problem(r.name, msg)

    for i, d in enumerate(world.doors):
        msg = ident(d.name) or points(d.start, d.end)
        if msg is None and d.start == d.end:
            msg = f"zero-length door: both ends are {_fmt(d.start)}"
        if msg is None and d.state not in DOOR_STATES:
            msg = f"door state must be open, closed or unknown, found {d.state!r}"
        idents.add(d.name)
        if msg:
            yield "doors", i, Problem(d.name, msg)
